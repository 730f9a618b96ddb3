// "taylor_adaptive": the sampled controller around TaylorAdaptiveLaw (taylor_law.h).
//
// At each call (period h, zero-order hold): when the call falls in a new interval the
// estimates are re-based (taylor_law.h: exact Taylor shift, so the estimated functions are
// continuous); the torque is computed from the estimates at the local time s; the
// estimates then advance by one explicit Euler step of length h and are kept inside their
// projection sets (SmoothProjection::contain). The first interval starts at the first call.
// Intervals are counted in integers (interval_clock.h), so T must be a ratio a / b of the
// period with b <= 1000 (T = 5 periods, T = period / 2, ...): no reset is ever lost to
// round-off.
//
// Parameters (vectors take one number for all entries, or one per entry):
//   model            regressor model name (regressor.h), plus that model's own parameters
//                    (single_link: fv, fc, friction, friction_sign; two_link_payload: fv,
//                    fc, friction); friction = "adapted" adds the friction coefficients to
//                    phi as constant parameters (seed eq. 27): only their khat0 adapts
//   joints           plant joints driven (1-based), default all; must match the model's dof
//   offset, amplitude, frequency [Hz], phase   desired trajectory per joint (tracking.h)
//   p, r             polynomial terms of phi and d (defaults 2, 2)
//   T [s]            interval (0.002)
//   Kv [N m s/rad], Lambda [1/s]                 (n)
//   gamma            p numbers: adaptation gain of each khat_i (all m entries), or
//   khat<i>_gamma    m numbers for one order
//   gamma_d          r numbers, or lhat<j>_gamma n numbers
//   khat<i>, lhat<j> initial estimates (default 0; khat<i>_rho when a box is given)
//   khat<i>_rho, khat<i>_sigma, lhat<j>_rho, lhat<j>_sigma   projection boxes (none = free)
//   proj_q (4), proj_eps (0.1)                    smooth projection shape
//   K1, K2, K3       robustness U = K1 |Y1| + K2/2 |Y2| + K3 (defaults 0); or give
//   cp, cd           bounds of the p-th derivative of phi and the r-th of d: then
//                    K1 = cp T^p / p!, K2 = cp T^(p-1) / (p-1)!, K3 = cd T^r / r! (section 3)
//   switch           "sgn" (default) or "sat" with boundary [rad/s] (width on ev)
//   transient [s]    metrics start here (0.5)
// Channels: <ctl>.e<j> [rad], .ev<j> [rad/s], .tau<j> [N m], .U (.U<j> for n > 1) [N m],
//   estimated functions .<name> (model's names, e.g. Ihat [kg m^2]) and .<name>_rate,
//   .dhat (.dhat<j>) [N m], estimates .khat<i>_<k> [unit of parameter k / s^i], .lhat<j>_<a>
//   [N m/s^j] (k, a from 0).
// Metrics: tracking.h's, and <ctl>.U_peak [N m], <ctl>.resets, <ctl>.reset_jump_max (the
//   largest change of an estimated function across a reset; round-off by construction),
//   <ctl>.<name>_final: each estimated function at the last update (e.g. Ihat_final),
//   <ctl>.<name>_mean, _min, _max over the updates after the transient, and
//   <ctl>.Ihat_err_rms [kg m^2] (after the transient) when the model estimates one joint's
//   inertia and the plant knows it (truth "link<j>.I", or "I" of a one-joint plant).
// Identifiability (after the transient): G = sum over the updates of R^T R h, R = d tau / d theta
//   (TaylorAdaptiveLaw::regressor) over the adapted estimates (gain > 0), normalised to unit
//   diagonal (D^-1/2 G D^-1/2: scale-free); <ctl>.gram_cond is its condition number
//   lambda_max / lambda_min (capped at 1e16: numerically singular), <ctl>.gram_cond_no_friction
//   the same without the adapted friction coefficients, and <ctl>.<name>_vif the variance
//   inflation factor of each khat0 entry, 1 / (1 - R^2) with R^2 of its column regressed on all
//   the others (1: orthogonal to them; 1e16: a combination of them, not identifiable). The
//   channel <ctl>.gram_cond is the running value. With gram_memory > 0 [s] the same over the
//   estimator's memory (G_w = sum e^(-(t - t_k)/gram_memory) R_k^T R_k h): the medians over the
//   run of its condition number and VIFs, <ctl>.gram_cond_windowed and <ctl>.<name>_vif_windowed
//   (the estimates re-based each window and adapting fast, such as lhat0, behave as free
//   functions of time: only over their memory are they constants).
#pragma once

#include <memory>

#include "controllers/basic/tracking.h"
#include "controllers/manipulator/interval_clock.h"
#include "controllers/manipulator/taylor_law.h"
#include "tvsim/controller.h"

namespace tvsim {

class TaylorAdaptiveController : public Controller {
 public:
  // models: the regressor models this controller may name (parameter `model`).
  explicit TaylorAdaptiveController(std::shared_ptr<const RegressorRegistry> models) : models_(std::move(models)) {}
  void init(ControllerContext& ctx) override;
  void reset() override;
  void update(double t, Plant& plant) override;
  void finish(Metrics& m) override;

  // For tests and logs.
  const TaylorAdaptiveLaw& law() const { return *law_; }
  const VecX& theta() const { return theta_; }
  double interval_start() const { return clock_.interval_start(interval_); }  // [s] t0 of the current interval
  double reset_jump_max() const { return reset_jump_max_; }
  long resets() const { return resets_; }
  const TrackingStats& stats() const { return stats_; }
  const MatX& gram() const { return gram_; }                 // sum of R^T R h after the transient
  const std::vector<int>& adapted_entries() const { return adapted_; }

 private:
  std::shared_ptr<const RegressorRegistry> models_;
  std::string name_;
  JointSelection sel_;
  SineTrajectory traj_;
  std::unique_ptr<TaylorAdaptiveLaw> law_;
  VecX theta0_, theta_;
  double h_ = 0.0;        // [s] update period
  IntervalClock clock_;
  std::int64_t interval_ = 0;  // index of the current interval (0 = the first)
  long resets_ = 0;
  double reset_jump_max_ = 0.0;
  double U_peak_ = 0.0;
  std::string inertia_key_;  // plant truth of the estimated inertia ("" = none)
  double inertia_err_sq_ = 0.0;
  long inertia_err_n_ = 0;
  VecX phi_sum_, phi_min_, phi_max_;  // of the estimated functions after the transient
  long phi_n_ = 0;
  TaylorEval last_;
  // Identifiability: the Gram matrix of the law's regressor after the transient.
  MatX gram_, gram_w_;          // over the run; over the last gram_memory_ seconds (forgetting)
  long gram_n_ = 0;
  double gram_memory_ = 0.0;    // [s], 0 = no windowed Gram
  std::vector<double> cond_w_;  // windowed condition numbers, per update once the window is full
  std::vector<std::vector<double>> vif_w_;  // windowed VIF of each khat0 entry, per update
  std::vector<int> adapted_;    // theta entries with a gain > 0
  double gram_cond(const MatX& gram, bool with_friction) const;
  double vif(const MatX& gram, int entry) const;
  VecX phi_now_, phi_rate_now_, d_now_;
  TrackingStats stats_;
};

}  // namespace tvsim
