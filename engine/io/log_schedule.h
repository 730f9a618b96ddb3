// Which physics steps the log samples: every n-th step (`decimation`), or at a rate in Hz.
//
// The rule for a rate (scenes/README.md, <log>): with r = 1 / (rate dt) steps per sample,
// sample n is the state at step k_n = floor(n r + 1/2), the step nearest to t_n = n / rate
// (a tie goes to the later step). When r is a whole number (to a relative 1e-9) that is
// exactly every r-th step; otherwise the logged times are the steps' own times, the
// intervals between samples are floor(r) or ceil(r) steps, no sample is more than dt/2 from
// n / rate, and the mean rate is exact. A rate above 1 / dt cannot be kept: an error.
#pragma once

namespace tvsim {

class LogSchedule {
 public:
  LogSchedule() = default;                      // every step
  static LogSchedule every(long steps);         // steps >= 1
  // rate [Hz] > 0, dt [s] > 0; std::invalid_argument when rate > 1 / dt (beyond 1e-9).
  static LogSchedule at_rate(double rate, double dt);

  bool due(long step) const { return every_ > 0 ? step % every_ == 0 : due_at_rate(step); }  // is step k sampled?
  long every_steps() const { return every_; }  // > 0: a whole decimation; 0: a fractional rate
  double steps_per_sample() const { return r_; }
  double rate(double dt) const { return 1.0 / (r_ * dt); }  // [Hz]

 private:
  bool due_at_rate(long step) const;
  long every_ = 1;
  double r_ = 1.0;
};

}  // namespace tvsim
