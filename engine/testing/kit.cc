// The plugin test kit (tvsim/testing.h): scenes run in memory through the same run loop
// as `tvsim run`, with a recorder on the step bus where the log would sample.
#include "tvsim/testing.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "controllers/builtin.h"
#include "engine/io/channel_table.h"
#include "engine/io/log_schedule.h"
#include "engine/scene/load.h"
#include "engine/sim/data_dir.h"
#include "engine/sim/simulation.h"
#include "engine/spec/spec.h"
#include "tvsim/error.h"

namespace fs = std::filesystem;

namespace tvsim::testing {

// ---------------------------------------------------------------- History

namespace {

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

}  // namespace

const std::vector<double>& History::operator[](const std::string& channel) const {
  auto it = index_.find(channel);
  if (it == index_.end())
    throw std::out_of_range("history: no channel '" + channel + "' (channels: " + joined(names_) + ")");
  return columns_[it->second];
}

const std::string& History::unit(const std::string& channel) const {
  (*this)[channel];
  return units_[index_.at(channel)];
}

double History::at(const std::string& channel, double t) const {
  const std::vector<double>& v = (*this)[channel];
  if (time_.empty() || t < time_.front() || t > time_.back())
    throw std::out_of_range("history: t = " + number_to_string(t) + " s is outside the recorded time");
  auto it = std::lower_bound(time_.begin(), time_.end(), t);
  const size_t i = size_t(it - time_.begin());
  if (time_[i] == t || i == 0) return v[i];
  const double t0 = time_[i - 1], t1 = time_[i];
  return v[i - 1] + (v[i] - v[i - 1]) * (t - t0) / (t1 - t0);
}

History History::window(double t0, double t1) const {
  History h;
  for (size_t c = 0; c < names_.size(); ++c) h.add_channel(names_[c], units_[c]);
  std::vector<double> row(names_.size());
  for (size_t i = 0; i < time_.size(); ++i) {
    if (time_[i] < t0 || time_[i] > t1) continue;
    for (size_t c = 0; c < names_.size(); ++c) row[c] = columns_[c][i];
    h.append(time_[i], row);
  }
  return h;
}

History History::renamed(const std::string& from, const std::string& to) const {
  History h;
  for (size_t c = 0; c < names_.size(); ++c)
    h.add_channel(names_[c].rfind(from, 0) == 0 ? to + names_[c].substr(from.size()) : names_[c], units_[c]);
  h.time_ = time_;
  h.columns_ = columns_;
  return h;
}

History History::renamed(const std::map<std::string, std::string>& names) const {
  History h;
  for (size_t c = 0; c < names_.size(); ++c) {
    auto it = names.find(names_[c]);
    h.add_channel(it == names.end() ? names_[c] : it->second, units_[c]);
  }
  h.time_ = time_;
  h.columns_ = columns_;
  return h;
}

void History::write_csv(const std::string& path) const {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("history: cannot write '" + path + "'");
  out << "time";  // names only, as in a run's log.csv (units: History::unit)
  for (const auto& n : names_) out << ',' << n;
  out << '\n';
  for (size_t i = 0; i < time_.size(); ++i) {
    out << number_to_string(time_[i]);
    for (const auto& col : columns_) out << ',' << number_to_string(col[i]);
    out << '\n';
  }
  if (!out) throw std::runtime_error("history: error writing '" + path + "'");
}

void History::add_channel(const std::string& name, const std::string& unit) {
  if (index_.count(name)) throw std::invalid_argument("history: channel '" + name + "' added twice");
  if (!time_.empty()) throw std::logic_error("history: add every channel before the first sample");
  index_[name] = names_.size();
  names_.push_back(name);
  units_.push_back(unit);
  columns_.emplace_back();
}

void History::append(double t, const std::vector<double>& values) {
  if (values.size() != names_.size())
    throw std::invalid_argument("history: " + std::to_string(values.size()) + " values for " +
                                std::to_string(names_.size()) + " channels");
  if (!time_.empty() && !(t > time_.back()))
    throw std::invalid_argument("history: times must increase (" + number_to_string(t) + " after " +
                                number_to_string(time_.back()) + ")");
  time_.push_back(t);
  for (size_t c = 0; c < values.size(); ++c) columns_[c].push_back(values[c]);
}

double RunResult::metric(const std::string& name) const {
  auto it = metrics.find(name);
  if (it == metrics.end()) {
    std::vector<std::string> known;
    for (const auto& [k, v] : metrics) known.push_back(k);
    throw std::out_of_range("run: no metric '" + name + "' (metrics: " + joined(known) + ")");
  }
  return it->second.value;
}

// ---------------------------------------------------------------- Scenario

Scenario::Scenario(std::string scene_file) : scene_(std::move(scene_file)) {}

std::string Scenario::data_dir() { return tvsim::data_dir(); }

Scenario Scenario::installed(const std::string& name) {
  const std::string data = tvsim::data_dir();
  if (data.empty())
    throw InputError({}, "", "tvsim's data directory (share/tvsim) was not found; set TVSIM_DATA_DIR");
  return Scenario(data + "/scenes/" + name);
}

Scenario& Scenario::set(const std::string& param, const std::string& value) {
  overrides_[param] = value;
  return *this;
}

Scenario& Scenario::duration(double seconds) {
  duration_ = seconds;
  return *this;
}

Scenario& Scenario::seed(unsigned long s) {
  seed_ = long(s);
  return *this;
}

Scenario& Scenario::controller(const std::string& name, ControllerFactory factory,
                               std::map<std::string, std::string> params) {
  swaps_.push_back({name, "", std::move(factory), std::move(params), nullptr, false});
  return *this;
}

Scenario& Scenario::controller(const std::string& name, ControllerFactory factory,
                               std::map<std::string, std::string> params, ParamDecls declarations) {
  swaps_.push_back({name, "", std::move(factory), std::move(params),
                    std::make_shared<const ParamDecls>(std::move(declarations)), false});
  return *this;
}

Scenario& Scenario::controller(const std::string& name, const std::string& builtin_type,
                               std::map<std::string, std::string> params) {
  swaps_.push_back({name, builtin_type, nullptr, std::move(params), nullptr, false});
  return *this;
}

Scenario& Scenario::controller_params(const std::string& name, std::map<std::string, std::string> params) {
  swaps_.push_back({name, "", nullptr, std::move(params), nullptr, true});
  return *this;
}

Scenario& Scenario::record(std::vector<std::string> patterns) {
  record_ = std::move(patterns);
  return *this;
}

Scenario& Scenario::every(long steps) {
  if (steps < 1) throw std::invalid_argument("Scenario::every: expected a whole number of steps >= 1");
  every_ = steps;
  return *this;
}

Scenario& Scenario::out_dir(std::string dir) {
  out_dir_ = std::move(dir);
  return *this;
}

Scenario& Scenario::allow_root(std::string dir) {
  roots_.push_back(std::move(dir));
  return *this;
}

namespace {

ControllerSpec& find_controller(SceneSpec& spec, const std::string& name) {
  if (name.empty()) {
    if (spec.controllers.size() != 1)
      throw InputError({spec.file, 1}, "tvsim",
                       "the scene has " + std::to_string(spec.controllers.size()) +
                           " controllers; name the one to replace");
    return spec.controllers.front();
  }
  std::vector<std::string> known;
  for (ControllerSpec& c : spec.controllers) {
    if (c.name == name) return c;
    known.push_back(c.name);
  }
  throw InputError({spec.file, 1}, "tvsim", "no controller named '" + name + "' (controllers: " + joined(known) + ")");
}

void set_params(ParamMap& pm, const std::map<std::string, std::string>& params, const SourceLoc& loc) {
  for (const auto& [k, v] : params) pm.set(k, {v, loc});
}

}  // namespace

RunResult Scenario::run() const {
  LoadOptions lo;
  lo.overrides = overrides_;
  std::error_code ec;
  lo.allowed_roots.push_back(fs::weakly_canonical(fs::absolute(scene_), ec).parent_path().string());
  if (const std::string data = tvsim::data_dir(); !data.empty()) {
    lo.allowed_roots.push_back(data + "/assets");
    lo.allowed_roots.push_back(data + "/scenes");
    lo.search_dirs.push_back(data + "/scenes");  // a copied shipped scene finds ../assets/
  }
  for (const auto& r : roots_) lo.allowed_roots.push_back(fs::weakly_canonical(fs::absolute(r), ec).string());
  SceneSpec spec = load_scene(scene_, lo);
  if (duration_ > 0.0) spec.physics.duration = duration_;
  if (seed_ >= 0) spec.physics.seed = std::uint64_t(seed_);

  ControllerRegistry registry;
  register_builtin_controllers(registry);
  int n_swaps = 0;
  for (const Swap& s : swaps_) {
    ControllerSpec& cs = find_controller(spec, s.name);
    if (s.keep) {
      set_params(cs.params, s.params, cs.loc);
      continue;
    }
    ParamMap pm("controller", cs.loc);
    set_params(pm, s.params, cs.loc);
    cs.params = std::move(pm);
    if (!s.builtin.empty()) {
      if (!registry.has(s.builtin)) {
        std::vector<std::string> known;
        for (const auto& [k, f] : registry.all()) known.push_back(k);
        throw InputError(cs.loc, "controller", "no built-in controller '" + s.builtin + "' (known: " + joined(known) + ")");
      }
      cs.type = s.builtin;
      continue;
    }
    // A type name no scene can write (scene names have no ':'), one per swap.
    const std::string type = "test:" + cs.name + ":" + std::to_string(n_swaps++);
    if (s.decls) registry.add(type, s.factory, *s.decls);
    else registry.add(type, s.factory);
    cs.type = type;
  }

  RunOptions opt;
  opt.out_dir = out_dir_;
  opt.quiet = true;
  opt.frames = false;
  opt.plots = false;  // no figures: a swapped-in controller need not log what the scene's plots show
  opt.command_line = {"tvsim::testing", scene_};
  if (!out_dir_.empty()) opt.scene_hash = scene_hash(spec);
  auto result = std::make_shared<RunResult>();
  // What the log records (its channels, its schedule): the log's own rows, the one read of
  // each sample that its files get too (a channel's getter need not give the same value
  // twice: RunOptions::log_tap).
  const bool as_log = record_.empty() && every_ == 0;
  if (as_log)
    opt.log_tap = [result](double t, const std::vector<double>& row) {
      if (result->history.size() && !(t > result->history.time().back())) return;
      result->history.append(t, row);
    };
  Simulation sim(spec, opt, &registry);

  // Otherwise a recorder: the channels asked for, at the schedule asked for (after the controllers).
  const std::vector<std::string> patterns = record_.empty() ? spec.log.channels : record_;
  for (const auto& p : patterns) {
    bool any = false;
    for (const auto& c : sim.channels().all()) any = any || glob_match(p, c.name);
    if (!any) throw InputError(spec.log.loc, "log", "channel pattern '" + p + "' matches no channel");
  }
  std::vector<const Channel*> chans = as_log ? sim.logged_channels() : sim.channels().select(patterns);
  for (const Channel* c : chans) result->history.add_channel(c->name, c->unit);
  auto sample = [chans, result](double t) {
    std::vector<double> row(chans.size());
    for (size_t i = 0; i < chans.size(); ++i) row[i] = chans[i]->get();
    if (result->history.size() && !(t > result->history.time().back())) return;
    result->history.append(t, row);
  };
  // The log's schedule (engine/io/log_schedule.h): every n-th step, or a rate in Hz.
  const LogSchedule sched = every_ > 0          ? LogSchedule::every(every_)
                            : spec.log.rate > 0 ? LogSchedule::at_rate(spec.log.rate, spec.physics.dt)
                                                : LogSchedule::every(std::max(1L, spec.log.decimation));
  if (!as_log) {
    if (sched.every_steps() > 0)
      sim.bus().subscribe_every("tvsim::testing", Phase::PreStep, sched.every_steps(),
                                [sample](const StepInfo& s) { sample(s.t); });
    else
      sim.bus().subscribe("tvsim::testing", Phase::PreStep, 0.0, [sample, sched](const StepInfo& s) {
        if (sched.due(s.step)) sample(s.t);
      });
  }

  tvsim::RunResult r = sim.run();
  if (!as_log && (result->history.size() == 0 || result->history.time().back() < r.time)) sample(r.time);  // the last state

  RunResult out = std::move(*result);
  out.status = status_name(r.status);
  out.reason = r.reason;
  out.steps = r.steps;
  out.time = r.time;
  out.stepper = sim.world().stepper_description();
  const auto& m = r.summary.value("metrics", nlohmann::json::object());
  for (const auto& [k, v] : m.items()) {
    Metric x;
    x.value = v.contains("value") && v["value"].is_number() ? v["value"].get<double>()
                                                             : std::numeric_limits<double>::quiet_NaN();
    x.unit = v.value("unit", "");
    out.metrics[k] = x;
  }
  for (const auto& e : r.summary.value("events", nlohmann::json::array())) out.events.push_back(e.get<std::string>());
  return out;
}

// ---------------------------------------------------------------- checks

const ChannelDiff& Comparison::operator[](const std::string& channel) const {
  for (const auto& c : channels)
    if (c.channel == channel) return c;
  std::vector<std::string> known;
  for (const auto& c : channels) known.push_back(c.channel);
  throw std::out_of_range("comparison: channel '" + channel + "' was not compared (compared: " + joined(known) + ")");
}

double Comparison::max_abs() const {
  double m = 0.0;
  for (const auto& c : channels) m = std::max(m, c.max_abs);
  return m;
}

std::string Comparison::report() const {
  std::string s = "compared over [" + number_to_string(t_begin) + ", " + number_to_string(t_end) + "] s:\n";
  char buf[512];
  std::snprintf(buf, sizeof buf, "  %-28s %12s %12s %10s %12s\n", "channel", "max |a-b|", "RMS", "at t [s]", "max |b|");
  s += buf;
  for (const auto& c : channels) {
    std::snprintf(buf, sizeof buf, "  %-28s %12.4g %12.4g %10.4g %12.4g\n", c.channel.c_str(), c.max_abs, c.rms,
                  c.t_at_max, c.scale);
    s += buf;
  }
  return s;
}

namespace {

// A NaN difference (a run that diverged) makes max_abs NaN, so no bound passes.
void accumulate(ChannelDiff& d, double t, double diff, double ref, double& sq) {
  const double a = std::fabs(diff);
  if (!std::isnan(d.max_abs) && (std::isnan(a) || a > d.max_abs || d.samples == 0)) {
    d.max_abs = a;
    d.t_at_max = t;
  }
  d.scale = std::max(d.scale, std::fabs(ref));
  sq += diff * diff;
  ++d.samples;
}

}  // namespace

Comparison compare(const History& a, const History& b, const CompareOptions& o) {
  if (a.size() == 0 || b.size() == 0) throw std::invalid_argument("compare: a history is empty");
  Comparison c;
  c.t_begin = std::max({a.time().front(), b.time().front(), o.t_begin});
  c.t_end = std::min({a.time().back(), b.time().back(), o.t_end});
  if (!(c.t_begin <= c.t_end)) throw std::invalid_argument("compare: the histories do not overlap in the window asked for");
  std::vector<std::string> names;
  for (const auto& n : a.channels()) {
    if (!b.has(n)) continue;
    bool want = o.channels.empty();
    for (const auto& p : o.channels) want = want || glob_match(p, n);
    if (want) names.push_back(n);
  }
  for (const auto& p : o.channels) {
    bool any = false;
    for (const auto& n : names) any = any || glob_match(p, n);
    if (!any) throw std::invalid_argument("compare: '" + p + "' matches no channel of both histories");
  }
  if (names.empty()) throw std::invalid_argument("compare: the histories have no channel in common");
  for (const auto& n : names) {
    ChannelDiff d;
    d.channel = n;
    double sq = 0.0;
    const auto& va = a[n];
    for (size_t i = 0; i < a.size(); ++i) {
      const double t = a.time()[i];
      if (t < c.t_begin || t > c.t_end) continue;
      const double ref = b.at(n, t);
      accumulate(d, t, va[i] - ref, ref, sq);
    }
    d.rms = d.samples ? std::sqrt(sq / double(d.samples)) : 0.0;
    c.channels.push_back(d);
  }
  return c;
}

ChannelDiff against(const History& h, const std::string& channel, const std::function<double(double)>& f,
                    double t_begin, double t_end) {
  ChannelDiff d;
  d.channel = channel;
  const auto& v = h[channel];
  double sq = 0.0;
  for (size_t i = 0; i < h.size(); ++i) {
    const double t = h.time()[i];
    if (t < t_begin || t > t_end) continue;
    const double ref = f(t);
    accumulate(d, t, v[i] - ref, ref, sq);
  }
  if (d.samples == 0) throw std::invalid_argument("against: no sample of '" + channel + "' in the window");
  d.rms = std::sqrt(sq / double(d.samples));
  return d;
}

ChannelDiff drift(const History& h, const std::string& channel, double t_begin, double t_end) {
  const auto& v = h[channel];
  double first = std::numeric_limits<double>::quiet_NaN();
  for (size_t i = 0; i < h.size(); ++i)
    if (h.time()[i] >= t_begin && h.time()[i] <= t_end) {
      first = v[i];
      break;
    }
  if (std::isnan(first)) throw std::invalid_argument("drift: no sample of '" + channel + "' in the window");
  ChannelDiff d = against(h, channel, [first](double) { return first; }, t_begin, t_end);
  d.scale = std::fabs(first);
  return d;
}

History derived(const History& h, const std::string& name, const std::string& unit,
                const std::function<double(const std::function<double(const std::string&)>&)>& f) {
  History out;
  out.add_channel(name, unit);
  for (size_t i = 0; i < h.size(); ++i) {
    auto get = [&h, i](const std::string& c) { return h[c][i]; };
    out.append(h.time()[i], {f(get)});
  }
  return out;
}

}  // namespace tvsim::testing
