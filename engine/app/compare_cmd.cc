#include "engine/app/compare_cmd.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <optional>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "controllers/builtin.h"
#include "tvsim/error.h"
#include "engine/scene/load.h"
#include "engine/sim/simulation.h"

namespace tvsim {

namespace {

using KV = std::vector<std::pair<std::string, std::string>>;

// A controller preset: taken from a scene's own <controller> (scene non-empty) or built
// from type + parameters.
struct Preset {
  std::string label, type;
  std::string scene;  // take the controller of this scene
  KV params;
};

struct PlantCase {
  std::string family, label, scene, plant;
  std::vector<Preset> controllers;
};

// The presets (gains chosen here, documented in README.md "Seed 001: results"):
//   single link: taylor_adaptive and robust_switching exactly as in their scenes; the
//     oracle computed_torque with Kp = 400, Kd = 40 (critically damped at 20 rad/s); pd with
//     the same Kv (e_dot + Lambda e) as the others: Kp = Kv Lambda = 2000, Kd = Kv = 100, and
//     the nominal inertia 3 as acceleration feed-forward.
//   two-link experiment (joint 1 only): taylor_adaptive as in its scene; robust_switching
//     with eq. (22)'s structure for link 1: Ihat = 2.9 (|I - 2.9| <= 0.125), Us = 0.15
//     |qr_ddot| + 130 (|d| <= ~125 N m); computed_torque mode link1; pd as for the link.
//   pouring arm (both joints): computed_torque as in the scene; pd and robust_switching per
//     joint with nominal inertias 2 and 0.4 kg m^2 and bounds 45 / 12 N m for gravity;
//     taylor_adaptive on the two_link_payload regressor (p1..p3 varying in time), the
//     gravity torques left to the disturbance estimates lhat.
std::vector<PlantCase> cases(const std::string& root) {
  const std::string s = root + "/scenes/";
  const std::vector<Preset> single = {
      {"taylor_adaptive", "", s + "single_link_taylor.xml", {}},
      {"robust_switching", "", s + "single_link_robust.xml", {}},
      {"computed_torque", "computed_torque", "",
       {{"Kp", "400"}, {"Kd", "40"}, {"amplitude", "0.5"}, {"frequency", "0.5"}, {"transient", "0.5"}}},
      {"pd", "pd", "",
       {{"Kp", "2000"}, {"Kd", "100"}, {"inertia", "3"}, {"amplitude", "0.5"}, {"frequency", "0.5"},
        {"transient", "0.5"}}},
  };
  const std::vector<Preset> two = {
      {"taylor_adaptive", "", s + "twolink_experiment.xml", {}},
      {"robust_switching", "robust_switching", "",
       {{"joints", "1"}, {"Ihat", "2.9"}, {"fv", "0.01"}, {"fc", "3"}, {"Kv", "100"}, {"Lambda", "20"},
        {"Us_qrdd", "0.15"}, {"Us_qd", "0"}, {"Us_const", "130"}, {"amplitude", "0.5"}, {"frequency", "0.5"},
        {"transient", "3"}}},
      {"computed_torque", "computed_torque", "",
       {{"mode", "link1"}, {"Kp", "400"}, {"Kd", "40"}, {"amplitude", "0.5"}, {"frequency", "0.5"},
        {"transient", "3"}}},
      {"pd", "pd", "",
       {{"joints", "1"}, {"Kp", "2000"}, {"Kd", "100"}, {"inertia", "2.9"}, {"amplitude", "0.5"},
        {"frequency", "0.5"}, {"transient", "3"}}},
  };
  const KV pour_traj = {{"offset", "0.7853981633974483 -1.5353981633974483"}, {"amplitude", "0 0.75"},
                        {"frequency", "0.1"}, {"phase", "0 1.5707963267948966"}, {"transient", "1"}};
  auto with = [&](KV kv) { kv.insert(kv.end(), pour_traj.begin(), pour_traj.end()); return kv; };
  const std::vector<Preset> pour = {
      {"taylor_adaptive", "taylor_adaptive", "",
       with({{"model", "two_link_payload"}, {"fv", "0.05"}, {"fc", "0"}, {"Kv", "40 8"}, {"Lambda", "20"},
             {"p", "2"}, {"r", "2"}, {"T", "0.002"}, {"gamma", "10 1000"}, {"gamma_d", "3000 3e5"},
             {"khat0_rho", "2 0.4 0.3"}, {"khat0_sigma", "2 0.5 0.5"}, {"khat1_sigma", "5"},
             {"lhat0_sigma", "80"}, {"lhat1_sigma", "2000"}, {"K1", "0.002"}, {"K2", "0.2"}, {"K3", "0.1"}})},
      {"robust_switching", "robust_switching", "",
       with({{"Ihat", "2 0.4"}, {"fv", "0.05"}, {"fc", "0"}, {"Kv", "40 8"}, {"Lambda", "20"},
             {"Us_qrdd", "1 0.3"}, {"Us_qd", "0"}, {"Us_const", "45 12"}})},
      {"computed_torque", "", s + "pouring_outflow.xml", {}},
      {"pd", "pd", "", with({{"Kp", "800 160"}, {"Kd", "80 16"}, {"inertia", "2 0.4"}})},
  };
  return {
      {"single_link", "single link, analytic (eq. 21)", s + "single_link_taylor.xml", "analytic", single},
      {"single_link", "single link, Bullet (sliding mass)", s + "single_link_taylor.xml", "bullet", single},
      {"twolink", "two-link experiment, analytic", s + "twolink_experiment.xml", "analytic", two},
      {"twolink", "two-link experiment, Bullet", s + "twolink_experiment.xml", "bullet", two},
      {"pouring", "pouring arm (outflow), analytic twin", s + "pouring_outflow.xml", "analytic", pour},
      {"pouring", "pouring arm (outflow), Bullet", s + "pouring_outflow.xml", "bullet", pour},
  };
}

SceneSpec load_with_plant(const std::string& scene, const std::string& plant) {
  LoadOptions o;
  o.overrides["plant"] = plant;
  return load_scene(scene, o);
}

struct Row {
  std::string plant, controller, status;
  double e_rms = NAN, e_peak = NAN, tau_peak = NAN, chatter = NAN, U_peak = NAN, wall = NAN;
};

double metric(const nlohmann::json& m, const std::string& key) {
  if (!m.contains(key) || m[key]["value"].is_null()) return NAN;
  return m[key]["value"].get<double>();
}

Row run_case(const PlantCase& pc, const Preset& pr, const ControllerRegistry& reg, const CompareOptions& o) {
  SceneSpec spec = load_with_plant(pc.scene, pc.plant);
  if (o.duration > 0.0) spec.physics.duration = o.duration;
  if (spec.controllers.empty()) throw InputError(spec.physics.loc, "compare", "the scene has no controller");
  ControllerSpec c = spec.controllers.front();
  if (!pr.scene.empty()) {
    const SceneSpec other = load_with_plant(pr.scene, pc.plant);
    const ControllerSpec& oc = other.controllers.front();
    c.type = oc.type;
    c.params = oc.params;
  } else {
    c.type = pr.type;
    c.params = ParamMap("controller", SourceLoc{"compare_cmd.cc", 0});
    for (const auto& [k, v] : pr.params) c.params.set(k, ParamValue{v, SourceLoc{"compare_cmd.cc", 0}});
  }
  c.name = "ctl";
  spec.controllers = {c};
  spec.cameras.clear();
  RunOptions opt;
  opt.quiet = true;
  opt.frames = false;
  Row row;
  row.plant = pc.label;
  row.controller = pr.label;
  Simulation sim(spec, opt, &reg);
  RunResult r = sim.run();
  row.status = status_name(r.status);
  row.wall = r.wall_time;
  const nlohmann::json& m = r.summary["metrics"];
  for (int j = 1; j <= 2; ++j) {
    const std::string k = fmt::format("ctl.e{}_rms", j);
    if (!m.contains(k)) continue;
    auto mx = [](double a, double b) { return std::isnan(a) ? b : std::max(a, b); };
    row.e_rms = mx(row.e_rms, metric(m, k));
    row.e_peak = mx(row.e_peak, metric(m, fmt::format("ctl.e{}_peak", j)));
    row.tau_peak = mx(row.tau_peak, metric(m, fmt::format("ctl.tau{}_peak", j)));
    row.chatter = mx(row.chatter, metric(m, fmt::format("ctl.tau{}_tv_rate", j)));
  }
  row.U_peak = metric(m, "ctl.U_peak");
  return row;
}

std::string num(double v, const char* f = "{:.3g}") { return std::isnan(v) ? "-" : fmt::format(fmt::runtime(f), v); }

bool selected(const std::vector<std::string>& filter, const std::string& name) {
  return filter.empty() || std::find(filter.begin(), filter.end(), name) != filter.end();
}

}  // namespace

CompareCommand add_compare_command(CLI::App& app) {
  CompareCommand c;
  c.options = std::make_unique<CompareOptions>();
  CompareOptions& o = *c.options;
  CLI::App* cmd = app.add_subcommand("compare", "every manipulator controller on every seed-001 plant: a markdown table");
#ifdef TVSIM_SOURCE_DIR
  o.root = TVSIM_SOURCE_DIR;
#endif
  cmd->add_option("--root", o.root, "repository root (holds scenes/)");
  cmd->add_option("--plants", o.plants, "only these plant families: single_link, twolink, pouring");
  cmd->add_option("--controllers", o.controllers,
                  "only these controllers: taylor_adaptive, robust_switching, computed_torque, pd");
  cmd->add_option("--duration", o.duration, "override every scene's duration [s]");
  cmd->add_option("--out,-o", o.out, "also write the table to this file");
  c.cmd = cmd;
  return c;
}

int run_compare_command(const CompareOptions& o) {
  ControllerRegistry reg;
  register_builtin_controllers(reg);
  std::string table =
      "| plant | controller | RMS error [rad] | peak error [rad] | peak torque [N m] | chattering [N m/s] | "
      "peak U [N m] | status |\n|---|---|---|---|---|---|---|---|\n";
  std::printf("%s", table.c_str());
  std::fflush(stdout);
  bool all_done = true;
  for (const PlantCase& pc : cases(o.root)) {
    if (!selected(o.plants, pc.family)) continue;
    for (const Preset& pr : pc.controllers) {
      if (!selected(o.controllers, pr.label)) continue;
      Row r = run_case(pc, pr, reg, o);
      const std::string line =
          fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} |\n", r.plant, r.controller, num(r.e_rms),
                      num(r.e_peak), num(r.tau_peak, "{:.1f}"), num(r.chatter, "{:.4g}"), num(r.U_peak), r.status);
      std::printf("%s", line.c_str());
      std::fflush(stdout);
      std::fprintf(stderr, "  (%s / %s: %.1f s wall)\n", r.plant.c_str(), r.controller.c_str(), r.wall);
      table += line;
      all_done = all_done && r.status == "done";
    }
  }
  if (!o.out.empty()) std::ofstream(o.out) << table;
  return all_done ? 0 : 1;
}

}  // namespace tvsim
