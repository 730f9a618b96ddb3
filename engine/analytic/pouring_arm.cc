#include "engine/analytic/pouring_arm.h"

#include <stdexcept>

#include "engine/spec/spec.h"

namespace tvsim {

// Planar 2R arm with link 2's COM at (a2, b2) in its frame (x along the link, z across):
//   M11 = I1 + m1 lc1^2 + I2 + m2 (l1^2 + a2^2 + b2^2 + 2 l1 (a2 c2 - b2 s2))
//   M12 = I2 + m2 (a2^2 + b2^2 + l1 (a2 c2 - b2 s2)),   M22 = I2 + m2 (a2^2 + b2^2)
//   with beta = m2 l1 (a2 s2 + b2 c2) = -dM12/dq2:  C qd = (-beta (2 qd1 qd2 + qd2^2), beta qd1^2)
//   gravity from V = g (m1 z1 + m2 z2): z1 = lc1 s1, z2 = l1 s1 + a2 s12 + b2 c12.
PlanarArmTerms pouring_arm_terms(const PouringArmParams& p, const Eigen::Vector2d& q, const Eigen::Vector2d& qd,
                                 double h) {
  const TorricelliContainer& c = p.c;
  const double mL = c.mass(h);
  const Eigen::Vector2d dry(p.lc2, 0.0), liq(p.xc, p.zc + 0.5 * std::max(h, 0.0));
  const double m2 = p.m2 + mL;
  const Eigen::Vector2d com = (p.m2 * dry + mL * liq) / m2;
  // Inertia of link 2 about its composite COM, about the joint axis (the liquid's axis is
  // link 2's z, perpendicular to the joint axis y: the "across" moment).
  const double I2 = p.I2 + p.m2 * (dry - com).squaredNorm() + c.inertia_diag(h)[0] + mL * (liq - com).squaredNorm();
  const double a2 = com[0], b2 = com[1];
  const double c2 = std::cos(q[1]), s2 = std::sin(q[1]);
  const double k = p.l1 * (a2 * c2 - b2 * s2);
  const double r2 = a2 * a2 + b2 * b2;
  PlanarArmTerms t;
  t.M(0, 0) = p.I1 + p.m1 * p.lc1 * p.lc1 + I2 + m2 * (p.l1 * p.l1 + r2 + 2.0 * k);
  t.M(0, 1) = t.M(1, 0) = I2 + m2 * (r2 + k);
  t.M(1, 1) = I2 + m2 * r2;
  const double beta = m2 * p.l1 * (a2 * s2 + b2 * c2);
  t.Cqd << -beta * (2.0 * qd[0] * qd[1] + qd[1] * qd[1]), beta * qd[0] * qd[0];
  const double c1 = std::cos(q[0]);
  const double c12 = std::cos(q[0] + q[1]), s12 = std::sin(q[0] + q[1]);
  const double g2 = p.g * m2 * (a2 * c12 - b2 * s12);
  t.grav << p.g * (p.m1 * p.lc1 * c1 + m2 * p.l1 * c1) + g2, g2;
  return t;
}

PouringArmModel::PouringArmModel(std::string name, PouringArmParams p) : name_(std::move(name)), p_(std::move(p)), x_(5) {
  x_ << p_.q0, p_.qd0, p_.h0;
}

void PouringArmModel::set_joint_torques(const VecX& tau) {
  if (tau.size() != 2)
    throw std::invalid_argument("plant '" + name_ + "': set_joint_torques expects 2 values, got " +
                                std::to_string(tau.size()));
  tau_ = tau;
}

void PouringArmModel::derivative(double t, const VecX& x, VecX& dx) const {
  (void)t;
  const Eigen::Vector2d q = x.head<2>(), qd = x.segment<2>(2);
  const PlanarArmTerms a = pouring_arm_terms(p_, q, qd, x[4]);
  Eigen::Vector2d f(p_.fv[0] * qd[0] + p_.fc[0] * sgn(qd[0]), p_.fv[1] * qd[1] + p_.fc[1] * sgn(qd[1]));
  dx.resize(5);
  dx.head<2>() = qd;
  dx.segment<2>(2) = a.M.ldlt().solve(tau_ - a.Cqd - a.grav - f);
  dx[4] = p_.c.dh_dt(x[4], cos_tilt(x), p_.g);
}

MassProperties PouringArmModel::composite() const {
  MassProperties m;
  m.mass = p_.m1 + p_.m2 + p_.c.mass(x_[4]);
  m.inertia(1, 1) = pouring_arm_terms(p_, x_.head<2>(), x_.segment<2>(2), x_[4]).M(0, 0);
  return m;
}

Vec3 PouringArmModel::angular_momentum() const {
  const PlanarArmTerms a = pouring_arm_terms(p_, x_.head<2>(), x_.segment<2>(2), x_[4]);
  return {0.0, -(a.M * x_.segment<2>(2))[0], 0.0};  // about -y
}

bool PouringArmModel::truth(std::string_view key, VecX& value) const {
  const Eigen::Vector2d q = x_.head<2>(), qd = x_.segment<2>(2);
  const PlanarArmTerms a = pouring_arm_terms(p_, q, qd, x_[4]);
  if (key == "M") {
    value = Eigen::Map<const VecX>(a.M.data(), 4);
  } else if (key == "bias") {
    Eigen::Vector2d f(p_.fv[0] * qd[0] + p_.fc[0] * sgn(qd[0]), p_.fv[1] * qd[1] + p_.fc[1] * sgn(qd[1]));
    value = a.Cqd + a.grav + f;
  } else if (key == "payload.mass") {
    value = VecX::Constant(1, p_.c.mass(x_[4]));
  } else if (key == "payload.h") {
    value = VecX::Constant(1, x_[4]);
  } else {
    return false;
  }
  return true;
}

void PouringArmModel::declare_channels(Channels& c) {
  c.add(name_ + ".q1", "rad", "joint 1 position", [this] { return x_[0]; });
  c.add(name_ + ".q2", "rad", "joint 2 position", [this] { return x_[1]; });
  c.add(name_ + ".qd1", "rad/s", "joint 1 velocity", [this] { return x_[2]; });
  c.add(name_ + ".qd2", "rad/s", "joint 2 velocity", [this] { return x_[3]; });
  c.add(name_ + ".tau1", "N m", "joint 1 torque applied", [this] { return tau_[0]; });
  c.add(name_ + ".tau2", "N m", "joint 2 torque applied", [this] { return tau_[1]; });
  c.add(name_ + ".pour.mass", "kg", "liquid mass in the container", [this] { return p_.c.mass(x_[4]); });
  c.add(name_ + ".pour.h", "m", "fill height", [this] { return x_[4]; });
  c.add(name_ + ".pour.head", "m", "liquid head above the spout", [this] { return p_.c.head(x_[4], cos_tilt(x_)); });
  c.add(name_ + ".pour.flow", "m^3/s", "volume flow out of the spout", [this] { return p_.c.flow(x_[4], cos_tilt(x_), p_.g); });
  c.add(name_ + ".E", "J", "kinetic energy of the arm", [this] {
    const PlanarArmTerms a = pouring_arm_terms(p_, x_.head<2>(), x_.segment<2>(2), x_[4]);
    const Eigen::Vector2d qd = x_.segment<2>(2);
    return 0.5 * qd.dot(a.M * qd);
  });
}

ParamDecls pouring_arm_params() {
  using enum ParamType;
  return ParamDecls("a planar two-link arm in a vertical plane pouring water from a cylinder on link 2 (Torricelli outflow)")
      .optional("m1", Number, "kg", "4", "link 1 mass, > 0")
      .optional("l1", Number, "m", "0.6", "link 1 length (joint 1 to joint 2), > 0")
      .optional("lc1", Number, "m", "0.3", "joint 1 to link 1's centre of mass")
      .optional("I1", Number, "kg m^2", "0.12", "link 1 inertia about its centre of mass, > 0")
      .optional("m2", Number, "kg", "2", "dry link 2 mass, > 0")
      .optional("lc2", Number, "m", "0.25", "joint 2 to dry link 2's centre of mass")
      .optional("I2", Number, "kg m^2", "0.04", "dry link 2 inertia about its centre of mass, > 0")
      .optional("xc", Number, "m", "0.5", "container bottom centre along link 2")
      .optional("zc", Number, "m", "0", "container bottom centre across link 2")
      .optional("R", Number, "m", "0.05", "container inner radius, > 0")
      .optional("H", Number, "m", "0.2", "container height, > 0")
      .optional("spout_area", Number, "m^2", "0.0001", "spout opening at the rim, > 0")
      .optional("Cd", Number, "1", "0.6", "discharge coefficient, > 0")
      .optional("rho", Number, "kg/m^3", "1000", "liquid density, > 0")
      .optional("h0", Number, "m", "0.12", "initial fill height, 0 <= h0 <= H")
      .optional("fv", Numbers, "N m s/rad", "0 0", "viscous friction per joint, >= 0").count(2)
      .optional("fc", Numbers, "N m", "0 0", "Coulomb friction per joint, >= 0").count(2)
      .optional("g", Number, "m/s^2", "(|gravity z| of the scene)", "gravity, >= 0")
      .optional("q0", Numbers, "rad", "0 0", "initial angles").count(2)
      .optional("qd0", Numbers, "rad/s", "0 0", "initial rates").count(2);
}

std::unique_ptr<AnalyticModel> make_pouring_arm_model(const AnalyticSpec& spec, const SceneSpec& scene) {
  const ParamMap& pm = spec.params;
  PouringArmParams p;
  p.m1 = pm.positive("m1", p.m1);
  p.l1 = pm.positive("l1", p.l1);
  p.lc1 = pm.number("lc1", p.lc1);
  p.I1 = pm.positive("I1", p.I1);
  p.m2 = pm.positive("m2", p.m2);
  p.lc2 = pm.number("lc2", p.lc2);
  p.I2 = pm.positive("I2", p.I2);
  p.xc = pm.number("xc", p.xc);
  p.zc = pm.number("zc", p.zc);
  p.c.R = pm.positive("R", p.c.R);
  p.c.H = pm.positive("H", p.c.H);
  p.c.spout_area = pm.positive("spout_area", p.c.spout_area);
  p.c.Cd = pm.positive("Cd", p.c.Cd);
  p.c.rho = pm.positive("rho", p.c.rho);
  p.h0 = pm.non_negative("h0", p.h0);
  if (p.h0 > p.c.H) pm.fail("h0", "the initial fill must not exceed the container's height H");
  p.fv = pm.vector("fv", VecX(p.fv));
  p.fc = pm.vector("fc", VecX(p.fc));
  for (int i = 0; i < 2; ++i)
    if (p.fv[i] < 0.0 || p.fc[i] < 0.0) pm.fail(p.fv[i] < 0.0 ? "fv" : "fc", "friction must be >= 0");
  p.g = pm.non_negative("g", std::abs(scene.physics.gravity.z()));
  p.q0 = pm.vector("q0", VecX(p.q0));
  p.qd0 = pm.vector("qd0", VecX(p.qd0));
  pm.reject_unread();
  return std::make_unique<PouringArmModel>(spec.name, std::move(p));
}

}  // namespace tvsim
