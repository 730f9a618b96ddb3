#include "engine/io/log_schedule.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include <fmt/format.h>

namespace tvsim {

LogSchedule LogSchedule::every(long steps) {
  if (steps < 1) throw std::invalid_argument(fmt::format("log decimation must be at least 1, got {}", steps));
  LogSchedule s;
  s.every_ = steps;
  s.r_ = double(steps);
  return s;
}

LogSchedule LogSchedule::at_rate(double rate, double dt) {
  if (!(rate > 0) || !std::isfinite(rate) || !(dt > 0))
    throw std::invalid_argument(fmt::format("log rate must be a positive number of Hz, got {}", rate));
  const double r = 1.0 / (rate * dt);
  const double whole = std::round(r);
  if (r < 1.0 - 1e-9)
    throw std::invalid_argument(
        fmt::format("log rate {} Hz is above the step rate 1 / dt = {} Hz; log every step with rate=\"{}\"", rate,
                    1.0 / dt, 1.0 / dt));
  LogSchedule s;
  if (std::abs(r - whole) <= 1e-9 * r) {
    s.every_ = long(whole);
    s.r_ = whole;
  } else {
    s.every_ = 0;
    s.r_ = r;
  }
  return s;
}

bool LogSchedule::due_at_rate(long k) const {
  // The smallest n whose step floor(n r + 1/2) is at or after k; k is due when it is k.
  const double n = std::ceil((double(k) - 0.5) / r_);
  long kn = long(std::floor(n * r_ + 0.5));
  if (kn < k) kn = long(std::floor((n + 1) * r_ + 0.5));  // round-off at the boundary
  return kn == k;
}

}  // namespace tvsim
