// A desired attitude x_d(t) (Gibbs vector or MRP) as a sum of sines per axis, with its
// analytic first and second derivatives:
//   x_d,i(t) = offset_i + sum_k amp_k,i sin(omega_k,i t + phase_k,i)
// Parameters (3 numbers per term, terms concatenated x y z, x y z, ...):
//   xd_offset (3), xd_amp (3 K), xd_omega [rad/s] (3 K), xd_phase [rad] (3 K).
// Defaults: docs/math.md's example x_d = (0.2 sin(0.5 t), 0.2 sin(0.3 t + 1), 0.1 cos(0.4 t)).
#pragma once

#include <vector>

#include "tvsim/types.h"

namespace tvsim {

class ParamMap;

struct DesiredAttitude {
  Vec3 offset = Vec3::Zero();
  std::vector<Vec3> amp, omega, phase;  // one entry per term

  Vec3 value(double t) const;
  Vec3 rate(double t) const;
  Vec3 accel(double t) const;

  static DesiredAttitude paper_example();
  static DesiredAttitude from_params(const ParamMap& p);
};

}  // namespace tvsim
