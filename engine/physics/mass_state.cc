#include "engine/physics/mass_state.h"

#include "tvsim/attitude.h"

namespace tvsim {

namespace {

// Inertia about the body's centre of mass, world axes.
Mat3 body_inertia(const BodyMass& b, const Mat3& R) { return R * b.moments.asDiagonal() * R.transpose(); }

// Inertia of a point mass m at offset d about the origin of d: m (|d|^2 1 - d d^T).
Mat3 point_inertia(double m, const Vec3& d) { return m * (d.squaredNorm() * Mat3::Identity() - d * d.transpose()); }

}  // namespace

MassProperties composite_world(const std::vector<BodyMass>& m, const TreeKinematics& k) {
  MassProperties out;
  Vec3 mc = Vec3::Zero();
  for (size_t b = 0; b < m.size(); ++b) {
    out.mass += m[b].mass;
    mc += m[b].mass * k.p[b];
  }
  out.com = out.mass > 0.0 ? Vec3(mc / out.mass) : Vec3::Zero();
  for (size_t b = 0; b < m.size(); ++b)
    out.inertia += body_inertia(m[b], k.R[b]) + point_inertia(m[b].mass, k.p[b] - out.com);
  return out;
}

Vec3 linear_momentum(const std::vector<BodyMass>& m, const TreeKinematics& k) {
  Vec3 P = Vec3::Zero();
  for (size_t b = 0; b < m.size(); ++b) P += m[b].mass * k.v[b];
  return P;
}

Vec3 angular_momentum(const std::vector<BodyMass>& m, const TreeKinematics& k, const Vec3& about) {
  Vec3 H = Vec3::Zero();
  for (size_t b = 0; b < m.size(); ++b)
    H += m[b].mass * (k.p[b] - about).cross(k.v[b]) +
         k.R[b] * (m[b].moments.asDiagonal() * (k.R[b].transpose() * k.w[b]));
  return H;
}

double kinetic_energy(const std::vector<BodyMass>& m, const TreeKinematics& k) {
  double T = 0.0;
  for (size_t b = 0; b < m.size(); ++b) {
    const Vec3 wb = k.R[b].transpose() * k.w[b];
    T += 0.5 * m[b].mass * k.v[b].squaredNorm() + 0.5 * wb.dot(m[b].moments.asDiagonal() * wb);
  }
  return T;
}

// I = sum J_b + m_b (|d|^2 1 - d d^T), d = p_b - c, J_b = R_b diag R_b^T:
// dJ_b/dt = [w_b]x J_b - J_b [w_b]x, and the point part's rate follows from dd = v_b - v_c.
Mat3 composite_inertia_rate_world(const std::vector<BodyMass>& m, const TreeKinematics& k) {
  double M = 0.0;
  Vec3 mc = Vec3::Zero(), mv = Vec3::Zero();
  for (size_t b = 0; b < m.size(); ++b) {
    M += m[b].mass;
    mc += m[b].mass * k.p[b];
    mv += m[b].mass * k.v[b];
  }
  if (!(M > 0.0)) return Mat3::Zero();
  const Vec3 c = mc / M, vc = mv / M;
  Mat3 dI = Mat3::Zero();
  for (size_t b = 0; b < m.size(); ++b) {
    const Mat3 J = body_inertia(m[b], k.R[b]);
    const Mat3 W = attitude::skew(k.w[b]);
    const Vec3 d = k.p[b] - c, dd = k.v[b] - vc;
    dI += W * J - J * W +
          m[b].mass * (2.0 * d.dot(dd) * Mat3::Identity() - dd * d.transpose() - d * dd.transpose());
  }
  return dI;
}

}  // namespace tvsim
