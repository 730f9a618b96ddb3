// Smooth projection of Pomet and Praly (seed 001, eqs. (12)-(14)) onto a box
// |k_j - rho_j| <= sigma_j, made smooth by a q-norm:
//   P(k)  = (sum_j |(k_j - rho_j) / sigma_j|^q - 1) / eps,   q >= 2, 0 < eps < 1
//   Proj(k, y) = y                                         where P(k) <= 0 or dP^T y <= 0
//              = y - P(k) G dP dP^T y / (dP^T G dP)         otherwise
// with G the (diagonal, positive) adaptation gain of y = G (...); G = I is the seed's form.
// Weighting by G keeps the two properties of eq. (14) for any diagonal gain:
//  - invariance: dP^T Proj = (1 - P) dP^T y <= 0 on P >= 1, so in continuous time the
//    estimate never leaves P(k) <= 1, i.e. sum_j |(k_j - rho_j)/sigma_j|^q <= 1 + eps and
//    each |k_j - rho_j| <= sigma_j (1 + eps)^(1/q);
//  - no harm to the Lyapunov function: with the true value in P <= 0, convexity gives
//    (k - k_true)^T dP >= P(k) > 0, so (k - k_true)^T G^-1 (Proj - y) <= 0.
// A sampled controller integrates the estimates with steps of finite size, which can
// overshoot P = 1 by O(step); contain() pulls such a point back radially (in the q-norm)
// onto P = 1, so the bound above holds at every sample.
#pragma once

#include "tvsim/types.h"

namespace tvsim {

class SmoothProjection {
 public:
  SmoothProjection() = default;  // unbounded: Proj(k, y) = y
  SmoothProjection(VecX rho, VecX sigma, double q, double eps);

  bool bounded() const { return bounded_; }
  double P(const VecX& k) const;
  VecX gradient(const VecX& k) const;
  VecX apply(const VecX& k, const VecX& y, const VecX& gain) const;  // gain: diagonal of G
  void contain(VecX& k) const;
  const VecX& rho() const { return rho_; }
  const VecX& sigma() const { return sigma_; }
  double q() const { return q_; }
  double eps() const { return eps_; }

 private:
  bool bounded_ = false;
  VecX rho_, sigma_;
  double q_ = 2.0, eps_ = 0.1;
};

}  // namespace tvsim
