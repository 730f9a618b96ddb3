#include "engine/analytic/single_link.h"

#include <cmath>
#include <stdexcept>

#include "engine/spec/spec.h"

namespace tvsim {

namespace {
double poly(const VecX& c, double t) {  // sum c_k t^k (Horner)
  double s = 0.0;
  for (Eigen::Index k = c.size() - 1; k >= 0; --k) s = s * t + c[k];
  return s;
}
double poly_rate(const VecX& c, double t) {
  double s = 0.0;
  for (Eigen::Index k = c.size() - 1; k >= 1; --k) s = s * t + double(k) * c[k];
  return s;
}
}  // namespace

double SingleLinkParams::inertia(double t) const { return I0 + I1 * std::sin(w_I * t + I_phase) + poly(I_poly, t); }
double SingleLinkParams::inertia_rate(double t) const {
  return I1 * w_I * std::cos(w_I * t + I_phase) + poly_rate(I_poly, t);
}
double SingleLinkParams::disturbance(double t) const { return d0 * std::sin(w_d * t + d_phase) + poly(d_poly, t); }

SingleLinkModel::SingleLinkModel(std::string name, SingleLinkParams p)
    : name_(std::move(name)), p_(std::move(p)), x_(2) {
  x_ << p_.q0, p_.qd0;
}

void SingleLinkModel::set_joint_torques(const VecX& tau) {
  if (tau.size() != 1)
    throw std::invalid_argument("plant '" + name_ + "': set_joint_torques expects 1 value, got " +
                                std::to_string(tau.size()));
  tau_ = tau[0];
}

// Seed 001, eq. (21) solved for qdd.
void SingleLinkModel::derivative(double t, const VecX& x, VecX& dx) const {
  const double I = p_.inertia(t), Id = p_.inertia_rate(t), d = p_.disturbance(t);
  const double qd = x[1];
  dx.resize(2);
  dx[0] = qd;
  dx[1] = (tau_ + d - Id * qd - p_.fc * sgn(qd) - p_.fv * qd) / I;
}

MassProperties SingleLinkModel::composite() const {
  MassProperties m;  // the model knows the inertia about the joint axis only
  m.inertia(2, 2) = p_.inertia(time());
  return m;
}

Vec3 SingleLinkModel::angular_momentum() const { return {0.0, 0.0, p_.inertia(time()) * x_[1]}; }

bool SingleLinkModel::truth(std::string_view key, VecX& value) const {
  const double qd = x_[1];
  if (key == "I") value = VecX::Constant(1, p_.inertia(time()));
  else if (key == "Idot") value = VecX::Constant(1, p_.inertia_rate(time()));
  else if (key == "d") value = VecX::Constant(1, p_.disturbance(time()));
  else if (key == "M") value = VecX::Constant(1, p_.inertia(time()));
  else if (key == "bias")
    value = VecX::Constant(1, p_.inertia_rate(time()) * qd + p_.fc * sgn(qd) + p_.fv * qd - p_.disturbance(time()));
  else return false;
  return true;
}

void SingleLinkModel::declare_channels(Channels& c) {
  c.add(name_ + ".q1", "rad", "joint angle", [this] { return x_[0]; });
  c.add(name_ + ".qd1", "rad/s", "joint rate", [this] { return x_[1]; });
  c.add(name_ + ".tau1", "N m", "joint torque applied", [this] { return tau_; });
  c.add(name_ + ".I", "kg m^2", "inertia I(t) about the joint", [this] { return p_.inertia(time()); });
  c.add(name_ + ".Idot", "kg m^2/s", "rate of the inertia I(t)", [this] { return p_.inertia_rate(time()); });
  c.add(name_ + ".d", "N m", "disturbance d(t)", [this] { return p_.disturbance(time()); });
}

ParamDecls single_link_params() {
  using enum ParamType;
  return ParamDecls("seed 001's single link, eq. (21): d(I(t) qd)/dt = tau + d(t) - fc sgn(qd) - fv qd")
      .optional("I0", Number, "kg m^2", "3", "I(t) = I0 + I1 sin(w_I t + I_phase) + sum_k I_poly_k t^k: mean inertia, > 0")
      .optional("I1", Number, "kg m^2", "1.5", "amplitude of I(t)'s sine, |I1| < I0")
      .optional("w_I", Number, "rad/s", "12.566370614359172", "angular frequency of I(t)'s sine (4 pi)")
      .optional("I_phase", Number, "rad", "0", "phase of I(t)'s sine")
      .optional("I_poly", Numbers, "kg m^2/s^k", "(none)", "polynomial coefficients added to I(t), constant term first")
      .optional("d0", Number, "N m", "120", "disturbance d(t) = d0 sin(w_d t + d_phase) + sum_k d_poly_k t^k: amplitude")
      .optional("w_d", Number, "rad/s", "9.42477796076938", "angular frequency of d(t)'s sine (3 pi)")
      .optional("d_phase", Number, "rad", "0", "phase of d(t)'s sine")
      .optional("d_poly", Numbers, "N m/s^k", "(none)", "polynomial coefficients added to d(t), constant term first")
      .optional("fv", Number, "N m s/rad", "0.01", "viscous friction, >= 0")
      .optional("fc", Number, "N m", "3", "Coulomb friction, >= 0")
      .optional("q0", Number, "rad", "0", "initial angle")
      .optional("qd0", Number, "rad/s", "0", "initial rate");
}

std::unique_ptr<AnalyticModel> make_single_link_model(const AnalyticSpec& spec, const SceneSpec& scene) {
  (void)scene;
  const ParamMap& pm = spec.params;
  SingleLinkParams p;
  p.I0 = pm.positive("I0", p.I0);
  p.I1 = pm.number("I1", p.I1);
  p.w_I = pm.number("w_I", p.w_I);
  p.I_phase = pm.number("I_phase", p.I_phase);
  if (pm.has("I_poly")) p.I_poly = pm.vector("I_poly");
  p.d0 = pm.number("d0", p.d0);
  p.w_d = pm.number("w_d", p.w_d);
  p.d_phase = pm.number("d_phase", p.d_phase);
  if (pm.has("d_poly")) p.d_poly = pm.vector("d_poly");
  p.fv = pm.non_negative("fv", p.fv);
  p.fc = pm.non_negative("fc", p.fc);
  p.q0 = pm.number("q0", p.q0);
  p.qd0 = pm.number("qd0", p.qd0);
  if (p.I_poly.size() == 0 && std::fabs(p.I1) >= p.I0)
    pm.fail("I1", "|I1| must be below I0 so that I(t) = I0 + I1 sin(w_I t) stays positive");
  pm.reject_unread();
  return std::make_unique<SingleLinkModel>(spec.name, std::move(p));
}

}  // namespace tvsim
