// The plugin test kit: run a scene in memory with your own controller in it, on the
// analytic twin or on the Bullet plant, and check what comes back.
//
//   #include <tvsim/testing.h>
//   namespace tt = tvsim::testing;
//
//   tt::Scenario s = tt::Scenario::installed("single_link_taylor.xml");   // or tt::Scenario("my.xml")
//   s.controller("ctl", [] { return std::make_unique<MyController>(); }, {{"gain", "40"}});
//   tt::RunResult a = s.plant("analytic").run();
//   tt::RunResult b = s.plant("bullet").run();
//   EXPECT_TRUE(a.ok()) << a.reason;
//   EXPECT_LT(tt::compare(a.history, b.history, {"ctl.e1"}).max_abs(), 1e-6);
//   EXPECT_LT(a.metric("ctl.e1_rms"), 1e-3);
//
// Nothing is written to disk unless Scenario::out_dir() asks for a run directory. The
// kit uses no test framework; its functions return numbers and throw on bad input
// (tvsim::InputError, with the scene's file:line), so any framework can assert on them.
// Include this header with tvsim's include directory on the path (find_package(tvsim)
// and link tvsim::testing); it includes nothing but the plugin API and the standard library.
#pragma once

#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "tvsim/controller.h"

namespace tvsim::testing {

// ---------------------------------------------------------------- histories

// Logged channels of one run: one time column and one column per channel, all of the
// same length, sampled where the run's log samples (every <log decimation> physics steps
// or at its <log rate>, after the controllers' updates of that step, plus the last state
// reached).
class TVSIM_API History {
 public:
  const std::vector<double>& time() const { return time_; }  // [s], increasing
  size_t size() const { return time_.size(); }
  bool has(const std::string& channel) const { return index_.count(channel) != 0; }
  // A channel's samples; throws std::out_of_range naming the channel and the ones there are.
  const std::vector<double>& operator[](const std::string& channel) const;
  const std::string& unit(const std::string& channel) const;  // e.g. "rad"; "" for a pure number
  const std::vector<std::string>& channels() const { return names_; }  // in declaration order
  // Linear interpolation of a channel at time t in [time().front(), time().back()]
  // (std::out_of_range outside).
  double at(const std::string& channel, double t) const;
  // The samples of [t0, t1] only.
  History window(double t0, double t1) const;
  // The same samples with channel names starting with `from` renamed to start with `to`,
  // to compare twins whose bodies have different names: b.renamed("body_bt.", "body.").
  History renamed(const std::string& from, const std::string& to) const;
  // The same with whole names mapped: renamed({{"link_bt.joint1.q", "link.q1"}}).
  History renamed(const std::map<std::string, std::string>& names) const;
  // "time,name,..." and one row per sample, like a run's log.csv.
  void write_csv(const std::string& path) const;

  // Building one (the kit does; tests may, for reference data).
  void add_channel(const std::string& name, const std::string& unit);
  void append(double t, const std::vector<double>& values);  // one value per channel, in order

 private:
  std::vector<double> time_;
  std::vector<std::string> names_, units_;
  std::vector<std::vector<double>> columns_;
  std::map<std::string, size_t> index_;
};

// ---------------------------------------------------------------- runs

struct TVSIM_API Metric {
  double value = 0.0;  // NaN when the controller published a non-finite value
  std::string unit;
};

struct TVSIM_API RunResult {
  std::string status;  // "done", "failed" (divergence, a controller's stop) or "interrupted"
  std::string reason;  // why it stopped early ("" when done)
  long steps = 0;
  double time = 0.0;   // [s] simulated
  History history;
  std::map<std::string, Metric> metrics;  // what summary.json's "metrics" holds
  std::vector<std::string> events;        // "t = 3.2 s: tank 't1' ran dry", ...
  std::string stepper;                    // how the world was stepped ("rk4 on the analytic model ...")

  bool ok() const { return status == "done"; }
  // A metric's value; throws std::out_of_range naming the metrics there are.
  double metric(const std::string& name) const;
};

// A scene to run, with what the test changes in it. Cheap to copy; run() never changes it,
// so one Scenario can run several times (different plants, controllers, seeds).
class TVSIM_API Scenario {
 public:
  // A scene file (relative paths are relative to the working directory). Its directory
  // and tvsim's data directory are the roots its includes and meshes may come from.
  explicit Scenario(std::string scene_file);
  // A scene that ships with tvsim (<prefix>/share/tvsim/scenes/NAME), e.g. "single_link_taylor.xml".
  static Scenario installed(const std::string& name);
  // The directory holding tvsim's scenes/ and assets/ ("" when none was found).
  static std::string data_dir();

  // Overrides a scene <param> (as `tvsim run --set name=value`); an undeclared name is an
  // InputError when the scene is run.
  Scenario& set(const std::string& param, const std::string& value);
  // set("plant", which): scenes that hold both twins declare a `plant` parameter,
  // "analytic" (the paper's equations) or "bullet" (the multibody plant).
  Scenario& plant(const std::string& which) { return set("plant", which); }
  Scenario& duration(double seconds);  // replaces <physics duration>
  Scenario& seed(unsigned long seed);  // replaces <physics seed>

