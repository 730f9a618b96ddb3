#include "controllers/manipulator/interval_clock.h"

#include <cmath>
#include <stdexcept>

#include "tvsim/schedule.h"

namespace tvsim {

IntervalClock::IntervalClock(double h, double T) : h_(h), T_(T) {
  if (!(h > 0.0) || !std::isfinite(h)) throw std::invalid_argument("the update period must be > 0");
  if (!(T > 0.0) || !std::isfinite(T)) throw std::invalid_argument("the interval T must be > 0");
  // The smallest b for which b T is a whole number a of periods h, by the rule every
  // schedule of tvsim follows (tvsim/schedule.h: whole_multiple, one tolerance).
  for (std::int64_t b = 1; b <= kMaxDenominator; ++b) {
    const long a = whole_multiple(T * double(b), h);
    if (a >= 1) {
      a_ = std::int64_t(a);
      b_ = b;
      return;
    }
  }
  throw std::invalid_argument("T / period must be a ratio of whole numbers a / b with b <= 1000");
}

IntervalClock::Position IntervalClock::at(double t) {
  if (!started_) {
    started_ = true;
    t_start_ = t;
  }
  const std::int64_t k = std::llround((t - t_start_) / h_);
  const std::int64_t tick = k * b_;
  // floor division (k < 0 only for a time before the first update)
  std::int64_t n = tick / a_;
  if (tick % a_ != 0 && tick < 0) --n;
  Position p;
  p.interval = n;
  p.s = double(tick - n * a_) * (h_ / double(b_));
  return p;
}

double IntervalClock::interval_start(std::int64_t n) const { return t_start_ + double(n) * T_; }

}  // namespace tvsim
