// Attitude representations, their conversions and kinematics (docs/math.md, section 1).
// Free functions with no state: call them anywhere.
//
// Frames (Drake-style names): every attitude here describes a body frame B relative to a
// parent frame N (the world). The quaternion q and the DCM R are parent_R_body:
// v_N = R v_B. Body rates w_B are B's angular velocity in N, expressed in B [rad/s].
// Quaternions are Hamilton (i j = k), scalar first in files (Eigen stores x, y, z, w);
// their kinematics is qdot = 1/2 q (x) (0, w_B).
//
//   Gibbs vector (classical Rodrigues parameters)  x = qv / q0 = e tan(theta/2)   (singular at pi)
//   Modified Rodrigues parameters                  p = qv / (1 + q0) = e tan(theta/4)
//       (singular at 2 pi; the shadow set -p/|p|^2 describes the same attitude, and
//        switching to it when |p| > 1 keeps |p| <= 1)
//   Euler angles, sequence 3-2-1 (yaw psi about z, then pitch theta about the new y, then
//       roll phi about the newest x): R = Rz(psi) Ry(theta) Rx(phi), stored (phi, theta, psi)
//       (singular at theta = +-pi/2)
//   Rotation vector (axis times angle), theta in [0, pi]: the log map, used for errors.
//
// Kinematic matrices: xdot = J(x) w_B with J^-1 and Jdot = dJ/dt, for Gibbs, MRP and
// the quaternion (4x3, with the left inverse w_B = J^+ qdot for unit q).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "tvsim/export.h"
#include "tvsim/types.h"

namespace tvsim::attitude {

using Mat43 = Eigen::Matrix<double, 4, 3>;
using Mat34 = Eigen::Matrix<double, 3, 4>;

// [v]x with [v]x u = v cross u.
TVSIM_API Mat3 skew(const Vec3& v);

// ---- quaternion (Eigen Quat; w, x, y, z as a Vec4 where a vector is needed) ------------
TVSIM_API Vec4 quat_to_wxyz(const Quat& q);
TVSIM_API Quat quat_from_wxyz(const Vec4& wxyz);  // normalised
// qdot (w, x, y, z) = G(q) w_B, G = 1/2 [ -qv^T ; q0 I + [qv]x ]
TVSIM_API Mat43 quat_kinematics(const Quat& q);
// w_B = G^+ qdot with G^+ = 4 G^T (exact left inverse for |q| = 1: G^+ G = I)
TVSIM_API Mat34 quat_kinematics_inverse(const Quat& q);
// dG/dt = G(qdot) (G is linear in q); qdot given as (w, x, y, z)
TVSIM_API Mat43 quat_kinematics_rate(const Vec4& qdot_wxyz);
TVSIM_API Vec4 quat_derivative(const Quat& q, const Vec3& w_body);

// ---- Gibbs vector ----------------------------------------------------------------------
TVSIM_API Vec3 gibbs_from_quat(const Quat& q);  // independent of the sign of q; infinite at q0 = 0
TVSIM_API Quat quat_from_gibbs(const Vec3& x);  // q0 > 0
TVSIM_API Mat3 gibbs_kinematics(const Vec3& x);                           // 1/2 (I + [x]x + x x^T)
TVSIM_API Mat3 gibbs_kinematics_inverse(const Vec3& x);                   // 2 (I - [x]x) / (1 + x^T x)
TVSIM_API Mat3 gibbs_kinematics_rate(const Vec3& x, const Vec3& xdot);    // 1/2 ([xd]x + xd x^T + x xd^T)

// ---- modified Rodrigues parameters --------------------------------------------------------
TVSIM_API Vec3 mrp_from_quat(const Quat& q);       // the set with |p| <= 1 (uses q0 >= 0)
TVSIM_API Quat quat_from_mrp(const Vec3& p);
TVSIM_API Vec3 mrp_shadow(const Vec3& p);          // -p / |p|^2, the same attitude
TVSIM_API Vec3 mrp_switched(const Vec3& p);        // p if |p| <= 1, else its shadow
// J = 1/4 [ (1 - p^T p) I + 2 [p]x + 2 p p^T ]
TVSIM_API Mat3 mrp_kinematics(const Vec3& p);
// J^-1 = 4 / (1 + p^T p)^2 [ (1 - p^T p) I - 2 [p]x + 2 p p^T ]
TVSIM_API Mat3 mrp_kinematics_inverse(const Vec3& p);
// Jdot = 1/4 [ -2 (p^T pd) I + 2 [pd]x + 2 (pd p^T + p pd^T) ]
TVSIM_API Mat3 mrp_kinematics_rate(const Vec3& p, const Vec3& pdot);

// ---- direction cosine matrix (parent_R_body) ---------------------------------------------
TVSIM_API Mat3 dcm_from_quat(const Quat& q);
TVSIM_API Quat quat_from_dcm(const Mat3& R);       // Shepperd's branch choice, q0 >= 0
TVSIM_API Mat3 dcm_from_gibbs(const Vec3& x);      // Cayley: ((1 - x^T x) I + 2 x x^T + 2 [x]x) / (1 + x^T x)
TVSIM_API Vec3 gibbs_from_dcm(const Mat3& R);
TVSIM_API Mat3 dcm_from_mrp(const Vec3& p);
TVSIM_API Vec3 mrp_from_dcm(const Mat3& R);

// ---- Euler angles, 3-2-1 sequence (phi, theta, psi) = (roll, pitch, yaw) [rad] ------------
TVSIM_API Mat3 dcm_from_euler321(const Vec3& e);
TVSIM_API Vec3 euler321_from_dcm(const Mat3& R);   // theta in [-pi/2, pi/2], phi, psi in (-pi, pi]
TVSIM_API Quat quat_from_euler321(const Vec3& e);
TVSIM_API Vec3 euler321_from_quat(const Quat& q);
TVSIM_API Vec3 euler321_from_gibbs(const Vec3& x);
TVSIM_API Vec3 gibbs_from_euler321(const Vec3& e);
TVSIM_API Vec3 euler321_from_mrp(const Vec3& p);
TVSIM_API Vec3 mrp_from_euler321(const Vec3& e);
// edot = B(e) w_B, B = 1/cos(theta) [[c, s_phi s, c_phi s], [0, c_phi c, -s_phi c], [0, s_phi, c_phi]]
// with c, s of theta (singular at theta = +-pi/2)
TVSIM_API Mat3 euler321_kinematics(const Vec3& e);
TVSIM_API Mat3 euler321_kinematics_inverse(const Vec3& e);  // w_B = B^-1 edot

// ---- Gibbs <-> MRP directly ----------------------------------------------------------------
TVSIM_API Vec3 mrp_from_gibbs(const Vec3& x);      // p = x / (1 + sqrt(1 + x^T x))
TVSIM_API Vec3 gibbs_from_mrp(const Vec3& p);      // x = 2 p / (1 - p^T p)

// ---- rotation vector (log and exp maps) ----------------------------------------------------
TVSIM_API Vec3 rotvec_from_quat(const Quat& q);    // axis * angle, angle in [0, pi]
TVSIM_API Quat quat_from_rotvec(const Vec3& r);
// Rotation angle [rad] in [0, pi] between two attitudes.
TVSIM_API double angle_between(const Quat& a, const Quat& b);

}  // namespace tvsim::attitude
