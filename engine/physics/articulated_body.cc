#include "engine/physics/articulated_body.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

namespace tvsim {

namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;

Mat3 skew(const Vec3& a) {
  Mat3 m;
  m << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return m;
}

// Spatial cross products (angular; linear): motion x motion and motion x force.
Vec6 cross_motion(const Vec6& v, const Vec6& m) {
  Vec6 r;
  const Vec3 w = v.head<3>(), vo = v.tail<3>(), mw = m.head<3>(), mv = m.tail<3>();
  r.head<3>() = w.cross(mw);
  r.tail<3>() = w.cross(mv) + vo.cross(mw);
  return r;
}

Vec6 cross_force(const Vec6& v, const Vec6& f) {
  Vec6 r;
  const Vec3 w = v.head<3>(), vo = v.tail<3>(), n = f.head<3>(), fl = f.tail<3>();
  r.head<3>() = w.cross(n) + vo.cross(fl);
  r.tail<3>() = w.cross(fl);
  return r;
}

}  // namespace

bool ArticulatedBody::supports(const PlantModel& m) {
  for (const PlantLink& L : m.links)
    if (L.type == JointType::Spherical) return false;
  return true;
}

ArticulatedBody::ArticulatedBody(const PlantModel& m) : model_(m) {
  links_.resize(m.links.size());
  for (size_t i = 0; i < m.links.size(); ++i) {
    const PlantLink& L = m.links[i];
    Link& k = links_[i];
    k.parent = L.parent;
    k.kind = L.type == JointType::Revolute ? 1 : L.type == JointType::Prismatic ? 2 : 0;
    k.R0 = L.origin.q.normalized().toRotationMatrix();
    k.p0 = L.origin.p;
    k.axis = L.axis;
    k.qi = L.qi;
    k.dof = L.vi;
    k.armature = L.armature;
  }
  work_.resize(links_.size());
  bodies_.resize(links_.size() + 1);
}

void ArticulatedBody::set_masses(const PlantMasses& masses) {
  for (size_t b = 0; b < bodies_.size(); ++b) {
    Body& B = bodies_[b];
    B.m = masses.body[b].mass;
    B.com = masses.com[b];
    // The principal form, as Bullet holds it (its frames are the principal axes).
    B.I = masses.axes[b] * masses.body[b].moments.asDiagonal() * masses.axes[b].transpose();
  }
  base_axes_ = masses.axes[0];
}

void ArticulatedBody::spatial_inertia(const Body& b, const Mat3& R, const Vec3& p, Mat6& I, Vec3& c, Mat3& Ic) const {
  c = p + R * b.com;
  Ic.noalias() = R * b.I * R.transpose();
  const Mat3 cx = skew(c);
  // Ic - m [c]x [c]x = Ic + m (c.c E - c c')
  I.topLeftCorner<3, 3>() = Ic;
  I.topLeftCorner<3, 3>().noalias() -= b.m * c * c.transpose();
  I.topLeftCorner<3, 3>().diagonal().array() += b.m * c.squaredNorm();
  I.topRightCorner<3, 3>() = b.m * cx;
  I.bottomLeftCorner<3, 3>() = -b.m * cx;
  I.bottomRightCorner<3, 3>() = b.m * Mat3::Identity();
}

// I v of a rigid body from its parts: the momentum of its centre of mass and about it.
ArticulatedBody::Vec6 ArticulatedBody::body_momentum(double m, const Vec3& c, const Mat3& Ic, const Vec6& v) {
  const Vec3 w = v.head<3>();
  const Vec3 vc = v.tail<3>() + w.cross(c);
  Vec6 h;
  h.tail<3>() = m * vc;
  h.head<3>() = Ic * w + c.cross(h.tail<3>());
  return h;
}

