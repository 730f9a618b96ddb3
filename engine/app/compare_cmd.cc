#include "engine/app/compare_cmd.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <optional>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "controllers/builtin.h"
#include "tvsim/error.h"
#include "engine/scene/load.h"
#include "engine/sim/data_dir.h"
#include "engine/sim/simulation.h"

namespace tvsim {

namespace {

// What `tvsim compare` was asked for, read back from its parsed subcommand (no globals).
struct CompareOptions {
  std::string table = "seed001";     // seed001 | taylor-window | friction | friction-identifiability
  std::string root;                  // repository root (scenes/)
  std::vector<std::string> plants;   // filter (seed001): single_link, twolink, pouring
  std::vector<std::string> controllers;
  double duration = 0.0;             // 0 = the scenes' own
  std::string out;                   // also write the table here
};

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

// The presets (gains chosen here, documented in docs/results.md "Seed 001"):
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

// ---------------------------------------------------------------- running one case

using MetricJson = nlohmann::json;

double metric(const MetricJson& m, const std::string& key) {
  if (!m.contains(key) || m[key]["value"].is_null()) return NAN;
  return m[key]["value"].get<double>();
}

SceneSpec load_with(const std::string& scene, const KV& overrides) {
  LoadOptions o;
  for (const auto& [k, v] : overrides) o.overrides[k] = v;
  return load_scene(scene, o);
}

struct Outcome {
  std::string status;
  double wall = NAN;
  MetricJson metrics;
};

// Runs the scene in memory with its first controller renamed "ctl" (its type and
// parameters replaced by `replace` when given), without frames and plots: a replaced
// controller need not publish the channels the scene's own plots draw.
Outcome run_scene(SceneSpec spec, const CompareOptions& opt, const ControllerRegistry& reg,
                  const std::function<void(ControllerSpec&)>& replace = {}) {
  if (opt.duration > 0.0) spec.physics.duration = opt.duration;
  if (spec.controllers.empty()) throw InputError(spec.physics.loc, "compare", "the scene has no controller");
  ControllerSpec c = spec.controllers.front();
  if (replace) replace(c);
  c.name = "ctl";
  spec.controllers = {c};
  spec.cameras.clear();
  spec.plots.clear();
  RunOptions ro;
  ro.quiet = true;
  ro.frames = false;
  ro.plots = false;
  Simulation sim(spec, ro, &reg);
  RunResult r = sim.run();
  return {status_name(r.status), r.wall_time, r.summary["metrics"]};
}

// Largest over joints 1..2 of ctl.<prefix><j><suffix> (the joints a controller drives).
double over_joints(const MetricJson& m, const std::string& prefix, const std::string& suffix) {
  double v = NAN;
  for (int j = 1; j <= 2; ++j) {
    const double x = metric(m, fmt::format("ctl.{}{}{}", prefix, j, suffix));
    if (!std::isnan(x)) v = std::isnan(v) ? x : std::max(v, x);
  }
  return v;
}

std::string num(double v, const char* f = "{:.3g}") { return std::isnan(v) ? "-" : fmt::format(fmt::runtime(f), v); }

bool selected(const std::vector<std::string>& filter, const std::string& name) {
  return filter.empty() || std::find(filter.begin(), filter.end(), name) != filter.end();
}

// A table: header, then rows printed as they finish (runs take seconds each).
class Table {
 public:
  explicit Table(const std::string& header) : text_(header) {
    std::printf("%s", header.c_str());
    std::fflush(stdout);
  }
  void row(const std::string& line, const std::string& what, const Outcome& o) {
    std::printf("%s", line.c_str());
    std::fflush(stdout);
    std::fprintf(stderr, "  (%s: %.1f s wall)\n", what.c_str(), o.wall);
    text_ += line;
    all_done_ = all_done_ && o.status == "done";
  }
  int finish(const CompareOptions& opt) const {
    if (!opt.out.empty()) std::ofstream(opt.out) << text_;
    return all_done_ ? 0 : 1;
  }