  // Puts your controller in place of the scene's controller `name` ("" = the scene's
  // only controller): same name, body and period, your factory and parameters (the
  // scene's parameters of that element are dropped). With declarations, the parameters
  // are checked against them as a registered plugin's would be.
  Scenario& controller(const std::string& name, ControllerFactory factory,
                       std::map<std::string, std::string> params = {});
  Scenario& controller(const std::string& name, ControllerFactory factory, std::map<std::string, std::string> params,
                       ParamDecls declarations);
  // The same with a built-in controller type (a baseline: "pd", "computed_torque", ...).
  Scenario& controller(const std::string& name, const std::string& builtin_type,
                       std::map<std::string, std::string> params);
  // Changes or adds parameters of the scene's controller `name`, keeping the others.
  Scenario& controller_params(const std::string& name, std::map<std::string, std::string> params);

  // Channels to record (glob patterns: '*', '?'); default: the scene's <log channels>.
  Scenario& record(std::vector<std::string> patterns);
  Scenario& every(long steps);  // record every `steps` physics steps (default: the scene's <log decimation>)
  // Also write a run directory (log.csv, summary.json, manifest.json) to `dir`.
  Scenario& out_dir(std::string dir);
  // A directory the scene's includes, meshes and plugin libraries may come from, besides
  // the scene's own and tvsim's data directory (as `tvsim run --allow-root DIR`).
  Scenario& allow_root(std::string dir);

  // Loads, builds and runs the scene in this process. Throws InputError (file:line) for
  // bad input; a run that fails (a non-finite state, a controller's stop) returns with
  // status "failed" and the histories up to that point.
  RunResult run() const;

  const std::string& scene_file() const { return scene_; }

 private:
  struct Swap {
    std::string name, builtin;
    ControllerFactory factory;
    std::map<std::string, std::string> params;
    std::shared_ptr<const ParamDecls> decls;
    bool keep = false;  // controller_params(): edit the scene's own parameters
  };
  std::string scene_;
  std::map<std::string, std::string> overrides_;
  double duration_ = -1.0;
  long seed_ = -1;
  std::vector<Swap> swaps_;
  std::vector<std::string> record_;
  long every_ = 0;
  std::string out_dir_;
  std::vector<std::string> roots_;
};

// ---------------------------------------------------------------- checks

// The difference of one channel between two histories, or between a history and a
// reference function.
struct TVSIM_API ChannelDiff {
  std::string channel;
  double max_abs = 0.0;   // max |a - b| over the samples compared
  double rms = 0.0;       // sqrt(mean (a - b)^2)
  double t_at_max = 0.0;  // [s] where max_abs is reached
  double scale = 0.0;     // max |b| (the reference's size, for relative statements)
  size_t samples = 0;
};

struct TVSIM_API Comparison {
  std::vector<ChannelDiff> channels;  // in the first history's order
  double t_begin = 0.0, t_end = 0.0;  // [s] the interval compared
  const ChannelDiff& operator[](const std::string& channel) const;  // std::out_of_range if not compared
  double max_abs() const;  // the largest max_abs over the channels (0 when none)
  // A table (channel, max, RMS, t at max, scale), for a test's failure message.
  std::string report() const;
};

struct TVSIM_API CompareOptions {
  std::vector<std::string> channels;  // glob patterns; default: every channel both histories have
  double t_begin = -std::numeric_limits<double>::infinity();  // [s] compare from here...
  double t_end = std::numeric_limits<double>::infinity();     // ...to here
};

// Compares a against b channel by channel at a's sample times: b is interpolated linearly
// (so two runs with different steps or log rates compare), over the times both cover and
// the window asked for. Throws std::invalid_argument when a pattern matches no common
// channel or the histories do not overlap.
TVSIM_API Comparison compare(const History& a, const History& b, const CompareOptions& options = {});
inline Comparison compare(const History& a, const History& b, std::vector<std::string> channels) {
  CompareOptions o;
  o.channels = std::move(channels);
  return compare(a, b, o);
}

// A channel against a closed form f(t) at its samples in [t_begin, t_end] (scale = max |f|).
TVSIM_API ChannelDiff against(const History& h, const std::string& channel, const std::function<double(double)>& f,
                    double t_begin = -std::numeric_limits<double>::infinity(),
                    double t_end = std::numeric_limits<double>::infinity());

// A quantity that should stay constant: its samples against its first value in the window
// (max_abs = the largest drift, scale = |first value|).
TVSIM_API ChannelDiff drift(const History& h, const std::string& channel,
                  double t_begin = -std::numeric_limits<double>::infinity(),
                  double t_end = std::numeric_limits<double>::infinity());

// A quantity computed from several channels at each sample (an energy, a norm):
// returns a History with one channel `name` [unit] that compare(), against() and drift() accept.
TVSIM_API History derived(const History& h, const std::string& name, const std::string& unit,
                const std::function<double(const std::function<double(const std::string&)>& channel)>& f);

}  // namespace tvsim::testing
