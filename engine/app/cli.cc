#include "engine/app/cli.h"
#include "engine/app/run_setup.h"

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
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
#include "engine/app/study_cmd.h"
#include "engine/app/sweep_cmd.h"
#include "tvsim/error.h"
#include "engine/io/io_error.h"
#include "engine/io/run_files.h"
#include "engine/render/mesh.h"
#include "engine/render/plot.h"
#include "engine/render/recorder.h"
#include "engine/scene/load.h"
#include "engine/scene/sha256.h"
#include "engine/sim/data_dir.h"
#include "engine/sim/simulation.h"
#include "engine/xml/document.h"

namespace fs = std::filesystem;

namespace tvsim {

void install_interrupt_handlers() {
  static const auto on_signal = [](int sig) { interrupt_signal().store(sig); };
  (void)interrupt_signal();  // its static is made now, not inside the handler
  struct sigaction sa {};
  sa.sa_handler = +on_signal;
  sigemptyset(&sa.sa_mask);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaction(sig, &sa, nullptr);
  // A closed terminal or pipe must not kill the run halfway through its summary: writes
  // to it fail instead.
  std::signal(SIGPIPE, SIG_IGN);
  // A file size limit (ulimit -f) makes a write fail with EFBIG, an I/O error like a full
  // disk, instead of killing the process halfway through a row.
  std::signal(SIGXFSZ, SIG_IGN);
}

void require_utf8(const std::string& what, const std::string& text) {
  std::size_t bad = 0;
  if (!xml::valid_utf8(text, &bad))
    throw InputError({}, what,
                     fmt::format("'{}' is not valid UTF-8 (byte 0x{:02X} at offset {}); tvsim records paths and "
                                 "values in JSON, which needs UTF-8",
                                 text, static_cast<unsigned char>(text[bad]), bad));
}

namespace {

constexpr int kExitOk = 0;
constexpr int kExitRunFailed = 1;
constexpr int kExitBadInput = 2;
constexpr int kExitIoError = 3;

struct SceneArgs {
  std::string scene;
  std::vector<std::string> sets;
  std::vector<std::string> allow_roots;
  ModelArgs model;
  std::string base, collisions;
};

void add_scene_args(CLI::App* cmd, SceneArgs& a) {
  cmd->add_option("scene", a.scene, "scene file (XML)")->required();
  cmd->add_option("--set", a.sets,
                  "a declared scene parameter or a built-in setting: --set kp=50, --set physics.dt=5e-4, "
                  "--set log.format=hdf5, --set camera.NAME.period=0.1 (repeatable)");
  cmd->add_option("--allow-root", a.allow_roots,
                  "a directory meshes, includes and plugins may come from (besides the scene's own and assets/)");
  cmd->add_option("--package-path", a.model.package_path,
                  "a directory searched for package://NAME/... in URDF models (repeatable; ROS_PACKAGE_PATH too)");
  cmd->add_option("--base", a.base, "a bare URDF or MJCF model's base: fixed or floating (default: the model's)")
      ->check(CLI::IsMember({"fixed", "floating"}));
  cmd->add_option("--collisions", a.collisions,
                  "a bare model: import collision geometry, true or false (default: true for an MJCF whose world has "
                  "geoms that collide, else false)")
      ->check(CLI::IsMember({"true", "false"}));
  cmd->add_option("--q0", a.model.q0, "a bare model's initial joint positions: \"joint:value ...\" [rad or m]");
  cmd->add_option("--qd0", a.model.qd0, "a bare model's initial joint rates: \"joint:value ...\" [rad/s or m/s]");
  cmd->add_option("--key", a.model.key, "a bare MJCF model: start from this keyframe (its name, or its index)");
  cmd->add_option("--pos", a.model.pos, "a bare model: place it at \"x y z\" [m] (composed with its own base pose)");
  cmd->add_option("--quat", a.model.quat, "a bare model: turn it by \"w x y z\"");
  cmd->add_option("--rpy", a.model.rpy, "a bare model: turn it by \"roll pitch yaw\" [rad]");
  cmd->add_option("--velocity", a.model.velocity, "a bare model's floating base: initial velocity \"vx vy vz\" [m/s, world]");
  cmd->add_option("--angular-velocity", a.model.angular_velocity,
                  "a bare model's floating base: initial angular velocity \"wx wy wz\" [rad/s, base axes]");
}

LoadOptions load_options(const SceneArgs& a) {
  std::map<std::string, std::string> overrides;
  for (const auto& s : a.sets) {
    require_utf8("--set", s);
    auto eq = s.find('=');
    if (eq == std::string::npos || eq == 0)
      throw InputError({}, "--set", fmt::format("expected name=value, got '{}'", s));
    overrides[s.substr(0, eq)] = s.substr(eq + 1);
  }
  return scene_load_options(a.scene, overrides, a.allow_roots, a.model);
}

SceneSpec load(const SceneArgs& a) {
  ModelArgs m = a.model;
  if (!a.base.empty()) m.fixed_base = a.base == "fixed";
  if (!a.collisions.empty()) m.collisions = a.collisions == "true";
  return load_scene_or_model(a.scene, load_options(a), m);
}

struct RunArgs {
  std::string out;
  bool quiet = false, no_frames = false, no_plots = false, overwrite = false;
  long max_steps = -1;
};


int exit_code(RunStatus s) {
  switch (s) {
    case RunStatus::Done: return kExitOk;
    case RunStatus::IoError: return kExitIoError;
    default: return kExitRunFailed;
  }
}

int cmd_run(const SceneArgs& a, RunArgs ra, const std::vector<std::string>& argv) {
  install_interrupt_handlers();
  SceneSpec spec = load(a);
  if (!ra.quiet) std::fputs(import_warnings(spec).c_str(), stderr);
  if (ra.out.empty()) ra.out = "runs/" + fs::path(a.scene).stem().string();
  require_utf8("--out", ra.out);
  RunOptions opt = validation_options(!ra.no_frames, !ra.no_plots);
  opt.out_dir = ra.out;
  opt.overwrite = ra.overwrite;
  opt.quiet = ra.quiet;
  opt.max_steps = ra.max_steps;
  opt.frame_sink = FrameRecorder::factory();
  opt.command_line = argv;
  opt.scene_hash = scene_hash(spec);
  opt.scene_copies = scene_copies(spec);
  opt.inputs = run_inputs(spec);
  if (!ra.no_plots && !spec.plots.empty()) opt.post_run = plots_after_run(ra.out, ra.quiet);
  ControllerRegistry builtins = builtin_registry();
  RunResult r;
  {
    Simulation sim(spec, opt, &builtins);
    r = sim.run();
  }
  if (!ra.quiet || r.status == RunStatus::IoError) {
    std::fprintf(stderr, "%s: %s after %ld steps (t = %g s, %.2f s wall, %.0f steps/s)%s%s\n", ra.out.c_str(),
                 status_name(r.status), r.steps, r.time, r.wall_time,
                 r.wall_time > 0 ? double(r.steps) / r.wall_time : 0.0, r.reason.empty() ? "" : ": ",
                 r.reason.c_str());
    // What the frames could not show (a subject out of view, a glyph the font lacks, ...).
    if (r.summary.contains("frames") && r.summary["frames"].contains("warnings"))
      for (const auto& w : r.summary["frames"]["warnings"])
        std::fprintf(stderr, "%s: warning: %s\n", ra.out.c_str(), w.get<std::string>().c_str());
  }
  if (!r.kept_in.empty())
    std::fprintf(stderr, "%s: the previous run is kept there; this run is in %s\n", ra.out.c_str(), r.kept_in.c_str());
  return exit_code(r.status);
}

int cmd_check(const SceneArgs& a, bool load_plugins) {
  SceneSpec spec = load(a);
  ControllerRegistry builtins = builtin_registry();
  RunOptions opt = validation_options(true, true);
  opt.quiet = true;
  opt.load_plugins = load_plugins;
  // Builds the world, initialises every controller, checks the log, the plots and the
  // cameras (meshes loaded, overlays resolved): everything `run` does before its first step.
  Simulation sim(spec, opt, &builtins);
  std::fputs(import_report(spec).c_str(), stdout);
  std::printf("%s: ok (%zu bodies, %zu controllers, %ld steps of %g s)\n", a.scene.c_str(), spec.bodies.size(),
              spec.controllers.size(), std::lround(spec.physics.duration / spec.physics.dt), spec.physics.dt);
  return kExitOk;
}

}  // namespace

LoadOptions scene_load_options(const std::string& scene, const std::map<std::string, std::string>& overrides,
                               const std::vector<std::string>& allow_roots, const ModelArgs& model) {
  require_utf8("scene", scene);
  LoadOptions o;
  for (const auto& [k, v] : overrides) {
    require_utf8("--set", k + "=" + v);
    o.overrides[k] = v;
  }
  std::error_code ec;
  fs::path scene_dir = fs::weakly_canonical(fs::absolute(scene), ec).parent_path();
  o.allowed_roots.push_back(scene_dir.string());
  if (const std::string data = data_dir(); !data.empty()) {  // installed or source-tree scenes and assets
    o.allowed_roots.push_back(data + "/assets");
    o.allowed_roots.push_back(data + "/scenes");
    o.search_dirs.push_back(data + "/scenes");  // a copied shipped scene finds ../assets/
  }
  for (const auto& r : allow_roots) {
    require_utf8("--allow-root", r);
    o.allowed_roots.push_back(fs::weakly_canonical(fs::absolute(r), ec).string());
  }
  add_importer(o, model);
  return o;
}

RunOptions validation_options(bool frames, bool plots) {
  RunOptions opt;
  opt.frames = frames;
  opt.plots = plots;
  opt.frame_check = FrameRecorder::checker();
  return opt;
}

// The scene's files as they were read, for the run directory's copy (scene/...): the
// scene file at scene/<its name>, the files beside or below it at the same relative
// place, others at scene/outside/<n>/<name>. Each is read again and must have the hash the
// reader recorded (else the file changed while the run started: refused). Files over
// kMaxCopyBytes (a mesh of an imported model) are listed in the manifest with their hash
// but not copied.
constexpr std::size_t kMaxCopyBytes = 4u << 20;       // one file
constexpr std::size_t kMaxCopyTotalBytes = 16u << 20;  // all of them

std::vector<RunFileCopy> scene_copies(const SceneSpec& spec) {
  std::vector<RunFileCopy> out;
  if (spec.files.empty()) return out;
  std::error_code ec;
  const fs::path scene_dir = fs::weakly_canonical(fs::absolute(spec.files[0]), ec).parent_path();
  std::size_t total = 0;
  for (std::size_t k = 0; k < spec.files.size() && k < spec.file_hashes.size(); ++k) {
    const std::string& f = spec.files[k];
    if (std::any_of(out.begin(), out.end(), [&](const RunFileCopy& c) { return c.source == f; })) continue;
    const auto size = fs::file_size(f, ec);
    if (ec || size > kMaxCopyBytes || total + size > kMaxCopyTotalBytes) continue;
    std::ifstream in(f, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (sha256_hex(bytes) != spec.file_hashes[k])
      throw InputError({f, 0}, "tvsim", fmt::format("'{}' changed while the run started (its SHA-256 is not the one "
                                                    "read); run again",
                                                    f));
    const fs::path real = fs::weakly_canonical(fs::absolute(f), ec);
    std::string rel = k == 0 ? real.filename().string() : real.lexically_relative(scene_dir).string();
    if (rel.empty() || rel.rfind("..", 0) == 0 || !plain_relative_path(rel))
      rel = fmt::format("outside/{}/{}", k, real.filename().string());
    total += size;
    out.push_back({f, "scene/" + rel, spec.file_hashes[k], std::move(bytes)});
  }
  return out;
}

// The plugin libraries and meshes (with the side files assimp reads: an OBJ's .mtl, a
// glTF's buffers and images) the run reads, each with its SHA-256, for the manifest.
std::vector<RunInput> run_inputs(const SceneSpec& spec) {
  std::vector<RunInput> out;
  std::set<std::string> seen;
  const auto add = [&](const std::string& kind, const std::string& file) {
    if (!seen.insert(file).second) return;
    std::ifstream in(file, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    out.push_back({kind, file, in || in.eof() ? sha256_hex(bytes) : std::string()});
  };
  for (const auto& p : spec.plugins) add("plugin", p.path);
  const auto meshes = [&](const std::vector<GeometrySpec>& gs) {
    for (const auto& g : gs) {
      if (g.kind != GeometrySpec::Kind::Mesh || seen.count(g.mesh)) continue;
      std::vector<std::string> files;
      try {
        (void)load_mesh_file(g.mesh, g.scale.cast<float>(), spec.allowed_roots, &files);
      } catch (const std::exception&) {
      }
      add("mesh", g.mesh);
      for (const auto& f : files) add("mesh", f);
    }
  };
  for (const auto& b : spec.bodies) {
    meshes(b.base_visuals);
    meshes(b.base_collisions);
    for (const auto& l : b.links) {
      meshes(l.visuals);
      meshes(l.collisions);
    }
  }
  return out;
}

std::function<nlohmann::json(const std::string&)> plots_after_run(const std::string& out, bool quiet) {
  return [quiet, out](const std::string& dir) {
    PlotRequest req;
    auto files = plot_runs({dir}, req);
    if (!quiet) std::fprintf(stderr, "%s: %zu plots in %s/plots\n", out.c_str(), files.size(), out.c_str());
    nlohmann::json list = nlohmann::json::array();  // listed in the manifest as the run's own files
    for (const auto& f : files) list.push_back("plots/" + fs::path(f).filename().string());
    return nlohmann::json{{"files", files.size()}, {"dir", "plots"}, {"list", list}};
  };
}

ControllerRegistry builtin_registry() {
  ControllerRegistry r;
  register_builtin_controllers(r);
  return r;
}

int tvsim_main(int argc, char** argv) {
  CLI::App app{"tvsim: simulation for control of systems whose parameters vary in time"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "tvsim 0.1.0");
  std::vector<std::string> args(argv, argv + argc);

  SceneArgs run_args;
  RunArgs ra;
  CLI::App* run = app.add_subcommand("run", "run a scene: log.csv, summary.json, manifest.json, frames, plots");
  add_scene_args(run, run_args);
  run->add_option("--out,-o", ra.out, "run directory (default runs/<scene name>; see docs/run-directory.md)");
  run->add_flag("--overwrite", ra.overwrite,
                "replace the run the directory holds (it is kept until the new run ends)");
  run->add_flag("--quiet,-q", ra.quiet, "no progress output");
  run->add_flag("--no-frames", ra.no_frames, "do not render the scene's cameras");
  run->add_flag("--no-plots", ra.no_plots, "do not write the scene's plots");
  run->add_option("--max-steps", ra.max_steps, "stop after this many steps (status interrupted): a quick trial")
      ->check(CLI::NonNegativeNumber);

  SceneArgs check_args;
  bool load_plugins = false;
  CLI::App* check = app.add_subcommand("check", "validate a scene as run would before its first step; exit 2 when bad");
  add_scene_args(check, check_args);
  check->add_flag("--load-plugins", load_plugins,
                  "load the scene's <plugin> libraries (this runs their code) and check their controllers");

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
  SweepCommand sweep = add_sweep_command(app);
  StudyCommand study = add_study_command(app);
  CLI::App* compare = add_compare_command(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    int rc = app.exit(e);
    return rc == 0 ? kExitOk : kExitBadInput;
  }

  try {
    if (*run) return cmd_run(run_args, ra, args);
    if (*check) return cmd_check(check_args, load_plugins);
    if (*sweep.cmd) return run_sweep_command(*sweep.args, args);
    if (*study.cmd) return run_study_command(*study.args, args);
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
    if (*describe) return run_describe_command(*describe);
  } catch (const InputError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return kExitBadInput;
  } catch (const IoError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return kExitIoError;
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
