#include "engine/analytic/two_link.h"

#include <cmath>
#include <stdexcept>

#include "engine/spec/spec.h"

namespace tvsim {

Eigen::Matrix2d two_link_mass(const TwoLinkParams& p, const Eigen::Vector2d& q) {
  const double c2 = std::cos(q[1]);
  Eigen::Matrix2d M;
  M << p.p1 + 2.0 * p.p3 * c2, p.p2 + p.p3 * c2,
       p.p2 + p.p3 * c2,       p.p2;
  return M;
}

Eigen::Matrix2d two_link_coriolis(const TwoLinkParams& p, const Eigen::Vector2d& q, const Eigen::Vector2d& qd) {
  const double s2 = std::sin(q[1]);
  Eigen::Matrix2d C;
  C << -p.p3 * qd[1] * s2, -p.p3 * (qd[0] + qd[1]) * s2,
        p.p3 * qd[0] * s2,  0.0;
  return C;
}

Eigen::Vector2d two_link_friction(const TwoLinkParams& p, const Eigen::Vector2d& qd) {
  return {p.fv[0] * qd[0] + p.fc[0] * sgn(qd[0]), p.fv[1] * qd[1] + p.fc[1] * sgn(qd[1])};
}

double two_link_link1_inertia(const TwoLinkParams& p, const Eigen::Vector2d& q) {
  const double c2 = std::cos(q[1]);
  return p.p1 - p.p2 - (p.p3 * p.p3 / p.p2) * c2 * c2;
}

double two_link_link1_disturbance(const TwoLinkParams& p, const Eigen::Vector2d& q, const Eigen::Vector2d& qd,
                                  double u2_net) {
  const double c2 = std::cos(q[1]), s2 = std::sin(q[1]);
  const double r = p.p3 / p.p2, w12 = qd[0] + qd[1];
  return p.p3 * s2 * (w12 * w12 + r * c2 * qd[0] * qd[0]) - (1.0 + r * c2) * u2_net;
}

TwoLinkModel::TwoLinkModel(std::string name, TwoLinkParams p) : name_(std::move(name)), p_(std::move(p)), x_(4) {
  x_ << p_.q0, p_.qd0;
}

VecX TwoLinkModel::q() const {
  VecX q = x_.head<2>();
  if (p_.resolver_counts > 0) {
    const double count = 2.0 * M_PI / double(p_.resolver_counts);  // [rad]
    for (int i = 0; i < 2; ++i) q[i] = std::round(q[i] / count) * count;
  }
  return q;
}

void TwoLinkModel::set_joint_torques(const VecX& tau) {
  if (tau.size() != 2)
    throw std::invalid_argument("plant '" + name_ + "': set_joint_torques expects 2 values, got " +
                                std::to_string(tau.size()));
  tau_ = tau;
}

Eigen::Vector2d TwoLinkModel::applied_torque() const { return tau_ + Eigen::Vector2d(0.0, p_.u2); }

// qdd = M^-1 (tau + (0, u2) - f(qd) - C qd), eq. (29) with u = tau - f.
void TwoLinkModel::derivative(double t, const VecX& x, VecX& dx) const {
  (void)t;
  const Eigen::Vector2d q = x.head<2>(), qd = x.tail<2>();
  const Eigen::Vector2d u = applied_torque() - two_link_friction(p_, qd);
  dx.resize(4);
  dx.head<2>() = qd;
  dx.tail<2>() = two_link_mass(p_, q).ldlt().solve(u - two_link_coriolis(p_, q, qd) * qd);
}

double TwoLinkModel::energy() const {
  const Eigen::Vector2d q = x_.head<2>(), qd = x_.tail<2>();
  return 0.5 * qd.dot(two_link_mass(p_, q) * qd);
}

MassProperties TwoLinkModel::composite() const {
  MassProperties m;  // parametrised by p1..p3 only: the inertia about the base axis
  m.inertia(2, 2) = two_link_mass(p_, x_.head<2>())(0, 0);
  return m;
}

Vec3 TwoLinkModel::angular_momentum() const {
  const Eigen::Vector2d q = x_.head<2>(), qd = x_.tail<2>();
  return {0.0, 0.0, (two_link_mass(p_, q) * qd)[0]};
}

bool TwoLinkModel::truth(std::string_view key, VecX& value) const {
  const Eigen::Vector2d q = x_.head<2>(), qd = x_.tail<2>();
  const Eigen::Vector2d f = two_link_friction(p_, qd);
  if (key == "link1.I") {
    value = VecX::Constant(1, two_link_link1_inertia(p_, q));
  } else if (key == "link1.d") {
    value = VecX::Constant(1, two_link_link1_disturbance(p_, q, qd, applied_torque()[1] - f[1]));
  } else if (key == "M") {
    const Eigen::Matrix2d M = two_link_mass(p_, q);
    value = Eigen::Map<const VecX>(M.data(), 4);
  } else if (key == "friction") {
    value = f;
  } else if (key == "Cqd") {
    value = two_link_coriolis(p_, q, qd) * qd;
  } else if (key == "bias") {
    value = two_link_coriolis(p_, q, qd) * qd + f - Eigen::Vector2d(0.0, p_.u2);
  } else {
    return false;
  }
  return true;
}

void TwoLinkModel::declare_channels(Channels& c) {
  c.add(name_ + ".q1", "rad", "joint 1 position", [this] { return x_[0]; });
  c.add(name_ + ".q2", "rad", "joint 2 position", [this] { return x_[1]; });
  c.add(name_ + ".qd1", "rad/s", "joint 1 velocity", [this] { return x_[2]; });
  c.add(name_ + ".qd2", "rad/s", "joint 2 velocity", [this] { return x_[3]; });
  c.add(name_ + ".tau1", "N m", "joint 1 torque applied", [this] { return applied_torque()[0]; });
  c.add(name_ + ".tau2", "N m", "joint 2 torque applied", [this] { return applied_torque()[1]; });
  c.add(name_ + ".link1.I", "kg m^2", "effective inertia joint 1 sees (seed 001, eq. (34))", [this] { return two_link_link1_inertia(p_, x_.head<2>()); });
  c.add(name_ + ".link1.d", "N m", "disturbance joint 1 sees (seed 001, eq. (35))", [this] {
    VecX d;
    truth("link1.d", d);
    return d[0];
  });
  c.add(name_ + ".E", "J", "kinetic energy", [this] { return energy(); });
}

ParamDecls two_link_params() {
  using enum ParamType;
  return ParamDecls("seed 001's planar two-link arm: M(q) qdd + C(q, qd) qd + friction = tau, M from p1 p2 p3")
      .optional("p1", Number, "kg m^2", "3.4", "M11 = p1 + 2 p3 cos q2, > 0")
      .optional("p2", Number, "kg m^2", "0.4", "M22 = p2, M12 = p2 + p3 cos q2; p2 (p1 - p2) > p3^2")
      .optional("p3", Number, "kg m^2", "0.3", "coupling term, >= 0")
      .optional("fv", Numbers, "N m s/rad", "0 0", "viscous friction per joint, >= 0").count(2)
      .optional("fc", Numbers, "N m", "0 0", "Coulomb friction per joint, >= 0").count(2)
      .optional("u2", Number, "N m", "0", "constant extra torque on joint 2 (spins link 2)")
      .optional("q0", Numbers, "rad", "0 0", "initial angles").count(2)
      .optional("qd0", Numbers, "rad/s", "0 0", "initial rates").count(2)
      .optional("resolver_counts", Integer, "", "0", "counts per revolution that quantise q as the controller reads it (0 = exact)");
}

std::unique_ptr<AnalyticModel> make_two_link_model(const AnalyticSpec& spec, const SceneSpec& scene) {
  (void)scene;
  const ParamMap& pm = spec.params;
  TwoLinkParams p;
  p.p1 = pm.positive("p1", p.p1);
  p.p2 = pm.positive("p2", p.p2);
  p.p3 = pm.non_negative("p3", p.p3);
  // M is positive definite for every q2 iff p2 (p1 - p2) > p3^2 (det at c2 = +-1 is p2 (p1 - p2) - p3^2 c2^2).
  if (!(p.p2 * (p.p1 - p.p2) > p.p3 * p.p3))
    pm.fail("p3", "the parameters must satisfy p2 (p1 - p2) > p3^2 so that M(q) is positive definite");
  auto vec2 = [&](const char* key, const Eigen::Vector2d& fallback) -> Eigen::Vector2d {
    return pm.vector(key, VecX(fallback));
  };
  p.fv = vec2("fv", p.fv);
  p.fc = vec2("fc", p.fc);
  for (int i = 0; i < 2; ++i) {
    if (p.fv[i] < 0.0) pm.fail("fv", "viscous friction must be >= 0");
    if (p.fc[i] < 0.0) pm.fail("fc", "Coulomb friction must be >= 0");
  }
  p.u2 = pm.number("u2", p.u2);
  p.q0 = vec2("q0", p.q0);
  p.qd0 = vec2("qd0", p.qd0);
  p.resolver_counts = pm.integer("resolver_counts", 0);
  if (p.resolver_counts < 0) pm.fail("resolver_counts", "expected a count per revolution >= 0");
  pm.reject_unread();
  return std::make_unique<TwoLinkModel>(spec.name, std::move(p));
}

}  // namespace tvsim
