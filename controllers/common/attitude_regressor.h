// Attitude dynamics in kinematic coordinates and their inertia regressor (docs/math.md
// sections 2-3, seed 000).
//
// With x a three-parameter attitude (Gibbs vector or MRP), xdot = J(x) w_B and a body of
// inertia H (body axes), tau = H wdot + w x (H w) becomes, with F = J^-T tau,
//   H* xddot + C* xdot = F,   H* = J^-T H J^-1,
//   C* = -H* Jdot J^-1 - J^-T [H w]x J^-1           (Hdot* - 2 C* is skew for constant H)
// and the regressor, linear in a = (H11, H12, H13, H22, H23, H33),
//   Y(x, xdot, xr_dot, xr_ddot) a = H* xr_ddot + C* xr_dot,
//   Y = J^-T ( Psi(u) - Psi(wv) + [z]x Psi(w) ),
//   u = J^-1 xr_ddot,  z = J^-1 xr_dot,  wv = J^-1 Jdot J^-1 xr_dot,  Psi(y) a = H y.
#pragma once

#include <Eigen/Core>

#include "tvsim/types.h"

namespace tvsim::attitude {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat36 = Eigen::Matrix<double, 3, 6>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

enum class Representation { Gibbs, Mrp };

// a = (H11, H12, H13, H22, H23, H33) of a symmetric H, and back.
Vec6 inertia_to_params(const Mat3& H);
Mat3 params_to_inertia(const Vec6& a);

// Psi(y) with Psi(y) a = H y.
Mat36 inertia_regressor(const Vec3& y);

// The attitude in kinematic coordinates at one instant: x, xdot = J w, J, J^-1, Jdot.
struct KinematicState {
  Representation rep = Representation::Gibbs;
  Vec3 x = Vec3::Zero();      // Gibbs vector or MRP [-]
  Vec3 xdot = Vec3::Zero();   // [1/s]
  Vec3 w = Vec3::Zero();      // w_B [rad/s], body axes
  Mat3 J = Mat3::Identity(), Jinv = Mat3::Identity(), Jdot = Mat3::Zero();
};

// From x (in the chosen representation) and body rates.
KinematicState kinematic_state(Representation rep, const Vec3& x, const Vec3& w_body);
// x, J, J^-1, Jdot of a given x (no rates): J(x) only.
Mat3 kinematics(Representation rep, const Vec3& x);
Mat3 kinematics_inverse(Representation rep, const Vec3& x);
Mat3 kinematics_rate(Representation rep, const Vec3& x, const Vec3& xdot);
Quat quat_from_params(Representation rep, const Vec3& x);
// The representation of q; for MRP, the set (p or its shadow) closest to `near`.
Vec3 params_from_quat(Representation rep, const Quat& q, const Vec3& near = Vec3::Zero());

// H* and C* from matrices (the reference the regressor is tested against).
Mat3 h_star(const KinematicState& k, const Mat3& H);
Mat3 c_star(const KinematicState& k, const Mat3& H);

// Y with Y a = H* xr_ddot + C* xr_dot.
Mat36 attitude_regressor(const KinematicState& k, const Vec3& xr_dot, const Vec3& xr_ddot);

}  // namespace tvsim::attitude
