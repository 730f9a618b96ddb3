#include "engine/app/cli.h"

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "controllers/builtin.h"
#include "engine/analytic/model.h"
#include "engine/app/compare_cmd.h"
#include "engine/app/import_cmd.h"
#include "engine/import/import.h"
#include "engine/app/describe_cmd.h"
#include "engine/app/report.h"
#include "engine/app/sweep_cmd.h"
#include "tvsim/error.h"
#include "engine/render/plot.h"
#include "engine/render/recorder.h"
#include "engine/scene/load.h"
#include "engine/sim/data_dir.h"
#include "engine/sim/simulation.h"

namespace fs = std::filesystem;

namespace tvsim {
namespace {

constexpr int kExitOk = 0;
constexpr int kExitRunFailed = 1;
constexpr int kExitBadInput = 2;

extern "C" void on_signal(int sig) { interrupt_signal().store(sig); }

void install_signal_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

struct SceneArgs {
  std::string scene;
  std::vector<std::string> sets;
  std::vector<std::string> allow_roots;
  ModelArgs model;
  std::string base;
};

void add_scene_args(CLI::App* cmd, SceneArgs& a) {
  cmd->add_option("scene", a.scene, "scene file (XML)")->required();
  cmd->add_option("--set", a.sets, "override a scene parameter: --set name=value (repeatable)");
  cmd->add_option("--allow-root", a.allow_roots,
                  "a directory meshes, includes and plugins may come from (besides the scene's own and assets/)");
  cmd->add_option("--package-path", a.model.package_path,
                  "a directory searched for package://NAME/... in URDF models (repeatable; ROS_PACKAGE_PATH too)");
  cmd->add_option("--base", a.base, "a bare URDF or MJCF model's base: fixed or floating (default: the model's)")
      ->check(CLI::IsMember({"fixed", "floating"}));
}

LoadOptions load_options(const SceneArgs& a) {
  LoadOptions o;
  for (const auto& s : a.sets) {
    auto eq = s.find('=');
    if (eq == std::string::npos || eq == 0)
      throw InputError({}, "--set", fmt::format("expected name=value, got '{}'", s));
    o.overrides[s.substr(0, eq)] = s.substr(eq + 1);
  }
  std::error_code ec;
  fs::path scene_dir = fs::weakly_canonical(fs::absolute(a.scene), ec).parent_path();
  o.allowed_roots.push_back(scene_dir.string());
  if (const std::string data = data_dir(); !data.empty()) {  // installed or source-tree scenes and assets
    o.allowed_roots.push_back(data + "/assets");
    o.allowed_roots.push_back(data + "/scenes");
  }
  for (const auto& r : a.allow_roots) o.allowed_roots.push_back(fs::weakly_canonical(fs::absolute(r), ec).string());
  add_importer(o, a.model);
  return o;
}

SceneSpec load(const SceneArgs& a) {
  ModelArgs m = a.model;
  if (!a.base.empty()) m.fixed_base = a.base == "fixed";
  return load_scene_or_model(a.scene, load_options(a), m);
}

ControllerRegistry builtin_registry() {
  ControllerRegistry r;
  register_builtin_controllers(r);
  return r;
}

int cmd_run(const SceneArgs& a, std::string out, bool quiet, bool no_frames, bool no_plots,
            const std::vector<std::string>& argv) {
  SceneSpec spec = load(a);
  if (!quiet) std::fputs(import_warnings(spec).c_str(), stderr);
  if (out.empty()) out = "runs/" + fs::path(a.scene).stem().string();
  RunOptions opt;
  opt.out_dir = out;
  opt.quiet = quiet;
  opt.frames = !no_frames;
  opt.frame_sink = FrameRecorder::factory();
  opt.command_line = argv;
  opt.scene_hash = scene_hash(spec);
  ControllerRegistry builtins = builtin_registry();
  RunResult r;
  {
    Simulation sim(spec, opt, &builtins);
    install_signal_handlers();
    r = sim.run();
  }
  if (!quiet) {
    std::fprintf(stderr, "%s: %s after %ld steps (t = %g s, %.2f s wall, %.0f steps/s)%s%s\n", out.c_str(),
                 status_name(r.status), r.steps, r.time, r.wall_time,
                 r.wall_time > 0 ? double(r.steps) / r.wall_time : 0.0, r.reason.empty() ? "" : ": ",
                 r.reason.c_str());
    // What the frames could not show (a subject out of view, a glyph the font lacks, ...).
    if (r.summary.contains("frames") && r.summary["frames"].contains("warnings"))
      for (const auto& w : r.summary["frames"]["warnings"])
        std::fprintf(stderr, "%s: warning: %s\n", out.c_str(), w.get<std::string>().c_str());
  }
  if (r.status == RunStatus::Done && !no_plots && !spec.plots.empty()) {
    PlotRequest req;
    auto files = plot_runs({out}, req);
    if (!quiet) std::fprintf(stderr, "%s: %zu plots in %s/plots\n", out.c_str(), files.size(), out.c_str());
  }
  return r.status == RunStatus::Done ? kExitOk : kExitRunFailed;
}

int cmd_check(const SceneArgs& a) {
  SceneSpec spec = load(a);
  ControllerRegistry builtins = builtin_registry();
  RunOptions opt;
  opt.quiet = true;
  Simulation sim(spec, opt, &builtins);  // builds the world and initialises every controller
  std::fputs(import_report(spec).c_str(), stdout);
  std::printf("%s: ok (%zu bodies, %zu controllers, %ld steps of %g s)\n", a.scene.c_str(), spec.bodies.size(),
              spec.controllers.size(), std::lround(spec.physics.duration / spec.physics.dt), spec.physics.dt);
  return kExitOk;
}

}  // namespace

int tvsim_main(int argc, char** argv) {
  CLI::App app{"tvsim: simulation for control of systems whose parameters vary in time"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "tvsim 0.1.0");
  std::vector<std::string> args(argv, argv + argc);

  SceneArgs run_args;
  std::string out;
  bool quiet = false, no_frames = false, no_plots = false;
  CLI::App* run = app.add_subcommand("run", "run a scene: log.csv, summary.json, manifest.json, frames, plots");
  add_scene_args(run, run_args);
  run->add_option("--out,-o", out, "run directory (default runs/<scene name>)");
  run->add_flag("--quiet,-q", quiet, "no progress output");
  run->add_flag("--no-frames", no_frames, "do not render the scene's cameras");
  run->add_flag("--no-plots", no_plots, "do not write the scene's plots");

  SceneArgs check_args;
  CLI::App* check = app.add_subcommand("check", "validate a scene: file:line errors, exit 2 when bad");
  add_scene_args(check, check_args);

  std::vector<std::string> plot_dirs;
  std::string plot_out;
  int plot_w = 0, plot_h = 0;
  CLI::App* plot = app.add_subcommand("plot", "PNG plots of logged runs; several runs are overlaid");
  plot->add_option("rundirs", plot_dirs, "run directories")->required();
  plot->add_option("--out,-o", plot_out, "output directory (default <first run>/plots)");
  plot->add_option("--width", plot_w, "width [px]");
  plot->add_option("--height", plot_h, "height [px]");
  PlotRequest plot_req;
  std::string plot_yscale;
  std::vector<double> plot_xlim, plot_ylim, plot_window;
  plot->add_option("--only", plot_req.only, "make only these figures (names)");
  plot->add_option("--channels", plot_req.channels, "one figure of these channels (names or glob patterns) instead");
  plot->add_option("--title", plot_req.title, "title of the --channels figure");
  plot->add_option("--yscale", plot_yscale, "linear or log, for every figure")->check(CLI::IsMember({"linear", "log"}));
  plot->add_option("--xlim", plot_xlim, "x axis limits: LOW HIGH")->expected(2);
  plot->add_option("--ylim", plot_ylim, "y axis limits: LOW HIGH")->expected(2);
  plot->add_option("--window", plot_window, "only samples with time in T0 T1 [s]")->expected(2);

  std::vector<std::string> report_dirs;
  std::string report_out;
  CLI::App* report = app.add_subcommand("report", "an HTML page of one or several runs (side by side)");
  report->add_option("rundirs", report_dirs, "run directories")->required();
  report->add_option("--out,-o", report_out, "the page (default RUNDIR/report.html, or report.html for several runs)");

  CLI::App* list = app.add_subcommand("list", "list built-in controllers, analytic models and effectors");
  CLI::App* describe = add_describe_command(app);
  CLI::App* sweep = add_sweep_command(app);
  CLI::App* compare = add_compare_command(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    int rc = app.exit(e);
    return rc == 0 ? kExitOk : kExitBadInput;
  }

  try {
    if (*run) return cmd_run(run_args, out, quiet, no_frames, no_plots, args);
    if (*check) return cmd_check(check_args);
    if (*sweep) return run_sweep_command(args);
    if (*compare) return run_compare_command(*compare);
    if (*plot) {
      PlotRequest req = plot_req;
      req.out_dir = plot_out;
      req.width = plot_w;
      req.height = plot_h;
      if (!plot_yscale.empty()) req.ylog = plot_yscale == "log";
      if (!plot_xlim.empty()) req.xlim = Range{plot_xlim[0], plot_xlim[1]};
      if (!plot_ylim.empty()) req.ylim = Range{plot_ylim[0], plot_ylim[1]};
      if (!plot_window.empty()) req.window = Range{plot_window[0], plot_window[1]};
      for (const auto& f : plot_runs(plot_dirs, req)) std::printf("%s\n", f.c_str());
      return kExitOk;
    }
    if (*report) {
      ReportOptions ro;
      ro.out = report_out;
      std::printf("%s\n", write_run_report(report_dirs, ro).c_str());
      return kExitOk;
    }
    if (*list) return run_list_command();
    if (*describe) return run_describe_command();
  } catch (const InputError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return kExitBadInput;
  } catch (const RunError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return kExitRunFailed;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return kExitBadInput;
  }
  return kExitOk;
}

}  // namespace tvsim
