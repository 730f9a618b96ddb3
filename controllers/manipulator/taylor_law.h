// The Taylor-series adaptive law of seed 001 (section 4, eqs. (10)-(17); docs/math.md section 5)
// for n joints, as a pure function of time, state and estimates, so that a sampled
// controller (taylor_adaptive.cc) and a continuous-time test integrate the same law.
//
// On the interval [t0, t0 + T], s = t - t0, the parameters and the disturbance are
//   phi(t) = sum_{i<p} k_i s^i + residue,   d(t) = sum_{j<r} l_j s^j + residue.
// With e = q - q_d, ev = e_dot + Lambda e, qr_dot = qd_d - Lambda e, qr_ddot = qdd_d - Lambda e_dot:
//   tau = known(q, qd, qr_dot) - Kv ev + Y1 khat_0 + sum_{i=1}^{p-1} W_i khat_i
//         - sum_{j<r} lhat_j s^j - U .* sw(ev),
//   W_i = s^i Y1(q, qd, qr_dot, qr_ddot) + i s^(i-1) 1/2 Y2(q, qd + qr_dot),
//   U_a = K1(s) |Y1_a|_1 + K2(s)/2 |Y2_a(q, qd + qr_dot)|_1 + K3_a(s)   (row a of each regressor;
//         K1(s) >= |residue of phi|, K2(s) >= |its rate|, K3_a(s) >= |residue of d_a| at s),
//   with the bounds of the seed's section 3 at s (eq. 10: |dphi| <= cp s^p / p!, |dphi_dot| <=
//   cp s^(p-1) / (p-1)!, |dd| <= cd s^r / r!), i.e. K1(s) = K1 (s/T)^p, K2(s) = K2 (s/T)^(p-1),
//   K3(s) = K3 (s/T)^r from their values K1, K2, K3 at s = T (ResidueBounds::WindowTime, the
//   default: U starts each window at 0), or held at their values at s = T over the whole window
//   (ResidueBounds::WindowEnd, the constant U of the seed's simulation, eq. 28),
//   sw = sgn, or sat(ev / boundary) (a boundary layer that trades exactness for smoothness),
//   khat_0' = Proj(khat_0, -G_0 Y1^T ev),  khat_i' = Proj(khat_i, -G_i W_i^T ev),
//   lhat_j' = Proj(lhat_j, +Gd_j s^j ev)   (smooth projection, projection.h).
// Lyapunov function (seed eq. 18): V = 1/2 ev^T M ev + sum_i 1/2 kt_i^T G_i^-1 kt_i
//   + sum_j 1/2 lt_j^T Gd_j^-1 lt_j (kt = khat - k, lt = lhat - l); inside an interval
//   Vdot <= -ev^T Kv ev when the residues are covered by U.
//
// Re-basing at a reset t0' = t0 + T (the rule tvsim uses; the seed leaves it open): the
// estimated polynomials are re-expanded about t0', the exact Taylor shift
//   khat_i' = sum_{m=i}^{p-1} C(m, i) khat_m T^(m-i)   (and the same for lhat_j),
// so the estimated phi(t), d(t) and all their derivatives are continuous at every reset
// (to round-off), and for parameters that are exactly polynomial of order < p the true
// coefficients shift by the same linear map. V may still jump at a reset: the estimate
// errors are mapped by that (non-orthogonal) matrix.
//
// Estimate vector theta = (khat_0, ..., khat_{p-1}, lhat_0, ..., lhat_{r-1}), khat_i of size
// m (the model's parameters), lhat_j of size n.
#pragma once

#include <memory>
#include <vector>

#include "controllers/manipulator/projection.h"
#include "controllers/manipulator/regressor.h"

namespace tvsim {

enum class SwitchKind { Sgn, Sat };
// Where the residue bounds of U are taken: at s = t - t0 (seed 001, eq. 10) or at s = T (eq. 28).
enum class ResidueBounds { WindowTime, WindowEnd };

struct TaylorSettings {
  int p = 2, r = 2;              // polynomial orders (terms) of phi and d
  double T = 0.002;              // [s] interval
  VecX Kv, Lambda;               // (n) diagonal gains [N m s/rad], [1/s]
  std::vector<VecX> gamma_k;     // p blocks of size m: diagonal of G_i
  std::vector<VecX> gamma_l;     // r blocks of size n: diagonal of Gd_j
  double K1 = 0.0, K2 = 0.0;     // robustness bounds at s = T (see above)
  VecX K3;                       // (n) [N m]
  ResidueBounds bounds = ResidueBounds::WindowTime;
  SwitchKind sw = SwitchKind::Sgn;
  double boundary = 0.0;         // [rad/s] Sat: width of the layer on ev
  std::vector<SmoothProjection> proj_k;  // p (default: unbounded)
  std::vector<SmoothProjection> proj_l;  // r
};

struct TaylorEval {
  VecX tau;        // joint torques [N m]
  VecX e, ev;      // tracking error [rad], reference velocity error [rad/s]
  VecX U;          // robustness gain per joint [N m]
  VecX theta_dot;  // estimate rates
};

class TaylorAdaptiveLaw {
 public:
  TaylorAdaptiveLaw(std::shared_ptr<const RegressorModel> model, TaylorSettings s);

  const TaylorSettings& settings() const { return s_; }
  const RegressorModel& model() const { return *model_; }
  int n() const { return n_; }
  int m() const { return m_; }
  int theta_size() const { return s_.p * m_ + s_.r * n_; }
  Eigen::Index k_offset(int i) const { return Eigen::Index(i) * m_; }
  Eigen::Index l_offset(int j) const { return Eigen::Index(s_.p) * m_ + Eigen::Index(j) * n_; }

  // The law at s = t - t0 [s] with desired q_d, qd_d, qdd_d.
  void eval(double s, const VecX& q, const VecX& qd, const VecX& q_des, const VecX& qd_des, const VecX& qdd_des,
            const VecX& theta, TaylorEval& out) const;

  // The law's regressor in the estimates: d tau / d theta (n x theta_size) at s, the columns
  // W_i of the khat_i and -s^j I of the lhat_j. Its Gram matrix over a run says which
  // estimates the run can tell apart (identifiability).
  MatX regressor(double s, const VecX& q, const VecX& qd, const VecX& q_des, const VecX& qd_des,
                 const VecX& qdd_des) const;

  // Taylor shift of the estimates by `shift` [s] (a reset, or several at once).
  void rebase(VecX& theta, double shift) const;
  // Pull every block back into P <= 1 after a finite integration step.
  void contain(VecX& theta) const;

  VecX phi_hat(double s, const VecX& theta) const;       // estimated phi(t)   (m)
  VecX phi_rate_hat(double s, const VecX& theta) const;  // estimated phidot(t) (m)
  VecX d_hat(double s, const VecX& theta) const;         // estimated d(t)     (n)
  // sum of 1/2 err^T G^-1 err over the blocks of theta_err = theta - theta_true.
  double estimate_energy(const VecX& theta_err) const;

 private:
  std::shared_ptr<const RegressorModel> model_;
  TaylorSettings s_;
  int n_, m_;
};

double binomial(int n, int k);

}  // namespace tvsim
