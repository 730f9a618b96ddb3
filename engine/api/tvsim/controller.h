// The controller plugin API. A controller is created by name from a registry, reads its
// typed parameters, declares log channels, and is called by the step bus at its period
// (a multiple of the physics step); its commands are held between calls.
//
// Lifecycle, one line each:
//   init(ctx)      read parameters (errors name the scene line), declare channels
//   reset()        set the internal state to its initial value; called once before the first update
//   update(t, p)   read the plant at time t [s], write commands to it
//   finish(m)      publish summary metrics at the end of the run (also after a failure)
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>

#include "tvsim/params.h"
#include "tvsim/plant.h"

#define TVSIM_PLUGIN_API_VERSION 1

namespace tvsim {

// Log channels: name (dotted, e.g. "ctl.tau1"), unit (e.g. "N m"), and a getter called
// at every logged sample. Channels are read after the step's post-step callbacks.
class Channels {
 public:
  virtual ~Channels() = default;
  virtual void add(const std::string& name, const std::string& unit, std::function<double()> get) = 0;
};

// Summary metrics: name, value, unit. They land in summary.json under "metrics".
class Metrics {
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
  Plant* plant = nullptr;  // the plant it controls
  const ParamMap* params = nullptr;
  Channels* channels = nullptr;
  double dt = 0.0;         // physics step [s]
  double period = 0.0;     // this controller's period [s]
  double duration = 0.0;   // run length [s]
  std::uint64_t seed = 0;  // stream seed for this controller (derived from the scene seed)
  // Ends the run after the current step with a status and a reason that reach the summary.
  std::function<void(RunStatus, const std::string&)> stop;
};

class Controller {
 public:
  virtual ~Controller() = default;
  virtual void init(ControllerContext& ctx) = 0;
  virtual void reset() {}
  virtual void update(double t, Plant& plant) = 0;
  virtual void finish(Metrics& metrics) { (void)metrics; }
};

using ControllerFactory = std::function<std::unique_ptr<Controller>()>;

class ControllerRegistry {
 public:
  void add(const std::string& type, ControllerFactory f) { factories_[type] = std::move(f); }
  bool has(const std::string& type) const { return factories_.count(type) != 0; }
  std::unique_ptr<Controller> create(const std::string& type) const {
    auto it = factories_.find(type);
    return it == factories_.end() ? nullptr : it->second();
  }
  const std::map<std::string, ControllerFactory>& all() const { return factories_; }

 private:
  std::map<std::string, ControllerFactory> factories_;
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
