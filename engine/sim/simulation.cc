#include "engine/sim/simulation.h"
#include "engine/sim/build_world.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>

#include <fmt/format.h>

#include "tvsim/error.h"
#include "engine/core/rng.h"
#include "engine/io/log_writer.h"
#include "engine/io/json_file.h"
#include "engine/physics/bullet_version.h"
#include "engine/sim/version.h"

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
  }
  return "unknown";
}

namespace {

class MetricsTable : public Metrics {
 public:
  void set(const std::string& name, double value, const std::string& unit) override {
    nlohmann::json v = {{"value", std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr)},
                        {"unit", unit}};
    j_[name] = v;
  }
  nlohmann::json j_ = nlohmann::json::object();
};

std::string fmt_duration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  if (s < 60) return fmt::format("{:.0f} s", s);
  if (s < 3600) return fmt::format("{:.0f} min {:02.0f} s", std::floor(s / 60), std::fmod(s, 60));
  return fmt::format("{:.0f} h {:02.0f} min", std::floor(s / 3600), std::fmod(s / 60, 60));
}

}  // namespace

Simulation::Simulation(const SceneSpec& spec, RunOptions options, const ControllerRegistry* builtins)
    : spec_(spec), opt_(std::move(options)), bus_(spec.physics.dt) {
  if (builtins) registry_ = *builtins;
  for (const auto& p : spec.plugins) libraries_.load(p.path, p.loc, registry_);

  world_ = build_world(spec);
  world_->declare_channels(channels_);

  // Controllers, in scene order (the order of the step bus).
  std::vector<Plant*> plants = world_->plants();
  controllers_.reserve(spec.controllers.size());
  for (const ControllerSpec& cs : spec.controllers) {
    if (!registry_.has(cs.type)) {
      std::string known;
      for (const auto& [k, f] : registry_.all()) known += (known.empty() ? "" : ", ") + k;
      throw InputError(cs.loc, "controller", fmt::format("unknown controller type '{}' (known: {})", cs.type, known));
    }
    Plant* plant = cs.body.empty() ? (plants.empty() ? nullptr : plants.front()) : world_->plant(cs.body);
    if (!plant) throw InputError(cs.loc, "controller", fmt::format("no plant named '{}' in the scene", cs.body));
    long every = StepBus::period_steps(cs.period, spec.physics.dt);
    if (every < 1)
      throw InputError(cs.loc, "controller",
                       fmt::format("period {} s is not a positive whole multiple of the time step {} s",
                                   cs.period, spec.physics.dt));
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
    slot.ctx.period = double(every) * spec.physics.dt;
    slot.ctx.duration = spec.physics.duration;
    slot.ctx.seed = stream_seed(spec.physics.seed, "controller:" + cs.name);
    slot.ctx.stop = [this, name = cs.name](RunStatus s, const std::string& why) {
      request_stop(s, fmt::format("controller '{}': {}", name, why));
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
    bus_.subscribe(slot.name, Phase::PreStep, slot.ctx.period, [c, p](const StepInfo& s) { c->update(s.t, *p); });
  }

  try {
    log_schedule_ = spec.log.rate > 0 ? LogSchedule::at_rate(spec.log.rate, spec.physics.dt)
                                      : LogSchedule::every(spec.log.decimation < 1 ? 1 : spec.log.decimation);
  } catch (const std::invalid_argument& e) {
    throw InputError(spec.log.loc, "log", e.what());
  }
  if (!opt_.out_dir.empty()) {
    std::filesystem::create_directories(opt_.out_dir);
    auto selected = channels_.select(spec.log.channels);
    for (const auto& pat : spec.log.channels) {
      bool any = false;
      for (const auto& c : channels_.all()) any = any || glob_match(pat, c.name);
      if (!any) throw InputError(spec.log.loc, "log", fmt::format("channel pattern '{}' matches no channel", pat));
    }
    const double rate = log_schedule_.rate(spec.physics.dt);
    log_ = open_log(opt_.out_dir, spec.log.formats, selected, rate);
    // The sidecar: every column's unit and description (log.csv's header has names only).
    write_json_file(opt_.out_dir + "/" + kLogColumnsFile, log_columns_json(log_columns(selected), log_->files(), rate));
    log_info_ = {{"files", log_->files()}, {"columns", kLogColumnsFile}, {"rate", rate}};
    if (spec.log.rate > 0) log_info_["requested_rate"] = spec.log.rate;
    LogWriter* log = log_.get();
    if (log_schedule_.every_steps() > 0) {
      bus_.subscribe("log", Phase::PreStep, double(log_schedule_.every_steps()) * spec.physics.dt,
                     [log](const StepInfo& s) { log->sample(s.t); });
    } else {
      bus_.subscribe("log", Phase::PreStep, 0.0, [log, sched = log_schedule_](const StepInfo& s) {
        if (sched.due(s.step)) log->sample(s.t);
      });
    }
    if (opt_.frames && !spec.cameras.empty()) {
      if (!opt_.frame_sink)
        throw InputError(spec.cameras.front().loc, "camera", "this run has no renderer; run without frames");
      recorder_ = opt_.frame_sink(spec, opt_.out_dir);
      // Frames at t = 0 (after the controllers' first call) and after every step that is due.
      bus_.subscribe("frames", Phase::PreStep, 0.0, [this](const StepInfo& s) {
        if (s.step == 0) capture_frames(s.t);
      });
      bus_.subscribe("frames", Phase::PostStep, 0.0, [this](const StepInfo& s) { capture_frames(s.t); });
    }
    write_manifest();
  }
  tty_ = isatty(STDERR_FILENO) != 0;
}

Simulation::~Simulation() = default;

void Simulation::capture_frames(double t) {
  if (t + 1e-9 * spec_.physics.dt < recorder_->next_frame_time()) return;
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
  const long n = std::lround(spec_.physics.duration / dt);
  start_ = last_progress_ = std::chrono::steady_clock::now();
  RunResult r;
  long k = 0;
  bool logged_last = false;
  std::exception_ptr bad_input;
  try {
    for (k = 0;; ++k) {
      time_ = double(k) * dt;
      bus_.run(Phase::PreStep, k, time_);
      logged_last = log_schedule_.due(k);
      if (stop_status_ != RunStatus::Running || k >= n) break;
      world_->step(dt);
      time_ = double(k + 1) * dt;
      std::string bad = world_->check_finite();
      if (!bad.empty()) {
        request_stop(RunStatus::Failed, fmt::format("non-finite state at t = {} s: {}", time_, bad));
        ++k;
        break;
      }
      for (auto& e : world_->take_events()) events_.push_back(fmt::format("t = {} s: {}", time_, e));
      bus_.run(Phase::PostStep, k + 1, time_);
      if (int sig = interrupt_signal().load()) request_stop(RunStatus::Interrupted, fmt::format("signal {}", sig));
      if ((k & 255) == 0) progress(k, n, false);
    }
  } catch (const InputError& e) {
    // Bad input found only once running (an overlay naming a channel that is not logged):
    // keep what was simulated, then report it as bad input.
    bad_input = std::current_exception();
    request_stop(RunStatus::Failed, e.what());
    logged_last = false;
  } catch (const std::exception& e) {
    request_stop(RunStatus::Failed, fmt::format("at t = {} s: {}", time_, e.what()));
    logged_last = false;
  }
  // The last state reached is always in the log, whatever the decimation or the reason to stop.
  if (log_ && !logged_last) log_->sample(time_);
  if (stop_status_ == RunStatus::Running) stop_status_ = RunStatus::Done;
  r.status = stop_status_;
  r.reason = stop_reason_;
  r.steps = k;
  r.time = time_;
  r.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  progress(k, n, true);
  r.summary = make_summary(r);
  if (log_) log_->close();
  if (!opt_.out_dir.empty()) write_json_file(opt_.out_dir + "/summary.json", r.summary);
  if (bad_input) std::rethrow_exception(bad_input);
  return r;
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
  if (log_) {
    j["log"] = log_info_;
    j["log"]["file"] = log_->files().front();
    j["log"]["rows"] = log_->rows();
  }
  if (recorder_) j["frames"] = recorder_->finish();
  return j;
}

void Simulation::write_manifest() const {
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
  write_json_file(opt_.out_dir + "/manifest.json", j);
}

}  // namespace tvsim
