#include "engine/sim/step_bus.h"

#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "engine/spec/steps.h"

namespace tvsim {

long StepBus::period_steps(double period, double dt) { return tvsim::period_steps(period, dt); }

void StepBus::subscribe(const std::string& name, Phase phase, double period, Callback cb) {
  long every = period_steps(period, dt_);
  if (every < 1)
    throw std::invalid_argument(fmt::format(
        "'{}': period {} s is not a positive whole multiple of the time step {} s", name, period, dt_));
  subscribe_every(name, phase, every, std::move(cb));
}

void StepBus::subscribe_every(const std::string& name, Phase phase, long every, Callback cb) {
  if (every < 1) throw std::invalid_argument(fmt::format("'{}': every {} steps: must be at least 1", name, every));
  subs_[phase == Phase::PreStep ? 0 : 1].push_back({StepSchedule::every(every), std::move(cb), name});
}

void StepBus::run(Phase phase, long step, double t) const {
  StepInfo info{step, t};
  for (const auto& s : subs_[phase == Phase::PreStep ? 0 : 1])
    if (s.schedule.due(step)) s.cb(info);
}

}  // namespace tvsim
