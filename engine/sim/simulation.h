// One simulation: a world built from a scene, its controllers and observers on a step
// bus, the log, frames and the summary. Everything belongs to this object; two
// simulations in one process share nothing.
#pragma once

#include <atomic>
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/io/channel_table.h"
#include "engine/io/frame_sink.h"
#include "engine/io/log_schedule.h"
#include "engine/spec/spec.h"
#include "engine/sim/plugin_loader.h"
#include "engine/sim/step_bus.h"
#include "engine/core/world.h"
#include "tvsim/controller.h"

namespace tvsim {

class LogWriter;

struct RunOptions {
  std::string out_dir;                    // "" = write nothing (tests); else log.csv, summary.json, manifest.json, frames/
  bool quiet = false;                     // no progress output
  bool frames = true;                     // render the scene's cameras (through frame_sink)
  FrameSinkFactory frame_sink;            // the renderer; scenes with cameras need it when frames is set
  std::vector<std::string> command_line;  // for the manifest
  std::string scene_hash;                 // for the manifest
};

struct RunResult {
  RunStatus status = RunStatus::Running;
  std::string reason;
  long steps = 0;
  double time = 0.0;       // [s] simulated
  double wall_time = 0.0;  // [s]
  nlohmann::json summary;  // what summary.json holds
};

// Set from a signal handler (SIGINT, SIGTERM); every running simulation stops after its
// current step with status "interrupted".
std::atomic<int>& interrupt_signal();

const char* status_name(RunStatus s);

class Simulation {
 public:
  // Builds the world, loads plugins, creates and initialises controllers, opens outputs.
  // Throws InputError (bad input, with file:line).
  Simulation(const SceneSpec& spec, RunOptions options, const ControllerRegistry* builtins = nullptr);
  ~Simulation();

  RunResult run();

  // Ends the run after the current step. The first request wins.
  void request_stop(RunStatus status, const std::string& reason);

  World& world() { return *world_; }
  StepBus& bus() { return bus_; }
  const ChannelTable& channels() const { return channels_; }
  Controller* controller(const std::string& name);

 private:
  void write_manifest() const;
  void capture_frames(double t);
  nlohmann::json make_summary(const RunResult& r);
  void progress(long k, long n, bool final);

  const SceneSpec& spec_;
  RunOptions opt_;
  PluginLibraries libraries_;   // outlives the registry and the controllers made from it
  ControllerRegistry registry_;
  std::unique_ptr<World> world_;
  StepBus bus_;
  ChannelTable channels_;
  struct ControllerSlot {
    std::string name;
    std::unique_ptr<Controller> ctl;
    Plant* plant = nullptr;
    std::unique_ptr<ParamMap> params;  // the scene's, with the type's declarations
    ControllerContext ctx;
  };
  std::vector<ControllerSlot> controllers_;
  std::unique_ptr<LogWriter> log_;
  LogSchedule log_schedule_;
  nlohmann::json log_info_;  // the manifest's and summary's "log"
  std::unique_ptr<FrameSink> recorder_;
  std::vector<LinkPose> poses_;
  Drawables drawables_;
  std::vector<std::string> events_;
  RunStatus stop_status_ = RunStatus::Running;
  std::string stop_reason_;
  double time_ = 0.0;
  std::chrono::steady_clock::time_point start_, last_progress_;
  bool tty_ = false;
  int last_decile_ = -1;
};

}  // namespace tvsim
