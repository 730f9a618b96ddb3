// One simulation: a world built from a scene, its controllers and observers on a step
// bus, the log, frames and the summary. Everything belongs to this object; two
// simulations in one process share nothing (except the signal flag below).
//
// Constructing a Simulation validates everything a run needs before its first step
// (world, plugins, controllers, log patterns, plot channels, cameras through
// RunOptions::frame_check) and touches no file; `tvsim check` is exactly this. run()
// then claims the run directory (engine/sim/run_directory.h) and writes it in this order:
//   summary.json (status "running": a killed run is recognisably unfinished),
//   manifest.json, log.csv header, frames/, ... rows and frames ..., plots,
//   summary.json (how the run ended), then the directory is put in place.
// Every way of ending that the process survives (done, failed, interrupted by SIGINT,
// SIGTERM or SIGHUP, an I/O error) gets its final summary; a fatal signal (a crash) gets
// a summary with status "crashed" from a signal handler; SIGKILL leaves the "running" one.
#pragma once

#include "tvsim/export.h"
#include <atomic>
#include <chrono>
#include <exception>
#include <functional>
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

class CrashGuard;
class LogWriter;
class RunDirectory;

// A file of the scene as it was read (the scene, its includes, the models it imports),
// kept in the run directory under `rel` (a plain relative path under "scene/").
struct RunFileCopy {
  std::string source;  // as the scene reader named it
  std::string rel;     // "scene/pendulum.xml"
  std::string sha256;  // of bytes
  std::string bytes;
};

// A file the run read besides the scene's own (a plugin library, a mesh and its side
// files), with its SHA-256, for the manifest's "inputs".
struct RunInput {
  std::string kind;  // "plugin", "mesh"
  std::string file;
  std::string sha256;
};

struct RunOptions {
  std::string out_dir;                    // "" = write nothing (tests, check); else the run directory
  bool overwrite = false;                 // out_dir may hold a previous run, which the new one replaces when it ends
  bool managed_dir = false;               // out_dir is made empty and owned by the caller (a campaign's case): no lock
  bool quiet = false;                     // no progress output
  bool frames = true;                     // render the scene's cameras (through frame_sink)
  bool plots = true;                      // the scene's <plot>s will be drawn: their channels must be logged
  bool load_plugins = true;               // false: <plugin> libraries are not loaded (their code never runs) and
                                          // the constructor refuses a scene that has one, after checking the rest
  long max_steps = -1;                    // >= 0: stop after this many steps (status "interrupted")
  FrameSinkFactory frame_sink;            // the renderer; scenes with cameras need it when frames is set
  FrameCheck frame_check;                 // validates the cameras without rendering (check and start-up)
  // Called after a run that is done, before the final summary, with the directory being
  // written (the CLI draws the plots); what it returns goes to the summary under "plots".
  // An IoError makes the run's status io_error.
  std::function<nlohmann::json(const std::string& dir)> post_run;
  std::vector<std::string> command_line;  // for the manifest
  // Every row the log samples (the scene's <log channels>, logged_channels() order, at its
  // schedule and the last state reached), with or without a run directory: the values of
  // the one read the log files get too. Called on the stepping thread.
  std::function<void(double t, const std::vector<double>& row)> log_tap;
  std::string scene_hash;                 // for the manifest
  std::vector<RunFileCopy> scene_copies;  // written to the run directory and listed in the manifest
  std::vector<RunInput> inputs;           // for the manifest
};

struct RunResult {
  RunStatus status = RunStatus::Running;
  std::string reason;
  long steps = 0;
  double time = 0.0;       // [s] simulated
  double wall_time = 0.0;  // [s]
  nlohmann::json summary;  // what summary.json holds
  std::string kept_in;     // a replacing run that did not end done: where it stays ("" otherwise)
};

// Set from a signal handler (SIGINT, SIGTERM, SIGHUP); every running simulation stops
// after its current step with status "interrupted".
TVSIM_API std::atomic<int>& interrupt_signal();

TVSIM_API const char* status_name(RunStatus s);

