#include "engine/app/sweep_cmd.h"
#include "engine/app/cli.h"
#include "engine/app/import_cmd.h"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <thread>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "controllers/builtin.h"
#include "engine/app/report.h"
#include "engine/campaign/campaign.h"
#include "tvsim/error.h"
#include "engine/render/recorder.h"
#include "engine/sim/data_dir.h"
#include "engine/sim/simulation.h"

namespace fs = std::filesystem;

namespace tvsim {
namespace {

std::string absolute(const std::string& p) {
  std::error_code ec;
  return fs::weakly_canonical(fs::absolute(p), ec).string();
}

LoadOptions load_options(const SweepSpec& s, const SweepArgs& a) {
  LoadOptions o;
  o.allowed_roots.push_back(fs::path(absolute(s.file)).parent_path().string());
  o.allowed_roots.push_back(fs::path(absolute(s.scene)).parent_path().string());
  if (const std::string data = data_dir(); !data.empty()) {  // installed or source-tree scenes and assets
    o.allowed_roots.push_back(data + "/assets");
    o.allowed_roots.push_back(data + "/scenes");
    o.search_dirs.push_back(data + "/scenes");  // a copied shipped scene finds ../assets/
  }
  for (const auto& r : a.allow_roots) o.allowed_roots.push_back(absolute(r));
  // --set for every case (a declared parameter the sweep does not vary, or a built-in
  // setting such as physics.duration): the cases' own values come on top.
  std::vector<std::string> varied = parameter_columns(s);
  for (const auto& [k, v] : s.sets) varied.push_back(k);
  for (const auto& set : a.sets) {
    require_utf8("--set", set);
    const auto eq = set.find('=');
    if (eq == std::string::npos || eq == 0) throw InputError({}, "--set", fmt::format("expected name=value, got '{}'", set));
    const std::string name = set.substr(0, eq);
    if (std::find(varied.begin(), varied.end(), name) != varied.end())
      throw InputError(s.scene_loc, "sweep", fmt::format("--set {}: the sweep sets '{}' itself", set, name));
    o.overrides[name] = set.substr(eq + 1);
  }
  add_importer(o, {});  // scenes may hold URDF and MJCF models
  return o;
}

std::string self_executable() {
  std::error_code ec;
  auto p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("tvsim") : p.string();
}

void print_report(const std::string& out, const CampaignReport& r) {
  if (r.interrupted_scan) {
    std::fprintf(stderr, "%s: interrupted while reading the cases' recorded results; no case was run\n", out.c_str());
    return;
  }
  if (!r.table_error.empty()) {
    std::fprintf(stderr, "%s: error: the results table was not written: %s\n", out.c_str(), r.table_error.c_str());
    if (!r.io_stop.empty()) std::fprintf(stderr, "%s: cases stopped after: %s\n", out.c_str(), r.io_stop.c_str());
    return;
  }
  std::fprintf(stderr, "%s: %ld cases: %ld done, %ld failed, %ld crashed, %ld io_error, %ld interrupted, %ld pending",
               out.c_str(), r.total, r.done, r.failed, r.crashed, r.io_error, r.interrupted, r.pending);
  if (r.ran || r.skipped)
    std::fprintf(stderr, " (ran %ld, skipped %ld finished in %.1f s)", r.ran, r.skipped, r.wall_time);
  std::fprintf(stderr, "\n%s: results in %s/results.csv and results.json\n", out.c_str(), out.c_str());
  if (!r.io_stop.empty())
    std::fprintf(stderr, "%s: error: no more cases were started after an I/O failure: %s\n", out.c_str(),
                 r.io_stop.c_str());
}

// 0 every case done, 1 some case is not, 3 an I/O failure (the table or a case's outputs).
int exit_code(const CampaignReport& r) {
  if (!r.table_error.empty() || !r.io_stop.empty() || r.io_error > 0) return 3;
  return r.done == r.total ? 0 : 1;
}

// The campaign's HTML page (engine/app/report.h); a failure to write it is reported, and
// leaves the results table and the exit status as they are.
void write_report(const std::string& out, bool quiet) {
  try {
    const std::string page = write_campaign_report(out);
    if (!quiet) std::fprintf(stderr, "%s: report in %s\n", out.c_str(), page.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: warning: no report: %s\n", out.c_str(), e.what());
  }
}

}  // namespace

SweepCommand add_sweep_command(CLI::App& app) {
  SweepCommand sc;
  sc.args = std::make_unique<SweepArgs>();
  SweepArgs& a = *sc.args;
  CLI::App* c = app.add_subcommand("sweep", "run a campaign from a sweep file: grids, dispersions, seeds; one results table");
  c->add_option("sweep", a.file, "sweep file (XML, see scenes/sweeps/README.md)")->required();
  c->add_option("--out,-o", a.out, "campaign directory (default runs/<sweep name>)");
  c->add_option("--jobs,-j", a.jobs, fmt::format("worker processes, 1 to {} (default: the number of cores)", kMaxJobs))
      ->check([](const std::string& v) -> std::string {
        char* end = nullptr;
        const long n = std::strtol(v.c_str(), &end, 10);
        if (v.empty() || *end || n < 1 || n > kMaxJobs)
          return fmt::format("expected a number of worker processes from 1 to {}, got '{}'", kMaxJobs, v);
        return "";
      });
  c->add_option("--case", a.case_index, "run case i alone (whatever its recorded state); writes no table")
      ->check([](const std::string& v) -> std::string {
        char* end = nullptr;
        const long n = std::strtol(v.c_str(), &end, 10);
        if (v.empty() || *end || n < 0) return fmt::format("expected a case number, 0 or more, got '{}'", v);
        return "";
      });
  c->add_option("--timeout", a.timeout,
                "seconds a case may run; a case that runs longer is stopped and recorded failed (reason timeout); "
                "over the sweep file's <sweep timeout>")
      ->check([](const std::string& v) -> std::string {
        char* end = nullptr;
        const double t = std::strtod(v.c_str(), &end);
        if (v.empty() || *end || !(t > 0 && t <= kMaxCaseTimeout))
          return fmt::format("expected seconds in (0, {:g}], got '{}'", kMaxCaseTimeout, v);
        return "";
      });
  c->add_flag("--retry-failed", a.retry_failed, "rerun the cases recorded as failed or crashed");
  c->add_option("--keep", a.keep, "what each case keeps besides summary.json: none, logs, frames (and logs)")
      ->check(CLI::IsMember({"none", "logs", "frames"}));
  c->add_option("--emit", a.emit, "write a cluster job script instead of running: slurm")
      ->check(CLI::IsMember({"slurm"}));
  c->add_flag("--collect", a.collect, "gather the cases' results (e.g. after a Slurm job) into the table");
  c->add_flag("--list", a.list, "print the cases (case, seed, parameters) and exit");
  c->add_flag("--quiet,-q", a.quiet, "no progress bar");
  c->add_option("--allow-root", a.allow_roots, "a directory the base scene's meshes, includes and plugins may come from");
  c->add_option("--set", a.sets,
                "for every case: a scene parameter the sweep does not vary, or a built-in setting such as "
                "physics.duration=10 (repeatable)");
  c->add_option("--chunk", a.chunk, "(--emit slurm) cases per array task")
      ->check([](const std::string& v) -> std::string {
        char* end = nullptr;
        const long n = std::strtol(v.c_str(), &end, 10);
        if (v.empty() || *end || n < 1) return fmt::format("expected a whole number of cases per array task, 1 or more, got '{}'", v);
        return "";
      });
  c->add_option("--time", a.time, "(--emit slurm) time limit per array task, HH:MM:SS");
  c->add_option("--cpus", a.cpus, "(--emit slurm) cpus per task")->check(CLI::PositiveNumber);
  c->add_option("--mem", a.mem, "(--emit slurm) memory per task, e.g. 1G (default 1G)");
  c->add_flag("--measure-mem", a.measure_mem,
              "(--emit slurm) measure --mem from case 0 here: this runs the scene's code (plugins too), for at most "
              "60 s");
  c->add_option("--partition", a.partition, "(--emit slurm) partition");
  sc.cmd = c;
  return sc;
}

// A shipped sweep copied elsewhere names its base scene relative to the shipped sweeps
// ("../spacecraft_slosh.xml"): when that scene is not beside the copy, the shipped one is
// used, as a copied scene finds the shipped meshes.
void find_shipped_base_scene(SweepSpec& s) {
  std::error_code ec;
  const std::string data = data_dir();
  if (data.empty() || fs::exists(s.scene, ec)) return;
  const fs::path rel = fs::absolute(s.scene, ec).lexically_normal().lexically_relative(
      fs::absolute(s.file, ec).parent_path().lexically_normal());
  if (rel.empty() || rel.is_absolute()) return;
  const fs::path shipped = (fs::path(data) / "scenes" / "sweeps" / rel).lexically_normal();
  if (fs::is_regular_file(shipped, ec)) s.scene = shipped.string();
}

int run_sweep_command(const SweepArgs& a, const std::vector<std::string>& argv) {
  require_utf8("sweep", a.file);
  SweepSpec s = load_sweep(a.file);
  find_shipped_base_scene(s);
  CampaignOptions opt;
  opt.out_dir = a.out.empty() ? "runs/" + s.name : a.out;
  require_utf8("--out", opt.out_dir);
  opt.jobs = a.jobs > 0 ? a.jobs : std::max(1, std::min(kMaxJobs, int(std::thread::hardware_concurrency())));
  opt.timeout = a.timeout;
  opt.retry_failed = a.retry_failed;
  opt.keep = a.keep == "logs" ? Keep::Logs : a.keep == "frames" ? Keep::Frames : Keep::None;
  opt.frame_sink = FrameRecorder::factory();
  opt.quiet = a.quiet;
  opt.load = load_options(s, a);
  opt.command_line = argv;
  const int modes = int(a.case_index >= 0) + int(!a.emit.empty()) + int(a.collect) + int(a.list);
  if (modes > 1) throw InputError({}, "sweep", "give at most one of --case, --emit, --collect, --list");

  if (a.list) {
    check_sweep_against_scene(s, opt.load);
    const long n = case_count(s);
    std::string head = "case,seed";
    for (const auto& p : parameter_columns(s)) head += "," + p;
    std::printf("%s\n", head.c_str());
    for (long i = 0; i < n; ++i) {
      SweepCase c = expand_case(s, i);
      std::string line = fmt::format("{},{}", i, c.seed ? std::to_string(*c.seed) : std::string("scene"));
      for (const auto& [k, v] : c.params) line += "," + v;
      std::printf("%s\n", line.c_str());
    }
    return 0;
  }
  if (a.collect) {
    CampaignReport r = collect_results(s, opt.out_dir);
    print_report(opt.out_dir, r);
    write_report(opt.out_dir, a.quiet);
    return exit_code(r);
  }
  if (!a.emit.empty()) {
    SlurmOptions so;
    so.chunk = a.chunk;
    so.time = a.time;
    so.cpus = a.cpus;
    so.mem = a.mem;
    so.measure_mem = a.measure_mem;
    if (a.measure_mem && !a.mem.empty()) throw InputError({}, "--measure-mem", "give --mem or --measure-mem, not both");
    so.partition = a.partition;
    so.tvsim_binary = self_executable();
    so.sweep_file = absolute(a.file);
    for (const auto& r : a.allow_roots) {
      so.extra_args.push_back("--allow-root");
      so.extra_args.push_back(absolute(r));
    }
    if (opt.keep != Keep::None) so.extra_args.push_back("--keep=" + a.keep);
    for (const auto& set : a.sets) {
      so.extra_args.push_back("--set");
      so.extra_args.push_back(set);
    }
    ControllerRegistry builtins;
    register_builtin_controllers(builtins);
    std::string path = emit_slurm(s, opt, so, &builtins);
    std::printf("%s\n", path.c_str());
    const long tasks = (case_count(s) + std::max(1L, a.chunk) - 1) / std::max(1L, a.chunk);
    if (tasks > kSlurmDefaultMaxArraySize)
      std::fprintf(stderr,
                   "warning: %ld array tasks; Slurm's default MaxArraySize allows %ld (0 to %ld): pass --chunk %ld or "
                   "more, or ask the cluster's administrators\n",
                   tasks, kSlurmDefaultMaxArraySize, kSlurmDefaultMaxArraySize - 1,
                   (case_count(s) + kSlurmDefaultMaxArraySize - 1) / kSlurmDefaultMaxArraySize);
    if (!a.quiet)
      std::fprintf(stderr, "%ld cases; submit with: sbatch %s; then: tvsim sweep %s --out %s --collect\n",
                   case_count(s), path.c_str(), a.file.c_str(), opt.out_dir.c_str());
    return 0;
  }
  ControllerRegistry builtins;
  register_builtin_controllers(builtins);
  install_interrupt_handlers();
  if (a.case_index >= 0) {
    nlohmann::json r = run_single_case(s, a.case_index, opt, &builtins);
    const std::string st = r.value("status", "");
    if (!a.quiet || st == "io_error")
      std::fprintf(stderr, "case %ld: %s%s%s\n", a.case_index, st.c_str(), r.value("reason", "").empty() ? "" : ": ",
                   r.value("reason", "").c_str());
    return st == "done" ? 0 : st == "io_error" ? 3 : 1;
  }
  CampaignReport r = run_campaign(s, opt, &builtins);
  if (!a.quiet || exit_code(r) != 0) print_report(opt.out_dir, r);
  write_report(opt.out_dir, a.quiet);
  return exit_code(r);
}

}  // namespace tvsim
