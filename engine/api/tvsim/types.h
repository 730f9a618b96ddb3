// Math types shared by every part of tvsim and its plugins (Eigen, double precision).
// SI units, radians, quaternions (w, x, y, z in files; Eigen stores x, y, z, w),
// right-handed frames with z up unless a scene says otherwise.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace tvsim {

using Vec3 = Eigen::Vector3d;
using Vec4 = Eigen::Vector4d;
using Mat3 = Eigen::Matrix3d;
using VecX = Eigen::VectorXd;
using MatX = Eigen::MatrixXd;
using Quat = Eigen::Quaterniond;  // Hamilton, stored (x, y, z, w) by Eigen, written w,x,y,z in files

// The sign of v: -1, 0 or 1 (sgn(0) = 0, as in the papers' friction and switching laws).
inline double sgn(double v) { return double(v > 0.0) - double(v < 0.0); }

// A rigid transform: position of the frame's origin and its orientation, both in the parent.
struct Pose {
  Vec3 p = Vec3::Zero();        // [m]
  Quat q = Quat::Identity();    // parent_R_frame
  Vec3 apply(const Vec3& v) const { return p + q * v; }
  Pose operator*(const Pose& o) const { return {p + q * o.p, (q * o.q).normalized()}; }
  Pose inverse() const { Quat qi = q.conjugate(); return {-(qi * p), qi}; }
};

// Mass properties of one body: mass, centre of mass and inertia about the centre of mass.
struct MassProperties {
  double mass = 0.0;                 // [kg]
  Vec3 com = Vec3::Zero();           // [m] in the frame the owner names
  Mat3 inertia = Mat3::Zero();       // [kg m^2] about com, axes of that frame
};

}  // namespace tvsim
