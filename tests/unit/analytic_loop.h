// Closed loops for unit tests on the real run loop (engine/sim's Simulation) without files:
// an analytic model made and set up by the test, one controller, channels and metrics in
// memory (see Loop below).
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

#include <limits>

#include <nlohmann/json.hpp>

#include "controllers/builtin.h"
#include "engine/analytic/model.h"
#include "engine/io/channel_table.h"
#include "engine/sim/analytic_world.h"
#include "engine/sim/simulation.h"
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

// A Channels of its own (not the engine's ChannelTable): groups reach it through the API's
// default add_group, one getter per channel.
class MemoryChannels : public Channels {
 public:
  using Channels::add;
  void add(const std::string& name, const std::string& unit, const std::string& description,
           std::function<double()> get) override {
    descriptions_[name] = description;
    if (index_.count(name)) throw std::runtime_error("channel declared twice: " + name);
    index_[name] = getters_.size();
    getters_.push_back(std::move(get));
    units_[name] = unit;
  }
  bool has(const std::string& name) const { return index_.count(name) != 0; }
  double get(const std::string& name) const { return getters_.at(index_.at(name))(); }
  const std::map<std::string, std::string>& units() const { return units_; }
  const std::map<std::string, std::string>& descriptions() const { return descriptions_; }

 private:
  std::map<std::string, size_t> index_;
  std::map<std::string, std::string> units_, descriptions_;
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

// The metrics of a run's summary (summary.json's "metrics"); NaN where a metric has no value.
inline MemoryMetrics summary_metrics(const nlohmann::json& summary) {
  MemoryMetrics out;
  const auto all = summary.find("metrics");
  if (all == summary.end()) return out;
  for (auto m = all->begin(); m != all->end(); ++m) {
    const auto value = m->find("value"), unit = m->find("unit");
    out.set(m.key(), value != m->end() && value->is_number() ? value->get<double>()
                                                              : std::numeric_limits<double>::quiet_NaN(),
            unit != m->end() && unit->is_string() ? unit->get<std::string>() : std::string());
  }
  return out;
}

// One plant, one controller, in memory, on the real run loop: a Simulation (engine/sim)
// around an AnalyticWorld that holds the model (RK4 at the physics step dt), the controller
// on the step bus every `period` (a whole number of steps; the scene's check), its commands
// held in between, no files. As in every run, the controller is also called at the final
// time (its outputs then describe the final state; that command is never applied).
struct Loop {
  // What the controller and the test read: the run's channel table, by name.
  struct ChannelView {
    const ChannelTable* table = nullptr;
    bool has(const std::string& name) const { return table->find(name) != nullptr; }
    double get(const std::string& name) const {
      const Channel* c = table->find(name);
      if (!c) throw std::runtime_error("no channel " + name);
      return c->get();
    }
  };

  std::unique_ptr<SceneSpec> spec;  // the Simulation refers to it: kept at one address
  ParamMap params;
  AnalyticModel* plant = nullptr;   // owned by the simulation's world
  std::unique_ptr<Simulation> sim;
  Controller* controller = nullptr;
  ChannelView channels;
  MemoryMetrics metrics;
  double dt = 1e-4, period = 1e-3, duration = 1.0;
  bool stopped = false;  // the run ended before its duration (a controller asked it to stop)

  Loop(std::unique_ptr<AnalyticModel> p, const std::string& type, ParamMap pm, double dt_, double period_,
       double duration_)
      : spec(std::make_unique<SceneSpec>()), params(std::move(pm)), dt(dt_), period(period_), duration(duration_) {
    plant = p.get();
    spec->physics.dt = dt;
    spec->physics.duration = duration;
    spec->physics.plant = PlantKind::Analytic;
    ControllerSpec cs;
    cs.name = "ctl";
    cs.type = type;
    cs.body = plant->name();
    cs.period = period;
    cs.params = params;
    cs.loc = params.loc();
    spec->controllers.push_back(std::move(cs));
    ControllerRegistry reg;
    register_builtin_controllers(reg);
    RunOptions opt;
    opt.quiet = true;
    opt.frames = false;
    opt.plots = false;
    sim = std::make_unique<Simulation>(*spec, std::make_unique<AnalyticWorld>(std::move(p)), opt, &reg);
    controller = sim->controller("ctl");
    channels.table = &sim->channels();
  }

  // Runs to `duration`; `on_update(t)` runs right after each controller call, `on_step(t)`
  // after each physics step (t is the new time).
  void run(const std::function<void(double)>& on_update = {}, const std::function<void(double)>& on_step = {}) {
    if (on_update)
      sim->bus().subscribe("test:on_update", Phase::PreStep, period, [on_update](const StepInfo& s) { on_update(s.t); });
    if (on_step) sim->bus().subscribe_every("test:on_step", Phase::PostStep, 1, [on_step](const StepInfo& s) { on_step(s.t); });
    const tvsim::RunResult r = sim->run();
    stopped = r.status != RunStatus::Done;
    metrics = summary_metrics(r.summary);
  }
};

}  // namespace tvsim::testing
