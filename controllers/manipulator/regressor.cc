#include "controllers/manipulator/regressor.h"

#include <cmath>

#include "controllers/basic/tracking.h"

namespace tvsim {

std::shared_ptr<RegressorRegistry> RegressorRegistry::with_builtin_models() {
  auto reg = std::make_shared<RegressorRegistry>();
  reg->add("single_link", [](const ParamMap& pm) -> std::unique_ptr<RegressorModel> {
    return std::make_unique<SingleLinkRegressor>(JointFriction::from_params(pm, 1));
  });
  reg->add("two_link_payload", [](const ParamMap& pm) -> std::unique_ptr<RegressorModel> {
    JointFriction f = JointFriction::from_params(pm, 2);
    if (!f.sign_of_qr) pm.fail("friction_sign", "two_link_payload compensates Coulomb friction with sgn(qr_dot) only");
    return std::make_unique<TwoLinkPayloadRegressor>(std::move(f));
  });
  return reg;
}

std::vector<std::string> RegressorRegistry::names() const {
  std::vector<std::string> out;
  for (const auto& [k, v] : factories_) out.push_back(k);
  return out;
}

std::unique_ptr<RegressorModel> RegressorRegistry::make(const ParamMap& pm) const {
  const std::string name = pm.string("model");
  auto it = factories_.find(name);
  if (it == factories_.end()) {
    std::string known;
    for (const auto& k : names()) known += (known.empty() ? "" : ", ") + k;
    pm.fail("model", "unknown regressor model '" + name + "' (known: " + known + ")");
  }
  return it->second(pm);
}

// ---------------------------------------------------------------- friction
JointFriction JointFriction::from_params(const ParamMap& pm, int n) {
  JointFriction f;
  const std::string mode = pm.string("friction", "known");
  if (mode != "known" && mode != "adapted") pm.fail("friction", "expected 'known' or 'adapted', got '" + mode + "'");
  f.adapted = mode == "adapted";
  const std::string sign = pm.string("friction_sign", "qr");
  if (sign != "qr" && sign != "q") pm.fail("friction_sign", "expected 'qr' or 'q'");
  f.sign_of_qr = sign == "qr";
  if (f.adapted) {
    for (const char* k : {"fv", "fc"})
      if (pm.has(k))
        pm.fail(k, "friction = \"adapted\" estimates the friction coefficients: give their initial estimates in khat0");
    f.fv = f.fc = VecX::Zero(n);
  } else {
    f.fv = param_vector(pm, "fv", n, 0.0);
    f.fc = param_vector(pm, "fc", n, 0.0);
    if ((f.fv.array() < 0.0).any()) pm.fail("fv", "expected coefficients >= 0");
    if ((f.fc.array() < 0.0).any()) pm.fail("fc", "expected coefficients >= 0");
  }
  return f;
}

std::vector<std::string> JointFriction::names(const std::string& joint_suffix) const {
  std::vector<std::string> out;
  if (!adapted) return out;
  const int n = int(fv.size());
  for (const char* k : {"fv", "fc"})
    for (int a = 0; a < n; ++a) out.push_back(std::string(k) + (n > 1 ? std::to_string(a + 1) : joint_suffix) + "hat");
  return out;
}

std::vector<std::string> JointFriction::units() const {
  std::vector<std::string> out;
  if (!adapted) return out;
  for (int a = 0; a < int(fv.size()); ++a) out.push_back("N m s/rad");
  for (int a = 0; a < int(fv.size()); ++a) out.push_back("N m");
  return out;
}

void JointFriction::fill_Y1(MatX& Y, int col0, const VecX& qd, const VecX& qr_dot) const {
  if (!adapted) return;
  const int n = int(fv.size());
  for (int a = 0; a < n; ++a) {
    Y.col(col0 + a).setZero();
    Y.col(col0 + n + a).setZero();
    Y(a, col0 + a) = qd[a];
    Y(a, col0 + n + a) = sgn(sign_of_qr ? qr_dot[a] : qd[a]);
  }
}

VecX JointFriction::known_torque(const VecX& qd, const VecX& qr_dot) const {
  const int n = int(fv.size());
  VecX t = VecX::Zero(n);
  if (adapted) return t;
  for (int a = 0; a < n; ++a) t[a] = fv[a] * qd[a] + fc[a] * sgn(sign_of_qr ? qr_dot[a] : qd[a]);
  return t;
}

namespace {
std::vector<bool> constant_tail(int varying, int constant) {
  std::vector<bool> c(size_t(varying + constant), true);
  for (int k = 0; k < varying; ++k) c[size_t(k)] = false;
  return c;
}
template <class T>
std::vector<T> concat(std::vector<T> a, const std::vector<T>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}
}  // namespace

// ---------------------------------------------------------------- single link
SingleLinkRegressor::SingleLinkRegressor(double fv, double fc, bool sign_of_qr) {
  fr_.sign_of_qr = sign_of_qr;
  fr_.fv = VecX::Constant(1, fv);
  fr_.fc = VecX::Constant(1, fc);
}
std::vector<std::string> SingleLinkRegressor::param_names() const { return concat<std::string>({"Ihat"}, fr_.names("")); }
std::vector<std::string> SingleLinkRegressor::param_units() const { return concat<std::string>({"kg m^2"}, fr_.units()); }
std::vector<bool> SingleLinkRegressor::constant_params() const { return constant_tail(1, fr_.num_params()); }
MatX SingleLinkRegressor::Y1(const VecX&, const VecX& qd, const VecX& qr_dot, const VecX& qr_ddot) const {
  MatX Y(1, num_params());
  Y(0, 0) = qr_ddot[0];
  fr_.fill_Y1(Y, 1, qd, qr_dot);
  return Y;
}
MatX SingleLinkRegressor::Y2(const VecX&, const VecX& v) const {
  MatX Y = MatX::Zero(1, num_params());
  Y(0, 0) = v[0];
  return Y;
}
VecX SingleLinkRegressor::known_torque(const VecX&, const VecX& qd, const VecX& qr_dot) const {
  return fr_.known_torque(qd, qr_dot);
}

// ---------------------------------------------------------------- two-link payload
TwoLinkPayloadRegressor::TwoLinkPayloadRegressor(VecX fv, VecX fc) {
  fr_.fv = std::move(fv);
  fr_.fc = std::move(fc);
}
std::vector<std::string> TwoLinkPayloadRegressor::param_names() const {
  return concat<std::string>({"p1hat", "p2hat", "p3hat"}, fr_.names(""));
}
std::vector<std::string> TwoLinkPayloadRegressor::param_units() const {
  return concat<std::string>({"kg m^2", "kg m^2", "kg m^2"}, fr_.units());
}
std::vector<bool> TwoLinkPayloadRegressor::constant_params() const { return constant_tail(3, fr_.num_params()); }

MatX TwoLinkPayloadRegressor::Y1(const VecX& q, const VecX& qd, const VecX& qr_dot, const VecX& qr_ddot) const {
  const double c2 = std::cos(q[1]), s2 = std::sin(q[1]);
  MatX Y(2, num_params());
  // column k: M_k qr_ddot + C_k qr_dot
  Y(0, 0) = qr_ddot[0];
  Y(1, 0) = 0.0;
  Y(0, 1) = qr_ddot[1];
  Y(1, 1) = qr_ddot[0] + qr_ddot[1];
  Y(0, 2) = c2 * (2.0 * qr_ddot[0] + qr_ddot[1]) - s2 * (qd[1] * qr_dot[0] + (qd[0] + qd[1]) * qr_dot[1]);
  Y(1, 2) = c2 * qr_ddot[0] + s2 * qd[0] * qr_dot[0];
  fr_.fill_Y1(Y, 3, qd, qr_dot);
  return Y;
}

MatX TwoLinkPayloadRegressor::Y2(const VecX& q, const VecX& v) const {
  const double c2 = std::cos(q[1]);
  MatX Y = MatX::Zero(2, num_params());
  Y(0, 0) = v[0];
  Y(0, 1) = v[1];
  Y(0, 2) = c2 * (2.0 * v[0] + v[1]);
  Y(1, 1) = v[0] + v[1];
  Y(1, 2) = c2 * v[0];
  return Y;
}

VecX TwoLinkPayloadRegressor::known_torque(const VecX&, const VecX& qd, const VecX& qr_dot) const {
  return fr_.known_torque(qd, qr_dot);
}

}  // namespace tvsim
