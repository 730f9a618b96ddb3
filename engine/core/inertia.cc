#include "engine/core/inertia.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>

namespace tvsim {

namespace {

std::string moments_text(const Vec3& l) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "%.6g %.6g %.6g kg m^2", l[0], l[1], l[2]);
  return buf;
}

}  // namespace

InertiaCheck check_inertia(const Mat3& I) {
  InertiaCheck out;
  if (!I.allFinite()) { out.why = "the inertia tensor is not finite"; return out; }
  const double scale = I.cwiseAbs().maxCoeff();
  if ((I - I.transpose()).cwiseAbs().maxCoeff() > kInertiaTolerance * scale) {
    out.why = "the inertia tensor is not symmetric";
    return out;
  }
  const Eigen::SelfAdjointEigenSolver<Mat3> es(0.5 * (I + I.transpose()), Eigen::EigenvaluesOnly);
  const Vec3 l = es.eigenvalues();  // ascending
  out.moments = l;
  if (es.info() != Eigen::Success || !(l[0] > 0.0)) {
    out.why = "the inertia tensor is not positive definite (principal moments " + moments_text(l) + ")";
    return out;
  }
  if (l[0] + l[1] < l[2] - kInertiaTolerance * l.sum()) {
    out.why = "the principal moments " + moments_text(l) +
              " violate the triangle inequality (I1 + I2 >= I3); no rigid body has this inertia";
    return out;
  }
  out.ok = true;
  return out;
}

}  // namespace tvsim
