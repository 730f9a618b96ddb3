#include "engine/io/log_schedule.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include <fmt/format.h>

namespace tvsim {

LogSchedule LogSchedule::every(long steps) {
  if (steps < 1) throw std::invalid_argument(fmt::format("log decimation must be at least 1, got {}", steps));
  LogSchedule s;
  s.s_ = StepSchedule::every(steps);
  return s;
}

LogSchedule LogSchedule::at_rate(double rate, double dt) {
  if (!(rate > 0) || !std::isfinite(rate) || !(dt > 0))
    throw std::invalid_argument(fmt::format("log rate must be a positive number of Hz, got {}", rate));
  const double r = 1.0 / (rate * dt);
  if (r < 1.0 - 1e-9)
    throw std::invalid_argument(
        fmt::format("log rate {} Hz is above the step rate 1 / dt = {} Hz; log every step with rate=\"{}\"", rate,
                    1.0 / dt, 1.0 / dt));
  LogSchedule s;
  s.s_ = StepSchedule::rate(rate, dt);
  return s;
}

}  // namespace tvsim