void ArticulatedBody::accelerations(const double* y, const Pose& base_pose, const double* tau, const Vec3& base_force,
                                    const Vec3& base_torque, double* acc, const unsigned char* locked, double* force) {
  const PlantModel& pm = model_;
  const Vec3 g = pm.gravity;
  const int vj = pm.joint_rate_offset();
  Mat3 Rb;
  Vec3 pb, cb = Vec3::Zero(), w0 = Vec3::Zero(), vc0 = Vec3::Zero();
  Vec6 v0 = Vec6::Zero();
  if (pm.floating) {
    const Quat qB = Quat(y[3], y[4], y[5], y[6]).normalized();
    Rb = qB.toRotationMatrix() * base_axes_.transpose();  // world_R_L of the base's scene frame
    cb = Vec3(y[0], y[1], y[2]);
    pb = cb - Rb * bodies_[0].com;
    vc0 = Vec3(y[pm.nq], y[pm.nq + 1], y[pm.nq + 2]);
    w0 = Vec3(y[pm.nq + 3], y[pm.nq + 4], y[pm.nq + 5]);
    v0.head<3>() = w0;
    v0.tail<3>() = vc0 - w0.cross(cb);
    Vec3 c;
    Mat3 Ic;
    spatial_inertia(bodies_[0], Rb, pb, base_.IA, c, Ic);
    const Vec3 F = bodies_[0].m * g + base_force;
    Vec6 fext;
    fext.head<3>() = cb.cross(F) + base_torque;
    fext.tail<3>() = F;
    base_.pA = cross_force(v0, body_momentum(bodies_[0].m, c, Ic, v0)) - fext;
  } else {
    Rb = base_pose.q.toRotationMatrix();
    pb = base_pose.p;
  }
  // Outward: poses, velocities, velocity products, each body's inertia and bias force.
  for (size_t i = 0; i < links_.size(); ++i) {
    const Link& L = links_[i];
    Work& w = work_[i];
    const Mat3& Rp = L.parent < 0 ? Rb : work_[size_t(L.parent)].R;
    const Vec3& pp = L.parent < 0 ? pb : work_[size_t(L.parent)].p;
    const Vec6& vp = L.parent < 0 ? v0 : work_[size_t(L.parent)].v;
    const Mat3 Rj = Rp * L.R0;
    w.p = pp + Rp * L.p0;
    if (L.kind == 1) {
      w.R = Rj * Eigen::AngleAxisd(y[L.qi], L.axis).toRotationMatrix();
      const Vec3 a = Rj * L.axis;
      w.S.head<3>() = a;
      w.S.tail<3>() = w.p.cross(a);
    } else if (L.kind == 2) {
      w.R = Rj;
      const Vec3 a = Rj * L.axis;
      w.p += a * y[L.qi];
      w.S.head<3>().setZero();
      w.S.tail<3>() = a;
    } else {
      w.R = Rj;
      w.S.setZero();
    }
    w.locked = L.kind != 0 && locked != nullptr && locked[L.dof] != 0;
    if (L.kind != 0 && !w.locked) {
      const Vec6 vJ = w.S * y[vj + L.dof];
      w.v = vp + vJ;
      w.c = cross_motion(w.v, vJ);
    } else {
      w.v = vp;
      w.c.setZero();
    }
    const Body& B = bodies_[i + 1];
    Vec3 c;
    Mat3 Ic;
    spatial_inertia(B, w.R, w.p, w.IA, c, Ic);
    Vec6 fext;
    fext.head<3>() = c.cross(B.m * g);
    fext.tail<3>() = B.m * g;
    w.pA = cross_force(w.v, body_momentum(B.m, c, Ic, w.v)) - fext;
  }
  // Inward: articulated inertias and bias forces.
  for (size_t k = links_.size(); k-- > 0;) {
    const Link& L = links_[k];
    Work& w = work_[k];
    if (w.locked) {
      // Rigid for this pass: the whole subtree's inertia and bias go to the parent (c = 0
      // at qd = 0); the joint's force is found on the way out.
      w.pA0 = w.pA;
    } else if (L.kind != 0) {
      w.U.noalias() = w.IA * w.S;
      w.D = w.S.dot(w.U) + L.armature;
      w.u = tau[L.dof] - w.S.dot(w.pA);
      w.IA.noalias() -= (w.U / w.D) * w.U.transpose();
      w.pA.noalias() += w.IA * w.c;
      w.pA += w.U * (w.u / w.D);
    }
    if (L.parent >= 0) {
      work_[size_t(L.parent)].IA += w.IA;
      work_[size_t(L.parent)].pA += w.pA;
    } else if (pm.floating) {
      base_.IA += w.IA;
      base_.pA += w.pA;
    }
  }
  // Outward: accelerations.
  Vec6 a0 = Vec6::Zero();
  if (pm.floating) a0 = -base_.IA.ldlt().solve(base_.pA);
  for (size_t i = 0; i < links_.size(); ++i) {
    const Link& L = links_[i];
    Work& w = work_[i];
    const Vec6& ap = L.parent < 0 ? a0 : work_[size_t(L.parent)].a;
    w.a = ap + w.c;
    if (w.locked) {
      // The subtree's equation along the joint: tau + f = S' (I^A a + p^A).
      force[L.dof] = w.S.dot(w.IA * w.a + w.pA0) - tau[L.dof];
      acc[6 + L.dof] = 0.0;
    } else if (L.kind != 0) {
      const double qdd = (w.u - w.U.dot(w.a)) / w.D;
      w.a += w.S * qdd;
      acc[6 + L.dof] = qdd;
    }
  }
  if (pm.floating) {
    const Vec3 alpha = a0.head<3>();
    // The centre of mass's acceleration: the spatial acceleration's linear part moved to
    // the point, plus w x v of the point.
    const Vec3 ac = a0.tail<3>() + alpha.cross(cb) + w0.cross(vc0);
    for (int k = 0; k < 3; ++k) { acc[k] = alpha[k]; acc[3 + k] = ac[k]; }
  } else {
    for (int k = 0; k < 6; ++k) acc[k] = 0.0;
  }
}

}  // namespace tvsim