 private:
  std::string text_;
  bool all_done_ = true;
};

// ---------------------------------------------------------------- the tables

int seed001_table(const CompareOptions& opt, const ControllerRegistry& reg) {
  Table table(
      "| plant | controller | RMS error [rad] | peak error [rad] | peak torque [N m] | chattering [N m/s] | "
      "peak U [N m] | status |\n|---|---|---|---|---|---|---|---|\n");
  for (const PlantCase& pc : cases(opt.root)) {
    if (!selected(opt.plants, pc.family)) continue;
    for (const Preset& pr : pc.controllers) {
      if (!selected(opt.controllers, pr.label)) continue;
      const Outcome o = run_scene(load_with(pc.scene, {{"plant", pc.plant}}), opt, reg, [&](ControllerSpec& c) {
        if (!pr.scene.empty()) {
          const SceneSpec other = load_with(pr.scene, {{"plant", pc.plant}});
          c.type = other.controllers.front().type;
          c.params = other.controllers.front().params;
        } else {
          c.type = pr.type;
          c.params = ParamMap("controller", SourceLoc{"compare_cmd.cc", 0});
          for (const auto& [k, v] : pr.params) c.params.set(k, ParamValue{v, SourceLoc{"compare_cmd.cc", 0}});
        }
      });
      const MetricJson& m = o.metrics;
      table.row(fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} |\n", pc.label, pr.label,
                            num(over_joints(m, "e", "_rms")), num(over_joints(m, "e", "_peak")),
                            num(over_joints(m, "tau", "_peak"), "{:.1f}"), num(over_joints(m, "tau", "_tv_rate"), "{:.4g}"),
                            num(metric(m, "ctl.U_peak")), o.status),
                pc.label + " / " + pr.label, o);
    }
  }
  return table.finish(opt);
}

// A copy of `pm` with `set` applied and the names in `erase` removed.
ParamMap edited(const ParamMap& pm, const KV& set, const std::vector<std::string>& erase) {
  ParamMap out(pm.element(), pm.loc());
  for (const auto& [k, v] : pm.values())
    if (std::find(erase.begin(), erase.end(), k) == erase.end()) out.set(k, v);
  for (const auto& [k, v] : set) out.set(k, ParamValue{v, SourceLoc{"compare_cmd.cc", 0}});
  return out;
}

