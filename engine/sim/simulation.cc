#include "engine/sim/simulation.h"
#include "engine/sim/build_world.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <exception>
#include <filesystem>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "tvsim/error.h"
#include "engine/core/rng.h"
#include "engine/io/io_error.h"
#include "engine/io/hdf5_log.h"
#include "engine/io/log_writer.h"
#include "engine/io/json_file.h"
#include "engine/io/run_files.h"
#include "engine/physics/bullet_version.h"
#include "engine/sim/crash_guard.h"
#include "engine/sim/run_directory.h"
#include "engine/sim/version.h"
#include "engine/spec/steps.h"

namespace fs = std::filesystem;

namespace tvsim {

namespace {
// The run's time k dt in messages, to 12 significant digits: 103 * 0.001 reads 0.103, not
// 0.10300000000000001.
std::string time_text(double t) { return fmt::format("{:.12g}", t); }
}  // namespace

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
  // Without the plugins' controllers their channels are unknown: the log, plots and
  // overlays are checked against the channels once the plugins are loaded (`check
  // --load-plugins`, `run`), and the refusal below names the <plugin> line, not a pattern.
  validate_outputs(!plugins_skipped);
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
void Simulation::validate_outputs(bool channels_complete) {
  const double dt = spec_.physics.dt;
  const long n = step_count(spec_.physics.duration, dt);
  if (n < 1 || !(dt <= spec_.physics.duration))
    throw InputError(spec_.physics.loc, "physics",
                     fmt::format("duration {} s and dt {} s give {} steps; a run takes at least one whole step",
                                 spec_.physics.duration, dt, n < 0 ? std::string("too many") : std::to_string(n)));
  // The run ends at n dt: a duration that is not a whole number of steps would be run
  // longer or shorter than asked (1 s in steps of 0.6 s is 1.2 s).
  if (std::fabs(double(n) * dt - spec_.physics.duration) > kStepMultipleTolerance * double(n) * dt)
    throw InputError(spec_.physics.loc, "physics",
                     fmt::format("duration {} s is not a whole number of steps of dt = {} s ({} steps); the run "
                                 "would end at {} s: choose a dt that divides the duration",
                                 spec_.physics.duration, dt, spec_.physics.duration / dt, double(n) * dt));
  logged_ = channels_.select(spec_.log.channels);
  // Every logged channel must make a column of every log format (a plugin's channels
  // too: they are known once the controllers are initialised).
  const bool hdf5 = std::find(spec_.log.formats.begin(), spec_.log.formats.end(), "hdf5") != spec_.log.formats.end();
  for (const Channel* c : logged_) {
    if (c->name == "time")
      throw InputError(spec_.log.loc, "log",
                       "a channel named 'time' would be a second time column of the log; give it another name or "
                       "leave it out of <log channels>");
    if (hdf5)
      if (const std::string why = hdf5_name_problem(c->name); !why.empty()) throw InputError(spec_.log.loc, "log", why);
  }
  if (!channels_complete) {
    if (opt_.frames && !spec_.cameras.empty() && opt_.frame_check)
      opt_.frame_check(spec_, [](const std::string&) { return true; });  // meshes, sizes; not the channels
    return;
  }
  for (const auto& pat : spec_.log.channels) {
    bool any = false;
    for (const auto& c : channels_.all()) any = any || glob_match(pat, c.name);
    if (!any) throw InputError(spec_.log.loc, "log", fmt::format("channel pattern '{}' matches no channel", pat));
  }
  if (opt_.plots) {
    // The plots are drawn from log.csv: their channels must be logged.
    auto logged = [&](const std::string& pat, const std::string& except, const std::vector<std::string>& units) {
      for (const Channel* c : logged_)
        if (c->name != except && glob_match(pat, c->name) &&
            (units.empty() || std::find(units.begin(), units.end(), c->unit) != units.end()))
          return true;
      return false;
    };
    for (const auto& p : spec_.plots) {
      if (p.x != "time" && !logged(p.x, "", {}))
        throw InputError(p.loc, "plot", fmt::format("plot '{}': x channel '{}' is not logged", p.name, p.x));
      for (const auto& pat : p.channels)
        if (!logged(pat, p.x, p.units))
          throw InputError(p.loc, "plot",
                           fmt::format("plot '{}': channel pattern '{}' matches no logged channel{}{}", p.name, pat,
                                       p.units.empty() ? "" : fmt::format(" in units {}", fmt::join(p.units, " | ")),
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
  j["stepper"] = world_->stepper_description();
  j["stepper_reason"] = world_->stepper_reason();
  j["started"] = started_at_;
  j["host"] = host_name();
  j["pid"] = long(::getpid());
  if (dir_ && dir_->replacing())
    j["replacing"] = {{"previous_run", dir_->path()},
                      {"this_run", dir_->unfinished_path()},
                      {"note", fmt::format("this run replaces the previous run in '{}' only when it ends done; until "
                                           "then, and when it ends otherwise, '{}' keeps the previous run and this "
                                           "run stays in '{}'",
                                           dir_->path(), dir_->path(), dir_->unfinished_path())}};
  return j;
}

nlohmann::json Simulation::outputs_json() const {
  nlohmann::json frame_dirs = nlohmann::json::array();
  if (opt_.frames)
    for (const auto& c : spec_.cameras) frame_dirs.push_back("frames/" + c.name);
  return {{"files", output_files_}, {"frame_dirs", frame_dirs}};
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
  output_files_ = {kSummaryFile, kManifestFile, kLogColumnsFile};
  for (const auto& f : log_->files()) output_files_.push_back(f);
  // The sidecar: every column's unit and description (log.csv's header has names only).
  write_json_file(dir + "/" + kLogColumnsFile, log_columns_json(log_columns(logged_), log_->files(), rate));
  // The scene as it was read (the report shows this copy, not the file as it is now).
  for (const auto& c : opt_.scene_copies) {
    if (!plain_relative_path(c.rel)) continue;
    std::error_code ec;
    fs::create_directories((fs::path(dir) / c.rel).parent_path(), ec);
    if (ec) throw_io("create", (fs::path(dir) / c.rel).parent_path().string(), ec.value());
    write_text_file(dir + "/" + c.rel, c.bytes);
    output_files_.push_back(c.rel);
  }
  log_info_ = {{"files", log_->files()}, {"columns", kLogColumnsFile}, {"rate", rate}};
  if (spec_.log.rate > 0) log_info_["requested_rate"] = spec_.log.rate;
  write_manifest(dir);
  subscribe_log();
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

void Simulation::begin() {
  if (begun_) throw std::logic_error("Simulation::begin: the run has begun already");
  begun_ = true;
  const double dt = spec_.physics.dt;
  n_ = step_count(spec_.physics.duration, dt);
  started_at_ = utc_now();
  if (!opt_.out_dir.empty()) {
    // Refusals (InputError) and a directory that cannot be started (IoError) leave
    // whatever was there as it was.
    dir_ = opt_.managed_dir ? RunDirectory::managed(opt_.out_dir) : RunDirectory::claim(opt_.out_dir, opt_.overwrite);
    work_ = dir_->work_path();
    try {
      start_outputs(work_);
    } catch (...) {
      recorder_.reset();
      log_.reset();
      dir_->abandon();
      dir_.reset();
      work_.clear();
      throw;
    }
    nlohmann::json fields = base_summary();
    std::string text = fields.dump(2, ' ', false, nlohmann::json::error_handler_t::replace);
    // The object's members without its braces, for the crash handler.
    text = text.substr(text.find('{') + 1);
    text = text.substr(0, text.rfind('}'));
    while (!text.empty() && (text.front() == '\n' || text.front() == ' ')) text.erase(text.begin());
    while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
    crash_ = std::make_unique<CrashGuard>(work_ + "/summary.json", text, dt);
  }
  if (!log_ && opt_.log_tap) subscribe_log();  // without a run directory: the tap alone
  start_ = last_progress_ = std::chrono::steady_clock::now();
}

// The log (and the tap) after the controllers' calls of a step that is due.
void Simulation::subscribe_log() {
  log_row_.resize(logged_.size());
  log_sampler_ = ChannelSampler(logged_);
  if (log_schedule_.every_steps() > 0) {
    bus_.subscribe_every("log", Phase::PreStep, log_schedule_.every_steps(),
                         [this](const StepInfo& s) { sample_log(s.t, true); });
  } else {
    bus_.subscribe("log", Phase::PreStep, 0.0, [this, sched = log_schedule_](const StepInfo& s) {
      if (sched.due(s.step)) sample_log(s.t, true);
    });
  }
}

void Simulation::sample_log(double t, bool to_file) {
  log_sampler_.sample(log_row_.data());  // each group of channels read once
  if (log_ && to_file) log_->append(t, log_row_.data());
  if (opt_.log_tap) opt_.log_tap(t, log_row_);
}

long Simulation::advance(long steps) {
  if (!begun_) throw std::logic_error("Simulation::advance: begin() first");
  return loop(steps, false);
}

bool Simulation::ended() const {
  return ended_ || stop_status_ != RunStatus::Running || (begun_ && k_ >= n_);
}

// The one loop. Step k, at t = k dt: the PreStep subscribers due at k (once per k: after
// a pause between advance() calls they have run already), the end of the run when a stop
// was asked for or k is the last step, the world to t + dt, the checks, the PostStep
// subscribers due at k + 1. `steps` bounds the world's steps taken; a pause comes before
// the PreStep calls of the step it reaches, so what is written to the world between two
// calls is what they see. `final`: the PreStep calls of the step reached and no step.
long Simulation::loop(long steps, bool final) {
  const double dt = spec_.physics.dt;
  long taken = 0;
  bool stepping = false;
  // What failed inside the world's step may have come after the world advanced (a check
  // after the step, such as Bullet's velocity clamp): the run then ends at the world's time,
  // and that state is logged (once). Anything that failed outside the step ends at time_,
  // whose state is logged unless it already is. A RunError from the step is the world
  // saying the step it took failed (Bullet's velocity clamp is checked on the stepped
  // state, before the clock moves): the run ends at the end of that step.
  const auto at_world_time = [&](bool step_completed) {
    if (!stepping) {
      logged_last_ = false;
      return;
    }
    const double wt = world_->time();
    const long reached =
        std::isfinite(wt) && wt > time_ + 0.5 * dt ? std::lround(wt / dt) : step_completed ? k_ + 1 : k_;
    if (reached > k_) {
      k_ = reached;
      time_ = double(k_) * dt;
      logged_last_ = false;
    }
  };
  try {
    while (!ended_) {
      if (!pre_done_) {
        if (taken >= steps && !final) break;
        time_ = world_->time();  // the world's clock, k dt: the run's only time
        bus_.run(Phase::PreStep, k_, time_);
        pre_done_ = true;
        logged_last_ = log_schedule_.due(k_);
        if (opt_.max_steps >= 0 && k_ >= opt_.max_steps && k_ < n_)
          request_stop(RunStatus::Interrupted, fmt::format("stopped after {} steps as asked (--max-steps)", k_));
      }
      if (stop_status_ != RunStatus::Running || k_ >= n_) {
        ended_ = true;
        break;
      }
      if (taken >= steps) break;
      stepping = true;
      world_->step(dt);
      stepping = false;
      ++taken;
      time_ = world_->time();
      if (crash_) crash_->set_step(k_ + 1);
      if (!world_->state_ok()) {
        std::string bad = world_->check_finite();
        if (bad.empty()) bad = "a state is not finite";
        request_stop(RunStatus::Failed, fmt::format("non-finite state at t = {} s: {}", time_text(time_), bad));
        ++k_;
        logged_last_ = false;  // the state that failed goes to the log too
        ended_ = true;
        break;
      }
      if (world_->has_events())
        for (auto& e : world_->take_events()) {
          if (events_.size() < kMaxEvents) events_.push_back(fmt::format("t = {} s: {}", time_text(time_), e));
          else ++dropped_events_;
        }
      bus_.run(Phase::PostStep, k_ + 1, time_);
      ++k_;
      pre_done_ = false;
      if (int sig = interrupt_signal().load())
        request_stop(RunStatus::Interrupted, fmt::format("signal {} ({})", sig, strsignal(sig)));
      if (log_ && log_->failed()) request_stop(RunStatus::IoError, log_->error());
      if (((k_ - 1) & 255) == 0) {
        progress(k_ - 1, n_, false);
        if (recorder_) {
          const std::string e = recorder_->write_error();
          if (!e.empty()) request_stop(RunStatus::IoError, e);
        }
      }
    }
  } catch (const InputError& e) {
    // Bad input found only once running: keep what was simulated, then report it as bad input.
    bad_input_ = std::current_exception();
    at_world_time(false);
    request_stop(RunStatus::Failed, e.what());
    ended_ = true;
  } catch (const IoError& e) {
    at_world_time(false);
    request_stop(RunStatus::IoError, e.what());
    ended_ = true;
  } catch (const RunError& e) {
    at_world_time(true);
    request_stop(RunStatus::Failed, fmt::format("at t = {} s: {}", time_text(time_), e.what()));
    ended_ = true;
  } catch (const std::exception& e) {
    at_world_time(false);
    request_stop(RunStatus::Failed, fmt::format("at t = {} s: {}", time_text(time_), e.what()));
    ended_ = true;
  }
  return taken;
}

RunResult Simulation::run() {
  begin();
  advance(std::numeric_limits<long>::max());
  return end();
}

RunResult Simulation::end() {
  if (!begun_) throw std::logic_error("Simulation::end: begin() first");
  if (finished_) throw std::logic_error("Simulation::end: the run has ended already");
  finished_ = true;
  loop(0, true);  // the calls at the step reached
  if (!ended_) {
    request_stop(RunStatus::Interrupted, fmt::format("stopped by the caller at t = {} s (step {} of {})", time_text(time_), k_, n_));
    ended_ = true;
  }
  // The last state reached is always in the log, whatever the decimation or the reason to stop.
  if (!logged_last_) {
    const bool file = log_ && !log_->failed();
    if (file || opt_.log_tap) sample_log(time_, file);
  }
  if (stop_status_ == RunStatus::Running) stop_status_ = RunStatus::Done;
  RunResult r;
  r.steps = k_;
  r.time = time_;
  r.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  progress(k_, n_, true);
  const std::string work = work_;
  if (!work.empty()) finish_outputs(r, work);
  r.status = stop_status_;
  r.reason = stop_reason_;
  r.summary = make_summary(r);
  if (!work.empty()) {
    dir_->release_reserve();
    // A replacing run that does not end done leaves the previous run in place and stays
    // where it was written: its summary says where both are.
    const auto note_unfinished = [&](nlohmann::json& j) {
      if (!dir_->replacing() || r.status == RunStatus::Done) return;
      r.kept_in = dir_->unfinished_path();
      j.erase("replacing");
      j["unfinished"] = {{"kept_in", r.kept_in},
                         {"previous_run", dir_->path()},
                         {"note", fmt::format("this run ended {} and did not replace the previous run: '{}' still "
                                              "holds it, this run is in '{}'",
                                              status_name(r.status), dir_->path(), r.kept_in)}};
    };
    note_unfinished(r.summary);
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
      r.status = RunStatus::IoError;
      r.reason = small["reason"];
      note_unfinished(small);
      try {
        write_json_file(work + "/summary.json", small);
        r.summary = small;
        written = true;
      } catch (const IoError& e2) {
        r.reason = fmt::format("{} (summary.json still says 'running')", e2.what());
      }
    }
    crash_.reset();
    if (r.status == RunStatus::Done) {
      try {
        dir_->commit();
      } catch (const IoError& e) {
        r.status = RunStatus::IoError;
        r.reason = fmt::format("{}; the new run is in '{}'", e.what(), dir_->unfinished_path());
        if (written) {
          r.summary["status"] = "io_error", r.summary["reason"] = r.reason;
          note_unfinished(r.summary);
          try {
            write_json_file(work + "/summary.json", r.summary);
          } catch (const IoError&) {
          }
        }
      }
    }
    if (r.status != RunStatus::Done) dir_->keep_unfinished();
    dir_.reset();
  }
  if (bad_input_) std::rethrow_exception(bad_input_);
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
    if (frames_.contains("cameras") && frames_["cameras"].is_object())
      for (const auto& [name, cam] : frames_["cameras"].items())
        if (cam.is_object() && cam.contains("video") && cam["video"].is_string())
          output_files_.push_back(cam["video"].get<std::string>());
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
    if (plots_.is_object() && plots_.contains("list") && plots_["list"].is_array())
      for (const auto& f : plots_["list"])
        if (f.is_string()) output_files_.push_back(f.get<std::string>());
  }
  // The manifest again, now listing every file the run wrote (videos, plots).
  try {
    write_manifest(dir);
  } catch (const IoError& e) {
    if (stop_status_ != RunStatus::IoError) {
      stop_reason_ = stop_status_ == RunStatus::Done ? e.what()
                                                     : fmt::format("{}; the run itself ended: {}{}{}", e.what(),
                                                                   status_name(stop_status_),
                                                                   stop_reason_.empty() ? "" : ": ", stop_reason_);
      stop_status_ = RunStatus::IoError;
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
  j["stepper"] = world_->stepper_description();
  j["stepper_reason"] = world_->stepper_reason();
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
  j["format"] = kRunFormat;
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
  // The controllers as run (their types after the parameters were applied).
  nlohmann::json ctls = nlohmann::json::array();
  for (const auto& c : spec_.controllers)
    ctls.push_back({{"name", c.name}, {"type", c.type}, {"body", c.body}, {"period", c.period}});
  j["controllers"] = ctls;
  j["seed"] = spec_.physics.seed;
  j["dt"] = spec_.physics.dt;
  j["duration"] = spec_.physics.duration;
  j["stepper"] = world_->stepper_description();
  j["stepper_reason"] = world_->stepper_reason();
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
                     {"yscale", p.ylog ? "log" : "linear"}, {"labels", p.labels}, {"units", p.units},
                     {"xlim", p.xlim.empty() ? nlohmann::json(nullptr) : nlohmann::json(p.xlim)},
                     {"ylim", p.ylim.empty() ? nlohmann::json(nullptr) : nlohmann::json(p.ylim)},
                     {"window", p.window.empty() ? nlohmann::json(nullptr) : nlohmann::json(p.window)}});
  j["plots"] = plots;
  j["log"] = log_info_;
  nlohmann::json chans = nlohmann::json::array();
  for (const auto& c : channels_.all()) chans.push_back({{"name", c.name}, {"unit", c.unit}});
  j["channels"] = chans;
  nlohmann::json copies = nlohmann::json::array();
  for (const auto& c : opt_.scene_copies) copies.push_back({{"file", c.source}, {"copy", c.rel}, {"sha256", c.sha256}});
  j["scene_copy"] = copies;
  nlohmann::json inputs = nlohmann::json::array();
  for (const auto& in : opt_.inputs) inputs.push_back({{"kind", in.kind}, {"file", in.file}, {"sha256", in.sha256}});
  j["inputs"] = inputs;
  // Every file of the run (docs/run-directory.md): --overwrite replaces a run directory
  // only when it holds nothing else.
  j["outputs"] = outputs_json();
  write_json_file(dir + "/manifest.json", j);
}

}  // namespace tvsim
