// The one clock of a world. Time after k steps of dt is t0 + k dt (not a running sum, so
// that long runs stay on the sample grid k dt the run loop and the log use); t0 is where
// the step size last changed. Worlds own one; their plants read it (Plant::time()).
#pragma once

namespace tvsim {

class StepClock {
 public:
  double time() const { return t_; }  // [s]
  long steps() const { return steps_; }  // steps taken since the start
  void advance(double dt) {
    if (dt != dt_) { dt_ = dt; k_ = 0; t0_ = t_; }
    ++k_;
    ++steps_;
    t_ = t0_ + double(k_) * dt_;
  }

 private:
  double t_ = 0.0, t0_ = 0.0, dt_ = 0.0;
  long k_ = 0, steps_ = 0;
};

}  // namespace tvsim
