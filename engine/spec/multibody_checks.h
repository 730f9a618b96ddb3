// Checks of a multibody that hold however it arrives: written in a scene, imported from a
// URDF or MJCF file (in a scene or as a bare model), or built in code. The scene reader
// and the importers call them with the line of the file at fault; the physics builder
// calls them again on what it is given, so no way around them reaches the first step.
#pragma once

#include <string>

#include "engine/spec/spec.h"

namespace tvsim {

// Refuses (InputError at `at`, naming `element`) a multibody with more than
// kMaxJointDofs joint degrees of freedom.
void check_joint_dofs(const MultibodySpec& mb, const SourceLoc& at, const std::string& element);

// The composite mass [kg], centre of mass [m] and inertia about it [kg m^2] of the whole
// tree at its initial configuration, world axes; every entry finite (each body's own
// numbers may be finite while their sums overflow: two links of 1e308 kg).
// `failed` names the body (-1 the base, k link k) at which a sum first stopped being
// finite, or is -2 when all are finite.
struct CompositeCheck {
  MassProperties total;
  int failed = -2;
  std::string why;  // what was not finite, "" when all are
};
CompositeCheck composite_at_start(const MultibodySpec& mb);

// composite_at_start, refused at the failing body's <inertial> (else the multibody's
// line) when a sum is not finite.
void check_composite_finite(const MultibodySpec& mb);

}  // namespace tvsim
