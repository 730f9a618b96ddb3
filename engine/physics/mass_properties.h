// Principal axes of a symmetric inertia tensor, for Bullet's diagonal link inertias.
#pragma once

#include <string>

#include "tvsim/types.h"

namespace tvsim {

struct PrincipalAxes {
  Vec3 moments = Vec3::Zero();  // [kg m^2] principal moments
  Mat3 R = Mat3::Identity();    // columns: principal axes in the input frame; det = +1
};

// I = R diag(moments) R^T. A diagonal I keeps R = identity (no axis permutation). Returns
// false (with the reason) when I breaks the rule of engine/core/inertia.h.
bool principal_axes(const Mat3& I, PrincipalAxes& out, std::string* why = nullptr);

}  // namespace tvsim
