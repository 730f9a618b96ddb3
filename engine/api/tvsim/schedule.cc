#include "tvsim/schedule.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace tvsim {

namespace {
std::string text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}
}  // namespace

long whole_multiple(double x, double unit) {
  if (!(unit > 0.0) || !(x > 0.0)) return 0;
  const double n = x / unit;
  if (!std::isfinite(n) || n > 1e15) return 0;
  const double k = std::round(n);
  if (k < 1.0 || std::fabs(n - k) > kStepTolerance * k) return 0;
  return long(k);
}

StepSchedule StepSchedule::every(long steps) {
  if (steps < 1) throw std::invalid_argument("a schedule of every " + std::to_string(steps) + " steps: must be at least 1");
  StepSchedule s;
  s.n_ = steps;
  s.r_ = double(steps);
  return s;
}

StepSchedule StepSchedule::period(double period, double dt) {
  if (!(period > 0.0) || !std::isfinite(period) || !(dt > 0.0) || !std::isfinite(dt))
    throw std::invalid_argument("a period of " + text(period) + " s on steps of " + text(dt) +
                                " s: both must be positive");
  StepSchedule s;
  const double r = period / dt;
  const long n = whole_multiple(period, dt);
  if (n >= 1) {
    s.n_ = n;
    s.r_ = double(n);
    return s;
  }
  if (!(r >= 1.0) || !std::isfinite(r) || r > 1e15)
    throw std::invalid_argument("a period of " + text(period) + " s is shorter than the time step " + text(dt) + " s");
  s.n_ = 0;
  s.r_ = r;
  return s;
}

StepSchedule StepSchedule::rate(double rate, double dt) {
  if (!(rate > 0.0) || !std::isfinite(rate) || !(dt > 0.0) || !std::isfinite(dt))
    throw std::invalid_argument("a rate of " + text(rate) + " Hz on steps of " + text(dt) + " s: both must be positive");
  const double r = 1.0 / (rate * dt);
  StepSchedule s;
  const double whole = std::round(r);
  if (whole >= 1.0 && std::fabs(r - whole) <= kStepTolerance * whole) {
    s.n_ = long(whole);
    s.r_ = whole;
    return s;
  }
  if (!(r >= 1.0) || !std::isfinite(r) || r > 1e15)
    throw std::invalid_argument("a rate of " + text(rate) + " Hz is above the step rate 1 / dt = " + text(1.0 / dt) + " Hz");
  s.n_ = 0;
  s.r_ = r;
  return s;
}

long StepSchedule::step_of(long m) const {
  if (n_ > 0) return m * n_;
  return long(std::floor(double(m) * r_ + 0.5));
}

long StepSchedule::last_event(long k) const {
  if (n_ > 0) return k / n_;
  // The largest m with floor(m r + 1/2) <= k: m <= (k + 1/2) / r, corrected for round-off.
  long m = long(std::floor((double(k) + 0.5) / r_));
  while (m > 0 && step_of(m) > k) --m;
  while (step_of(m + 1) <= k) ++m;
  return m;
}

bool StepSchedule::due_fractional(long k) const {
  // The smallest m whose step floor(m r + 1/2) is at or after k; k is due when it is k.
  const double m = std::ceil((double(k) - 0.5) / r_);
  long km = long(std::floor(m * r_ + 0.5));
  if (km < k) km = long(std::floor((m + 1) * r_ + 0.5));  // round-off at the boundary
  return km == k;
}

}  // namespace tvsim
