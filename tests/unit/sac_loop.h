// The closed loop of the attitude controller tests: an analytic spacecraft and one attitude
// controller on the real run loop (testing::Loop), sampled at every controller call.
#pragma once

#include <cmath>
#include <functional>
#include <map>
#include <stdexcept>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "controllers/attitude/attitude_controller.h"
#include "controllers/builtin.h"
#include "engine/analytic/model.h"
#include "engine/analytic/models.h"
#include "engine/spec/spec.h"
#include "tests/unit/analytic_loop.h"

namespace tvsim::sac_test {

inline ParamMap make_params(const std::string& element,
                            const std::vector<std::pair<std::string, std::string>>& kv) {
  ParamMap p(element, SourceLoc{"test.xml", 1});
  int line = 2;
  for (const auto& [k, v] : kv) p.set(k, ParamValue{v, SourceLoc{"test.xml", line++}});
  return p;
}

struct NullChannels : Channels {
  using Channels::add;
  void add(const std::string&, const std::string&, const std::string&, std::function<double()>) override {}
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

// The closed loop on the real run loop (tests/unit/analytic_loop.h): the controller every
// `every` steps of dt, samples after each call (t = 0, every dt ... up to the duration);
// `each_update`, when given, also sees the controller after each call.
inline LoopResult run_loop(const std::string& model, const std::vector<std::pair<std::string, std::string>>& plant_kv,
                           const std::string& controller, const std::vector<std::pair<std::string, std::string>>& ctl_kv,
                           double duration, double dt, int every,
                           const std::function<void(const AttitudeController&)>& each_update = {}) {
  AnalyticSpec spec;
  spec.model = model;
  spec.name = "sc";
  spec.params = make_params("analytic", plant_kv);
  SceneSpec scene;
  std::unique_ptr<AnalyticModel> plant = analytic_models().at(model)(spec, scene);
  const AnalyticModel& p = *plant;
  testing::Loop loop(std::move(plant), controller, make_params("controller", ctl_kv), dt, dt * every, duration);
  const auto* att = dynamic_cast<const AttitudeController*>(loop.controller);
  if (!att) throw std::runtime_error(controller + " is not an attitude controller");

  LoopResult r;
  VecX H;
  p.truth("H", H);
  loop.run([&](double t) {
    r.t.push_back(t);
    r.V.push_back(att->lyapunov());
    r.err.push_back(att->error_angle());
    Eigen::Matrix<double, 6, 1> a;
    a << H[0], H[1], H[2], H[4], H[5], H[8];
    r.aerr.push_back((att->ahat() - a).norm());
    r.tau_peak.push_back(att->torque().cwiseAbs().maxCoeff());
    if (each_update) each_update(*att);
  });
  r.metrics = loop.metrics.values;
  return r;
}

}  // namespace tvsim::sac_test
