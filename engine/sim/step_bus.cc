#include "engine/sim/step_bus.h"

#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

namespace tvsim {

long StepBus::period_steps(double period, double dt) {
  if (period == 0.0) return 1;
  if (!(period > 0.0) || !(dt > 0.0)) return -1;
  double n = period / dt;
  double r = std::round(n);
  if (r < 1.0 || std::fabs(n - r) > 1e-9 * r) return -1;
  return long(r);
}

void StepBus::subscribe(const std::string& name, Phase phase, double period, Callback cb) {
  long every = period_steps(period, dt_);
  if (every < 1)
    throw std::invalid_argument(fmt::format(
        "'{}': period {} s is not a positive whole multiple of the time step {} s", name, period, dt_));
  subs_.push_back({name, phase, every, std::move(cb)});
}

void StepBus::run(Phase phase, long step, double t) const {
  StepInfo info{step, t};
  for (const auto& s : subs_)
    if (s.phase == phase && step % s.every == 0) s.cb(info);
}

}  // namespace tvsim
