#include "controllers/common/attitude_regressor.h"

#include "tvsim/attitude.h"

namespace tvsim::attitude {

Vec6 inertia_to_params(const Mat3& H) {
  Vec6 a;
  a << H(0, 0), H(0, 1), H(0, 2), H(1, 1), H(1, 2), H(2, 2);
  return a;
}

Mat3 params_to_inertia(const Vec6& a) {
  Mat3 H;
  H << a[0], a[1], a[2], a[1], a[3], a[4], a[2], a[4], a[5];
  return H;
}

Mat36 inertia_regressor(const Vec3& y) {
  Mat36 P;
  P << y[0], y[1], y[2], 0.0, 0.0, 0.0,
       0.0, y[0], 0.0, y[1], y[2], 0.0,
       0.0, 0.0, y[0], 0.0, y[1], y[2];
  return P;
}

Mat3 kinematics(Representation rep, const Vec3& x) {
  return rep == Representation::Gibbs ? gibbs_kinematics(x) : mrp_kinematics(x);
}

Mat3 kinematics_inverse(Representation rep, const Vec3& x) {
  return rep == Representation::Gibbs ? gibbs_kinematics_inverse(x) : mrp_kinematics_inverse(x);
}

Mat3 kinematics_rate(Representation rep, const Vec3& x, const Vec3& xdot) {
  return rep == Representation::Gibbs ? gibbs_kinematics_rate(x, xdot) : mrp_kinematics_rate(x, xdot);
}

Quat quat_from_params(Representation rep, const Vec3& x) {
  return rep == Representation::Gibbs ? quat_from_gibbs(x) : quat_from_mrp(x);
}

Vec3 params_from_quat(Representation rep, const Quat& q, const Vec3& near) {
  if (rep == Representation::Gibbs) return gibbs_from_quat(q);
  const Vec3 p = mrp_from_quat(q);  // |p| <= 1
  if (p.squaredNorm() < 1e-300) return p;
  const Vec3 ps = mrp_shadow(p);
  return (ps - near).squaredNorm() < (p - near).squaredNorm() ? ps : p;
}

KinematicState kinematic_state(Representation rep, const Vec3& x, const Vec3& w_body) {
  KinematicState k;
  k.rep = rep;
  k.x = x;
  k.w = w_body;
  k.J = kinematics(rep, x);
  k.Jinv = kinematics_inverse(rep, x);
  k.xdot = k.J * w_body;
  k.Jdot = kinematics_rate(rep, x, k.xdot);
  return k;
}

Mat3 h_star(const KinematicState& k, const Mat3& H) { return k.Jinv.transpose() * H * k.Jinv; }

Mat3 c_star(const KinematicState& k, const Mat3& H) {
  const Mat3 Hs = h_star(k, H);
  return -Hs * k.Jdot * k.Jinv - k.Jinv.transpose() * skew(H * k.w) * k.Jinv;
}

Mat36 attitude_regressor(const KinematicState& k, const Vec3& xr_dot, const Vec3& xr_ddot) {
  const Vec3 u = k.Jinv * xr_ddot;
  const Vec3 z = k.Jinv * xr_dot;
  const Vec3 wv = k.Jinv * (k.Jdot * z);
  return k.Jinv.transpose() * (inertia_regressor(u) - inertia_regressor(wv) + skew(z) * inertia_regressor(k.w));
}

}  // namespace tvsim::attitude
