// Seed 001, section 5, eq. (21): one link whose inertia and disturbance vary in time,
//   I(t) qdd + Idot(t) qd + fc sgn(qd) + fv qd = tau + d(t),
//   I(t) = I0 + I1 sin(w_I t) + sum_k I_poly_k t^k,   d(t) = d0 sin(w_d t) + sum_k d_poly_k t^k.
// The form d(I qd)/dt = tau + ... is what a point mass sliding radially along the link
// gives. Defaults are the seed's: I0 = 3, I1 = 1.5 kg m^2, w_I = 4 pi rad/s, d0 = 120 N m,
// w_d = 3 pi rad/s, fv = 0.01 N m s, fc = 3 N m. The polynomial terms (default none) let a
// test give the plant parameters that are exactly polynomial in time.
//
// Parameters: I0, I1, w_I, I_phase, I_poly, d0, w_d, d_phase, d_poly, fv, fc, q0, qd0.
// State x = (q [rad], qd [rad/s]). Truth keys: "I" [kg m^2], "Idot" [kg m^2/s],
// "d" [N m], and for oracles "M" (1x1) and "bias" (Idot qd + friction - d), so that
// M qdd + bias = tau.
#pragma once

#include <cmath>
#include <memory>
#include <string>

#include "engine/analytic/model.h"

namespace tvsim {

struct SingleLinkParams {
  double I0 = 3.0, I1 = 1.5, w_I = 4.0 * M_PI, I_phase = 0.0;  // [kg m^2], [rad/s], [rad]
  VecX I_poly;                                                  // [kg m^2 / s^k]
  double d0 = 120.0, w_d = 3.0 * M_PI, d_phase = 0.0;           // [N m], [rad/s], [rad]
  VecX d_poly;                                                  // [N m / s^k]
  double fv = 0.01;                                             // [N m s/rad]
  double fc = 3.0;                                              // [N m]
  double q0 = 0.0, qd0 = 0.0;                                   // [rad], [rad/s]

  double inertia(double t) const;       // I(t) [kg m^2]
  double inertia_rate(double t) const;  // Idot(t) [kg m^2/s]
  double disturbance(double t) const;   // d(t) [N m]
};

class SingleLinkModel : public AnalyticModel {
 public:
  SingleLinkModel(std::string name, SingleLinkParams p);

  const SingleLinkParams& params() const { return p_; }

  // Plant
  const std::string& name() const override { return name_; }
  int dof() const override { return 1; }
  VecX q() const override { return VecX::Constant(1, x_[0]); }
  VecX qd() const override { return VecX::Constant(1, x_[1]); }
  std::vector<std::string> joint_names() const override { return {"joint1"}; }
  bool floating_base() const override { return false; }
  Pose base_pose() const override { return {}; }
  Vec3 base_linear_velocity() const override { return Vec3::Zero(); }
  Vec3 base_angular_velocity() const override { return Vec3::Zero(); }
  void set_joint_torques(const VecX& tau) override;
  MassProperties composite() const override;
  Vec3 angular_momentum() const override;  // (0, 0, I(t) qd) about the joint axis
  bool truth(std::string_view key, VecX& value) const override;

  // AnalyticModel
  int state_size() const override { return 2; }
  VecX state() const override { return x_; }
  void set_state(double t, const VecX& x) override { t_ = t; x_ = x; }
  void derivative(double t, const VecX& x, VecX& dx) const override;
  void declare_channels(Channels& channels) override;

  double tau() const { return tau_; }

 private:
  std::string name_;
  SingleLinkParams p_;
  VecX x_;
  double tau_ = 0.0;  // held joint torque [N m]
};

std::unique_ptr<AnalyticModel> make_single_link_model(const AnalyticSpec& spec, const SceneSpec& scene);

}  // namespace tvsim
