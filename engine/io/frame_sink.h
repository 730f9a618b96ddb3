// What the run loop hands rendered output to. The run loop (engine/sim) knows only this
// interface; the OSMesa renderer (engine/render, FrameRecorder) implements it, and the
// command line passes a factory in RunOptions, so a run loop without frames never links
// the renderer.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/core/world.h"

namespace tvsim {

struct SceneSpec;

using ChannelLookup = std::function<bool(const std::string& name, double& value)>;  // current value of a log channel

class FrameSink {
 public:
  virtual ~FrameSink() = default;
  // The earliest physics step at which a camera wants a frame (LONG_MAX when none does):
  // cameras are scheduled in whole steps by the one rule of tvsim/schedule.h.
  virtual long next_frame_step() const = 0;
  // Called at simulated time t [s] (a step's time, k dt) with the world's link poses and
  // what the physics holds (World::drawables); renders what is due.
  virtual void capture(double t, const std::vector<LinkPose>& poses, const Drawables& drawables,
                       const ChannelLookup& lookup) = 0;
  // Waits for pending writes and returns what the summary records under "frames".
  virtual nlohmann::json finish() = 0;
  // The first failure to write a frame or a video so far ("" when none). The run loop
  // polls it and ends the run with status io_error.
  virtual std::string write_error() const { return {}; }
};

// Creates the sink of a scene's cameras writing under out_dir; throws InputError at the
// offending element's line (a mesh that does not load, an unknown overlay).
using FrameSinkFactory = std::function<std::unique_ptr<FrameSink>(const SceneSpec& spec, const std::string& out_dir)>;

// Checks everything the factory would check (meshes load, camera sizes, overlays and the
// channels they name, which `has_channel` answers) without rendering or writing anything:
// InputError at the offending element's line. `tvsim check` and the run's start-up use it.
using FrameCheck =
    std::function<void(const SceneSpec& spec, const std::function<bool(const std::string& channel)>& has_channel)>;

}  // namespace tvsim
