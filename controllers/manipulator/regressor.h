// Regressor models for the manipulator controllers (seed 001, Property IV). A model states
// the structure of M(q, phi) qdd + C(q, qd, phi) qd + F(q, phidot) qd = tau + d(t) - known
// terms, linear in the m parameters phi of one interval:
//   Y1(q, qd, qr_dot, qr_ddot) phi = M(q, phi) qr_ddot + C(q, qd, phi) qr_dot
//   Y2(q, v) phidot               = F(q, phidot) v        (F = dM/dt at fixed q)
// and the torque the controller may compute exactly (friction with known coefficients).
// With M = sum_k phi_k M_k(q), column k of Y2(q, v) is M_k(q) v, and Mdot - 2C - F is
// skew-symmetric, so the Lyapunov argument of seed 001 eqs. (18)-(20) holds.
//
// To add a model: derive from RegressorModel and call register_regressor_model() before the
// scene is loaded (e.g. from a plugin's entry point); scenes name it by the controller
// parameter `model`.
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
};

// Factory: reads the model's own parameters from the controller's ParamMap.
using RegressorFactory = std::function<std::unique_ptr<RegressorModel>(const ParamMap& params)>;

void register_regressor_model(const std::string& name, RegressorFactory f);
// Throws InputError at the `model` parameter's line when the name is unknown.
std::unique_ptr<RegressorModel> make_regressor_model(const ParamMap& params);
std::vector<std::string> regressor_model_names();

// "single_link": seed 001 eq. (21), phi = I, Y1 = qr_ddot, Y2(q, v) = v; known torque
// fv qd + fc sgn(qr_dot) (parameters fv, fc; `friction_sign` = "qr" (default, seed eq. 25)
// or "q").
class SingleLinkRegressor : public RegressorModel {
 public:
  SingleLinkRegressor(double fv, double fc, bool sign_of_qr) : fv_(fv), fc_(fc), sign_of_qr_(sign_of_qr) {}
  int dof() const override { return 1; }
  int num_params() const override { return 1; }
  std::vector<std::string> param_names() const override { return {"Ihat"}; }
  std::vector<std::string> param_units() const override { return {"kg m^2"}; }
  MatX Y1(const VecX& q, const VecX& qd, const VecX& qr_dot, const VecX& qr_ddot) const override;
  MatX Y2(const VecX& q, const VecX& v) const override;
  VecX known_torque(const VecX& q, const VecX& qd, const VecX& qr_dot) const override;

 private:
  double fv_, fc_;
  bool sign_of_qr_;
};

// "two_link_payload": the seed's horizontal two-link arm with phi = (p1, p2, p3) free to
// vary in time (a payload): M = p1 M1 + p2 M2 + p3 M3(q2), M1 = [[1,0],[0,0]],
// M2 = [[0,1],[1,1]], M3 = [[2 c2, c2],[c2, 0]], C = p3 C3(q2, qd) with
// C3 = [[-qd2 s2, -(qd1 + qd2) s2], [qd1 s2, 0]]. Known torque: per-joint fv qd + fc sgn(qr_dot)
// (parameters fv, fc: one number or two).
class TwoLinkPayloadRegressor : public RegressorModel {
 public:
  TwoLinkPayloadRegressor(VecX fv, VecX fc) : fv_(std::move(fv)), fc_(std::move(fc)) {}
  int dof() const override { return 2; }
  int num_params() const override { return 3; }
  std::vector<std::string> param_names() const override { return {"p1hat", "p2hat", "p3hat"}; }
  std::vector<std::string> param_units() const override { return {"kg m^2", "kg m^2", "kg m^2"}; }
  MatX Y1(const VecX& q, const VecX& qd, const VecX& qr_dot, const VecX& qr_ddot) const override;
  MatX Y2(const VecX& q, const VecX& v) const override;
  VecX known_torque(const VecX& q, const VecX& qd, const VecX& qr_dot) const override;

 private:
  VecX fv_, fc_;
};

}  // namespace tvsim
