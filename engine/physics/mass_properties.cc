#include "engine/physics/mass_properties.h"

#include <Eigen/Eigenvalues>
#include <cmath>

namespace tvsim {

bool principal_axes(const Mat3& I, PrincipalAxes& out, std::string* why) {
  auto fail = [&](const char* w) { if (why) *why = w; return false; };
  if (!I.allFinite()) return fail("not finite");
  const double scale = I.cwiseAbs().maxCoeff();
  if (!(scale > 0.0)) return fail("must be positive definite");
  if ((I - I.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale) return fail("must be symmetric");
  const Mat3 S = 0.5 * (I + I.transpose());
  const bool diagonal = S(0, 1) == 0.0 && S(0, 2) == 0.0 && S(1, 2) == 0.0;
  if (diagonal) {
    out.moments = S.diagonal();
    out.R.setIdentity();
  } else {
    Eigen::SelfAdjointEigenSolver<Mat3> es(S);
    out.moments = es.eigenvalues();
    out.R = es.eigenvectors();
    if (out.R.determinant() < 0) out.R.col(2) = -out.R.col(2);
  }
  const Vec3& m = out.moments;
  if (!(m.minCoeff() > 0.0)) return fail("must be positive definite");
  const double tol = 1e-9 * m.sum();
  if (m[0] + m[1] < m[2] - tol || m[0] + m[2] < m[1] - tol || m[1] + m[2] < m[0] - tol)
    return fail("principal moments must satisfy the triangle inequality");
  return true;
}

}  // namespace tvsim
