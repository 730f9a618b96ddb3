#include "engine/campaign/campaign.h"

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <set>
#include <thread>

#include <fmt/format.h>

#include "tvsim/error.h"
#include "engine/io/channel_table.h"
#include "engine/io/io_error.h"
#include "engine/io/json_file.h"
#include "engine/io/run_files.h"
#include "engine/sim/run_directory.h"
#include "engine/sim/simulation.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace tvsim {

std::string case_dir(const std::string& out_dir, long i, long total) {
  int width = std::max<int>(6, int(std::to_string(std::max(0L, total - 1)).size()));
  return fmt::format("{}/cases/{:0{}d}", out_dir, i, width);
}

namespace {

using Clock = std::chrono::steady_clock;

std::string host_name() {
  char buf[256] = {0};
  if (gethostname(buf, sizeof buf - 1) != 0) return "";
  return buf;
}

LoadOptions case_load_options(const SweepSpec& s, const LoadOptions& base, const SweepCase* c) {
  LoadOptions lo = base;
  for (const auto& [k, v] : s.sets) lo.overrides[k] = v;
  if (c)
    for (const auto& [k, v] : c->params) lo.overrides[k] = v;
  return lo;
}

// What a campaign needs of its sweep besides the cases themselves: cases are expanded one
// at a time (expand_case is a pure function of the sweep and the index), never all at once.
struct Prepared {
  json identity;
  std::uint64_t scene_seed = 0;
  long n = 0;  // cases
};

SourceLoc loc_of_param(const SweepSpec& s, const std::string& p) {
  for (const auto& g : s.grids) if (g.param == p) return g.loc;
  for (const auto& d : s.dispersions) if (d.param == p) return d.loc;
  return s.scene_loc;
}

std::string element_of_param(const SweepSpec& s, const std::string& p) {
  for (const auto& g : s.grids) if (g.param == p) return "grid";
  for (const auto& d : s.dispersions) {
    if (d.param != p) continue;
    switch (d.kind) {
      case DispersionKind::Uniform: return "uniform";
      case DispersionKind::Normal: return "normal";
      case DispersionKind::LogUniform: return "loguniform";
      case DispersionKind::Inertia: return "inertia";
    }
  }
  return "set";
}

SceneSpec load_base_scene(const SweepSpec& s, const LoadOptions& load) {
  if (!fs::is_regular_file(s.scene))
    throw InputError(s.scene_loc, "sweep", fmt::format("scene: no such file '{}'", s.scene));
  SceneSpec plain = load_scene(s.scene, load);
  for (size_t k = 0; k < s.sets.size(); ++k)
    if (!plain.params.count(s.sets[k].first))
      throw InputError(k < s.set_locs.size() ? s.set_locs[k] : s.scene_loc, "set",
                       fmt::format("the scene '{}' declares no parameter '{}'", s.scene, s.sets[k].first));
  if (s.sets.empty()) return plain;
  // The swept parameters are checked by name (prepare), their values case by case: a case
  // whose values the scene rejects is a failed case, not a failed campaign.
  LoadOptions lo = load;
  for (const auto& [k, v] : s.sets) lo.overrides[k] = v;
  return load_scene(s.scene, lo);
}

Prepared prepare(const SweepSpec& s, const CampaignOptions& opt) {
  SceneSpec base = load_base_scene(s, opt.load);
  for (const auto& p : parameter_columns(s))
    if (!base.params.count(p)) {
      std::string known;
      for (const auto& [k, v] : base.params) known += (known.empty() ? "" : ", ") + k;
      throw InputError(loc_of_param(s, p), element_of_param(s, p),
                       fmt::format("the scene '{}' declares no parameter '{}' (it declares: {})", s.scene, p,
                                   known.empty() ? "none" : known));
    }
  Prepared pr;
  pr.scene_seed = base.physics.seed;
  const long n = case_count(s);
  pr.n = n;
  pr.identity = {{"sweep", s.name},
                 {"sweep_file", s.file},
                 {"sweep_hash", s.text_hash},
                 {"scene", s.scene},
                 {"scene_hash", scene_hash(base)},
                 {"cases", n},
                 {"scene_seed", pr.scene_seed},
                 {"parameters", parameter_columns(s)}};
  return pr;
}

// Writes DIR/sweep.json, or checks that the one there describes the same campaign.
void claim_directory(const std::string& out_dir, const json& identity) {
  std::error_code ec;
  fs::create_directories(fs::path(out_dir) / "cases", ec);
  if (ec) throw IoError(fmt::format("cannot create '{}/cases': {}", out_dir, ec.message()));
  const std::string path = out_dir + "/sweep.json";
  if (fs::exists(path)) {
    json old;
    try {
      old = read_json_file(path);
    } catch (const std::exception&) {
      old = json();
    }
    for (const char* k : {"sweep_hash", "scene_hash", "cases"})
      if (!old.is_object() || !old.contains(k) || old[k] != identity[k])
        throw InputError({}, "sweep",
                         fmt::format("'{}' holds results of a different campaign ({} differs: the sweep file or "
                                     "its scene changed); use another --out directory",
                                     out_dir, k));
    return;
  }
  write_json_file(path, identity);
}

json params_json(const SweepCase& c) {
  json p = json::object();
  for (const auto& [k, v] : c.params) p[k] = v;
  return p;
}

// A case's result.json, believed only after a check: it must be the result of this case
// (its case number, seed and parameters are the case's), and only the fields a result has,
// with their types, are kept (a hand-edited or foreign result is as if the case had not
// run: pending, run again on resume). Anything the table, the report or a resume reads of
// a result comes from here.
std::optional<json> read_result(const std::string& dir, const SweepCase& c, std::uint64_t seed) {
  auto j = read_run_json(dir + "/result.json");
  if (!j || !j->is_object()) return std::nullopt;
  const json& r = *j;
  static const std::set<std::string> statuses{"done", "failed", "crashed", "interrupted", "io_error"};
  const auto it = r.find("status");
  if (it == r.end() || !it->is_string() || !statuses.count(it->get<std::string>())) return std::nullopt;
  if (!r.contains("case") || !r["case"].is_number_integer() || r["case"].get<long long>() != c.index) return std::nullopt;
  if (!r.contains("seed") || !r["seed"].is_number_unsigned() || r["seed"].get<std::uint64_t>() != seed) {
    if (!(r.contains("seed") && r["seed"].is_number_integer() && r["seed"].get<long long>() >= 0 &&
          std::uint64_t(r["seed"].get<long long>()) == seed))
      return std::nullopt;
  }
  if (!r.contains("params") || r["params"] != params_json(c)) return std::nullopt;
  json out = {{"case", c.index}, {"seed", seed}, {"params", params_json(c)}, {"status", *it}};
  out["reason"] = r.contains("reason") && r["reason"].is_string() ? r["reason"] : json("");
  out["steps"] = r.contains("steps") && r["steps"].is_number_integer() && r["steps"].get<long long>() >= 0 ? r["steps"]
                                                                                                          : json();
  const auto finite = [&](const char* k) {
    return r.contains(k) && r[k].is_number() && std::isfinite(r[k].get<double>()) ? r[k] : json();
  };
  out["simulated_time"] = finite("simulated_time");
  json metrics = json::object();
  if (r.contains("metrics") && r["metrics"].is_object())
    for (const auto& [name, m] : r["metrics"].items()) {
      if (!m.is_object()) continue;
      json clean = json::object();
      const auto v = m.find("value");
      clean["value"] = v != m.end() && v->is_number() && std::isfinite(v->get<double>()) ? *v : json();
      clean["unit"] = m.contains("unit") && m["unit"].is_string() ? m["unit"] : json("");
      if (m.contains("reason") && m["reason"].is_string()) clean["reason"] = m["reason"];
      metrics[name] = clean;
    }
  out["metrics"] = metrics;
  if (!finite("wall_time").is_null()) out["wall_time"] = finite("wall_time");
  if (r.contains("host") && r["host"].is_string()) out["host"] = r["host"];
  return out;
}


constexpr int kWorkerIoError = 3;  // a worker's exit code when its case hit an I/O error

// The body of a worker process: run one case and write its result.json. Never returns.
[[noreturn]] void case_worker(const SweepSpec& s, const SweepCase& c, const Prepared& pr, const CampaignOptions& opt,
                              const ControllerRegistry* builtins, const std::string& dir) {
  int fd = ::open((dir + "/stderr.txt").c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd >= 0) {
    ::dup2(fd, STDERR_FILENO);
    ::dup2(fd, STDOUT_FILENO);
    ::close(fd);
  }
  json r;
  r["case"] = c.index;
  r["seed"] = c.seed ? *c.seed : pr.scene_seed;
  r["params"] = params_json(c);
  r["host"] = host_name();
  const auto t0 = Clock::now();
  int code = 1;
  try {
    SceneSpec spec = load_scene(s.scene, case_load_options(s, opt.load, &c));
    if (c.seed) spec.physics.seed = *c.seed;
    if (opt.keep == Keep::None)  // the log is not kept: sample only the first and the last state
      spec.log.decimation = std::lround(spec.physics.duration / spec.physics.dt) + 1;
    RunOptions ro;
    ro.out_dir = dir;
    ro.managed_dir = true;  // the campaign made the directory and owns it
    ro.quiet = true;
    ro.frames = opt.keep == Keep::Frames;
    ro.plots = false;       // a campaign draws no plots
    ro.frame_sink = opt.frame_sink;
    ro.command_line = opt.command_line;
    ro.command_line.push_back("--case");
    ro.command_line.push_back(std::to_string(c.index));
    ro.scene_hash = scene_hash(spec);
    RunResult res;
    {
      Simulation sim(spec, ro, builtins);
      res = sim.run();
    }
    r["status"] = status_name(res.status);
    r["reason"] = res.reason;
    r["steps"] = res.steps;
    r["simulated_time"] = res.time;
    r["metrics"] = res.summary.value("metrics", json::object());
    code = res.status == RunStatus::Done ? 0 : res.status == RunStatus::IoError ? kWorkerIoError : 1;
  } catch (const InputError& e) {
    r["status"] = "failed";
    r["reason"] = e.what();
  } catch (const IoError& e) {
    r["status"] = "io_error";
    r["reason"] = e.what();
    code = kWorkerIoError;
  } catch (const std::exception& e) {
    r["status"] = "failed";
    r["reason"] = fmt::format("error: {}", e.what());
  }
  if (!r.contains("steps")) r["steps"] = nullptr, r["simulated_time"] = nullptr, r["metrics"] = json::object();
  r["wall_time"] = std::chrono::duration<double>(Clock::now() - t0).count();
  std::error_code ec;
  if (opt.keep == Keep::None) {
    fs::remove(dir + "/log.csv", ec);
    fs::remove(dir + "/log.h5", ec);
  }
  try {
    write_json_file(dir + "/result.json", r);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "case %ld: %s\n", c.index, e.what());
    code = kWorkerIoError;
  }
  std::fflush(nullptr);
  ::_exit(code);
}

