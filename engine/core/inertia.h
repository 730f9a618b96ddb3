// The one rule for a rigid body's inertia tensor, used wherever one enters tvsim (the
// scene reader, model import, sweeps, the analytic plants and the Bullet plants' mass
// changes), so that what one accepts the others accept.
//
// An inertia tensor I [kg m^2] about the centre of mass is valid when
//   - every entry is finite;
//   - it is symmetric: |I_ij - I_ji| <= kInertiaTolerance * max |I_kl|;
//   - it is positive definite: the smallest principal moment is > 0;
//   - its principal moments I1 <= I2 <= I3 satisfy the triangle inequality
//     I1 + I2 >= I3 - kInertiaTolerance * (I1 + I2 + I3), which every mass distribution
//     does (a planar body is the equality case).
// The relative tolerance kInertiaTolerance = 1e-9 lets round-off in tensors computed
// elsewhere (CAD exports, a rotated diagonal) through and nothing else.
#pragma once

#include <string>

#include "tvsim/types.h"

namespace tvsim {

inline constexpr double kInertiaTolerance = 1e-9;

struct InertiaCheck {
  bool ok = false;
  std::string why;               // when not ok: what is wrong, with the principal moments
  Vec3 moments = Vec3::Zero();   // principal moments, ascending [kg m^2] (when symmetric and finite)
};

InertiaCheck check_inertia(const Mat3& I);

}  // namespace tvsim
