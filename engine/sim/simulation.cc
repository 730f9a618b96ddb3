#include "engine/sim/simulation.h"
#include "engine/sim/build_world.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <exception>
#include <filesystem>

#include <fmt/format.h>

#include "tvsim/error.h"
#include "engine/core/rng.h"
#include "engine/io/io_error.h"
#include "engine/io/log_writer.h"
#include "engine/io/json_file.h"
#include "engine/physics/bullet_version.h"
#include "engine/sim/crash_guard.h"
#include "engine/sim/run_directory.h"
#include "engine/sim/version.h"
#include "engine/spec/steps.h"

namespace fs = std::filesystem;

namespace tvsim {

std::atomic<int>& interrupt_signal() {
  static std::atomic<int> s{0};
  return s;
}

const char* status_name(RunStatus s) {
  switch (s) {
    case RunStatus::Running: return "running";
    case RunStatus::Done: return "done";
    case RunStatus::Failed: return "failed";
    case RunStatus::Interrupted: return "interrupted";
    case RunStatus::IoError: return "io_error";
  }
  return "unknown";
}

namespace {

// Room kept free in the run directory for the final summary (a full disk still gets one).
constexpr std::size_t kSummaryReserve = 256 * 1024;
// At most this many events are listed in the summary (the rest are counted).
constexpr std::size_t kMaxEvents = 1000;

class MetricsTable : public Metrics {
 public:
  void set(const std::string& name, double value, const std::string& unit) override {
    if (std::isfinite(value)) {
      j_[name] = {{"value", value}, {"unit", unit}};
    } else {
      j_[name] = {{"value", nullptr}, {"unit", unit}, {"reason", fmt::format("the value is not finite ({})", value)}};
    }
  }
  void unavailable(const std::string& name, const std::string& unit, const std::string& reason) override {
    j_[name] = {{"value", nullptr}, {"unit", unit}, {"reason", reason}};
  }
  nlohmann::json j_ = nlohmann::json::object();
};

std::string fmt_duration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  if (s < 60) return fmt::format("{:.0f} s", s);
  if (s < 3600) return fmt::format("{:.0f} min {:02.0f} s", std::floor(s / 60), std::fmod(s, 60));
  return fmt::format("{:.0f} h {:02.0f} min", std::floor(s / 3600), std::fmod(s / 60, 60));
}

std::string utc_now() {
  std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string host_name() {
  char buf[256] = {0};
  if (gethostname(buf, sizeof buf - 1) != 0) return "";
  return buf;
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

}  // namespace

Simulation::Simulation(const SceneSpec& spec, RunOptions options, const ControllerRegistry* builtins)
    : Simulation(spec, nullptr, std::move(options), builtins) {}

Simulation::Simulation(const SceneSpec& spec, std::unique_ptr<World> world, RunOptions options,
                       const ControllerRegistry* builtins)
    : spec_(spec), opt_(std::move(options)), world_(std::move(world)), bus_(spec.physics.dt) {
  if (builtins) registry_ = *builtins;
  const bool plugins_skipped = !opt_.load_plugins && !spec.plugins.empty();
  if (opt_.load_plugins)
    for (const auto& p : spec.plugins) libraries_.load(p.path, p.loc, registry_);

  if (!world_) world_ = build_world(spec);
  world_->declare_channels(channels_);

  // Controllers, in scene order (the order of the step bus).
  std::vector<Plant*> plants = world_->plants();
  std::vector<std::string> unchecked;  // controllers whose type a plugin that was not loaded may define
  controllers_.reserve(spec.controllers.size());
  for (const ControllerSpec& cs : spec.controllers) {
    if (!registry_.has(cs.type)) {
      if (plugins_skipped) {
        unchecked.push_back(fmt::format("'{}' (type {})", cs.name, cs.type));
        continue;
      }
      std::string known;
      for (const auto& [k, f] : registry_.all()) known += (known.empty() ? "" : ", ") + k;
      throw InputError(cs.loc, "controller", fmt::format("unknown controller type '{}' (known: {})", cs.type, known));
    }
    Plant* plant = cs.body.empty() ? (plants.empty() ? nullptr : plants.front()) : world_->plant(cs.body);
    if (!plant) throw InputError(cs.loc, "controller", fmt::format("no plant named '{}' in the scene", cs.body));
    // A spec built in code has not met the reader: the same check, at the controller's line.
    const long every = controller_period_steps(cs.period, spec.physics.dt, cs.loc);
    ControllerSlot slot;
    slot.name = cs.name;
    slot.ctl = registry_.create(cs.type);
    slot.plant = plant;
    slot.ctx.name = cs.name;
    slot.ctx.plant = plant;
    // The scene's values, checked against the type's declarations when it has them.
    slot.params = std::make_unique<ParamMap>(cs.params);
    slot.params->declare(registry_.params(cs.type));
    slot.ctx.params = slot.params.get();
    slot.ctx.channels = &channels_;
    slot.ctx.dt = spec.physics.dt;
    slot.every = every;
    slot.ctx.period = double(every) * spec.physics.dt;
    slot.ctx.duration = spec.physics.duration;
    slot.ctx.seed = stream_seed(spec.physics.seed, "controller:" + cs.name);
    slot.ctx.stop = [this, name = cs.name](RunStatus s, const std::string& why) {
      request_stop(s == RunStatus::IoError ? RunStatus::Failed : s, fmt::format("controller '{}': {}", name, why));
    };
    controllers_.push_back(std::move(slot));
  }
  for (auto& slot : controllers_) {
    try {
      slot.ctl->init(slot.ctx);
    } catch (const std::invalid_argument& e) {
      throw InputError(slot.ctx.params->loc(), "controller", e.what());
    }
    slot.ctx.params->reject_unread();
    slot.ctl->reset();
    Controller* c = slot.ctl.get();
    Plant* p = slot.plant;
    bus_.subscribe_every(slot.name, Phase::PreStep, slot.every, [c, p](const StepInfo& s) { c->update(s.t, *p); });
  }

  try {
    log_schedule_ = spec.log.rate > 0 ? LogSchedule::at_rate(spec.log.rate, spec.physics.dt)
                                      : LogSchedule::every(spec.log.decimation < 1 ? 1 : spec.log.decimation);
  } catch (const std::invalid_argument& e) {
    throw InputError(spec.log.loc, "log", e.what());
  }
  validate_outputs();
  if (plugins_skipped) {
    const PluginSpec& p = spec.plugins.front();
    throw InputError(p.loc, "plugin",
                     fmt::format("'{}' was not loaded: checking a scene runs no library code unless asked to; pass "
                                 "--load-plugins to load {} and check {}",
                                 p.path, spec.plugins.size() > 1 ? "the scene's plugins" : "it",
                                 unchecked.empty() ? std::string("the scene with it")
                                                   : "the controllers " + join(unchecked)));
  }
  tty_ = isatty(STDERR_FILENO) != 0;
}

Simulation::~Simulation() = default;

// Everything the outputs will need, checked before anything is written.
void Simulation::validate_outputs() {
  const double dt = spec_.physics.dt;
  const long n = step_count(spec_.physics.duration, dt);
  if (n < 1 || !(dt <= spec_.physics.duration))
    throw InputError(spec_.physics.loc, "physics",
                     fmt::format("duration {} s and dt {} s give {} steps; a run takes at least one whole step",
                                 spec_.physics.duration, dt, n < 0 ? std::string("too many") : std::to_string(n)));
  logged_ = channels_.select(spec_.log.channels);
  for (const auto& pat : spec_.log.channels) {
    bool any = false;
    for (const auto& c : channels_.all()) any = any || glob_match(pat, c.name);
    if (!any) throw InputError(spec_.log.loc, "log", fmt::format("channel pattern '{}' matches no channel", pat));
  }
  if (opt_.plots) {
    // The plots are drawn from log.csv: their channels must be logged.
    auto logged = [&](const std::string& pat, const std::string& except) {
      for (const Channel* c : logged_)
        if (c->name != except && glob_match(pat, c->name)) return true;
      return false;
    };
    for (const auto& p : spec_.plots) {
      if (p.x != "time" && !logged(p.x, ""))
        throw InputError(p.loc, "plot", fmt::format("plot '{}': x channel '{}' is not logged", p.name, p.x));
      for (const auto& pat : p.channels)
        if (!logged(pat, p.x))
          throw InputError(p.loc, "plot",
                           fmt::format("plot '{}': channel pattern '{}' matches no logged channel{}", p.name, pat,
                                       spec_.log.channels.empty() ? "" : " (see <log channels>)"));
    }
  }
  if (opt_.frames && !spec_.cameras.empty()) {
    if (opt_.frame_check)
      opt_.frame_check(spec_, [this](const std::string& name) { return channels_.find(name) != nullptr; });
    if (!opt_.out_dir.empty() && !opt_.frame_sink)
      throw InputError(spec_.cameras.front().loc, "camera", "this run has no renderer; run without frames");
  }
}

nlohmann::json Simulation::base_summary() const {
  nlohmann::json j;
  j["scene"] = spec_.file;
  j["duration"] = spec_.physics.duration;
  j["dt"] = spec_.physics.dt;
  j["started"] = started_at_;
  j["host"] = host_name();
  j["pid"] = long(::getpid());
  return j;
}

void Simulation::start_outputs(const std::string& dir) {
  dir_->reserve(kSummaryReserve);
  nlohmann::json running = base_summary();
  running["status"] = "running";
  running["reason"] = fmt::format(
      "the run has not ended; if no tvsim process {} on host {} is writing it, it was killed (the log holds the "
      "rows up to then)",
      ::getpid(), host_name());
  running["steps"] = nullptr;
  running["simulated_time"] = nullptr;
  write_json_file(dir + "/summary.json", running);
  const double rate = log_schedule_.rate(spec_.physics.dt);
  try {
    log_ = open_log(dir, spec_.log.formats, logged_, rate);
  } catch (const std::invalid_argument& e) {
    throw InputError(spec_.log.loc, "log", e.what());
  }
  // The sidecar: every column's unit and description (log.csv's header has names only).
  write_json_file(dir + "/" + kLogColumnsFile, log_columns_json(log_columns(logged_), log_->files(), rate));
  log_info_ = {{"files", log_->files()}, {"columns", kLogColumnsFile}, {"rate", rate}};
  if (spec_.log.rate > 0) log_info_["requested_rate"] = spec_.log.rate;
  write_manifest(dir);
  LogWriter* log = log_.get();
  if (log_schedule_.every_steps() > 0) {
    bus_.subscribe_every("log", Phase::PreStep, log_schedule_.every_steps(),
                   [log](const StepInfo& s) { log->sample(s.t); });
  } else {
    bus_.subscribe("log", Phase::PreStep, 0.0, [log, sched = log_schedule_](const StepInfo& s) {
      if (sched.due(s.step)) log->sample(s.t);
    });
  }
  if (opt_.frames && !spec_.cameras.empty()) {
    // Absolute: the renderer hands these paths to ffmpeg, which would take "-x/..." for an option.
    std::error_code ec;
    fs::path abs = fs::absolute(dir, ec);
    recorder_ = opt_.frame_sink(spec_, ec ? dir : abs.lexically_normal().string());
    // Frames at t = 0 (after the controllers' first call) and after every step that is due.
    bus_.subscribe("frames", Phase::PreStep, 0.0, [this](const StepInfo& s) {
      if (s.step == 0) capture_frames(s.t);
    });
    bus_.subscribe("frames", Phase::PostStep, 0.0, [this](const StepInfo& s) { capture_frames(s.t); });
  }
}

void Simulation::capture_frames(double t) {
  if (world_->steps() < recorder_->next_frame_step()) return;
  world_->link_poses(poses_);
  drawables_.clear();
  world_->drawables(drawables_);
  recorder_->capture(t, poses_, drawables_, [this](const std::string& name, double& v) {
    const Channel* c = channels_.find(name);
    if (!c) return false;
    v = c->get();
    return true;
  });
}

Controller* Simulation::controller(const std::string& name) {
  for (auto& s : controllers_) if (s.name == name) return s.ctl.get();
  return nullptr;
}

void Simulation::request_stop(RunStatus status, const std::string& reason) {
  if (stop_status_ != RunStatus::Running) return;
  stop_status_ = status;
  stop_reason_ = reason;
}

void Simulation::progress(long k, long n, bool final) {
  if (opt_.quiet) return;
  auto now = std::chrono::steady_clock::now();
  double wall = std::chrono::duration<double>(now - start_).count();
  double frac = n > 0 ? double(k) / double(n) : 1.0;
  double rate = wall > 0 ? double(k) / wall : 0.0;
  double eta = rate > 0 ? double(n - k) / rate : NAN;
  if (tty_) {
    if (!final && std::chrono::duration<double>(now - last_progress_).count() < 0.1) return;
    last_progress_ = now;
    int width = 30, fill = int(frac * width + 0.5);
    std::fprintf(stderr, "\r[%s%s] %3.0f%%  t = %.3f / %.3f s  %.0f steps/s  %s left   ",
                 std::string(size_t(fill), '#').c_str(), std::string(size_t(width - fill), '-').c_str(),
                 100 * frac, time_, spec_.physics.duration, rate, fmt_duration(eta).c_str());
    if (final) std::fputc('\n', stderr);
    std::fflush(stderr);
  } else {
    int decile = int(frac * 10 + 1e-9);
    if (decile == last_decile_ && !final) return;
    if (final && decile == last_decile_) return;
    last_decile_ = decile;
    std::fprintf(stderr, "progress %3d%%  t = %.3f / %.3f s  %.0f steps/s  %s left\n", decile * 10, time_,
                 spec_.physics.duration, rate, fmt_duration(eta).c_str());
  }
}

RunResult Simulation::run() {
  const double dt = spec_.physics.dt;
  const long n = step_count(spec_.physics.duration, dt);
  started_at_ = utc_now();
  std::unique_ptr<CrashGuard> crash;
  std::string work;
  if (!opt_.out_dir.empty()) {
    // Refusals (InputError) and a directory that cannot be started (IoError) leave
    // whatever was there as it was.
    dir_ = opt_.managed_dir ? RunDirectory::managed(opt_.out_dir) : RunDirectory::claim(opt_.out_dir, opt_.overwrite);
    work = dir_->work_path();
    try {
      start_outputs(work);
    } catch (...) {
      recorder_.reset();
      log_.reset();
      dir_->abandon();
      throw;
    }
    nlohmann::json fields = base_summary();
    std::string text = fields.dump(2, ' ', false, nlohmann::json::error_handler_t::replace);
    // The object's members without its braces, for the crash handler.
    text = text.substr(text.find('{') + 1);
    text = text.substr(0, text.rfind('}'));
    while (!text.empty() && (text.front() == '\n' || text.front() == ' ')) text.erase(text.begin());
    while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
    crash = std::make_unique<CrashGuard>(work + "/summary.json", text, dt);
  }
  start_ = last_progress_ = std::chrono::steady_clock::now();
  RunResult r;
  long k = 0;
  bool logged_last = false;
  std::exception_ptr bad_input;
  try {
    for (k = 0;; ++k) {
      time_ = world_->time();  // the world's clock, k dt: the run's only time
      bus_.run(Phase::PreStep, k, time_);
      logged_last = log_schedule_.due(k);
      if (opt_.max_steps >= 0 && k >= opt_.max_steps && k < n)
        request_stop(RunStatus::Interrupted, fmt::format("stopped after {} steps as asked (--max-steps)", k));
      if (stop_status_ != RunStatus::Running || k >= n) break;
      world_->step(dt);
      time_ = world_->time();
      if (crash) crash->set_step(k + 1);
      if (!world_->state_ok()) {
        std::string bad = world_->check_finite();
        if (bad.empty()) bad = "a state is not finite";
        request_stop(RunStatus::Failed, fmt::format("non-finite state at t = {} s: {}", time_, bad));
        ++k;
        logged_last = false;  // the state that failed goes to the log too
        break;
      }
      if (world_->has_events())
        for (auto& e : world_->take_events()) {
          if (events_.size() < kMaxEvents) events_.push_back(fmt::format("t = {} s: {}", time_, e));
          else ++dropped_events_;
        }
      bus_.run(Phase::PostStep, k + 1, time_);
      if (int sig = interrupt_signal().load())
        request_stop(RunStatus::Interrupted, fmt::format("signal {} ({})", sig, strsignal(sig)));
      if (log_ && log_->failed()) request_stop(RunStatus::IoError, log_->error());
      if ((k & 255) == 0) {
        progress(k, n, false);
        if (recorder_) {
          const std::string e = recorder_->write_error();
          if (!e.empty()) request_stop(RunStatus::IoError, e);
        }
      }
    }
  } catch (const InputError& e) {
    // Bad input found only once running: keep what was simulated, then report it as bad input.
    bad_input = std::current_exception();
    request_stop(RunStatus::Failed, e.what());
    logged_last = false;
  } catch (const IoError& e) {
    request_stop(RunStatus::IoError, e.what());
    logged_last = false;
  } catch (const std::exception& e) {
    request_stop(RunStatus::Failed, fmt::format("at t = {} s: {}", time_, e.what()));
    logged_last = false;
  }
  // The last state reached is always in the log, whatever the decimation or the reason to stop.
  if (log_ && !logged_last && !log_->failed()) log_->sample(time_);
  if (stop_status_ == RunStatus::Running) stop_status_ = RunStatus::Done;
  r.steps = k;
  r.time = time_;
  r.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  progress(k, n, true);
  if (!work.empty()) finish_outputs(r, work);
  r.status = stop_status_;
  r.reason = stop_reason_;
  r.summary = make_summary(r);
  if (!work.empty()) {
    dir_->release_reserve();
    bool written = false;
    try {
      write_json_file(work + "/summary.json", r.summary);
      written = true;
    } catch (const IoError& e) {
      // Not even the reserved room was enough: write the essentials.
      nlohmann::json small = base_summary();
      small["status"] = "io_error";
      small["reason"] = fmt::format("{}; the run itself ended: {}{}{}", e.what(), status_name(r.status),
                                    r.reason.empty() ? "" : ": ", r.reason);
      small["steps"] = r.steps;
      small["simulated_time"] = r.time;
      try {
        write_json_file(work + "/summary.json", small);
        r.summary = small;
        r.status = RunStatus::IoError;
        r.reason = small["reason"];
        written = true;
      } catch (const IoError& e2) {
        r.status = RunStatus::IoError;
        r.reason = fmt::format("{} (summary.json still says 'running')", e2.what());
      }
    }
    crash.reset();
    try {
      dir_->commit();
    } catch (const IoError& e) {
      r.status = RunStatus::IoError;
      r.reason = fmt::format("{}; the new run is in '{}'", e.what(), dir_->work_path());
      if (written) r.summary["status"] = "io_error", r.summary["reason"] = r.reason;
    }
    dir_.reset();
  }
  if (bad_input) std::rethrow_exception(bad_input);
  return r;
}

void Simulation::finish_outputs(RunResult& r, const std::string& dir) {
  (void)r;
  if (log_) {
    try {
      log_->close();
    } catch (const std::exception& e) {  // every log backend's close fails only on I/O
      request_stop(RunStatus::IoError, e.what());
      if (stop_status_ != RunStatus::IoError) {
        // The run had already ended otherwise: the log's failure still decides the status.
        stop_reason_ = fmt::format("{}; the run itself ended: {}{}{}", e.what(), status_name(stop_status_),
                                   stop_reason_.empty() ? "" : ": ", stop_reason_);
        stop_status_ = RunStatus::IoError;
      }
    }
  }
  if (recorder_) {
    frames_ = recorder_->finish();
    const std::string e = recorder_->write_error();
    if (!e.empty() && stop_status_ != RunStatus::IoError) {
      stop_reason_ = stop_status_ == RunStatus::Done ? e
                                                     : fmt::format("{}; the run itself ended: {}{}{}", e,
                                                                   status_name(stop_status_),
                                                                   stop_reason_.empty() ? "" : ": ", stop_reason_);
      stop_status_ = RunStatus::IoError;
    }
  }
  if (stop_status_ == RunStatus::Done && opt_.post_run) {
    try {
      plots_ = opt_.post_run(dir);
    } catch (const IoError& e) {
      stop_status_ = RunStatus::IoError;
      stop_reason_ = e.what();
    } catch (const std::exception& e) {
      plots_ = {{"error", e.what()}};
      if (events_.size() < kMaxEvents) events_.push_back(fmt::format("plots failed: {}", e.what()));
    }
  }
}

nlohmann::json Simulation::make_summary(const RunResult& r) {
  MetricsTable m;
  for (auto& s : controllers_) {
    try {
      s.ctl->finish(m);
    } catch (const std::exception& e) {
      events_.push_back(fmt::format("controller '{}' failed to finish: {}", s.name, e.what()));
    }
  }
  try {
    world_->finish(m);
  } catch (const std::exception& e) {
    events_.push_back(fmt::format("world failed to finish: {}", e.what()));
  }
  nlohmann::json j;
  j["status"] = status_name(r.status);
  j["reason"] = r.reason;
  j["scene"] = spec_.file;
  j["steps"] = r.steps;
  j["simulated_time"] = r.time;
  j["duration"] = spec_.physics.duration;
  j["wall_time"] = r.wall_time;
  j["steps_per_second"] = r.wall_time > 0 ? double(r.steps) / r.wall_time : 0.0;
  j["realtime_factor"] = r.wall_time > 0 ? r.time / r.wall_time : 0.0;
  j["metrics"] = m.j_;
  j["events"] = events_;
  if (dropped_events_ > 0) j["events_not_listed"] = dropped_events_;
  if (log_) {
    j["log"] = log_info_;
    j["log"]["file"] = log_->files().front();
    j["log"]["rows"] = log_->rows_written();  // the complete rows in the file
  }
  if (!frames_.is_null()) j["frames"] = frames_;
  if (!plots_.is_null()) j["plots"] = plots_;
  if (!started_at_.empty()) {
    j["started"] = started_at_;
    j["host"] = host_name();
    j["pid"] = long(::getpid());
  }
  return j;
}

void Simulation::write_manifest(const std::string& dir) const {
  nlohmann::json j;
  j["scene"] = spec_.file;
  j["title"] = spec_.title;
  j["scene_hash"] = opt_.scene_hash;
  j["files"] = spec_.files;
  // Imported models (URDF, MJCF): every file each read, with its SHA-256, and what the
  // import could not represent.
  nlohmann::json imports = nlohmann::json::array();
  for (const auto& im : spec_.imports) {
    nlohmann::json files = nlohmann::json::array();
    for (const auto& f : im.files) {
      std::string hash;
      for (size_t k = 0; k < spec_.files.size() && k < spec_.file_hashes.size(); ++k)
        if (spec_.files[k] == f) hash = spec_.file_hashes[k];
      files.push_back({{"file", f}, {"sha256", hash}});
    }
    nlohmann::json warnings = nlohmann::json::array();
    for (const auto& w : im.warnings)
      warnings.push_back({{"code", w.code}, {"element", w.element}, {"file", w.loc.file}, {"line", w.loc.line},
                          {"message", w.message}});
    imports.push_back({{"format", im.format}, {"file", im.file}, {"bodies", im.bodies}, {"files", files},
                       {"warnings", warnings}});
  }
  j["imports"] = imports;
  nlohmann::json params = nlohmann::json::object();
  for (const auto& [name, p] : spec_.params) params[name] = {{"value", p.value}, {"overridden", p.overridden}};
  j["parameters"] = params;
  j["seed"] = spec_.physics.seed;
  j["dt"] = spec_.physics.dt;
  j["duration"] = spec_.physics.duration;
  j["stepper"] = world_->stepper_description();
  j["command_line"] = opt_.command_line;
  j["versions"] = {{"tvsim", tvsim_version()},
                   {"bullet", bullet_version()},
                   {"eigen", fmt::format("{}.{}.{}", EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION)},
                   {"compiler", compiler_version()},
                   {"build_type", build_type()}};
  nlohmann::json plots = nlohmann::json::array();
  for (const auto& p : spec_.plots)
    plots.push_back({{"name", p.name}, {"title", p.title}, {"channels", p.channels}, {"x", p.x},
                     {"ylabel", p.ylabel}, {"width", p.width}, {"height", p.height},
                     {"yscale", p.ylog ? "log" : "linear"}, {"labels", p.labels},
                     {"xlim", p.xlim.empty() ? nlohmann::json(nullptr) : nlohmann::json(p.xlim)},
                     {"ylim", p.ylim.empty() ? nlohmann::json(nullptr) : nlohmann::json(p.ylim)},
                     {"window", p.window.empty() ? nlohmann::json(nullptr) : nlohmann::json(p.window)}});
  j["plots"] = plots;
  j["log"] = log_info_;
  nlohmann::json chans = nlohmann::json::array();
  for (const auto& c : channels_.all()) chans.push_back({{"name", c.name}, {"unit", c.unit}});
  j["channels"] = chans;
  write_json_file(dir + "/manifest.json", j);
}

}  // namespace tvsim