json crash_result(const SweepCase& c, const Prepared& pr, int status, double wall) {
  json r;
  r["case"] = c.index;
  r["seed"] = c.seed ? *c.seed : pr.scene_seed;
  r["params"] = params_json(c);
  r["status"] = "crashed";
  if (WIFSIGNALED(status)) {
    r["reason"] = fmt::format("the worker was killed by signal {} ({})", WTERMSIG(status), strsignal(WTERMSIG(status)));
  } else if (WIFEXITED(status) && WEXITSTATUS(status) == kWorkerIoError) {
    r["status"] = "io_error";
    r["reason"] = "the case's result could not be written (see its stderr.txt; a full disk?)";
  } else {
    r["reason"] = fmt::format("the worker exited with code {} without a result", WIFEXITED(status) ? WEXITSTATUS(status) : -1);
  }
  r["steps"] = nullptr;
  r["simulated_time"] = nullptr;
  r["metrics"] = json::object();
  r["wall_time"] = wall;
  r["host"] = host_name();
  return r;
}

// Results the campaign knows but could not store in the case's directory (a full disk).
using Unsaved = std::map<long, json>;

pid_t launch(const SweepSpec& s, const SweepCase& c, const Prepared& pr, const CampaignOptions& opt,
             const ControllerRegistry* builtins) {
  const std::string dir = case_dir(opt.out_dir, c.index, pr.n);
  std::error_code ec;
  fs::remove_all(dir, ec);  // no stale frames, logs or result from an earlier attempt
  fs::create_directories(dir, ec);
  if (ec) throw IoError(fmt::format("cannot create '{}': {}", dir, ec.message()));
  std::fflush(nullptr);
  pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(fmt::format("fork failed: {}", std::strerror(errno)));
  if (pid == 0) {
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);  // a killed campaign does not leave its workers running
    case_worker(s, c, pr, opt, builtins, dir);
  }
  return pid;
}

