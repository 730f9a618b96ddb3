// Frames of a run: loads the scene's meshes, renders every camera offscreen (OSMesa) at
// its period with overlays, writes PNG frames (plus depth and segmentation images when
// asked) on a worker thread, and encodes video.mp4 with ffmpeg at the end.
//
// Layout of a run directory:
//   frames/<camera>/000000.png        RGB, 8 bit
//   frames/<camera>/depth_000000.png  16-bit grey: distance along the view axis [mm], 0 = nothing
//   frames/<camera>/seg_000000.png    RGB segmentation colours (black = nothing), map in the summary
//   video.mp4 (one camera asks) or video_<camera>.mp4 (several)
#pragma once

#include "tvsim/export.h"
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/io/frame_sink.h"
#include "engine/render/plot.h"
#include "engine/spec/spec.h"

namespace tvsim {

class FrameRecorder final : public FrameSink {
 public:
  // Loads every mesh of every visual now (errors: InputError at the visual's file:line),
  // checks every camera's overlays (InputError at their lines), and creates the OSMesa
  // context only if the scene has cameras. Creates out_dir/frames/<camera>/.
  static std::unique_ptr<FrameRecorder> create(const SceneSpec& spec, const std::string& out_dir);
  // The factory a RunOptions takes (engine/io/frame_sink.h).
  TVSIM_API static FrameSinkFactory factory();
  // The same checks as create() (meshes, cameras, overlays and their channels) without an
  // OpenGL context and without writing anything: RunOptions::frame_check, `tvsim check`.
  static FrameCheck checker();
  ~FrameRecorder() override;

  bool active() const;             // any camera
  long next_frame_step() const override;  // earliest step a camera wants a frame (LONG_MAX without cameras)
  // Called after a physics step at simulated time t = k dt; renders every camera whose
  // period is due: camera frame m is at step k_m of its period (tvsim/schedule.h: every
  // n-th step when the period is n steps), the first at step 0. An overlay channel that is
  // not in the log: InputError at the overlay's line.
  void capture(double t, const std::vector<LinkPose>& poses, const Drawables& drawables,
               const ChannelLookup& lookup) override;
  // The same without anything beyond the visuals.
  void capture(double t, const std::vector<LinkPose>& poses, const ChannelLookup& lookup) {
    capture(t, poses, Drawables{}, lookup);
  }
  // Waits for pending PNG writes, encodes videos where asked, returns
  // {"gl": ..., "cameras": {name: {frames, fps, width, height, dir, video, blank_frames,
  //  render_ms}}, "segmentation": {body: [r, g, b]}, "warnings": [...]}.
  nlohmann::json finish() override;
  // The first frame that could not be written ("" when none); finish() lists them all
  // under "errors".
  std::string write_error() const override;

  const std::string& gl_description() const;  // GL version and renderer ("" without cameras)

 private:
  FrameRecorder();
  struct Impl;
  static void prepare(Impl& impl, const SceneSpec& spec);
  std::unique_ptr<Impl> impl_;
};

// The colour a body has in segmentation images (index in SceneSpec::bodies; statics use -1).
void segmentation_color(int body_index, unsigned char rgb[3]);

}  // namespace tvsim
