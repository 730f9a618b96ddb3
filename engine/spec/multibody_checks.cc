#include "engine/spec/multibody_checks.h"

#include <cmath>

#include "tvsim/error.h"

namespace tvsim {

void check_joint_dofs(const MultibodySpec& mb, const SourceLoc& at, const std::string& element) {
  // Bullet's multibody allocates a dense n x n matrix of scratch for its n joint degrees
  // of freedom when it is built (8 n^2 bytes: 800 MB for a 10,000-joint chain, before any
  // step); refuse what would take more than kMaxJointDofs (134 MB).
  const long dofs = mb.joint_dofs();
  if (dofs <= kMaxJointDofs) return;
  const double mb_at = 8e-6 * double(dofs) * double(dofs), mb_max = 8e-6 * double(kMaxJointDofs) * double(kMaxJointDofs);
  throw InputError(at, element,
                   "multibody '" + mb.name + "' has " + std::to_string(dofs) +
                       " joint degrees of freedom; Bullet's multibody keeps a dense " + std::to_string(dofs) + " x " +
                       std::to_string(dofs) + " scratch matrix (" + std::to_string(std::lround(mb_at)) +
                       " MB), tvsim takes at most " + std::to_string(kMaxJointDofs) + " per multibody (" +
                       std::to_string(std::lround(mb_max)) + " MB)");
}

namespace {

// The link frame's pose relative to its parent's at the joint's initial position.
Pose joint_pose(const JointSpec& j) {
  Pose m;
  switch (j.type) {
    case JointType::Revolute: m.q = Quat(Eigen::AngleAxisd(j.q0, j.axis.normalized())); break;
    case JointType::Prismatic: m.p = j.q0 * j.axis.normalized(); break;
    case JointType::Spherical: m.q = j.q0_spherical.normalized(); break;
    case JointType::Fixed: break;
  }
  return j.origin * m;
}

bool finite(const Vec3& v) { return v.allFinite(); }
bool finite(const Mat3& m) { return m.allFinite(); }

}  // namespace

CompositeCheck composite_at_start(const MultibodySpec& mb) {
  CompositeCheck out;
  const size_t n = mb.links.size();
  std::vector<Pose> X(n + 1);
  X[0] = mb.base_pose;
  for (size_t k = 0; k < n; ++k) {
    const LinkSpec& l = mb.links[k];
    const Pose& parent = l.parent < 0 ? X[0] : X[size_t(l.parent) + 1];
    X[k + 1] = parent * joint_pose(l.joint);
  }
  auto body = [&](size_t b) -> const InertialSpec& { return b == 0 ? mb.base_inertial : mb.links[b - 1].inertial; };
  // Mass and first moment, in the order of the tree (the first body at which a sum
  // overflows is the one reported).
  double M = 0.0;
  Vec3 first = Vec3::Zero();
  for (size_t b = 0; b <= n; ++b) {
    const InertialSpec& in = body(b);
    if (in.mass == 0.0) continue;
    M += in.mass;
    first += in.mass * X[b].apply(in.com);
    if (!std::isfinite(M) || !finite(first)) {
      out.failed = int(b) - 1;
      out.why = !std::isfinite(M) ? "mass" : "centre of mass";
      out.total.mass = M;
      return out;
    }
  }
  out.total.mass = M;
  out.total.com = M > 0.0 ? Vec3(first / M) : X[0].p;
  if (!finite(out.total.com)) {
    out.failed = -1;
    out.why = "centre of mass";
    return out;
  }
  Mat3 I = Mat3::Zero();
  for (size_t b = 0; b <= n; ++b) {
    const InertialSpec& in = body(b);
    if (in.mass == 0.0) continue;
    const Mat3 R = X[b].q.toRotationMatrix();
    const Vec3 r = X[b].apply(in.com) - out.total.com;
    I += R * in.inertia * R.transpose() + in.mass * (r.squaredNorm() * Mat3::Identity() - r * r.transpose());
    if (!finite(I)) {
      out.failed = int(b) - 1;
      out.why = "inertia";
      out.total.inertia = I;
      return out;
    }
  }
  out.total.inertia = I;
  return out;
}

void check_composite_finite(const MultibodySpec& mb) {
  const CompositeCheck c = composite_at_start(mb);
  if (c.failed == -2) return;
  const InertialSpec& in = c.failed < 0 ? mb.base_inertial : mb.links[size_t(c.failed)].inertial;
  const std::string body = c.failed < 0 ? "the base" : "link '" + mb.links[size_t(c.failed)].name + "'";
  throw InputError(in.loc.known() ? in.loc : mb.loc, "inertial",
                   "the composite " + c.why + " of '" + mb.name + "' is not finite once " + body +
                       " is added (each number is finite, their sum overflows double precision): its log channels "
                       "(mass, centre of mass, inertia, momentum, energy) would be inf or nan from the first step");
}

}  // namespace tvsim
