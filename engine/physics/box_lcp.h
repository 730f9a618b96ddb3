// The small box-constrained linear complementarity problem that joint stops and joint
// friction pose at an event (engine/physics/joint_events.h):
//
//   find x with lo <= x <= hi and w = W x + q such that for every i
//     x_i = lo_i  and  w_i >= 0,   or   x_i = hi_i  and  w_i <= 0,   or   lo_i < x_i < hi_i  and  w_i = 0,
//
// W symmetric positive definite (m x m, a block of the joint-space inverse inertia), lo_i
// in [-inf, 0], hi_i in [0, inf]. It is the optimality condition of the strictly convex
// quadratic program min 1/2 x'Wx + q'x over the box, so the solution is unique. Solved by
// a primal-dual active-set iteration (each iterate solves the free block exactly, so the
// answer is exact to round-off once the sets are right), with projected Gauss-Seidel to
// find the sets when the active-set iteration cycles.
#pragma once

#include "tvsim/types.h"

namespace tvsim {

struct BoxLcpResult {
  bool ok = false;      // the conditions hold to the tolerance
  int iterations = 0;
  double residual = 0;  // largest violation of the conditions (units of w)
};

BoxLcpResult solve_box_lcp(const MatX& W, const VecX& q, const VecX& lo, const VecX& hi, VecX& x);

}  // namespace tvsim
