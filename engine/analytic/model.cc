#include "engine/analytic/model.h"

#include <cmath>

namespace tvsim {

std::string AnalyticModel::check_finite() const {
  VecX x = state();
  for (Eigen::Index i = 0; i < x.size(); ++i)
    if (!std::isfinite(x[i])) return "plant '" + name() + "': state component " + std::to_string(i) + " is not finite";
  return {};
}

void AnalyticOde::derivative(double t, const double* y, double* dy) {
  const int n = size();
  x_ = Eigen::Map<const VecX>(y, n);
  model_.derivative(t, x_, dx_);
  Eigen::Map<VecX>(dy, n) = dx_;
}

void AnalyticOde::normalize(double* y) {
  const int n = size();
  x_ = Eigen::Map<const VecX>(y, n);
  model_.normalize(x_);
  Eigen::Map<VecX>(y, n) = x_;
}

void rk4_step(AnalyticModel& model, double t, double h) {
  AnalyticOde ode(model);
  Rk4 rk4(ode.size());
  VecX x = model.state();
  rk4.step(ode, t, h, x.data());
  model.set_state(t + h, x);
}

}  // namespace tvsim
