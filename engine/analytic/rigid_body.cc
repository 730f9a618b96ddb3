#include "engine/analytic/rigid_body.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <fmt/format.h>

#include "engine/analytic/models.h"
#include "engine/core/inertia.h"
#include "tvsim/attitude.h"
#include "engine/spec/spec.h"
#include "tvsim/params.h"

namespace tvsim {

RigidBodyModel::RigidBodyModel(std::string name, const Mat3& inertia, const Quat& q0, const Vec3& w0)
    : name_(std::move(name)), inertia_(inertia), x_(7) {
  const Quat q = q0.normalized();
  x_ << q.w(), q.x(), q.y(), q.z(), w0.x(), w0.y(), w0.z();
}

void RigidBodyModel::set_state(double t, const VecX& x) {
  t_ = t;
  x_ = x;
}

void RigidBodyModel::derivative(double t, const VecX& x, VecX& dx) const {
  const Quat q(x[0], x[1], x[2], x[3]);
  const Vec3 w = x.tail<3>();
  const Mat3 H1 = inertia(t);
  Vec3 rhs = tau_ + disturbance(t) - w.cross(H1 * w);
  if (hdot_term_) rhs -= inertia_rate(t) * w;
  dx.resize(7);
  dx.head<4>() = attitude::quat_derivative(q, w);  // not normalised: q stays on |q| = 1 to O(h^5)
  dx.tail<3>() = H1.ldlt().solve(rhs);
}

void RigidBodyModel::set_disturbance(const Vec3& bias, const Vec3& amp, const Vec3& omega, const Vec3& phase) {
  dist_bias_ = bias, dist_amp_ = amp, dist_omega_ = omega, dist_phase_ = phase;
}

Vec3 RigidBodyModel::disturbance(double t) const {
  Vec3 d = dist_bias_;
  for (int i = 0; i < 3; ++i)
    if (dist_amp_[i] != 0.0) d[i] += dist_amp_[i] * std::sin(dist_omega_[i] * t + dist_phase_[i]);
  return d;
}

void RigidBodyModel::normalize(VecX& x) const { x.head<4>() /= x.head<4>().norm(); }

Quat RigidBodyModel::attitude() const { return Quat(x_[0], x_[1], x_[2], x_[3]); }

Pose RigidBodyModel::base_pose() const {
  Pose p;
  p.q = attitude().normalized();
  return p;
}

void RigidBodyModel::set_base_torque(const Vec3& torque_body) {
  for (int i = 0; i < 3; ++i) {
    const double lim = torque_limit_[i];
    tau_[i] = lim > 0.0 ? std::clamp(torque_body[i], -lim, lim) : torque_body[i];
  }
}

MassProperties RigidBodyModel::composite() const {
  MassProperties m;
  m.mass = mass_;
  m.com = Vec3::Zero();
  m.inertia = inertia(time());
  return m;
}

Vec3 RigidBodyModel::angular_momentum() const {
  return attitude().normalized() * (inertia(time()) * base_angular_velocity());
}

double RigidBodyModel::kinetic_energy() const {
  const Vec3 w = base_angular_velocity();
  return 0.5 * w.dot(inertia(time()) * w);
}

bool RigidBodyModel::truth(std::string_view key, VecX& value) const {
  auto mat = [&](const Mat3& m) {
    value.resize(9);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) value[3 * r + c] = m(r, c);
    return true;
  };
  if (key == "H1") return mat(inertia(time()));
  if (key == "H") return mat(inertia_);
  if (key == "H1dot") return mat(inertia_rate(time()));
  if (key == "hdot_term") {
    value = VecX::Constant(1, hdot_term_ ? 1.0 : 0.0);
    return true;
  }
  return false;
}