// The case's result after its worker ended: its result.json, or what the campaign knows
// (crashed, io_error), stored if possible.
json finish(int status, const SweepCase& c, const Prepared& pr, const CampaignOptions& opt, double wall,
            Unsaved& unsaved, double timed_out = 0.0, int killed_after_signal = 0) {
  const std::string dir = case_dir(opt.out_dir, c.index, pr.n);
  auto r = read_result(dir, c, c.seed ? *c.seed : pr.scene_seed);
  if (r && WIFEXITED(status) && timed_out <= 0) return *r;
  json cr = crash_result(c, pr, status, wall);
  if (killed_after_signal > 0 && timed_out <= 0 && WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) {
    cr["status"] = "interrupted";
    cr["reason"] = fmt::format("signal {} ({}): the worker did not stop within {:g} s and was killed",
                               killed_after_signal, strsignal(killed_after_signal), kTimeoutGraceSeconds);
  }
  if (timed_out > 0) {
    if (r) cr = *r;  // what the case measured before it was stopped
    cr["status"] = "failed";
    cr["reason"] = fmt::format("timeout: the case ran longer than {:g} s (the sweep's timeout) and was stopped{}",
                               timed_out, WIFSIGNALED(status) ? fmt::format(" by signal {}", WTERMSIG(status)) : "");
    cr["wall_time"] = wall;
  }
  try {
    write_json_file(dir + "/result.json", cr);
  } catch (const IoError& e) {
    cr["reason"] = cr["reason"].get<std::string>() + "; " + e.what();
    if (cr["status"] == "crashed") cr["status"] = "io_error", cr["reason"] = "crashed, and " + std::string(e.what());
    unsaved[c.index] = cr;
  }
  return cr;
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char ch : s) {
    if (ch == '"') out += '"';
    out += ch;
  }
  return out + "\"";
}

std::string json_number_text(const json& v) {
  if (v.is_number_integer()) return std::to_string(v.get<long long>());
  if (v.is_number_unsigned()) return std::to_string(v.get<unsigned long long>());
  if (v.is_number_float()) return format_number(v.get<double>());
  if (v.is_string()) return v.get<std::string>();
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  return "";
}

