// A free rigid body with a full inertia tensor as an analytic plant (Euler's equations
// with quaternion attitude, RK4 from engine/analytic/model.h), and the time-varying
// inertia hooks that seed 000's plant (spacecraft_paper.h) fills in.
//
// State (7): q = world_R_body as (qw, qx, qy, qz), then w_B = (wx, wy, wz) [rad/s] in body axes.
// Dynamics:  qdot = 1/2 q (x) (0, w_B)
//            H1(t) wdot + w x (H1(t) w) [+ H1dot(t) w] = tau_B
// The bracketed term is present only when the model says so (hdot_term); a rigid body of
// constant inertia has H1dot = 0 and the two forms agree.
//
// Parameters (rigid_body): inertia [kg m^2] (9 row-major or 6: xx xy xz yy yz zz),
//   w0 [rad/s] (body), quat0 (w x y z), mass [kg] (default 1, only reported),
//   torque_limit [N m] (1 or 3 numbers, per-axis saturation of the applied torque, 0 = none).
// An external disturbance torque in body axes may be added to tau_B (set_disturbance):
//   d_i(t) = bias_i + amp_i sin(omega_i t + phase_i)   [N m], per axis.
#pragma once

#include <memory>
#include <string>

#include "engine/analytic/model.h"

namespace tvsim {

class ParamMap;

class RigidBodyModel : public AnalyticModel {
 public:
  RigidBodyModel(std::string name, const Mat3& inertia, const Quat& q0, const Vec3& w0);

  // ---- AnalyticModel
  int state_size() const override { return 7; }
  VecX state() const override { return x_; }
  void set_state(double t, const VecX& x) override;
  void derivative(double t, const VecX& x, VecX& dx) const override;
  void normalize(VecX& x) const override;
  void declare_channels(Channels& channels) override;

  // ---- Plant
  const std::string& name() const override { return name_; }
  int dof() const override { return 0; }
  VecX q() const override { return VecX(0); }
  VecX qd() const override { return VecX(0); }
  std::vector<std::string> joint_names() const override { return {}; }
  bool floating_base() const override { return true; }
  Pose base_pose() const override;
  Vec3 base_linear_velocity() const override { return Vec3::Zero(); }
  Vec3 base_angular_velocity() const override { return x_.tail<3>(); }
  void set_joint_torques(const VecX& tau) override { (void)tau; }
  void set_base_torque(const Vec3& torque_body) override;
  Vec3 applied_base_torque() const override { return tau_; }
  MassProperties composite() const override;
  Mat3 composite_inertia_rate() const override { return inertia_rate(time()); }
  Vec3 angular_momentum() const override;
  bool truth(std::string_view key, VecX& value) const override;

  // ---- the body's inertia as a function of time (constant here)
  virtual Mat3 inertia(double t) const { (void)t; return inertia_; }
  virtual Mat3 inertia_rate(double t) const { (void)t; return Mat3::Zero(); }
  bool hdot_term() const { return hdot_term_; }

  void set_mass(double m) { mass_ = m; }
  void set_torque_limit(const Vec3& limit) { torque_limit_ = limit; }  // [N m], 0 = none per axis
  void set_hdot_term(bool on) { hdot_term_ = on; }
  // d(t) = bias + amp .* sin(omega t + phase) [N m, rad/s, rad], body axes.
  void set_disturbance(const Vec3& bias, const Vec3& amp, const Vec3& omega, const Vec3& phase);
  Vec3 disturbance(double t) const;

  Quat attitude() const;
  double kinetic_energy() const;  // 1/2 w^T H1 w [J]

 protected:
  std::string name_;
  Mat3 inertia_;               // [kg m^2] body axes (the final value H for the paper's plant)
  double mass_ = 1.0;          // [kg]
  Vec3 torque_limit_ = Vec3::Zero();
  bool hdot_term_ = true;
  VecX x_;                     // (qw qx qy qz wx wy wz)
  Vec3 tau_ = Vec3::Zero();    // [N m] held body torque after saturation
  Vec3 dist_bias_ = Vec3::Zero(), dist_amp_ = Vec3::Zero(), dist_omega_ = Vec3::Zero(), dist_phase_ = Vec3::Zero();
};

// Reads and checks an inertia tensor parameter: symmetric, positive definite.
Mat3 read_inertia_param(const ParamMap& p, const std::string& name);
// Reads the optional per-axis torque limit (1 or 3 non-negative numbers; 0 = none).
Vec3 read_torque_limit_param(const ParamMap& p);
// Reads an optional quaternion w x y z (normalised; zero norm is an error).
Quat read_quat_param(const ParamMap& p, const std::string& name, const Quat& fallback);

}  // namespace tvsim
