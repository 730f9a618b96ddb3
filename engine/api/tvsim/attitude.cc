#include "tvsim/attitude.h"

#include <algorithm>
#include <cmath>

namespace tvsim::attitude {

Mat3 skew(const Vec3& v) {
  Mat3 m;
  m << 0.0, -v.z(), v.y(),
       v.z(), 0.0, -v.x(),
       -v.y(), v.x(), 0.0;
  return m;
}

// ---------------------------------------------------------------- quaternion
Vec4 quat_to_wxyz(const Quat& q) { return Vec4(q.w(), q.x(), q.y(), q.z()); }

Quat quat_from_wxyz(const Vec4& v) { return Quat(v[0], v[1], v[2], v[3]).normalized(); }

namespace {
// Xi(q) = [ -qv^T ; q0 I + [qv]x ], so that q (x) (0, w) = Xi(q) w.
Mat43 xi(double q0, const Vec3& qv) {
  Mat43 g;
  g.row(0) = -qv.transpose();
  g.bottomRows<3>() = q0 * Mat3::Identity() + skew(qv);
  return g;
}
}  // namespace

Mat43 quat_kinematics(const Quat& q) { return 0.5 * xi(q.w(), q.vec()); }

Mat34 quat_kinematics_inverse(const Quat& q) { return 2.0 * xi(q.w(), q.vec()).transpose(); }

Mat43 quat_kinematics_rate(const Vec4& qd) { return 0.5 * xi(qd[0], qd.tail<3>()); }

Vec4 quat_derivative(const Quat& q, const Vec3& w) { return quat_kinematics(q) * w; }

// ---------------------------------------------------------------- Gibbs
Vec3 gibbs_from_quat(const Quat& q) { return q.vec() / q.w(); }

Quat quat_from_gibbs(const Vec3& x) {
  const double n = 1.0 / std::sqrt(1.0 + x.squaredNorm());
  return Quat(n, n * x.x(), n * x.y(), n * x.z());
}

Mat3 gibbs_kinematics(const Vec3& x) {
  return 0.5 * (Mat3::Identity() + skew(x) + x * x.transpose());
}

Mat3 gibbs_kinematics_inverse(const Vec3& x) {
  return (2.0 / (1.0 + x.squaredNorm())) * (Mat3::Identity() - skew(x));
}

Mat3 gibbs_kinematics_rate(const Vec3& x, const Vec3& xd) {
  return 0.5 * (skew(xd) + xd * x.transpose() + x * xd.transpose());
}

// ---------------------------------------------------------------- MRP
Vec3 mrp_from_quat(const Quat& q) {
  const double s = q.w() < 0.0 ? -1.0 : 1.0;  // q and -q: take the one with q0 >= 0
  return (s * q.vec()) / (1.0 + s * q.w());
}

Quat quat_from_mrp(const Vec3& p) {
  const double p2 = p.squaredNorm();
  const double d = 1.0 / (1.0 + p2);
  const Vec3 v = 2.0 * d * p;
  return Quat((1.0 - p2) * d, v.x(), v.y(), v.z());
}

Vec3 mrp_shadow(const Vec3& p) { return -p / p.squaredNorm(); }

Vec3 mrp_switched(const Vec3& p) { return p.squaredNorm() > 1.0 ? mrp_shadow(p) : p; }

Mat3 mrp_kinematics(const Vec3& p) {
  return 0.25 * ((1.0 - p.squaredNorm()) * Mat3::Identity() + 2.0 * skew(p) + 2.0 * p * p.transpose());
}

Mat3 mrp_kinematics_inverse(const Vec3& p) {
  const double p2 = p.squaredNorm();
  const double d = 1.0 + p2;
  return (4.0 / (d * d)) * ((1.0 - p2) * Mat3::Identity() - 2.0 * skew(p) + 2.0 * p * p.transpose());
}

Mat3 mrp_kinematics_rate(const Vec3& p, const Vec3& pd) {
  return 0.25 * (-2.0 * p.dot(pd) * Mat3::Identity() + 2.0 * skew(pd) +
                 2.0 * (pd * p.transpose() + p * pd.transpose()));
}

// ---------------------------------------------------------------- DCM
Mat3 dcm_from_quat(const Quat& qin) {
  const Quat q = qin.normalized();
  const double q0 = q.w();
  const Vec3 v = q.vec();
  return (q0 * q0 - v.squaredNorm()) * Mat3::Identity() + 2.0 * v * v.transpose() + 2.0 * q0 * skew(v);
}

Quat quat_from_dcm(const Mat3& R) {
  // Shepperd: pick the largest of 4 q0^2, 4 q1^2, 4 q2^2, 4 q3^2 to divide by.
  const double tr = R.trace();
  const double c[4] = {tr, R(0, 0), R(1, 1), R(2, 2)};
  const int k = int(std::max_element(c, c + 4) - c);
  double w, x, y, z;
  if (k == 0) {
    const double s = 2.0 * std::sqrt(1.0 + tr);  // 4 q0
    w = 0.25 * s;
    x = (R(2, 1) - R(1, 2)) / s;
    y = (R(0, 2) - R(2, 0)) / s;
    z = (R(1, 0) - R(0, 1)) / s;
  } else if (k == 1) {
    const double s = 2.0 * std::sqrt(1.0 + 2.0 * R(0, 0) - tr);  // 4 q1
    w = (R(2, 1) - R(1, 2)) / s;
    x = 0.25 * s;
    y = (R(0, 1) + R(1, 0)) / s;
    z = (R(0, 2) + R(2, 0)) / s;
  } else if (k == 2) {
    const double s = 2.0 * std::sqrt(1.0 + 2.0 * R(1, 1) - tr);  // 4 q2
    w = (R(0, 2) - R(2, 0)) / s;
    x = (R(0, 1) + R(1, 0)) / s;
    y = 0.25 * s;
    z = (R(1, 2) + R(2, 1)) / s;
  } else {
    const double s = 2.0 * std::sqrt(1.0 + 2.0 * R(2, 2) - tr);  // 4 q3
    w = (R(1, 0) - R(0, 1)) / s;
    x = (R(0, 2) + R(2, 0)) / s;
    y = (R(1, 2) + R(2, 1)) / s;
    z = 0.25 * s;
  }
  Quat q(w, x, y, z);
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  return q;
}

Mat3 dcm_from_gibbs(const Vec3& x) {
  const double x2 = x.squaredNorm();
  return ((1.0 - x2) * Mat3::Identity() + 2.0 * x * x.transpose() + 2.0 * skew(x)) / (1.0 + x2);
}

Vec3 gibbs_from_dcm(const Mat3& R) { return gibbs_from_quat(quat_from_dcm(R)); }

Mat3 dcm_from_mrp(const Vec3& p) { return dcm_from_quat(quat_from_mrp(p)); }

Vec3 mrp_from_dcm(const Mat3& R) { return mrp_from_quat(quat_from_dcm(R)); }

// ---------------------------------------------------------------- Euler 3-2-1
Mat3 dcm_from_euler321(const Vec3& e) {
  const double cf = std::cos(e[0]), sf = std::sin(e[0]);
  const double ct = std::cos(e[1]), st = std::sin(e[1]);
  const double cp = std::cos(e[2]), sp = std::sin(e[2]);
  Mat3 R;  // Rz(psi) Ry(theta) Rx(phi)
  R << cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf,
       sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf,
       -st, ct * sf, ct * cf;
  return R;
}

Vec3 euler321_from_dcm(const Mat3& R) {
  const double st = std::clamp(-R(2, 0), -1.0, 1.0);
  return Vec3(std::atan2(R(2, 1), R(2, 2)), std::asin(st), std::atan2(R(1, 0), R(0, 0)));
}

Quat quat_from_euler321(const Vec3& e) {
  // Rz(psi) Ry(theta) Rx(phi) as a product of elementary quaternions.
  const Quat qz(std::cos(0.5 * e[2]), 0.0, 0.0, std::sin(0.5 * e[2]));
  const Quat qy(std::cos(0.5 * e[1]), 0.0, std::sin(0.5 * e[1]), 0.0);
  const Quat qx(std::cos(0.5 * e[0]), std::sin(0.5 * e[0]), 0.0, 0.0);
  return qz * qy * qx;
}

Vec3 euler321_from_quat(const Quat& q) { return euler321_from_dcm(dcm_from_quat(q)); }
Vec3 euler321_from_gibbs(const Vec3& x) { return euler321_from_dcm(dcm_from_gibbs(x)); }
Vec3 gibbs_from_euler321(const Vec3& e) { return gibbs_from_quat(quat_from_euler321(e)); }
Vec3 euler321_from_mrp(const Vec3& p) { return euler321_from_quat(quat_from_mrp(p)); }
Vec3 mrp_from_euler321(const Vec3& e) { return mrp_from_quat(quat_from_euler321(e)); }

Mat3 euler321_kinematics(const Vec3& e) {
  const double cf = std::cos(e[0]), sf = std::sin(e[0]);
  const double ct = std::cos(e[1]), st = std::sin(e[1]);
  Mat3 B;
  B << ct, sf * st, cf * st,
       0.0, cf * ct, -sf * ct,
       0.0, sf, cf;
  return B / ct;
}

Mat3 euler321_kinematics_inverse(const Vec3& e) {
  const double cf = std::cos(e[0]), sf = std::sin(e[0]);
  const double ct = std::cos(e[1]), st = std::sin(e[1]);
  Mat3 Bi;
  Bi << 1.0, 0.0, -st,
        0.0, cf, sf * ct,
        0.0, -sf, cf * ct;
  return Bi;
}

// ---------------------------------------------------------------- Gibbs <-> MRP
Vec3 mrp_from_gibbs(const Vec3& x) { return x / (1.0 + std::sqrt(1.0 + x.squaredNorm())); }

Vec3 gibbs_from_mrp(const Vec3& p) { return 2.0 * p / (1.0 - p.squaredNorm()); }

// ---------------------------------------------------------------- rotation vector
Vec3 rotvec_from_quat(const Quat& qin) {
  Quat q = qin.normalized();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();  // shortest rotation, angle in [0, pi]
  const double sn = q.vec().norm();
  if (sn < 1e-12) return 2.0 * q.vec() / q.w();  // first order, exact to round-off here
  const double angle = 2.0 * std::atan2(sn, q.w());
  return (angle / sn) * q.vec();
}

Quat quat_from_rotvec(const Vec3& r) {
  const double a = r.norm();
  if (a < 1e-12) return Quat(1.0, 0.5 * r.x(), 0.5 * r.y(), 0.5 * r.z()).normalized();
  const Vec3 v = (std::sin(0.5 * a) / a) * r;
  return Quat(std::cos(0.5 * a), v.x(), v.y(), v.z());
}

double angle_between(const Quat& a, const Quat& b) {
  return rotvec_from_quat(a.conjugate() * b).norm();
}

}  // namespace tvsim::attitude