class Progress {
 public:
  Progress(long total, bool quiet) : total_(total), quiet_(quiet), tty_(isatty(STDERR_FILENO) != 0), t0_(Clock::now()) {}
  void update(long finished, long failed, bool final) {
    if (quiet_ || total_ == 0) return;
    auto now = Clock::now();
    double wall = std::chrono::duration<double>(now - t0_).count();
    double rate = wall > 0 ? double(finished) / wall * 60.0 : 0.0;  // cases per minute
    double frac = double(finished) / double(total_);
    double eta = rate > 0 ? double(total_ - finished) / rate * 60.0 : NAN;
    if (tty_) {
      if (!final && std::chrono::duration<double>(now - last_).count() < 0.1) return;
      last_ = now;
      int width = 30, fill = int(frac * width + 0.5);
      std::fprintf(stderr, "\r[%s%s] %ld/%ld cases  %ld failed  %.1f cases/min  %s left   ",
                   std::string(size_t(fill), '#').c_str(), std::string(size_t(width - fill), '-').c_str(), finished,
                   total_, failed, rate, std::isfinite(eta) ? fmt::format("{:.0f} s", eta).c_str() : "?");
      if (final) std::fputc('\n', stderr);
    } else {
      int decile = int(frac * 10 + 1e-9);
      if (decile == last_decile_ && !final) return;
      if (final && decile == last_decile_) return;
      last_decile_ = decile;
      std::fprintf(stderr, "sweep %3d%%  %ld/%ld cases  %ld failed  %.1f cases/min\n", decile * 10, finished, total_,
                   failed, rate);
    }
    std::fflush(stderr);
  }

 private:
  long total_;
  bool quiet_, tty_;
  Clock::time_point t0_, last_{};
  int last_decile_ = -1;
};

// A case that ran to the end but whose collected metrics have no value (no samples: a
// transient longer than the run, ...) is failed in the table: it measured nothing, so it
// must not rank with (or above) the cases that did.
void fail_unmeasured(json& r, const std::vector<std::string>& metrics) {
  if (r["status"] != "done" || !r.contains("metrics") || !r["metrics"].is_object()) return;
  for (const auto& m : metrics) {
    if (!r["metrics"].contains(m)) continue;
    const json& v = r["metrics"][m];
    if (!v.is_object() || !v.contains("value") || !v["value"].is_null()) continue;
    r["status"] = "failed";
    r["reason"] = fmt::format("metric '{}' has no value: {}", m, v.value("reason", "not measured"));
    return;
  }
}

CampaignReport write_table(const SweepSpec& s, const std::string& out_dir, const Prepared& pr, const Unsaved& unsaved) {
  const long n = pr.n;
  std::vector<json> rows(static_cast<size_t>(n));
  CampaignReport rep;
  rep.total = n;
  for (long i = 0; i < n; ++i) {
    const SweepCase c = expand_case(s, i);
    auto r = read_result(case_dir(out_dir, i, n), c, c.seed ? *c.seed : pr.scene_seed);
    if (!r) {
      auto u = unsaved.find(i);
      if (u != unsaved.end()) r = u->second;
    }
    if (!r) {
      r = json{{"case", i}, {"seed", c.seed ? *c.seed : pr.scene_seed}, {"params", params_json(c)},
               {"status", "pending"}, {"reason", ""}, {"steps", nullptr}, {"simulated_time", nullptr},
               {"metrics", json::object()}};
    }
    rows[size_t(i)] = std::move(*r);
  }
  // Metric columns: every metric matching the sweep's patterns (default all), in pattern
  // order, alphabetical within a pattern.
  std::vector<std::string> patterns = s.metrics.empty() ? std::vector<std::string>{"*"} : s.metrics;
  std::set<std::string> all;
  std::map<std::string, std::string> units;
  for (const auto& r : rows)
    if (r.contains("metrics") && r["metrics"].is_object())
      for (const auto& [k, v] : r["metrics"].items()) {
        all.insert(k);
        if (!units.count(k) && v.is_object() && v.contains("unit") && v["unit"].is_string())
          units[k] = v["unit"].get<std::string>();
      }
  std::vector<std::string> metrics;
  std::set<std::string> seen;
  for (const auto& p : patterns)
    for (const auto& m : all)
      if (glob_match(p, m) && seen.insert(m).second) metrics.push_back(m);
  for (auto& r : rows) {
    fail_unmeasured(r, metrics);
    const std::string st = r["status"].get<std::string>();
    if (st == "done") ++rep.done;
    else if (st == "failed") ++rep.failed;
    else if (st == "crashed") ++rep.crashed;
    else if (st == "interrupted") ++rep.interrupted;
    else if (st == "io_error") ++rep.io_error;
    else ++rep.pending;
  }
  const auto params = parameter_columns(s);

  std::string csv = "case,seed";
  for (const auto& p : params) csv += "," + csv_field(p);
  csv += ",status,reason,steps,simulated_time[s]";
  for (const auto& m : metrics) csv += "," + csv_field(units[m].empty() ? m : m + "[" + units[m] + "]");
  csv += "\n";
  std::string timing = "case,wall_time[s],host\n";
  json jrows = json::array();
  for (const auto& r : rows) {
    csv += json_number_text(r["case"]) + "," + json_number_text(r["seed"]);
    json jp = json::object();
    for (const auto& p : params) {
      std::string v = r["params"].is_object() && r["params"].contains(p) ? r["params"][p].get<std::string>() : "";
      csv += "," + csv_field(v);
      jp[p] = v;
    }
    csv += "," + r["status"].get<std::string>() + "," + csv_field(r.value("reason", "")) + "," +
           json_number_text(r.value("steps", json())) + "," + json_number_text(r.value("simulated_time", json()));
    json jm = json::object();
    for (const auto& m : metrics) {
      json v = json();
      if (r["metrics"].is_object() && r["metrics"].contains(m) && r["metrics"][m].is_object())
        v = r["metrics"][m].value("value", json());
      csv += "," + json_number_text(v);
      jm[m] = v;
    }
    csv += "\n";
    if (r.contains("wall_time"))
      timing += json_number_text(r["case"]) + "," + json_number_text(r["wall_time"]) + "," +
                csv_field(r.value("host", "")) + "\n";
    jrows.push_back({{"case", r["case"]}, {"seed", r["seed"]}, {"params", jp}, {"status", r["status"]},
                     {"reason", r.value("reason", "")}, {"steps", r.value("steps", json())},
                     {"simulated_time", r.value("simulated_time", json())}, {"metrics", jm}});
  }
  json jmetrics = json::array();
  for (const auto& m : metrics) jmetrics.push_back({{"name", m}, {"unit", units[m]}});
  json table = {{"sweep", s.name}, {"scene", s.scene}, {"cases", n}, {"parameters", params},
                {"metrics", jmetrics}, {"rows", jrows}};
  write_text_file(out_dir + "/results.csv", csv);
  write_json_file(out_dir + "/results.json", table);
  write_text_file(out_dir + "/timing.csv", timing);
  return rep;
}

