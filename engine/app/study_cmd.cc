#include "engine/app/study_cmd.h"
#include "engine/app/cli.h"
#include "engine/app/import_cmd.h"

#include <cstdio>
#include <filesystem>
#include <thread>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "controllers/builtin.h"
#include "engine/app/report.h"
#include "engine/campaign/study.h"
#include "engine/render/recorder.h"
#include "engine/sim/data_dir.h"
#include "engine/sim/simulation.h"
#include "tvsim/error.h"

namespace fs = std::filesystem;

namespace tvsim {
namespace {

std::string absolute(const std::string& p) {
  std::error_code ec;
  return fs::weakly_canonical(fs::absolute(p), ec).string();
}

std::string self_executable() {
  std::error_code ec;
  auto p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("tvsim") : p.string();
}

// The tables and the report of a complete study; prints where they are and the comparisons.
int finish(const StudySpec& s, const std::string& out, bool quiet) {
  const StudyAnalysis a = analyse_study(s, out);
  std::string page;
  try {
    page = write_study_report(out);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: warning: no report: %s\n", out.c_str(), e.what());
  }
  std::printf("%s", comparisons_markdown(s, a).c_str());
  if (!quiet) {
    std::fprintf(stderr, "%s: comparisons in %s/comparisons.csv and comparisons.md, matching in matching.csv%s%s\n",
                 out.c_str(), out.c_str(), page.empty() ? "" : ", report in ", page.c_str());
  }
  long failed = 0;
  for (const auto& r : a.matching)
    if (r.status != "matched") ++failed;
  for (const auto& lv : a.values)
    for (const auto& c : lv)
      for (double v : c.empty() ? std::vector<double>{} : c.front())
        if (!std::isfinite(v)) ++failed;
  return failed ? 1 : 0;
}

}  // namespace

StudyCommand add_study_command(CLI::App& app) {
  StudyCommand sc;
  sc.args = std::make_unique<StudyArgs>();
  StudyArgs& a = *sc.args;
  CLI::App* c = app.add_subcommand(
      "study", "compare controllers fairly from a study file: paired replicates, matched gains, confidence intervals");
  c->add_option("study", a.file, "study file (XML, see scenes/studies/README.md)")->required();
  c->add_option("--out,-o", a.out, "study directory (default runs/<study name>)");
  c->add_option("--jobs,-j", a.jobs, "worker processes (default: the number of cores)");
  c->add_flag("--quiet,-q", a.quiet, "no progress");
  c->add_option("--replicates", a.replicates, "run only the first N replicates (a reduced study)")->check(CLI::PositiveNumber);
  c->add_option("--set", a.sets, "name=value: a scene parameter set in every run (e.g. duration=10 for a short horizon)");
  c->add_option("--allow-root", a.allow_roots, "a directory the base scene's meshes, includes and plugins may come from");
  c->add_option("--emit", a.emit, "slurm: write the next round as a Slurm job array instead of running it")
      ->check(CLI::IsMember({"slurm"}));
  c->add_flag("--report", a.report, "only rewrite the tables and the report of a complete study");
  c->add_option("--chunk", a.chunk, "(--emit slurm) runs per array task")->check(CLI::PositiveNumber);
  c->add_option("--time", a.time, "(--emit slurm) time limit per array task, HH:MM:SS");
  c->add_option("--cpus", a.cpus, "(--emit slurm) cpus per task")->check(CLI::PositiveNumber);
  c->add_option("--mem", a.mem, "(--emit slurm) memory per task, e.g. 1G (default: measured)");
  c->add_option("--partition", a.partition, "(--emit slurm) partition");
  sc.cmd = c;
  return sc;
}

int run_study_command(const StudyArgs& a, const std::vector<std::string>& argv) {
  require_utf8("study", a.file);
  StudyOverrides ov;
  ov.replicates = a.replicates;
  for (const auto& kv : a.sets) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0)
      throw InputError({}, "--set", fmt::format("expected name=value, got '{}'", kv));
    ov.sets.emplace_back(kv.substr(0, eq), kv.substr(eq + 1));
  }
  const StudySpec s = load_study(a.file, ov);
  CampaignOptions opt;
  opt.out_dir = a.out.empty() ? "runs/" + s.name : a.out;
  require_utf8("--out", opt.out_dir);
  opt.jobs = a.jobs > 0 ? a.jobs : std::max(1, int(std::thread::hardware_concurrency()));
  opt.quiet = a.quiet;
  opt.frame_sink = FrameRecorder::factory();
  opt.command_line = argv;
  opt.load.allowed_roots.push_back(fs::path(absolute(s.file)).parent_path().string());
  opt.load.allowed_roots.push_back(fs::path(absolute(s.scene)).parent_path().string());
  if (const std::string data = data_dir(); !data.empty()) {
    opt.load.allowed_roots.push_back(data + "/assets");
    opt.load.allowed_roots.push_back(data + "/scenes");
  }
  for (const auto& r : a.allow_roots) opt.load.allowed_roots.push_back(absolute(r));
  add_importer(opt.load, {});
  if (a.report && !a.emit.empty()) throw InputError({}, "study", "give at most one of --report and --emit");

  if (a.report) return finish(s, opt.out_dir, a.quiet);
  ControllerRegistry builtins;
  register_builtin_controllers(builtins);
  if (!a.emit.empty()) {
    SlurmOptions so;
    so.chunk = a.chunk;
    so.time = a.time;
    so.cpus = a.cpus;
    so.mem = a.mem;
    so.partition = a.partition;
    so.tvsim_binary = self_executable();
    for (const auto& r : a.allow_roots) {
      so.extra_args.push_back("--allow-root");
      so.extra_args.push_back(absolute(r));
    }
    const std::string script = emit_study_round_slurm(s, opt, so, &builtins);
    if (script.empty()) {
      if (!a.quiet) std::fprintf(stderr, "%s: the study is complete\n", opt.out_dir.c_str());
      return finish(s, opt.out_dir, a.quiet);
    }
    std::printf("%s\n", script.c_str());
    if (!a.quiet)
      std::fprintf(stderr,
                   "submit with: sbatch --wait %s; then run this command again for the next round (or, in one job: "
                   "while s=$(tvsim study %s --out %s --emit slurm --quiet | tail -1) && [ -f \"$s\" ]; do sbatch "
                   "--wait \"$s\"; done)\n",
                   script.c_str(), a.file.c_str(), opt.out_dir.c_str());
    return 0;
  }
  install_interrupt_handlers();
  const StudyReport r = run_study(s, opt, &builtins);
  if (!r.complete) {
    std::fprintf(stderr, "%s: the study stopped after %d rounds: %s\n", opt.out_dir.c_str(), r.rounds, r.message.c_str());
    return 1;
  }
  if (!a.quiet) std::fprintf(stderr, "%s: %d rounds, %ld runs this time\n", opt.out_dir.c_str(), r.rounds, r.runs);
  return finish(s, opt.out_dir, a.quiet);
}

}  // namespace tvsim