// The Taylor window (scenes/single_link_taylor_window.xml): T = 1, 5, 10, 20 control
// periods of 1 ms on both single-link plants, the robustness term following T through the
// bounds of the scene (section 3 of the seed), taken at s = t - t0 as in the seed's eq. (10)
// (robustness = eq10, the default: U = 0 at each window's start) or held at their values at
// s = T (eq28, the constant U of the seed's simulation). Beside the scene's lines (p = r = 2),
// the same law with constants (p = r = 1: khat0, lhat0 only, re-based at each window start),
// whose residues are first order in T: cp = sup |Idot| = 1.5 x 4 pi = 18.85 kg m^2/s,
// cd = sup |ddot| = 120 x 3 pi = 1131 N m/s, K1 = cp T, K3 = cd T.
int taylor_window_table(const CompareOptions& opt, const ControllerRegistry& reg) {
  Table table(
      "| plant | terms p = r | U's bounds | T / period (T [ms]) | RMS error [rad] | peak error [rad] | peak torque [N m] "
      "| RMS torque [N m] | chattering [N m/s] | peak U [N m] | RMS error of Ihat [kg m^2] | status |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  const std::string scene = opt.root + "/scenes/single_link_taylor_window.xml";
  for (const char* plant : {"analytic", "bullet"}) {
    for (int terms : {2, 1}) {
      for (const char* form : {"eq10", "eq28"}) {
        for (int periods : {1, 5, 10, 20}) {
          const std::string T = fmt::format("{:g}", 0.001 * periods);
          const Outcome o = run_scene(load_with(scene, {{"plant", plant}, {"T", T}}), opt, reg, [&](ControllerSpec& c) {
            KV set = {{"robustness", form}};
            std::vector<std::string> erase;
            if (terms == 1) {
              set.insert(set.end(), {{"p", "1"}, {"r", "1"}, {"gamma", "100"}, {"gamma_d", "3e4"}, {"cp", "18.85"},
                                     {"cd", "1131"}});
              erase = {"khat1_sigma", "lhat1_sigma"};
            }
            c.params = edited(c.params, set, erase);
          });
          const MetricJson& m = o.metrics;
          table.row(fmt::format("| single link, {} | {} | {} | {} ({}) | {} | {} | {} | {} | {} | {} | {} | {} |\n",
                                plant, terms, std::string(form) == "eq10" ? "at s (eq. 10)" : "at T (eq. 28)", periods,
                                periods, num(metric(m, "ctl.e1_rms")), num(metric(m, "ctl.e1_peak")),
                                num(metric(m, "ctl.tau1_peak"), "{:.1f}"), num(metric(m, "ctl.tau1_rms"), "{:.1f}"),
                                num(metric(m, "ctl.tau1_tv_rate"), "{:.4g}"), num(metric(m, "ctl.U_peak")),
                                num(metric(m, "ctl.Ihat_err_rms")), o.status),
                    fmt::format("{} / p = r = {} / {} / T = {} periods", plant, terms, form, periods), o);
        }
      }
    }
  }
  return table.finish(opt);
}

// "mean (min .. max)" of an estimated function after the transient, "-" when absent.
std::string range(const MetricJson& m, const std::string& name) {
  const double mean = metric(m, name + "_mean");
  if (std::isnan(mean)) return "-";
  return fmt::format("{} ({} .. {})", num(mean), num(metric(m, name + "_min")), num(metric(m, name + "_max")));
}

// Link 1's friction in the two-link experiment: compensated with the true coefficients
// (twolink_experiment.xml), estimated from 0 (twolink_experiment_friction.xml, friction =
// "adapted"), or ignored (the first scene with fv = fc = 0: the disturbance estimates are
// left to absorb it).
int friction_table(const CompareOptions& opt, const ControllerRegistry& reg) {
  Table table(
      "| plant | link 1 friction | RMS error [rad] | peak error [rad] | peak torque [N m] | chattering [N m/s] "
      "| fv estimate: mean (min .. max) [N m s] (true 0.01) | fc estimate: mean (min .. max) [N m] (true 3) "
      "| status |\n"
      "|---|---|---|---|---|---|---|---|---|\n");
  const std::string known = opt.root + "/scenes/twolink_experiment.xml";
  const std::string adapted = opt.root + "/scenes/twolink_experiment_friction.xml";
  for (const char* plant : {"analytic", "bullet"}) {
    struct Variant {
      const char* label;
      std::string scene;
      bool zero;
    };
    for (const Variant& v : {Variant{"known (compensated)", known, false}, Variant{"adapted (eq. 27)", adapted, false},
                             Variant{"ignored", known, true}}) {
      const Outcome o = run_scene(load_with(v.scene, {{"plant", plant}}), opt, reg, [&](ControllerSpec& c) {
        if (!v.zero) return;
        for (const char* k : {"fv", "fc"}) c.params.set(k, ParamValue{"0", SourceLoc{"compare_cmd.cc", 0}});
      });
      const MetricJson& m = o.metrics;
      table.row(fmt::format("| two-link experiment, {} | {} | {} | {} | {} | {} | {} | {} | {} |\n", plant, v.label,
                            num(metric(m, "ctl.e1_rms")), num(metric(m, "ctl.e1_peak")),
                            num(metric(m, "ctl.tau1_peak"), "{:.1f}"), num(metric(m, "ctl.tau1_tv_rate"), "{:.4g}"),
                            range(m, "ctl.fvhat"), range(m, "ctl.fchat"), o.status),
                fmt::format("{} / {}", plant, v.label), o);
    }
  }
  return table.finish(opt);
}


// Can the run identify the friction? scenes/single_link_friction.xml (analytic single link,
// friction estimated as in the seed's eq. 27) under the seed's regressor (p = r = 2) and with
// fewer free functions: p = 1 (no inertia rate), r = 0 (no disturbance estimate), both; on a
// plant with constant inertia and no disturbance (the favourable case: no residues, U = 0)
// and on the seed's plant (U of its eq. 28); for the seed's trajectory (0.5 sin(pi t)) and a
// faster, larger one (0.8 sin(2 pi 1.3 t)). The columns: the Gram matrix's condition number
// over the run with and without the friction columns, the variance inflation factors of fv
// and fc over the run and over the estimator's memory (50 ms, gram_memory: the re-based
// disturbance estimate is a free function of time, a constant only over its memory; medians
// over the run; 1e16: a combination of the other columns), and the estimates after the
// transient (true fv = 0.01 N m s, fc = 3 N m).
int friction_identifiability_table(const CompareOptions& opt, const ControllerRegistry& reg) {
  Table table(
      "| plant | p | r | q_d | RMS error [rad] | Gram condition number | without friction | VIF of fv | VIF of fc "
      "| VIF of fv, 50 ms | VIF of fc, 50 ms | fv estimate: final, mean (min .. max) [N m s] "
      "| fc estimate: final, mean (min .. max) [N m] | status |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  const std::string scene = opt.root + "/scenes/single_link_friction.xml";
  struct PlantVariant { const char* label; const char* I1; const char* d0; bool residues; };
  struct Excitation { const char* label; const char* amplitude; const char* frequency; };
  for (const PlantVariant& pv : {PlantVariant{"constant I, no d", "0", "0", false},
                                 PlantVariant{"seed's (I(t), d(t))", "1.5", "120", true}}) {
    for (const Excitation& ex : {Excitation{"0.5 sin(pi t)", "0.5", "0.5"}, Excitation{"0.8 sin(2 pi 1.3 t)", "0.8", "1.3"}}) {
      for (const auto& [p, r] : std::vector<std::pair<int, int>>{{2, 2}, {1, 2}, {2, 0}, {1, 0}}) {
        const Outcome o = run_scene(load_with(scene, {{"I1", pv.I1}, {"d0", pv.d0}, {"amplitude", ex.amplitude},
                                                      {"frequency", ex.frequency}}),
                                    opt, reg, [&, p = p, r = r](ControllerSpec& c) {
          KV set = {{"p", std::to_string(p)}, {"r", std::to_string(r)}, {"gram_memory", "0.05"}};
          std::vector<std::string> erase = {"K1", "K2", "K3"};
          if (p == 1) erase.insert(erase.end(), {"khat1_gamma", "khat1_sigma"});
          if (r == 0) erase.insert(erase.end(), {"gamma_d", "lhat0_sigma", "lhat1_sigma"});
          if (pv.residues) set.insert(set.end(), {{"K1", "0.002"}, {"K2", "1.9"}, {"K3", r == 0 ? "0" : "0.085"}});
          c.params = edited(c.params, set, erase);
        });
        const MetricJson& m = o.metrics;
        auto est = [&](const std::string& n) {
          return fmt::format("{}, {}", num(metric(m, "ctl." + n + "_final")), range(m, "ctl." + n));
        };
        table.row(fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n", pv.label, p, r,
                              ex.label, num(metric(m, "ctl.e1_rms")), num(metric(m, "ctl.gram_cond")),
                              num(metric(m, "ctl.gram_cond_no_friction")), num(metric(m, "ctl.fvhat_vif")),
                              num(metric(m, "ctl.fchat_vif")), num(metric(m, "ctl.fvhat_vif_windowed")),
                              num(metric(m, "ctl.fchat_vif_windowed")), est("fvhat"), est("fchat"), o.status),
                  fmt::format("{} / p = {} r = {} / {}", pv.label, p, r, ex.label), o);
      }
    }
  }
  return table.finish(opt);
}
}  // namespace

