#include "controllers/manipulator/regressor.h"

#include <cmath>
#include <mutex>

#include "controllers/basic/tracking.h"
#include "controllers/common/text.h"

namespace tvsim {

namespace {

double sgn(double v) { return (v > 0.0) - (v < 0.0); }

struct Registry {
  std::mutex mu;
  std::map<std::string, RegressorFactory> factories;
};

void add_builtin_models(Registry& reg) {
  reg.factories["single_link"] = [](const ParamMap& pm) -> std::unique_ptr<RegressorModel> {
    const std::string sign = pm.string("friction_sign", "qr");
    if (sign != "qr" && sign != "q") pm.fail("friction_sign", "expected 'qr' or 'q'");
    return std::make_unique<SingleLinkRegressor>(pm.non_negative("fv", 0.0), pm.non_negative("fc", 0.0), sign == "qr");
  };
  reg.factories["two_link_payload"] = [](const ParamMap& pm) -> std::unique_ptr<RegressorModel> {
    return std::make_unique<TwoLinkPayloadRegressor>(param_vector(pm, "fv", 2, 0.0), param_vector(pm, "fc", 2, 0.0));
  };
}

Registry& registry() {
  static Registry r;
  static const bool filled = (add_builtin_models(r), true);
  (void)filled;
  return r;
}

}  // namespace

void register_regressor_model(const std::string& name, RegressorFactory f) {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mu);
  r.factories[name] = std::move(f);
}

std::vector<std::string> regressor_model_names() {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mu);
  std::vector<std::string> out;
  for (const auto& [k, v] : r.factories) out.push_back(k);
  return out;
}

std::unique_ptr<RegressorModel> make_regressor_model(const ParamMap& pm) {
  const std::string name = pm.string("model");
  RegressorFactory f;
  {
    Registry& r = registry();
    std::lock_guard<std::mutex> lock(r.mu);
    auto it = r.factories.find(name);
    if (it != r.factories.end()) f = it->second;
  }
  if (!f) {
    std::string known;
    for (const auto& k : regressor_model_names()) known += (known.empty() ? "" : ", ") + k;
    pm.fail("model", text::cat("unknown regressor model '", name, "' (known: ", known, ")"));
  }
  return f(pm);
}

// ---------------------------------------------------------------- single link
MatX SingleLinkRegressor::Y1(const VecX&, const VecX&, const VecX&, const VecX& qr_ddot) const {
  return MatX::Constant(1, 1, qr_ddot[0]);
}
MatX SingleLinkRegressor::Y2(const VecX&, const VecX& v) const { return MatX::Constant(1, 1, v[0]); }
VecX SingleLinkRegressor::known_torque(const VecX&, const VecX& qd, const VecX& qr_dot) const {
  return VecX::Constant(1, fv_ * qd[0] + fc_ * sgn(sign_of_qr_ ? qr_dot[0] : qd[0]));
}

// ---------------------------------------------------------------- two-link payload
MatX TwoLinkPayloadRegressor::Y1(const VecX& q, const VecX& qd, const VecX& qr_dot, const VecX& qr_ddot) const {
  const double c2 = std::cos(q[1]), s2 = std::sin(q[1]);
  MatX Y(2, 3);
  // column k: M_k qr_ddot + C_k qr_dot
  Y(0, 0) = qr_ddot[0];
  Y(1, 0) = 0.0;
  Y(0, 1) = qr_ddot[1];
  Y(1, 1) = qr_ddot[0] + qr_ddot[1];
  Y(0, 2) = c2 * (2.0 * qr_ddot[0] + qr_ddot[1]) - s2 * (qd[1] * qr_dot[0] + (qd[0] + qd[1]) * qr_dot[1]);
  Y(1, 2) = c2 * qr_ddot[0] + s2 * qd[0] * qr_dot[0];
  return Y;
}

MatX TwoLinkPayloadRegressor::Y2(const VecX& q, const VecX& v) const {
  const double c2 = std::cos(q[1]);
  MatX Y(2, 3);
  Y << v[0], v[1], c2 * (2.0 * v[0] + v[1]),
       0.0,  v[0] + v[1], c2 * v[0];
  return Y;
}

VecX TwoLinkPayloadRegressor::known_torque(const VecX&, const VecX& qd, const VecX& qr_dot) const {
  VecX t(2);
  for (int i = 0; i < 2; ++i) t[i] = fv_[i] * qd[i] + fc_[i] * sgn(qr_dot[i]);
  return t;
}

}  // namespace tvsim
