#include "engine/spec/steps.h"

#include <cmath>

namespace tvsim {

long period_steps(double period, double dt) {
  if (period == 0.0) return 1;
  if (!(period > 0.0) || !(dt > 0.0)) return -1;
  const double n = period / dt;
  if (!std::isfinite(n) || n > kMaxSteps) return -1;
  const double k = std::round(n);
  if (k < 1.0 || std::fabs(n - k) > kStepMultipleTolerance * k) return -1;
  return long(k);
}

long step_count(double duration, double dt) {
  if (!(duration > 0.0) || !(dt > 0.0)) return -1;
  const double n = duration / dt;
  if (!std::isfinite(n) || n > kMaxSteps) return -1;
  return std::lround(n);
}

}  // namespace tvsim
