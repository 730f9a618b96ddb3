// Joint-space quantities of a Bullet plant, measured from Bullet's own forward dynamics
// (so they hold for any tree, with every load, friction and effector of the scene):
//   M      the mass matrix of the actuated joints (n x n, column-major), with the joints
//          that are not actuated moving as their effectors and loads make them (a
//          prescribed slider is then part of M: the single link's I(t));
//   bias   everything else, so that M qdd + bias = tau for the actuated joints' torques tau
//          (Coriolis, gravity, friction, loads such as a disturbance or a constant u2);
//   friction  per actuated joint, viscous qd + coulomb sgn(qd) [N m or N];
//   link<k>.I, link<k>.d  (k = 1..n, the actuated joint's number) what joint k sees when
//          every other actuated joint keeps its held torque: I_k qdd_k = u_k + d_k with
//          u_k = tau_k - friction_k, I_k = 1 / (M^-1)_kk. For the seed's two-link arm these
//          are eqs. (34)-(35) exactly (eliminating qdd2 is what M^-1 does).
// How: accelerations are affine in the joint torques, a(tau) = M^-1 (tau - bias); n + 2
// forward-dynamics evaluations at the current state (held torques, zero, unit torques)
// give M^-1, bias and the held accelerations. The plant's state and commands are restored.
// Contact forces (Bullet's constraint solver) are not part of the forward dynamics and so
// not part of bias.
#pragma once

#include <string_view>

#include "tvsim/types.h"

namespace tvsim {

class BulletPlant;

struct JointSpaceDynamics {
  MatX M, Minv;  // n x n
  VecX bias;     // n
  VecX qdd;      // n, accelerations with the held torques
  VecX tau;      // n, the held torques
  VecX friction; // n
};

JointSpaceDynamics joint_space_dynamics(BulletPlant& plant);

// The keys above; false for any other key (without touching the plant).
bool joint_space_truth(BulletPlant& plant, std::string_view key, VecX& value);

}  // namespace tvsim
