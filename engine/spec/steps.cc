#include "engine/spec/steps.h"

#include <cmath>

#include <fmt/format.h>

#include "tvsim/error.h"

namespace tvsim {

long period_steps(double period, double dt) {
  if (period == 0.0) return 1;
  if (!(period > 0.0) || !(dt > 0.0)) return -1;
  const double n = period / dt;
  if (!std::isfinite(n) || n > kMaxSteps) return -1;
  const long k = whole_multiple(period, dt);
  return k >= 1 ? k : -1;
}

long controller_period_steps(double period, double dt, const SourceLoc& where) {
  const long every = period_steps(period, dt);
  if (every < 1)
    throw InputError(where, "controller",
                     fmt::format("attribute 'period': {} s is not a positive integer multiple of the time step dt = "
                                 "{} s ({} steps)", period, dt, period / dt));
  return every;
}

long step_count(double duration, double dt) {
  if (!(duration > 0.0) || !(dt > 0.0)) return -1;
  const double n = duration / dt;
  if (!std::isfinite(n) || n > kMaxSteps) return -1;
  return std::lround(n);
}

}  // namespace tvsim
