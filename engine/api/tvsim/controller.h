// The controller plugin API. A controller is created by name from a registry, reads its
// typed parameters, declares log channels, and is called by the step bus at its period
// (a whole multiple of the physics step); its commands are held between calls.
//
// Lifecycle and when each call is made (one simulation, one thread):
//   factory()      once per <controller> element, when the simulation is built
//   init(ctx)      once, right after: read parameters (errors name the scene line), size
//                  buffers, declare log channels. ctx.plant is the plant at t = 0 (its
//                  state, dof() and truth() may be read; commands written here are
//                  overwritten by the first update). Throw InputError (ParamMap::fail) for
//                  bad parameters; std::invalid_argument is reported at the element's line.
//   reset()        once after init, before the first update: the internal state's initial value
//   update(t, p)   at t = 0, period, 2 period, ... (t = k dt exactly for the step k it runs
//                  before): read the plant at time t [s], write commands to it. They are held
//                  (zero-order hold) until the next update, over every physics step in between.
//                  Controllers run in scene order, before the log samples time t.
//   finish(m)      once at the end of the run, also after a failure or an interrupt:
//                  publish summary metrics
// The objects in ctx (plant, params, channels) outlive the controller; the Plant reference
// passed to update() is ctx.plant. A controller never outlives its simulation.
//
// Log channels: the getter given to Channels::add (the sampler given to add_group) is
// called at every logged sample (after the controllers' updates of that step), so it
// returns the value of the last update; it must stay valid for the whole run (capture
// `this`, not locals).
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "tvsim/export.h"
#include "tvsim/params.h"
#include "tvsim/plant.h"
#include "tvsim/schedule.h"

// The version of everything a plugin compiles against (this header, plant.h, params.h,
// types.h, error.h, source.h, attitude.h). The host refuses a library built with another.
//   1: first version
//   2: parameter declarations (ParamDecls, ControllerRegistry::add with declarations)
//   3: Plant::read_q and read_qd (joint coordinates into the caller's vector)
//   4: Channels::add with a description, Channels::add_group (channels sampled by one
//      call); StepSchedule (schedule.h); TVSIM_API (export.h). A plugin written for 3
//      compiles unchanged (add without a description still exists).
#define TVSIM_PLUGIN_API_VERSION 4