// The final table: the space reserved for it is freed first; a failure is stated in the
// report (never an exception that loses the campaign's outcome).
CampaignReport final_table(const SweepSpec& s, const std::string& out_dir, const Prepared& pr, const Unsaved& unsaved,
                           std::unique_ptr<RunDirectory>& reserve) {
  if (reserve) reserve->release_reserve();
  try {
    return write_table(s, out_dir, pr, unsaved);
  } catch (const IoError& e) {
    CampaignReport rep;
    rep.total = pr.n;
    rep.table_error = fmt::format(
        "{}; every finished case's result is in {}/cases/*/result.json: free some space, then gather the table "
        "with: tvsim sweep {} --out {} --collect",
        e.what(), out_dir, s.file, out_dir);
    return rep;
  }
}

// Room for the results table: about 2 kB a case (the rows of results.csv, results.json
// and timing.csv), at least 64 kB.
std::size_t table_reserve(long n) { return std::size_t(std::min<long>(64 * 1024 + n * 2048, 256L << 20)); }

// The workers get the signal the campaign got (SIGINT, SIGTERM or SIGHUP), so that each
// case's reason names it.
void forward_interrupt(const std::map<pid_t, long>& running) {
  const int sig = interrupt_signal().load();
  for (const auto& [pid, i] : running) ::kill(pid, sig > 0 ? sig : SIGTERM);
}

// The per-case timeout: the command line's, else the sweep file's (0 = none).
double case_timeout(const SweepSpec& s, const CampaignOptions& o) { return o.timeout > 0 ? o.timeout : s.timeout; }

// Stops a worker that ran past the timeout: SIGTERM (it records what it has), then
// SIGKILL after kTimeoutGraceSeconds. Returns the timeout when the worker was stopped.
struct Deadline {
  Clock::time_point start = Clock::now(), term{};
  bool termed = false;
  void check(pid_t pid, double timeout) {
    if (timeout <= 0) return;
    const auto now = Clock::now();
    if (!termed && std::chrono::duration<double>(now - start).count() > timeout) {
      ::kill(pid, SIGTERM);
      termed = true;
      term = now;
    } else if (termed && std::chrono::duration<double>(now - term).count() > kTimeoutGraceSeconds) {
      ::kill(pid, SIGKILL);
    }
  }
};

}  // namespace

void check_sweep_against_scene(const SweepSpec& s, const LoadOptions& load) {
  CampaignOptions o;
  o.load = load;
  (void)prepare(s, o);
}

