// Regressor models for the manipulator controllers (seed 001, Property IV). A model states
// the structure of M(q, phi) qdd + C(q, qd, phi) qd + F(q, phidot) qd = tau + d(t) - known
// terms, linear in the m parameters phi of one interval:
//   Y1(q, qd, qr_dot, qr_ddot) phi = M(q, phi) qr_ddot + C(q, qd, phi) qr_dot
//   Y2(q, v) phidot               = F(q, phidot) v        (F = dM/dt at fixed q)
// and the torque the controller may compute exactly (friction with known coefficients).
// With M = sum_k phi_k M_k(q), column k of Y2(q, v) is M_k(q) v, and Mdot - 2C - F is
// skew-symmetric, so the Lyapunov argument of seed 001 eqs. (18)-(20) holds.
//
// Models are created by name from a RegressorRegistry that belongs to the controllers
// registered with it (register_manipulator_controllers), not to the process: two
// simulations in one process may use different sets. To add a model, derive from
// RegressorModel, add its factory to a registry (RegressorRegistry::with_builtin_models()
// then add()) and register taylor_adaptive with that registry
// (make_taylor_adaptive_controller(models), manipulator.h); scenes name it by the
// controller parameter `model`.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "tvsim/types.h"
#include "tvsim/params.h"

namespace tvsim {

class RegressorModel {
 public:
  virtual ~RegressorModel() = default;
  virtual int dof() const = 0;         // n, joints the model describes
  virtual int num_params() const = 0;  // m, size of phi
  // Names of phi's entries as estimated functions in logs, e.g. "Ihat", "p1hat".
  virtual std::vector<std::string> param_names() const = 0;
  // Units of phi's entries for logs (e.g. "kg m^2"); empty strings when unitless.
  virtual std::vector<std::string> param_units() const { return std::vector<std::string>(size_t(num_params())); }
  virtual MatX Y1(const VecX& q, const VecX& qd, const VecX& qr_dot, const VecX& qr_ddot) const = 0;  // n x m
  virtual MatX Y2(const VecX& q, const VecX& v) const = 0;                                            // n x m
  // Terms known exactly, added to the control (friction compensation).
  virtual VecX known_torque(const VecX& q, const VecX& qd, const VecX& qr_dot) const = 0;
  // Entries of phi that are constant in time (friction coefficients): the controller
  // estimates only their khat_0 and keeps their higher Taylor coefficients at 0.
  virtual std::vector<bool> constant_params() const { return std::vector<bool>(size_t(num_params()), false); }
};

// Joint friction fv_a qd_a + fc_a sgn(qr_dot_a) (or sgn(qd_a)) per joint, either known and
// compensated exactly (friction = "known", the default: parameters fv, fc) or estimated
// as constant parameters of the regressor, as the seed's eq. (27) does (friction =
// "adapted": 2n more entries of phi, fv_1..fv_n then fc_1..fc_n, with the Y1 columns
// e_a qd_a and e_a sgn(qr_dot_a), Y2 columns 0; their initial estimates are khat0's
// entries, so fv and fc are not given then). Compensating Coulomb friction with
// sgn(qr_dot) leaves the mismatch fc (sgn(qr_dot) - sgn(qd)) ev <= 0: no harm to V.
struct JointFriction {
  bool adapted = false;
  bool sign_of_qr = true;  // sgn(qr_dot) (seed eq. 25) or sgn(qd)
  VecX fv, fc;             // (n) known coefficients [N m s/rad], [N m] (friction = known)
  int num_params() const { return adapted ? 2 * int(fv.size()) : 0; }
  std::vector<std::string> names(const std::string& suffix_of_joint_1) const;
  std::vector<std::string> units() const;
  void fill_Y1(MatX& Y, int col0, const VecX& qd, const VecX& qr_dot) const;  // columns col0..col0+2n-1
  VecX known_torque(const VecX& qd, const VecX& qr_dot) const;
  // From the parameters friction, fv, fc, friction_sign of n joints.
  static JointFriction from_params(const ParamMap& pm, int n);
};

// Factory: reads the model's own parameters from the controller's ParamMap.
using RegressorFactory = std::function<std::unique_ptr<RegressorModel>(const ParamMap& params)>;

class RegressorRegistry {
 public:
  // The models that ship with tvsim: "single_link", "two_link_payload".
  static std::shared_ptr<RegressorRegistry> with_builtin_models();

  void add(const std::string& name, RegressorFactory f) { factories_[name] = std::move(f); }
  bool has(const std::string& name) const { return factories_.count(name) != 0; }
  std::vector<std::string> names() const;
  // The model named by the `model` parameter; an unknown name is an InputError at its line.
  std::unique_ptr<RegressorModel> make(const ParamMap& params) const;

 private:
  std::map<std::string, RegressorFactory> factories_;
};

// "single_link": seed 001 eq. (21), phi = I, Y1 = qr_ddot, Y2(q, v) = v; friction as in
// JointFriction (fv, fc, friction, friction_sign = "qr" (default, seed eq. 25) or "q"):
// with friction = "adapted", phi = (I, fv, fc).
class SingleLinkRegressor : public RegressorModel {
 public:
  SingleLinkRegressor(double fv, double fc, bool sign_of_qr);
  explicit SingleLinkRegressor(JointFriction friction) : fr_(std::move(friction)) {}
  int dof() const override { return 1; }
  int num_params() const override { return 1 + fr_.num_params(); }
  std::vector<std::string> param_names() const override;
  std::vector<std::string> param_units() const override;
  MatX Y1(const VecX& q, const VecX& qd, const VecX& qr_dot, const VecX& qr_ddot) const override;
  MatX Y2(const VecX& q, const VecX& v) const override;
  VecX known_torque(const VecX& q, const VecX& qd, const VecX& qr_dot) const override;
  std::vector<bool> constant_params() const override;

 private:
  JointFriction fr_;
};

// "two_link_payload": the seed's horizontal two-link arm with phi = (p1, p2, p3) free to
// vary in time (a payload): M = p1 M1 + p2 M2 + p3 M3(q2), M1 = [[1,0],[0,0]],
// M2 = [[0,1],[1,1]], M3 = [[2 c2, c2],[c2, 0]], C = p3 C3(q2, qd) with
// C3 = [[-qd2 s2, -(qd1 + qd2) s2], [qd1 s2, 0]]. Friction per joint as in JointFriction
// (fv, fc: one number or two; Coulomb with sgn(qr_dot)); with friction = "adapted",
// phi = (p1, p2, p3, fv1, fv2, fc1, fc2).
class TwoLinkPayloadRegressor : public RegressorModel {
 public:
  TwoLinkPayloadRegressor(VecX fv, VecX fc);
  explicit TwoLinkPayloadRegressor(JointFriction friction) : fr_(std::move(friction)) {}
  int dof() const override { return 2; }
  int num_params() const override { return 3 + fr_.num_params(); }
  std::vector<std::string> param_names() const override;
  std::vector<std::string> param_units() const override;
  MatX Y1(const VecX& q, const VecX& qd, const VecX& qr_dot, const VecX& qr_ddot) const override;
  MatX Y2(const VecX& q, const VecX& v) const override;
  VecX known_torque(const VecX& q, const VecX& qd, const VecX& qr_dot) const override;
  std::vector<bool> constant_params() const override;

 private:
  JointFriction fr_;
};

}  // namespace tvsim