CLI::App* add_compare_command(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("compare", "the manipulator laws on the seed-001 plants: markdown tables");
  const std::string root = data_dir();  // installed or source-tree scenes
  cmd->add_option("--table", "seed001 (every controller on every plant, the default), taylor-window (the Taylor "
                             "window over several control periods), friction (link 1's friction known, adapted, ignored), "
                             "friction-identifiability (the regressor's Gram matrix with the friction estimated)")
      ->check(CLI::IsMember({"seed001", "taylor-window", "friction", "friction-identifiability"}));
  cmd->add_option("--root", "repository root (holds scenes/)")->default_str(root);
  cmd->add_option("--plants", "seed001: only these plant families: single_link, twolink, pouring")
      ->expected(1, -1)
      ->allow_extra_args()
      ->check(CLI::IsMember({"single_link", "twolink", "pouring"}));
  cmd->add_option("--controllers", "seed001: only these controllers: taylor_adaptive, robust_switching, computed_torque, pd")
      ->expected(1, -1)
      ->allow_extra_args()
      ->check(CLI::IsMember({"taylor_adaptive", "robust_switching", "computed_torque", "pd"}));
  cmd->add_option("--duration", "override every scene's duration [s]");
  cmd->add_option("--out,-o", "also write the table to this file");
  return cmd;
}

int run_compare_command(const CLI::App& cmd) {
  CompareOptions opt;
  auto get = [&](const char* name) { return cmd.get_option(name); };
  if (get("--table")->count()) opt.table = get("--table")->as<std::string>();
  opt.root = get("--root")->as<std::string>();
  if (get("--plants")->count()) opt.plants = get("--plants")->as<std::vector<std::string>>();
  if (get("--controllers")->count()) opt.controllers = get("--controllers")->as<std::vector<std::string>>();
  if (get("--duration")->count()) opt.duration = get("--duration")->as<double>();
  if (get("--out")->count()) opt.out = get("--out")->as<std::string>();
  ControllerRegistry reg;
  register_builtin_controllers(reg);
  if (opt.table == "taylor-window") return taylor_window_table(opt, reg);
  if (opt.table == "friction") return friction_table(opt, reg);
  if (opt.table == "friction-identifiability") return friction_identifiability_table(opt, reg);
  return seed001_table(opt, reg);
}

}  // namespace tvsim
