// Smooth projection of Pomet and Praly (seed 001, eqs. (12)-(14)) onto a box
// |k_j - rho_j| <= sigma_j, made smooth by a q-norm:
//   P(k)  = (sum_j |(k_j - rho_j) / sigma_j|^q - 1) / eps,   q >= 2, 0 < eps < 1
//   Proj(k, y) = y                                         where P(k) <= 0 or dP^T y <= 0
//              = y - P(k) G dP dP^T y / (dP^T G dP)         otherwise
// with G the (diagonal, positive) adaptation gain of y = G (...).
//
// Why the correction is weighted by G (and not y - P(k) dP dP^T y / |dP|^2, the form with
// G = I that the seed prints): the projection enters the Lyapunov function through
// kt^T G^-1 (Proj - y), kt = k - k_true. Weighted, that term is
//   -P(k) (kt^T dP) (dP^T y) / (dP^T G dP) <= 0,
// because dP^T y > 0 where the correction acts and, the truth lying in P <= 0, convexity
// of P gives kt^T dP >= P(k) - P(k_true) > 0. Unweighted it is
// -P(k) (kt^T G^-1 dP) (dP^T y) / |dP|^2, and G^-1 dP is not along dP unless the block's
// gains are all equal, so for a block of several parameters with unequal gains it can be
// positive: the projection would feed V (tests/unit/taylor_projection_test.cc finds such
// points). For a scalar block, or equal gains, the two forms are the same. Both keep the
// set invariant: dP^T Proj = (1 - P) dP^T y <= 0 on P >= 1, so in continuous time the
// estimate never leaves P(k) <= 1, i.e. sum_j |(k_j - rho_j)/sigma_j|^q <= 1 + eps and each
// |k_j - rho_j| <= sigma_j (1 + eps)^(1/q).
// A sampled controller integrates the estimates with steps of finite size, which can
// overshoot P = 1 by O(step); contain() pulls such a point back radially (in the q-norm)
// onto P = 1, so the bound above holds at every sample. A zero gain entry (a frozen
// estimate) takes no part: it has no component in G dP.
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
