// The pouring arm: a two-link arm in a vertical plane with gravity, carrying at the tip of
// link 2 a cylindrical container whose liquid leaves through a spout at the rim by
// Torricelli's law. The outflow law (engine/core/torricelli.h) is shared with the Bullet
// effector <outflow> (engine/physics/effectors/outflow.cc), so the twins differ only in
// the multibody dynamics.
//
// Outflow law (container: radius R, height H, cross-section A = pi R^2, spout area a,
// discharge coefficient Cd, liquid density rho; state: fill height h along the axis):
//   tilt  theta = angle between the container's axis and the upward vertical, in [0, pi/2]
//         (clamped there: beyond, the container is upside down and the law is not meant for it)
//   head  h_eff = (h - H) cos(theta) + R sin(theta)   the liquid's height above the lowest
//         point of the rim, with the free surface through the axis at height h (volume A h,
//         exact while the surface meets the side wall only: h >= R tan(theta))
//   flow  Q = Cd a sqrt(2 g h_eff) [m^3/s] when h_eff > 0 and h > 0, else 0;  dh/dt = -Q / A
// At a fixed tilt d sqrt(h_eff)/dt = -cos(theta) Cd a sqrt(2 g) / (2 A): sqrt(h_eff) falls
// linearly (the closed form the tests use).
// Mass properties of the liquid: it moves with the container (no slosh; the tilted surface
// is ignored): a solid cylinder of height h on the container's bottom, m = rho A h, COM at
// h/2 on the axis, inertia about the COM m (3R^2 + h^2)/12 across and m R^2 / 2 along the axis.
// Mass leaves with the velocity of the container (no thrust), and between the updates of
// the mass properties the arm is a rigid body: M(q, h) qdd + C(q, qd, h) qd + g(q, h) + f(qd) = tau.
//
// The arm (analytic twin "pouring_arm"): planar, angles measured in the vertical plane
// (X horizontal, Z up), joint axes along -y (so that q rotates X towards Z); link i's frame
// has x along the link; link 1 (mass m1, COM at lc1 on x, inertia I1 about its COM) turns
// about the fixed joint 1 at the origin; joint 2 at l1 on link 1's x; link 2 (dry mass m2,
// COM at lc2 on x, inertia I2) carries the container with its bottom centre at
// (xc, zc) in link 2's (x, z) and its axis along link 2's z: upright when q1 + q2 = 0.
// Parameters: m1 l1 lc1 I1 m2 lc2 I2 [kg, m, kg m^2], xc zc R H spout_area Cd rho h0,
// fv "fv1 fv2", fc "fc1 fc2", g [m/s^2] (9.81), q0 "q1 q2", qd0.
// State x = (q1, q2, qd1, qd2, h). Truth: "M" (2x2 column-major), "bias" (C qd + g + f),
// "payload.mass" [kg], "payload.h" [m]. Channels: <name>.q1 .q2 .qd1 .qd2 .tau1 .tau2
// .pour.mass .pour.h .pour.head .pour.flow .E.
#pragma once

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "engine/analytic/model.h"
#include "engine/core/torricelli.h"

namespace tvsim {

struct PouringArmParams {
  double m1 = 4.0, l1 = 0.6, lc1 = 0.3, I1 = 0.12;   // [kg], [m], [m], [kg m^2]
  double m2 = 2.0, lc2 = 0.25, I2 = 0.04;            // dry link 2
  double xc = 0.5, zc = 0.0;                          // container bottom centre in link 2 [m]
  TorricelliContainer c;
  double h0 = 0.12;                                   // [m] initial fill
  Eigen::Vector2d fv = Eigen::Vector2d::Zero(), fc = Eigen::Vector2d::Zero();
  double g = 9.81;
  Eigen::Vector2d q0 = Eigen::Vector2d::Zero(), qd0 = Eigen::Vector2d::Zero();
};

struct PlanarArmTerms {
  Eigen::Matrix2d M;
  Eigen::Vector2d Cqd, grav;
};
// M, C qd and the gravity torques of the arm with fill h.
PlanarArmTerms pouring_arm_terms(const PouringArmParams& p, const Eigen::Vector2d& q, const Eigen::Vector2d& qd,
                                 double h);

class PouringArmModel : public AnalyticModel {
 public:
  PouringArmModel(std::string name, PouringArmParams p);
  const PouringArmParams& params() const { return p_; }

  const std::string& name() const override { return name_; }
  int dof() const override { return 2; }
  VecX q() const override { return x_.head<2>(); }
  VecX qd() const override { return x_.segment<2>(2); }
  std::vector<std::string> joint_names() const override { return {"joint1", "joint2"}; }
  bool floating_base() const override { return false; }
  Pose base_pose() const override { return {}; }
  Vec3 base_linear_velocity() const override { return Vec3::Zero(); }
  Vec3 base_angular_velocity() const override { return Vec3::Zero(); }
  void set_joint_torques(const VecX& tau) override;
  MassProperties composite() const override;
  Vec3 angular_momentum() const override;
  bool truth(std::string_view key, VecX& value) const override;

  int state_size() const override { return 5; }
  VecX state() const override { return x_; }
  void set_state(double t, const VecX& x) override { t_ = t; x_ = x; }
  void derivative(double t, const VecX& x, VecX& dx) const override;
  void declare_channels(Channels& channels) override;

  double cos_tilt(const VecX& x) const { return std::cos(x[0] + x[1]); }

 private:
  std::string name_;
  PouringArmParams p_;
  VecX x_;
  Eigen::Vector2d tau_ = Eigen::Vector2d::Zero();
};

std::unique_ptr<AnalyticModel> make_pouring_arm_model(const AnalyticSpec& spec, const SceneSpec& scene);

}  // namespace tvsim
