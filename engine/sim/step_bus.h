// The step-callback bus of one simulation. Subscribers run at a phase of the step, each at
// its own period (a whole number of physics steps), in the order they subscribed; what
// they write to the plant is held until their next call (zero-order hold). Nothing here is
// global: two simulations in one process have two buses.
//
// One step k (time t_k = k dt):  PreStep subscribers due at k (controllers: read sensors,
// write commands; then the log samples t_k) -> the world advances to t_{k+1} ->
// PostStep subscribers due at k+1 (monitors, frames).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "tvsim/schedule.h"

namespace tvsim {

enum class Phase { PreStep, PostStep };

struct StepInfo {
  long step = 0;   // k, the number of physics steps taken so far
  double t = 0.0;  // [s] simulated time k * dt
};

class StepBus {
 public:
  using Callback = std::function<void(const StepInfo&)>;

  explicit StepBus(double dt) : dt_(dt) {}

  // period [s] must be a positive whole multiple of dt (0 means every step); else throws
  // std::invalid_argument naming the subscriber.
  void subscribe(const std::string& name, Phase phase, double period, Callback cb);
  // Every `every` steps (>= 1; else std::invalid_argument): for periods already counted in
  // steps (controllers, whose period the scene's check turned into steps; the log).
  void subscribe_every(const std::string& name, Phase phase, long every, Callback cb);
  void run(Phase phase, long step, double t) const;

  // -1 when not a whole multiple (the rule of engine/spec/steps.h)
  static long period_steps(double period, double dt);
  double dt() const { return dt_; }

 private:
  struct Sub {
    StepSchedule schedule;  // whole steps (tvsim/schedule.h)
    Callback cb;
    std::string name;
  };
  double dt_;
  std::vector<Sub> subs_[2];  // per phase, in the order they subscribed
};

}  // namespace tvsim
