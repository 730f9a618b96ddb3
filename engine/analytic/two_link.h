// Seed 001, section 6, eqs. (29)-(36): the horizontal two-link direct-drive arm,
//   M(q) qdd + C(q, qd) qd = u,   u = tau - f(qd),   f_i = fv_i qd_i + fc_i sgn(qd_i),
//   M = [[p1 + 2 p3 c2, p2 + p3 c2], [p2 + p3 c2, p2]],
//   C = [[-p3 qd2 s2, -p3 (qd1 + qd2) s2], [p3 qd1 s2, 0]],
// with tau the joint torques of set_joint_torques plus a constant extra torque u2 on joint 2
// (the seed's experiment spins link 2 with 4 N m). Eliminating qdd2 gives link 1 exactly
//   I(t) qdd1 = u1 + d,   I = p1 - p2 - (p3^2/p2) c2^2,                              (34)
//   d = p3 s2 ((qd1 + qd2)^2 + (p3/p2) c2 qd1^2) - (1 + (p3/p2) c2) u2               (35)
// where u1, u2 are the net joint torques (motor minus friction, eq. 36).
//
// Parameters: p1, p2, p3 [kg m^2] (3.4, 0.4, 0.3), fv "fv1 fv2" [N m s/rad], fc "fc1 fc2"
// [N m] (0 0), u2 [N m] (0), q0 "q1 q2" [rad], qd0 [rad/s], resolver_counts (0 = exact
// positions; N > 0 quantises q() to 2 pi / N, rates stay exact).
// State x = (q1, q2, qd1, qd2). Truth keys: "link1.I" [kg m^2], "link1.d" [N m], "M"
// (2x2, column-major), "Cqd" (C qd), "friction" (f), "bias" (C qd + f - (0, u2)), so M qdd + bias = tau.
// Energy E = 1/2 qd^T M qd [J]; dE/dt = qd^T (tau + (0, u2)) - qd^T f (M_dot - 2C skew).
#pragma once

#include <memory>
#include <string>

#include "engine/analytic/model.h"

namespace tvsim {

struct TwoLinkParams {
  double p1 = 3.4, p2 = 0.4, p3 = 0.3;   // [kg m^2]
  Eigen::Vector2d fv = Eigen::Vector2d::Zero();  // [N m s/rad]
  Eigen::Vector2d fc = Eigen::Vector2d::Zero();  // [N m]
  double u2 = 0.0;                       // [N m] constant extra torque on joint 2
  Eigen::Vector2d q0 = Eigen::Vector2d::Zero(), qd0 = Eigen::Vector2d::Zero();
  long resolver_counts = 0;              // counts per revolution, 0 = exact
};

// The arm's matrices as free functions (so tests and controllers' oracles share them).
Eigen::Matrix2d two_link_mass(const TwoLinkParams& p, const Eigen::Vector2d& q);
Eigen::Matrix2d two_link_coriolis(const TwoLinkParams& p, const Eigen::Vector2d& q, const Eigen::Vector2d& qd);
Eigen::Vector2d two_link_friction(const TwoLinkParams& p, const Eigen::Vector2d& qd);
double two_link_link1_inertia(const TwoLinkParams& p, const Eigen::Vector2d& q);            // eq. (34)
double two_link_link1_disturbance(const TwoLinkParams& p, const Eigen::Vector2d& q,
                                  const Eigen::Vector2d& qd, double u2_net);                 // eq. (35)

class TwoLinkModel : public AnalyticModel {
 public:
  TwoLinkModel(std::string name, TwoLinkParams p);

  const TwoLinkParams& params() const { return p_; }

  // Plant
  const std::string& name() const override { return name_; }
  int dof() const override { return 2; }
  VecX q() const override;   // quantised when resolver_counts > 0
  VecX qd() const override { return x_.tail<2>(); }
  std::vector<std::string> joint_names() const override { return {"joint1", "joint2"}; }
  bool floating_base() const override { return false; }
  Pose base_pose() const override { return {}; }
  Vec3 base_linear_velocity() const override { return Vec3::Zero(); }
  Vec3 base_angular_velocity() const override { return Vec3::Zero(); }
  void set_joint_torques(const VecX& tau) override;
  MassProperties composite() const override;
  // (0, 0, (M qd)_1): the momentum conjugate to q1 is the angular momentum about the base axis.
  Vec3 angular_momentum() const override;
  bool truth(std::string_view key, VecX& value) const override;

  // AnalyticModel
  int state_size() const override { return 4; }
  VecX state() const override { return x_; }
  void set_state(double t, const VecX& x) override { t_ = t; x_ = x; }
  void derivative(double t, const VecX& x, VecX& dx) const override;
  void declare_channels(Channels& channels) override;

  Eigen::Vector2d applied_torque() const;  // motor torques incl. u2 [N m]
  double energy() const;                   // [J]

 private:
  std::string name_;
  TwoLinkParams p_;
  VecX x_;
  Eigen::Vector2d tau_ = Eigen::Vector2d::Zero();  // held commanded torques
};

std::unique_ptr<AnalyticModel> make_two_link_model(const AnalyticSpec& spec, const SceneSpec& scene);

}  // namespace tvsim
