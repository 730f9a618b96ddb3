// A small closed loop for unit tests: an AnalyticModel advanced with rk4_step at the
// physics step dt, a controller called every `period` (a whole number of steps) with its
// torques held in between (zero-order hold), channels and metrics kept in memory. The real
// run loop (engine/sim) does the same with logs and callbacks; this one has no I/O.
#pragma once

#include <cmath>
#include <functional>
#include <initializer_list>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "controllers/builtin.h"
#include "engine/analytic/model.h"
#include "engine/spec/spec.h"
#include "tvsim/controller.h"

namespace tvsim::testing {

using KeyValues = std::initializer_list<std::pair<const char*, std::string>>;

inline ParamMap make_params(const std::string& element, KeyValues kv) {
  ParamMap pm(element, SourceLoc{"test.xml", 1});
  int line = 2;
  for (const auto& [k, v] : kv) pm.set(k, ParamValue{v, SourceLoc{"test.xml", line++}});
  return pm;
}

inline std::unique_ptr<AnalyticModel> make_model(const std::string& model, KeyValues kv,
                                                 const std::string& name = "arm") {
  AnalyticSpec spec;
  spec.model = model;
  spec.name = name;
  spec.params = make_params("analytic", kv);
  SceneSpec scene;
  auto it = analytic_models().find(model);
  if (it == analytic_models().end()) throw std::runtime_error("no analytic model " + model);
  return it->second(spec, scene);
}

class MemoryChannels : public Channels {
 public:
  void add(const std::string& name, const std::string& unit, std::function<double()> get) override {
    if (index_.count(name)) throw std::runtime_error("channel declared twice: " + name);
    index_[name] = getters_.size();
    getters_.push_back(std::move(get));
    units_[name] = unit;
  }
  bool has(const std::string& name) const { return index_.count(name) != 0; }
  double get(const std::string& name) const { return getters_.at(index_.at(name))(); }
  const std::map<std::string, std::string>& units() const { return units_; }

 private:
  std::map<std::string, size_t> index_;
  std::map<std::string, std::string> units_;
  std::vector<std::function<double()>> getters_;
};

class MemoryMetrics : public Metrics {
 public:
  void set(const std::string& name, double value, const std::string& unit) override {
    values[name] = value;
    units[name] = unit;
  }
  double at(const std::string& name) const {
    auto it = values.find(name);
    if (it == values.end()) throw std::runtime_error("no metric " + name);
    return it->second;
  }
  std::map<std::string, double> values;
  std::map<std::string, std::string> units;
};

// One plant, one controller, in memory.
struct Loop {
  std::unique_ptr<AnalyticModel> plant;
  std::unique_ptr<Controller> controller;
  ParamMap params;
  MemoryChannels channels;
  MemoryMetrics metrics;
  double dt = 1e-4, period = 1e-3, duration = 1.0;
  bool stopped = false;

  Loop(std::unique_ptr<AnalyticModel> p, const std::string& type, ParamMap pm, double dt_, double period_,
       double duration_)
      : plant(std::move(p)), params(std::move(pm)), dt(dt_), period(period_), duration(duration_) {
    ControllerRegistry reg;
    register_builtin_controllers(reg);
    controller = reg.create(type);
    if (!controller) throw std::runtime_error("no controller " + type);
    plant->declare_channels(channels);
    ControllerContext ctx;
    ctx.name = "ctl";
    ctx.plant = plant.get();
    ctx.params = &params;
    ctx.channels = &channels;
    ctx.dt = dt;
    ctx.period = period;
    ctx.duration = duration;
    ctx.stop = [this](RunStatus, const std::string&) { stopped = true; };
    controller->init(ctx);
    controller->reset();
  }

  // Runs to `duration`; `on_update(t)` runs right after each controller call, `on_step(t)`
  // after each physics step (t is the new time).
  void run(const std::function<void(double)>& on_update = {}, const std::function<void(double)>& on_step = {}) {
    const long every = std::lround(period / dt);
    if (every < 1 || std::fabs(double(every) * dt - period) > 1e-9 * period)
      throw std::runtime_error("period must be a whole multiple of dt");
    const long steps = std::lround(duration / dt);
    for (long k = 0; k < steps && !stopped; ++k) {
      const double t = double(k) * dt;
      if (k % every == 0) {
        controller->update(t, *plant);
        if (on_update) on_update(t);
      }
      rk4_step(*plant, t, dt);
      if (on_step) on_step(double(k + 1) * dt);
    }
    controller->finish(metrics);
  }
};

}  // namespace tvsim::testing