CampaignReport run_campaign(const SweepSpec& s, const CampaignOptions& opt, const ControllerRegistry* builtins) {
  const auto t0 = Clock::now();
  Prepared pr = prepare(s, opt);
  // One campaign at a time in a directory (as one run at a time in a run directory).
  std::error_code ec;
  fs::create_directories(opt.out_dir, ec);
  if (ec) throw IoError(fmt::format("cannot create '{}': {}", opt.out_dir, ec.message()));
  DirectoryLock lock(opt.out_dir);
  claim_directory(opt.out_dir, pr.identity);
  std::unique_ptr<RunDirectory> reserve = RunDirectory::managed(opt.out_dir);
  reserve->reserve(table_reserve(pr.n), "the campaign's results table");
  const long n = pr.n;
  std::vector<long> todo;
  long skipped = 0;
  for (long i = 0; i < n; ++i) {
    // A signal stops the scan of a large campaign's results too (nothing has run yet).
    if ((i & 1023) == 0 && interrupt_signal().load() != 0) {
      CampaignReport rep;
      rep.total = n;
      rep.stopped_by_signal = true;
      rep.pending = n;
      rep.io_stop = "";
      rep.interrupted_scan = true;
      return rep;
    }
    const SweepCase c = expand_case(s, i);
    auto r = read_result(case_dir(opt.out_dir, i, n), c, c.seed ? *c.seed : pr.scene_seed);
    std::string st = r ? (*r)["status"].get<std::string>() : "pending";
    if (st == "done" || ((st == "failed" || st == "crashed") && !opt.retry_failed)) {
      ++skipped;
      continue;
    }
    todo.push_back(i);
  }
  const int jobs = std::max(1, opt.jobs);
  Progress bar(long(todo.size()), opt.quiet);
  std::map<pid_t, long> running;
  std::map<pid_t, Clock::time_point> started;
  std::map<pid_t, Deadline> deadlines;
  const double timeout = case_timeout(s, opt);
  Unsaved unsaved;
  size_t next = 0;
  long finished = 0, failed = 0;
  bool forwarded = false;
  Clock::time_point forwarded_at{};
  std::string io_stop;  // the I/O failure that stopped launching cases
  auto last_table = Clock::now();
  bar.update(0, 0, false);
  while (next < todo.size() || !running.empty()) {
    const bool stop = interrupt_signal().load() != 0;
    if (stop && !forwarded) {
      forward_interrupt(running);
      forwarded = true;
      forwarded_at = Clock::now();
    }
    // A worker that does not stop (a plugin that hangs) is killed after the grace time.
    if (forwarded && std::chrono::duration<double>(Clock::now() - forwarded_at).count() > kTimeoutGraceSeconds)
      for (const auto& [pid, i] : running) ::kill(pid, SIGKILL);
    while (!stop && io_stop.empty() && next < todo.size() && int(running.size()) < jobs) {
      const SweepCase c = expand_case(s, todo[next++]);
      try {
        pid_t pid = launch(s, c, pr, opt, builtins);
        running[pid] = c.index;
        started[pid] = Clock::now();
        deadlines[pid] = Deadline{};
      } catch (const IoError& e) {
        io_stop = e.what();
      }
    }
    if ((stop || !io_stop.empty()) && running.empty()) break;
    bool reaped = false;
    for (;;) {
      int status = 0;
      pid_t pid = ::waitpid(-1, &status, WNOHANG);
      if (pid <= 0) break;
      auto it = running.find(pid);
      if (it == running.end()) continue;
      reaped = true;
      double wall = std::chrono::duration<double>(Clock::now() - started[pid]).count();
      json r = finish(status, expand_case(s, it->second), pr, opt, wall, unsaved, deadlines[pid].termed ? timeout : 0.0,
                      forwarded ? interrupt_signal().load() : 0);
      running.erase(it);
      started.erase(pid);
      deadlines.erase(pid);
      ++finished;
      if (r["status"] != "done") ++failed;
      // A case that could not write its outputs: the disk is full (or gone); launching
      // more cases would only fail the same way.
      if (r["status"] == "io_error" && io_stop.empty())
        io_stop = fmt::format("case {}: {}", r["case"].get<long>(), r.value("reason", ""));
      bar.update(finished, failed, false);
    }
    if (reaped && std::chrono::duration<double>(Clock::now() - last_table).count() > 2.0) {
      try {
        write_table(s, opt.out_dir, pr, unsaved);  // a table while the campaign runs; the final one counts
      } catch (const IoError&) {
      }
      last_table = Clock::now();
    }
    for (auto& [pid, d] : deadlines) d.check(pid, timeout);
    if (!reaped) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  bar.update(finished, failed, true);
  CampaignReport rep = final_table(s, opt.out_dir, pr, unsaved, reserve);
  rep.ran = finished;
  rep.skipped = skipped;
  rep.stopped_by_signal = interrupt_signal().load() != 0;
  rep.io_stop = io_stop;
  rep.wall_time = std::chrono::duration<double>(Clock::now() - t0).count();
  return rep;
}

json run_single_case(const SweepSpec& s, long i, const CampaignOptions& opt, const ControllerRegistry* builtins) {
  Prepared pr = prepare(s, opt);
  if (i < 0 || i >= pr.n)
    throw InputError({}, "sweep", fmt::format("--case {}: the sweep has {} cases (0 to {})", i, pr.n, pr.n - 1));
  claim_directory(opt.out_dir, pr.identity);
  const SweepCase c = expand_case(s, i);  // this case only, whatever the size of the sweep
  const auto t0 = Clock::now();
  pid_t pid = launch(s, c, pr, opt, builtins);
  int status = 0;
  bool forwarded = false;
  Deadline deadline;
  const double timeout = case_timeout(s, opt);
  for (;;) {
    pid_t w = ::waitpid(pid, &status, WNOHANG);
    if (w == pid) break;
    if (w < 0 && errno != EINTR) break;
    if (const int sig = interrupt_signal().load(); sig && !forwarded) {
      ::kill(pid, sig);
      forwarded = true;
    }
    deadline.check(pid, timeout);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  Unsaved unsaved;
  return finish(status, c, pr, opt, std::chrono::duration<double>(Clock::now() - t0).count(), unsaved,
                deadline.termed ? timeout : 0.0);
}

CampaignReport collect_results(const SweepSpec& s, const std::string& out_dir) {
  Prepared pr;
  // The collected table must describe the campaign the directory holds.
  if (!fs::exists(out_dir + "/sweep.json"))
    throw InputError({}, "sweep", fmt::format("'{}' holds no campaign (no sweep.json)", out_dir));
  DirectoryLock lock(out_dir);
  json id = read_json_file(out_dir + "/sweep.json");
  if (id.value("sweep_hash", "") != s.text_hash)
    throw InputError({}, "sweep", fmt::format("'{}' holds results of a different sweep file", out_dir));
  pr.n = case_count(s);
  pr.scene_seed = id.value("scene_seed", std::uint64_t(0));
  std::unique_ptr<RunDirectory> none;
  return final_table(s, out_dir, pr, {}, none);
}

namespace {

// Slurm's time formats: M, M:S, H:M:S, D-H, D-H:M, D-H:M:S (digits only).
bool valid_slurm_time(const std::string& t) {
  if (t.empty() || t.size() > 32) return false;
  std::size_t dash = t.find('-');
  std::string rest = t;
  if (dash != std::string::npos) {
    const std::string days = t.substr(0, dash);
    if (days.empty() || days.find_first_not_of("0123456789") != std::string::npos) return false;
    rest = t.substr(dash + 1);
  }
  int fields = 0;
  std::size_t i = 0;
  for (;;) {
    std::size_t j = rest.find(':', i);
    std::string f = rest.substr(i, j == std::string::npos ? std::string::npos : j - i);
    if (f.empty() || f.find_first_not_of("0123456789") != std::string::npos) return false;
    ++fields;
    if (j == std::string::npos) break;
    i = j + 1;
  }
  return fields <= 3;
}

// A memory size for --mem: digits and an optional unit K, M, G or T.
bool valid_slurm_mem(const std::string& m) {
  if (m.empty() || m.size() > 16) return false;
  std::size_t digits = m.find_first_not_of("0123456789");
  if (digits == 0) return false;
  if (digits == std::string::npos) return true;
  return digits == m.size() - 1 && std::string("KMGTkmgt").find(m.back()) != std::string::npos;
}

bool valid_slurm_name(const std::string& p) {
  if (p.empty() || p.size() > 64) return false;
  for (char c : p)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.' || c == ','))
      return false;
  return true;
}

// Peak memory [bytes] of building case 0 and taking a few steps, measured in a child
// process (so that the measurement is of one case, as a Slurm task runs it).
long measure_case_memory(const SweepSpec& s, const CampaignOptions& o, const ControllerRegistry* builtins) {
  std::fflush(nullptr);
  pid_t pid = ::fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    int devnull = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
    if (devnull >= 0) ::dup2(devnull, STDERR_FILENO), ::dup2(devnull, STDOUT_FILENO);
    try {
      const SweepCase c = expand_case(s, 0);
      SceneSpec spec = load_scene(s.scene, case_load_options(s, o.load, &c));
      spec.physics.duration = std::min(spec.physics.duration, 100 * spec.physics.dt);
      RunOptions ro;
      ro.quiet = true;
      ro.frames = false;
      ro.plots = false;
      Simulation sim(spec, ro, builtins);
      (void)sim.run();
    } catch (...) {
      ::_exit(1);
    }
    ::_exit(0);
  }
  int status = 0;
  struct rusage ru {};
  const auto t0 = Clock::now();
  for (;;) {
    const pid_t w = ::wait4(pid, &status, WNOHANG, &ru);
    if (w == pid) break;
    if (w < 0 && errno != EINTR) return -1;
    if (std::chrono::duration<double>(Clock::now() - t0).count() > kMeasureSeconds) {
      ::kill(pid, SIGKILL);
      ::wait4(pid, &status, 0, &ru);
      return -2;  // too long
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) return -1;
  return long(ru.ru_maxrss) * 1024;
}

}  // namespace

std::string emit_slurm(const SweepSpec& s, const CampaignOptions& o, const SlurmOptions& so,
                       const ControllerRegistry* builtins) {
  const std::string& out_dir = o.out_dir;
  // Everything that goes into the script is checked or quoted: a value that could end a
  // line or a directive is refused here rather than written into a job script.
  if (!valid_slurm_time(so.time))
    throw InputError({}, "--time", fmt::format("'{}' is not a Slurm time limit (minutes, M:S, H:M:S, D-H, D-H:M or "
                                               "D-H:M:S)", so.time));
  if (!so.mem.empty() && !valid_slurm_mem(so.mem))
    throw InputError({}, "--mem", fmt::format("'{}' is not a Slurm memory size (a number with K, M, G or T)", so.mem));
  if (!so.partition.empty() && !valid_slurm_name(so.partition))
    throw InputError({}, "--partition", fmt::format("'{}' is not a partition name (letters, digits, _ - . ,)", so.partition));
  if (so.cpus < 1) throw InputError({}, "--cpus", "expected a positive number of cpus");
  std::string abs_out = fs::absolute(out_dir).lexically_normal().string();
  for (const std::string* p : std::initializer_list<const std::string*>{&abs_out, &so.sweep_file, &so.tvsim_binary})
    if (p->find_first_of("\n\r\"") != std::string::npos)
      throw InputError({}, "sweep", fmt::format("the path '{}' holds a newline or a double quote; a job script "
                                                "cannot name it safely",
                                                *p));
  for (const auto& a : so.extra_args)
    if (a.find_first_of("\n\r") != std::string::npos)
      throw InputError({}, "sweep", fmt::format("the argument '{}' holds a newline", a));
  Prepared pr = prepare(s, o);
  std::string mem = so.mem;
  std::string mem_note;
  if (mem.empty() && !so.measure_mem) {
    mem = kDefaultSlurmMem;
    mem_note = fmt::format("# memory: {} by default (pass --mem to choose, or --measure-mem to measure case 0)\n", mem);
  }
  if (mem.empty()) {
    const long peak = measure_case_memory(s, o, builtins);
    // Twice the measured peak for what a whole run adds (buffers, the log writer), plus
    // room for the renderer when frames are kept; in steps of 64 MiB, at least 256 MiB.
    long need = peak > 0 ? 2 * peak : 1L << 30;
    if (o.keep == Keep::Frames) need += 512L << 20;
    long mib = std::max<long>(256, ((need >> 20) + 63) / 64 * 64);
    mem = fmt::format("{}M", mib);
    mem_note = peak > 0 ? fmt::format("# memory: case 0 peaked at {} MiB building its world and taking 100 steps; "
                                      "--mem asks {} (pass --mem to choose)\n",
                                      peak >> 20, mem)
                        : peak == -2 ? fmt::format("# memory: case 0 ran longer than {:g} s and was stopped; --mem asks "
                                                   "1 GiB (pass --mem to choose)\n",
                                                   kMeasureSeconds)
                                     : "# memory: could not measure case 0; --mem asks 1 GiB (pass --mem to choose)\n";
  }
  claim_directory(out_dir, pr.identity);
  const long n = pr.n;
  const long chunk = std::max(1L, so.chunk);
  const long tasks = (n + chunk - 1) / chunk;
  auto q = [](const std::string& a) {
    std::string out = "'";
    for (char c : a) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return out + "'";
  };
  // In #SBATCH lines Slurm takes a double-quoted value whole; '%' starts its file-name
  // patterns, so a literal one is doubled.
  auto sbatch_path = [](const std::string& p) {
    std::string out;
    for (char c : p) out += c == '%' ? std::string("%%") : std::string(1, c);
    return out;
  };
  std::error_code ec;
  fs::create_directories(fs::path(out_dir) / "slurm", ec);
  if (ec) throw IoError(fmt::format("cannot create '{}/slurm': {}", out_dir, ec.message()));
  std::string job = s.name;
  for (char& c : job)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) c = '_';
  auto comment = [](std::string t) {
    for (char& c : t)
      if (c == '\n' || c == '\r') c = ' ';
    return t;
  };
  std::string sc;
  sc += "#!/bin/bash\n";
  sc += fmt::format("#SBATCH --job-name=tvsim-{}\n", job);
  sc += fmt::format("#SBATCH --array=0-{}\n", tasks - 1);
  sc += fmt::format("#SBATCH --time={}\n", so.time);
  sc += fmt::format("#SBATCH --cpus-per-task={}\n", so.cpus);
  sc += fmt::format("#SBATCH --mem={}\n", mem);
  if (!so.partition.empty()) sc += fmt::format("#SBATCH --partition={}\n", so.partition);
  sc += fmt::format("#SBATCH --output=\"{}/slurm/%A_%a.out\"\n", sbatch_path(abs_out));
  sc += comment(fmt::format("# tvsim campaign '{}': {} cases in {} array tasks of up to {} cases.", s.name, n, tasks,
                            chunk)) + "\n";
  sc += mem_note;
  if (tasks > kSlurmDefaultMaxArraySize)
    sc += fmt::format("# {} array tasks: Slurm's default MaxArraySize allows {}; emit again with --chunk {} or more\n",
                      tasks, kSlurmDefaultMaxArraySize, (n + kSlurmDefaultMaxArraySize - 1) / kSlurmDefaultMaxArraySize);
  sc += comment("# Submit with: sbatch " + q(abs_out + "/sweep.sbatch")) + "\n";
  sc += comment("# then gather the table with: tvsim sweep " + q(so.sweep_file) + " --out " + q(abs_out) + " --collect") + "\n";
  sc += "set -u\n";
  sc += fmt::format("chunk={}\ncases={}\n", chunk, n);
  sc += "first=$(( SLURM_ARRAY_TASK_ID * chunk ))\n";
  sc += "last=$(( first + chunk - 1 )); if [ $last -ge $cases ]; then last=$(( cases - 1 )); fi\n";
  sc += "rc=0\n";
  std::string extra;
  for (const auto& a : so.extra_args) extra += " " + q(a);
  sc += "for i in $(seq $first $last); do\n";
  sc += fmt::format("  {} sweep {} --out {} --case \"$i\" --quiet{}\n", q(so.tvsim_binary), q(so.sweep_file), q(abs_out),
                    extra);
  sc += "  r=$?\n";
  sc += "  # 0 done, 1 the case failed (recorded in its result.json); anything else is an error of the task.\n";
  sc += "  if [ $r -gt 1 ]; then rc=$r; fi\n";
  sc += "done\n";
  sc += "exit $rc\n";
  const std::string path = out_dir + "/sweep.sbatch";
  write_text_file(path, sc);
  fs::permissions(path, fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec, fs::perm_options::add);
  return path;
}

}  // namespace tvsim
