#include "engine/analytic/model.h"

#include <cmath>

namespace tvsim {

std::string AnalyticModel::check_finite() const {
  VecX x = state();
  for (Eigen::Index i = 0; i < x.size(); ++i)
    if (!std::isfinite(x[i])) return "plant '" + name() + "': state component " + std::to_string(i) + " is not finite";
  return {};
}

void rk4_step(AnalyticModel& model, double t, double h) {
  const VecX x = model.state();
  const int n = model.state_size();
  VecX k1(n), k2(n), k3(n), k4(n);
  model.derivative(t, x, k1);
  model.derivative(t + 0.5 * h, x + 0.5 * h * k1, k2);
  model.derivative(t + 0.5 * h, x + 0.5 * h * k2, k3);
  model.derivative(t + h, x + h * k3, k4);
  VecX xn = x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  model.normalize(xn);
  model.set_state(t + h, xn);
}

}  // namespace tvsim