void RigidBodyModel::declare_channels(Channels& ch) {
  const std::string& n = name_;
  const char* qn[4] = {"qw", "qx", "qy", "qz"};
  for (int i = 0; i < 4; ++i) ch.add(n + "." + qn[i], "1", "attitude quaternion world_R_body, component " + std::string(qn[i] + 1), [this, i] { return x_[i]; });
  const char* ax[3] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) ch.add(n + ".w" + ax[i], "rad/s", "body angular velocity, " + std::string(ax[i]) + " (body axes)", [this, i] { return x_[4 + i]; });
  for (int i = 0; i < 3; ++i)
    ch.add(n + ".L." + ax[i], "kg m^2/s", "angular momentum, " + std::string(ax[i]) + " (world)", [this, i] { return angular_momentum()[i]; });
  ch.add(n + ".energy", "J", "kinetic energy", [this] { return kinetic_energy(); });
  for (int i = 0; i < 3; ++i) ch.add(n + ".tau." + ax[i], "N m", "torque applied, " + std::string(ax[i]) + " (body axes)", [this, i] { return tau_[i]; });
  if (dist_bias_ != Vec3::Zero() || dist_amp_ != Vec3::Zero())
    for (int i = 0; i < 3; ++i)
      ch.add(n + ".dist." + ax[i], "N m", "disturbance torque, " + std::string(ax[i]) + " (body axes)",
             [this, i] { return disturbance(t_)[i]; });
}

// ---------------------------------------------------------------- parameter helpers
Mat3 read_inertia_param(const ParamMap& p, const std::string& name) {
  const Mat3 H = p.mat3(name);
  if (const InertiaCheck c = check_inertia(H); !c.ok) p.fail(name, c.why);
  return H;
}

Vec3 read_torque_limit_param(const ParamMap& p) {
  if (!p.has("torque_limit")) return Vec3::Zero();
  const VecX v = p.vector("torque_limit");
  Vec3 lim;
  if (v.size() == 1) lim = Vec3::Constant(v[0]);
  else if (v.size() == 3) lim = v;
  else p.fail("torque_limit", fmt::format("expected 1 or 3 numbers [N m], got {}", v.size()));
  if (lim.minCoeff() < 0.0) p.fail("torque_limit", "expected numbers >= 0 (0 = no limit)");
  return lim;
}

Quat read_quat_param(const ParamMap& p, const std::string& name, const Quat& fallback) {
  if (!p.has(name)) return fallback;
  const VecX v = p.vector(name, 4);
  if (!(v.norm() > 1e-9)) p.fail(name, "the quaternion (w x y z) must not be zero");
  return Quat(v[0], v[1], v[2], v[3]).normalized();
}

ParamDecls rigid_body_params() {
  using enum ParamType;
  return ParamDecls("a free rigid body's attitude: H wdot + w x (H w) = tau (body axes)")
      .required("inertia", Numbers, "kg m^2", "inertia about the centre of mass, body axes: 6 numbers (xx xy xz yy yz zz) or 9")
      .optional("w0", Numbers, "rad/s", "0 0 0", "initial body rates").count(3)
      .optional("quat0", Numbers, "1", "1 0 0 0", "initial attitude world_R_body, w x y z").count(4)
      .optional("mass", Number, "kg", "1", "mass (reported only), > 0")
      .optional("torque_limit", Numbers, "N m", "0", "per-axis saturation of the applied torque: 1 or 3 numbers, 0 = none");
}

std::unique_ptr<AnalyticModel> make_rigid_body_model(const AnalyticSpec& spec, const SceneSpec& scene) {
  (void)scene;
  const ParamMap& p = spec.params;
  const Mat3 H = read_inertia_param(p, "inertia");
  const Vec3 w0 = p.vec3("w0", Vec3::Zero());
  const Quat q0 = read_quat_param(p, "quat0", Quat::Identity());
  auto m = std::make_unique<RigidBodyModel>(spec.name, H, q0, w0);
  m->set_mass(p.positive("mass", 1.0));
  m->set_torque_limit(read_torque_limit_param(p));
  p.reject_unread();
  return m;
}

}  // namespace tvsim
