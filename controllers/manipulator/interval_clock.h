// IntervalClock: which Taylor interval an update of a sampled controller falls in, and
// its local time s = t - t0 in that interval, counted in integers.
//
// Why integers: with a clock that adds T to t0 at every reset and compares t - t0 with T,
// round-off in t (t = k dt in the run loop) and in the accumulated t0 eventually loses a
// reset (or adds one), and every later update is then evaluated at s = T instead of 0.
// Here the ratio of the interval to the period is written once as a fraction of small
// integers, T / h = a / b, and time is measured in ticks of h / b: update k (the k-th
// period after the first update) is at tick k b, interval n = floor(k b / a) starts at
// tick n a, and s = (k b - n a) h / b. Nothing accumulates, so the count is exact for any
// run length and any period, exact in binary or not.
//
// The update index is k = round((t - t_start) / h): updates are expected on the period's
// grid, as the step bus makes them (a time off the grid by less than h / 2 is taken as the
// nearest update).
#pragma once

#include <cstdint>

namespace tvsim {

class IntervalClock {
 public:
  IntervalClock() = default;
  // h [s] the update period, T [s] the interval. Throws std::invalid_argument unless
  // h > 0, T > 0 and b T is a whole number a of periods h for an integer b <= kMaxDenominator
  // (tvsim/schedule.h: whole_multiple, the tolerance of every schedule of tvsim).
  IntervalClock(double h, double T);
  static constexpr std::int64_t kMaxDenominator = 1000;

  struct Position {
    std::int64_t interval = 0;  // n: intervals completed since the first update
    double s = 0.0;             // [s] local time in the interval, 0 <= s < T
  };
  // Position of an update at time t [s]; the first call sets the start (interval 0, s = 0).
  Position at(double t);
  void restart() { started_ = false; }

  bool started() const { return started_; }
  double start() const { return t_start_; }           // [s] time of the first update
  double interval_start(std::int64_t n) const;         // [s] t_start + n T
  std::int64_t ticks_per_interval() const { return a_; }  // a
  std::int64_t ticks_per_update() const { return b_; }    // b
  double period() const { return h_; }
  double interval() const { return T_; }

 private:
  double h_ = 0.0, T_ = 0.0;
  std::int64_t a_ = 1, b_ = 1;
  bool started_ = false;
  double t_start_ = 0.0;
};

}  // namespace tvsim
