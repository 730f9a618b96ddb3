// Which physics steps the log samples: every n-th step (`decimation`), or at a rate in Hz.
// The rule is the one every periodic thing in tvsim follows (tvsim/schedule.h,
// StepSchedule): with r = 1 / (rate dt) steps per sample, sample n is the state at step
// k_n = floor(n r + 1/2), the step nearest to t_n = n / rate (a tie goes to the later
// step). When r is a whole number (to a relative 1e-9) that is exactly every r-th step;
// otherwise the logged times are the steps' own times, the intervals between samples are
// floor(r) or ceil(r) steps, no sample is more than dt/2 from n / rate, and the mean rate is
// exact. A rate above 1 / dt cannot be kept: an error.
#pragma once

#include "tvsim/schedule.h"

namespace tvsim {

class LogSchedule {
 public:
  LogSchedule() = default;                      // every step
  static LogSchedule every(long steps);         // steps >= 1
  // rate [Hz] > 0, dt [s] > 0; std::invalid_argument when rate > 1 / dt (beyond 1e-9).
  static LogSchedule at_rate(double rate, double dt);

  bool due(long step) const { return s_.due(step); }  // is step k sampled?
  long every_steps() const { return s_.every_steps(); }  // > 0: a whole decimation; 0: a fractional rate
  double steps_per_sample() const { return s_.steps_per_event(); }
  double rate(double dt) const { return 1.0 / (s_.steps_per_event() * dt); }  // [Hz]
  const StepSchedule& schedule() const { return s_; }

 private:
  StepSchedule s_;
};

}  // namespace tvsim
