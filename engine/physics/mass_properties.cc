#include "engine/physics/mass_properties.h"

#include "engine/core/inertia.h"

#include <Eigen/Eigenvalues>
#include <cmath>

namespace tvsim {

bool principal_axes(const Mat3& I, PrincipalAxes& out, std::string* why) {
  const InertiaCheck c = check_inertia(I);
  if (!c.ok) {
    if (why) *why = c.why;
    return false;
  }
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
  return true;
}

}  // namespace tvsim
