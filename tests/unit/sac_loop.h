// A small closed loop for the attitude controller tests: an analytic plant stepped with
// rk4_step, a controller called every `every` steps (zero-order hold in between).
#pragma once

#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "controllers/attitude/attitude_controller.h"
#include "controllers/builtin.h"
#include "engine/analytic/model.h"
#include "engine/analytic/models.h"
#include "engine/spec/spec.h"

namespace tvsim::sac_test {

inline ParamMap make_params(const std::string& element,
                            const std::vector<std::pair<std::string, std::string>>& kv) {
  ParamMap p(element, SourceLoc{"test.xml", 1});
  int line = 2;
  for (const auto& [k, v] : kv) p.set(k, ParamValue{v, SourceLoc{"test.xml", line++}});
  return p;
}

struct NullChannels : Channels {
  void add(const std::string&, const std::string&, std::function<double()>) override {}
};

struct MapMetrics : Metrics {
  std::map<std::string, double> values;
  void set(const std::string& name, double value, const std::string&) override { values[name] = value; }
};

// The paper's plant with tvsim's documented choices (scenes/paper_sac.xml).
inline std::vector<std::pair<std::string, std::string>> paper_plant(double m) {
  return {{"H", "20 1.2 0.9 17 1.4 15"}, {"m", std::to_string(m)}, {"eta", "0.2"}, {"x0", "0.3 -0.2 0.1"}};
}
inline const char* kHalfAhat = "10 0.6 0.45 8.5 0.7 7.5";

struct LoopResult {
  std::vector<double> t, V, err, aerr, tau_peak;
  std::map<std::string, double> metrics;
};

inline LoopResult run_loop(const std::string& model, const std::vector<std::pair<std::string, std::string>>& plant_kv,
                           const std::string& controller, const std::vector<std::pair<std::string, std::string>>& ctl_kv,
                           double duration, double dt, int every) {
  AnalyticSpec spec;
  spec.model = model;
  spec.name = "sc";
  spec.params = make_params("analytic", plant_kv);
  SceneSpec scene;
  std::unique_ptr<AnalyticModel> plant = analytic_models().at(model)(spec, scene);

  ControllerRegistry reg;
  register_attitude_controllers(reg);
  std::unique_ptr<Controller> ctl = reg.create(controller);
  auto* att = dynamic_cast<AttitudeController*>(ctl.get());
  const ParamMap cp = make_params("controller", ctl_kv);
  NullChannels ch;
  ControllerContext ctx;
  ctx.name = "ctl";
  ctx.plant = plant.get();
  ctx.params = &cp;
  ctx.channels = &ch;
  ctx.dt = dt;
  ctx.period = dt * every;
  ctx.duration = duration;
  ctl->init(ctx);
  ctl->reset();

  LoopResult r;
  VecX H;
  plant->truth("H", H);
  const long n = std::lround(duration / dt);
  for (long k = 0; k <= n; ++k) {
    const double t = double(k) * dt;
    if (k % every == 0) {
      ctl->update(t, *plant);
      r.t.push_back(t);
      r.V.push_back(att->lyapunov());
      r.err.push_back(att->error_angle());
      Eigen::Matrix<double, 6, 1> a;
      a << H[0], H[1], H[2], H[4], H[5], H[8];
      r.aerr.push_back((att->ahat() - a).norm());
      r.tau_peak.push_back(att->torque().cwiseAbs().maxCoeff());
    }
    if (k < n) rk4_step(*plant, t, dt);
  }
  MapMetrics m;
  ctl->finish(m);
  r.metrics = m.values;
  return r;
}

}  // namespace tvsim::sac_test