// Public to the front ends (the Python package): exported from libtvsim.so (tvsim/export.h).
class TVSIM_API Simulation {
 public:
  // Builds the world, loads plugins, creates and initialises controllers and checks the
  // outputs' requests (log patterns, plot channels, cameras). Writes nothing.
  // Throws InputError (bad input, with file:line).
  Simulation(const SceneSpec& spec, RunOptions options, const ControllerRegistry* builtins = nullptr);
  // The same around a world built in code (for instance an AnalyticWorld around a model
  // made and set up by a test): the spec gives the physics step and duration, the
  // controllers (each on the world's plant its `body` names), the log and the outputs;
  // its plant descriptions are not used.
  Simulation(const SceneSpec& spec, std::unique_ptr<World> world, RunOptions options,
             const ControllerRegistry* builtins = nullptr);
  ~Simulation();

  // Runs to the end. Throws InputError when the run directory is refused or bad input
  // shows only once running (after writing the summary), IoError when the run directory
  // cannot be started (nothing is left behind then); an I/O error during the run is the
  // status io_error instead.
  RunResult run();

  // The same run in parts, for a caller that steps it (run() is begin(), advance() to the
  // end, end()): begin() starts the outputs as run() does; advance(n) takes up to n more
  // steps of the one loop and returns how many it took, fewer only when the run ended (its
  // duration reached, a failure, a stop); end() makes the calls of the step reached (the
  // controllers' and the log's; a run ended before its duration is "interrupted"), the
  // final sample, the controllers' finish and the summary, and returns what run() would.
  // advance() pauses before the PreStep calls of the step it reaches: the state read and
  // written between two calls is what the next step's controllers see. Errors as run().
  void begin();
  long advance(long steps);
  RunResult end();
  bool ended() const;                 // advance() takes no more steps
  long step_index() const { return k_; }  // steps taken
  double time() const { return time_; }   // [s] k dt
  long step_total() const { return n_; }  // steps of the whole run (after begin())

  // Ends the run after the current step. The first request wins.
  void request_stop(RunStatus status, const std::string& reason);

  World& world() { return *world_; }
  StepBus& bus() { return bus_; }
  const ChannelTable& channels() const { return channels_; }
  Controller* controller(const std::string& name);
  // The channels the log holds (the scene's <log channels>) and when it samples them.
  const std::vector<const Channel*>& logged_channels() const { return logged_; }
  const LogSchedule& log_schedule() const { return log_schedule_; }

 private:
  // channels_complete = false: controllers of plugins that were not loaded would add
  // channels, so patterns and overlays are not checked against the channels (the rest is).
  void validate_outputs(bool channels_complete = true);
  void start_outputs(const std::string& dir);
  void write_manifest(const std::string& dir) const;
  nlohmann::json outputs_json() const;
  void capture_frames(double t);
  nlohmann::json make_summary(const RunResult& r);
  nlohmann::json base_summary() const;
  void finish_outputs(RunResult& r, const std::string& dir);
  void progress(long k, long n, bool final);
  long loop(long steps, bool final);
  void subscribe_log();
  void sample_log(double t, bool to_file);  // one read of the logged channels, to the log and the tap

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
    long every = 1;  // steps per call
    std::unique_ptr<ParamMap> params;  // the scene's, with the type's declarations
    ControllerContext ctx;
  };
  std::vector<ControllerSlot> controllers_;
  std::vector<const Channel*> logged_;
  std::unique_ptr<RunDirectory> dir_;
  std::unique_ptr<LogWriter> log_;
  LogSchedule log_schedule_;
  nlohmann::json log_info_;  // the manifest's and summary's "log"
  std::vector<double> log_row_;
  ChannelSampler log_sampler_;  // reads logged_ into log_row_, each group once
  std::unique_ptr<FrameSink> recorder_;
  std::vector<LinkPose> poses_;
  Drawables drawables_;
  std::vector<std::string> events_;
  long dropped_events_ = 0;
  nlohmann::json frames_, plots_;
  std::vector<std::string> output_files_;  // relative paths of what the run wrote (the manifest's "outputs")
  RunStatus stop_status_ = RunStatus::Running;
  std::string stop_reason_;
  double time_ = 0.0;
  // The loop's place (begin(), advance(), end()).
  bool begun_ = false, ended_ = false, finished_ = false;
  bool pre_done_ = false;     // the PreStep calls of step k_ have run
  bool logged_last_ = false;  // the log sampled step k_
  long k_ = 0, n_ = 0;
  std::string work_;          // the run directory being written ("" = none)
  std::unique_ptr<CrashGuard> crash_;
  std::exception_ptr bad_input_;
  std::chrono::steady_clock::time_point start_, last_progress_;
  std::string started_at_;
  bool tty_ = false;
  int last_decile_ = -1;
};

}  // namespace tvsim