namespace tvsim {

// Log channels. A channel has a name (dotted, e.g. "ctl.tau1"; the controller's name
// first), a unit (SI, e.g. "N m"; "1" for a pure number) and one line of meaning (it goes
// to the run's log_columns.json and to log.h5's attributes). Its value is read at every
// logged sample, after the controllers' updates of that step: by a getter per channel
// (add), or for several channels at once by one call that writes them all (add_group):
// a source with many channels declares them as a group, so that a logged sample costs one
// call per source rather than one per channel.
struct ChannelInfo {
  std::string name, unit, description;
};

class TVSIM_API Channels {
 public:
  virtual ~Channels() = default;
  virtual void add(const std::string& name, const std::string& unit, const std::string& description,
                   std::function<double()> get) = 0;
  // A channel without a meaning (as plugins written for API version 3 declare them).
  void add(const std::string& name, const std::string& unit, std::function<double()> get) {
    add(name, unit, std::string(), std::move(get));
  }
  // Channels sampled by one call: sample(out) writes the value of channels[i] to out[i],
  // for every i (channels.size() values). The default declares each channel with add().
  virtual void add_group(const std::vector<ChannelInfo>& channels, std::function<void(double* out)> sample) {
    auto shared = std::make_shared<std::function<void(double*)>>(std::move(sample));
    auto values = std::make_shared<std::vector<double>>(channels.size());
    for (size_t i = 0; i < channels.size(); ++i)
      add(channels[i].name, channels[i].unit, channels[i].description, [shared, values, i] {
        (*shared)(values->data());
        return (*values)[i];
      });
  }
};

// Summary metrics: name (e.g. "ctl.e1_rms"), value, unit. They land in summary.json under
// "metrics" as {value, unit}; a non-finite value is written as null.
class TVSIM_API Metrics {
 public:
  virtual ~Metrics() = default;
  virtual void set(const std::string& name, double value, const std::string& unit) = 0;
  // A metric that has no value (no samples were taken, ...): null in summary.json, with
  // the reason, so that a run that never measured cannot look perfect.
  virtual void unavailable(const std::string& name, const std::string& unit, const std::string& reason) {
    (void)reason;
    set(name, std::nan(""), unit);
  }
};

// IoError: the file system failed (a full disk); set by the engine, not by controllers.
enum class RunStatus { Running, Done, Failed, Interrupted, IoError };

struct ControllerContext {
  std::string name;        // the controller's name in the scene
  Plant* plant = nullptr;  // the plant it controls (never null)
  const ParamMap* params = nullptr;  // its parameters (declared when the type declares them)
  Channels* channels = nullptr;
  double dt = 0.0;         // physics step [s]
  double period = 0.0;     // this controller's period [s] (dt when the scene gives none)
  double duration = 0.0;   // run length [s]
  std::uint64_t seed = 0;  // stream seed for this controller (derived from the scene seed and its name)
  // Ends the run after the current step with a status and a reason that reach the summary.
  std::function<void(RunStatus, const std::string&)> stop;
};

class TVSIM_API Controller {
 public:
  virtual ~Controller() = default;
  virtual void init(ControllerContext& ctx) = 0;
  virtual void reset() {}
  virtual void update(double t, Plant& plant) = 0;
  virtual void finish(Metrics& metrics) { (void)metrics; }
};

using ControllerFactory = std::function<std::unique_ptr<Controller>()>;

// Controller types by name. A type registered with declarations has its parameters
// checked against them before init() (unknown names, malformed values and missing
// required ones are errors at their scene line, also for `tvsim check`), and
// `tvsim describe TYPE` prints them.
class TVSIM_API ControllerRegistry {
 public:
  void add(const std::string& type, ControllerFactory f) {
    factories_[type] = std::move(f);
    params_.erase(type);
  }
  void add(const std::string& type, ControllerFactory f, ParamDecls params) {
    factories_[type] = std::move(f);
    params_[type] = std::make_shared<const ParamDecls>(std::move(params));
  }
  bool has(const std::string& type) const { return factories_.count(type) != 0; }
  std::unique_ptr<Controller> create(const std::string& type) const {
    auto it = factories_.find(type);
    return it == factories_.end() ? nullptr : it->second();
  }
  // The declarations of a type; null when it has none (or is unknown).
  std::shared_ptr<const ParamDecls> params(const std::string& type) const {
    auto it = params_.find(type);
    return it == params_.end() ? nullptr : it->second;
  }
  const std::map<std::string, ControllerFactory>& all() const { return factories_; }
  // Adds (or replaces) every type of another registry, with its declarations.
  void merge(const ControllerRegistry& other) {
    for (const auto& [type, f] : other.factories_) factories_[type] = f;
    for (const auto& [type, f] : other.factories_) params_.erase(type);
    for (const auto& [type, p] : other.params_) params_[type] = p;
  }

 private:
  std::map<std::string, ControllerFactory> factories_;
  std::map<std::string, std::shared_ptr<const ParamDecls>> params_;
};

}  // namespace tvsim

// The one C entry point of an external plugin library. The host passes its API version;
// the plugin registers its factories only when the versions match and returns its own
// version either way, so the host can refuse a mismatch with a clear message.
extern "C" typedef int (*tvsim_plugin_entry_fn)(int host_api_version, tvsim::ControllerRegistry* registry);
#define TVSIM_PLUGIN_ENTRY_SYMBOL "tvsim_plugin_entry"

// Use once in a plugin source file:
//   TVSIM_PLUGIN(registry) { registry->add("my_ctl", [] { return std::make_unique<MyCtl>(); }); }
#define TVSIM_PLUGIN(reg)                                                                   \
  static void tvsim_plugin_register_impl(tvsim::ControllerRegistry* reg);                  \
  extern "C" __attribute__((visibility("default"))) int tvsim_plugin_entry(                \
      int host_api_version, tvsim::ControllerRegistry* registry) {                         \
    if (host_api_version == TVSIM_PLUGIN_API_VERSION) tvsim_plugin_register_impl(registry); \
    return TVSIM_PLUGIN_API_VERSION;                                                        \
  }                                                                                         \
  static void tvsim_plugin_register_impl(tvsim::ControllerRegistry* reg)
