// The one rule by which tvsim schedules whatever happens periodically on the physics
// step grid t_k = k dt (the world's clock): controllers (the step bus), the log, sensors,
// camera frames, and the Taylor intervals of taylor_adaptive.
//
// A period P [s] is r = P / dt steps. When r is a whole number n >= 1 (within the relative
// tolerance kStepTolerance) event m is at step m n exactly. Otherwise event m is at the
// step nearest to m P, k_m = floor(m r + 1/2) (a tie goes to the later step): the
// intervals between events are floor(r) or ceil(r) steps, no event is more than dt/2 from
// m P, and the mean period is exact. Event 0 is at step 0. Everything is counted in whole
// steps (integers), never by adding periods, so a long run stays on the grid.
#pragma once

#include "tvsim/export.h"

namespace tvsim {

// The relative distance from a whole number within which a ratio of times counts as one
// (a period written as 0.002 with dt = 0.0001 is 20 steps up to rounding).
constexpr double kStepTolerance = 1e-9;

// n when x / unit is within kStepTolerance (relative) of a whole number n >= 1; 0 when not
// (or when unit <= 0, or the ratio is not finite or above 1e15).
TVSIM_API long whole_multiple(double x, double unit);

class TVSIM_API StepSchedule {
 public:
  StepSchedule() = default;  // every step
  // Every `steps` steps (>= 1, else std::invalid_argument).
  static StepSchedule every(long steps);
  // A period [s] on a grid of dt [s]: whole or not (the rule above). std::invalid_argument
  // when period or dt is not positive and finite, or the period is below one step.
  static StepSchedule period(double period, double dt);
  // A rate [Hz]: the period 1 / rate, with r = 1 / (rate dt).
  static StepSchedule rate(double rate, double dt);

  // Whether step k (>= 0) has an event.
  bool due(long k) const { return n_ > 0 ? (n_ == 1 || k % n_ == 0) : due_fractional(k); }
  // The step of event m (>= 0).
  long step_of(long m) const;
  // The number of the last event at or before step k (>= 0): m with k_m <= k < k_{m+1}.
  long last_event(long k) const;
  long every_steps() const { return n_; }       // n when the period is whole, else 0
  double steps_per_event() const { return r_; }  // r

 private:
  bool due_fractional(long k) const;
  long n_ = 1;
  double r_ = 1.0;
};

}  // namespace tvsim
