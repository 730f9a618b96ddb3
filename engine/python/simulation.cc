// tvsim.check, tvsim.run and tvsim.Simulation: a scene read as `tvsim run` reads it, the
// same run loop (engine/sim/simulation.h), a recorder where the log samples, and Python
// controllers in place of the scene's.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>

#include "engine/app/run_setup.h"
#include "engine/app/import_cmd.h"
#include "engine/import/import.h"
#include "engine/io/channel_table.h"
#include "engine/python/bindings.h"
#include "engine/render/recorder.h"
#include "engine/scene/load.h"
#include "engine/sim/simulation.h"
#include "tvsim/error.h"
#include "tvsim/testing.h"

namespace tvsim::python {

namespace {

using History = testing::History;

struct Request {
  std::string scene;
  std::map<std::string, std::string> overrides;
  std::vector<std::pair<std::string, py::object>> controllers;  // name -> Python controller
  std::vector<std::string> allow_roots;
  std::string out;
  bool overwrite = false, frames = false, plots = false, quiet = true, check = false, load_plugins = true;
  long max_steps = -1;
};

std::map<std::string, std::string> text_map(const py::object& d, const char* what) {
  std::map<std::string, std::string> out;
  if (d.is_none()) return out;
  if (!py::isinstance<py::dict>(d)) throw py::type_error(std::string("tvsim: ") + what + " must be a dict");
  for (auto [k, v] : d.cast<py::dict>()) out[py::str(k).cast<std::string>()] = param_text(v);
  return out;
}

std::vector<std::pair<std::string, py::object>> controller_list(const py::object& d) {
  std::vector<std::pair<std::string, py::object>> out;
  if (d.is_none()) return out;
  if (!py::isinstance<py::dict>(d))
    throw py::type_error("tvsim: controllers must be a dict {name: controller object or class}");
  for (auto [k, v] : d.cast<py::dict>()) {
    if (!is_python_controller(v))
      throw py::type_error("tvsim: controllers['" + py::str(k).cast<std::string>() +
                           "']: expected a controller (an object with update(t, plant)) or a class");
    out.emplace_back(py::str(k).cast<std::string>(), py::reinterpret_borrow<py::object>(v));
  }
  return out;
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

// The scene's controller `name`; InputError naming the ones there are.
ControllerSpec& find_controller(SceneSpec& spec, const std::string& name) {
  std::vector<std::string> known;
  for (ControllerSpec& c : spec.controllers) {
    if (c.name == name) return c;
    known.push_back(c.name);
  }
  throw InputError({spec.file, 1}, "controller",
                   "controllers={'" + name + "': ...}: the scene has no controller named '" + name + "' (controllers: " +
                       (known.empty() ? std::string("none") : join(known)) + ")");
}

// One run being built or stepped: the scene, the registry with the Python controllers, the
// simulation and the recorder. Members in this order: the simulation (destroyed first)
// refers to the spec and the registry.
class Session {
 public:
  explicit Session(const Request& rq) : rq_(rq), flags_(std::make_shared<RunFlags>()), life_(std::make_shared<Lifetime>()) {
    spec_ = std::make_unique<SceneSpec>(
        load_scene_or_model(rq.scene, scene_load_options(rq.scene, rq.overrides, rq.allow_roots), {}));
    registry_ = builtin_registry();
    for (const auto& [name, obj] : rq.controllers) {
      ControllerSpec& cs = find_controller(*spec_, name);
      cs.type = "python:" + name;  // a type no scene can name (scene names have no ':')
      registry_.add(cs.type, python_controller_factory(obj, flags_));
    }
    RunOptions opt = validation_options(rq.check || rq.frames, rq.check || rq.plots);
    opt.quiet = rq.quiet;
    opt.load_plugins = rq.load_plugins;
    opt.max_steps = rq.max_steps;
    if (!rq.out.empty()) {
      opt.out_dir = rq.out;
      opt.overwrite = rq.overwrite;
      if (rq.frames) opt.frame_sink = FrameRecorder::factory();
      if (rq.plots && !spec_->plots.empty()) opt.post_run = plots_after_run(rq.out, rq.quiet);
      opt.scene_hash = scene_hash(*spec_);
      opt.scene_copies = scene_copies(*spec_);
      opt.inputs = run_inputs(*spec_);
    }
    opt.command_line = {"tvsim.run (Python)", rq.scene};
    for (const auto& [k, v] : rq.overrides) opt.command_line.push_back("--set=" + k + "=" + v);
    for (const auto& [k, v] : rq.controllers)
      opt.command_line.push_back("--controller=" + k + "=" + py::str(py::type::of(v)).cast<std::string>());
    // The log in memory: every row the log samples, the values its files get.
    history_ = std::make_shared<History>();
    if (!rq.check)
      opt.log_tap = [h = history_](double t, const std::vector<double>& row) {
        if (h->size() && !(t > h->time().back())) return;
        h->append(t, row);
      };
    sim_ = std::make_unique<Simulation>(*spec_, opt, &registry_);
    for (const Channel* c : sim_->logged_channels()) history_->add_channel(c->name, c->unit);
  }

  ~Session() { life_->alive = false; }

  Simulation& sim() { return *sim_; }
  const SceneSpec& spec() const { return *spec_; }
  const Request& request() const { return rq_; }
  RunFlags& flags() { return *flags_; }
  const LifetimePtr& life() const { return life_; }
  const std::shared_ptr<History>& history() const { return history_; }

  void begin() {
    if (!begun_) sim_->begin();
    begun_ = true;
  }

  // Up to n steps with the GIL released, looking for Ctrl-C between chunks.
  long advance(long n) {
    begin();
    long taken = 0;
    while (taken < n && !sim_->ended() && !flags_->keyboard_interrupt) {
      const long chunk = std::min(n - taken, 2000L);
      long got = 0;
      {
        py::gil_scoped_release nogil;
        got = sim_->advance(chunk);
      }
      taken += got;
      if (PyErr_CheckSignals() != 0) {
        py::error_already_set e;
        if (!e.matches(PyExc_KeyboardInterrupt)) pending_ = std::make_unique<py::error_already_set>(std::move(e));
        flags_->keyboard_interrupt = true;
        sim_->request_stop(RunStatus::Interrupted, "KeyboardInterrupt");
      }
      if (got < chunk) break;
    }
    return taken;
  }

  RunResult end() {
    begin();
    RunResult r;
    {
      py::gil_scoped_release nogil;
      r = sim_->end();
    }
    return r;
  }

  // Raises what a Ctrl-C (or another signal handler) raised during the run, after the run
  // has ended and written its summary.
  void reraise() {
    if (pending_) {
      auto e = std::move(pending_);
      flags_->keyboard_interrupt = false;
      throw std::move(*e);
    }
    if (flags_->keyboard_interrupt) {
      flags_->keyboard_interrupt = false;
      PyErr_SetNone(PyExc_KeyboardInterrupt);
      throw py::error_already_set();
    }
  }

 private:
  Request rq_;
  std::shared_ptr<RunFlags> flags_;
  LifetimePtr life_;
  std::unique_ptr<SceneSpec> spec_;
  ControllerRegistry registry_;
  std::shared_ptr<History> history_;
  std::unique_ptr<Simulation> sim_;
  bool begun_ = false;
  std::unique_ptr<py::error_already_set> pending_;
};

// What a run returns to Python (tvsim.Result is made of it in Python).
struct RunOutput {
  std::string status, reason;
  long steps = 0;
  double time = 0.0, wall_time = 0.0;
  std::string summary;  // summary.json's text
  std::shared_ptr<History> history;
  std::string out;
};

RunOutput output(Session& s, const RunResult& r) {
  RunOutput o;
  o.status = status_name(r.status);
  o.reason = r.reason;
  o.steps = r.steps;
  o.time = r.time;
  o.wall_time = r.wall_time;
  o.summary = r.summary.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  o.history = s.history();
  o.out = s.request().out;
  return o;
}

Request make_request(const std::string& scene, const py::object& overrides, const py::object& controllers,
                     const std::vector<std::string>& allow_roots) {
  Request rq;
  rq.scene = scene;
  rq.overrides = text_map(overrides, "overrides");
  rq.controllers = controller_list(controllers);
  rq.allow_roots = allow_roots;
  return rq;
}

py::object path_text(const py::object& p) {
  if (p.is_none()) return p;
  return py::module_::import("os").attr("fspath")(p);
}

// ---------------------------------------------------------------- tvsim.Simulation

class PySimulation {
  // One caller at a time: step() and run() release the GIL, and a second thread (or a
  // controller calling back into its own simulation) must not touch the world meanwhile.
  struct Busy {
    explicit Busy(const PySimulation& s) : s_(s) {
      if (s_.busy_.exchange(true))
        throw std::runtime_error("tvsim: this Simulation is stepping (in another thread, or this is a call from "
                                 "one of its own controllers); use one Simulation per thread");
    }
    ~Busy() { s_.busy_.store(false); }
    const PySimulation& s_;
  };

 public:
  PySimulation(const std::string& scene, py::object overrides, py::object controllers,
               std::vector<std::string> allow_roots)
      : rq_(make_request(scene, overrides, controllers, allow_roots)) {
    session_ = std::make_unique<Session>(rq_);
  }

  long step(long n) {
    if (n < 0) throw py::value_error("tvsim: step(n): n >= 0");
    Busy busy(*this);
    if (finished_) throw_ended();
    const long taken = session_->advance(n);
    session_->reraise();
    return taken;
  }

  RunOutput run() {
    Busy busy(*this);
    if (finished_) throw_ended();
    session_->advance(std::numeric_limits<long>::max());
    finished_ = true;
    RunResult r = session_->end();
    RunOutput o = output(*session_, r);
    status_ = o.status;
    session_->reraise();
    return o;
  }

  void reset() {
    Busy busy(*this);
    session_.reset();
    finished_ = false;
    session_ = std::make_unique<Session>(rq_);
  }

  double time() const { return session_->sim().time(); }
  long steps() const { return session_->sim().step_index(); }
  double dt() const { return session_->spec().physics.dt; }
  double duration() const { return session_->spec().physics.duration; }
  bool ended() const { return finished_ || session_->sim().ended(); }

  py::array_t<double> state() const {
    Busy busy(*this);
    World& w = session_->sim().world();
    py::array_t<double> a(w.state_size());
    w.get_state(a.mutable_data());
    return a;
  }
  void set_state(py::array_t<double, py::array::c_style | py::array::forcecast> y) {
    Busy busy(*this);
    World& w = session_->sim().world();
    if (y.ndim() != 1 || y.shape(0) != w.state_size())
      throw py::value_error("tvsim: state: expected " + std::to_string(w.state_size()) + " numbers (state_names), got " +
                            std::to_string(y.size()));
    if (finished_) throw_ended();
    w.set_state(y.data());
  }
  std::vector<std::string> state_names() const { return session_->sim().world().state_names(); }

  double channel(const std::string& name) const {
    Busy busy(*this);
    const Channel* c = session_->sim().channels().find(name);
    if (!c) throw py::key_error("tvsim: no channel '" + name + "'");
    return c->get();
  }
  py::dict channels() const {
    Busy busy(*this);
    py::dict d;
    for (const auto& c : session_->sim().channels().all()) d[py::str(c.name)] = c.get();
    return d;
  }
  py::dict channel_units() const {
    py::dict d;
    for (const auto& c : session_->sim().channels().all()) d[py::str(c.name)] = c.unit;
    return d;
  }

  py::object plant(const py::object& name) {
    World& w = session_->sim().world();
    std::vector<Plant*> plants = w.plants();
    if (name.is_none()) {
      if (plants.empty()) throw py::value_error("tvsim: the scene has no plant");
      return plant_proxy(plants.front(), session_->life());
    }
    const std::string n = name.cast<std::string>();
    Plant* p = w.plant(n);
    if (!p) {
      std::vector<std::string> known;
      for (Plant* x : plants) known.push_back(x->name());
      throw py::key_error("tvsim: no plant '" + n + "' (plants: " + join(known) + ")");
    }
    return plant_proxy(p, session_->life());
  }
  std::vector<std::string> plant_names() {
    std::vector<std::string> out;
    for (Plant* p : session_->sim().world().plants()) out.push_back(p->name());
    return out;
  }

  // A copy of what the recorder holds so far (it grows while stepping).
  std::shared_ptr<History> log() const {
    Busy busy(*this);
    return std::make_shared<History>(*session_->history());
  }
  std::string status() const {
    if (!ended()) return "running";
    return finished_ ? status_ : "ended";
  }

 private:
  [[noreturn]] void throw_ended() const {
    py::object run_error = py::module_::import("tvsim.errors").attr("RunError");
    PyErr_SetString(run_error.ptr(), "tvsim: this simulation's run has ended (run() returned); reset() starts it again");
    throw py::error_already_set();
  }
  Request rq_;
  std::unique_ptr<Session> session_;
  mutable std::atomic<bool> busy_{false};
  bool finished_ = false;
  std::string status_;
};

}  // namespace

void bind_simulation(py::module_& m) {
  py::class_<RunOutput>(m, "RunOutput")
      .def_readonly("status", &RunOutput::status)
      .def_readonly("reason", &RunOutput::reason)
      .def_readonly("steps", &RunOutput::steps)
      .def_readonly("time", &RunOutput::time)
      .def_readonly("wall_time", &RunOutput::wall_time)
      .def_readonly("summary", &RunOutput::summary)
      .def_readonly("history", &RunOutput::history)
      .def_readonly("out", &RunOutput::out);

  m.def(
      "check",
      [](const std::string& scene, py::object overrides, py::object controllers, std::vector<std::string> allow_roots,
         bool load_plugins) {
        Request rq = make_request(scene, overrides, controllers, allow_roots);
        rq.check = true;
        rq.load_plugins = load_plugins;
        Session s(rq);
        const SceneSpec& spec = s.spec();
        py::dict d;
        d["scene"] = scene;
        d["bodies"] = spec.bodies.size();
        d["controllers"] = spec.controllers.size();
        d["steps"] = std::lround(spec.physics.duration / spec.physics.dt);
        d["dt"] = spec.physics.dt;
        d["imports"] = import_report(spec);
        return d;
      },
      py::arg("scene"), py::arg("overrides") = py::none(), py::arg("controllers") = py::none(),
      py::arg("allow_roots") = std::vector<std::string>{}, py::arg("load_plugins") = false);

  m.def(
      "run",
      [](const std::string& scene, py::object overrides, py::object controllers, py::object out, bool frames,
         bool plots, bool overwrite, bool quiet, std::vector<std::string> allow_roots, long max_steps) {
        Request rq = make_request(scene, overrides, controllers, allow_roots);
        py::object o = path_text(out);
        rq.out = o.is_none() ? std::string() : o.cast<std::string>();
        rq.frames = frames;
        rq.plots = plots;
        rq.overwrite = overwrite;
        rq.quiet = quiet;
        rq.max_steps = max_steps;
        if (rq.out.empty() && (frames || plots))
          throw py::value_error("tvsim.run: frames and plots are written to a run directory: give out=");
        Session s(rq);
        s.advance(std::numeric_limits<long>::max());
        RunResult r = s.end();
        RunOutput res = output(s, r);
        s.reraise();
        return res;
      },
      py::arg("scene"), py::arg("overrides") = py::none(), py::arg("controllers") = py::none(),
      py::arg("out") = py::none(), py::arg("frames") = false, py::arg("plots") = false, py::arg("overwrite") = false,
      py::arg("quiet") = true, py::arg("allow_roots") = std::vector<std::string>{}, py::arg("max_steps") = -1);

  py::class_<PySimulation>(m, "Simulation", py::dynamic_attr())
      .def(py::init<const std::string&, py::object, py::object, std::vector<std::string>>(), py::arg("scene"),
           py::arg("overrides") = py::none(), py::arg("controllers") = py::none(),
           py::arg("allow_roots") = std::vector<std::string>{})
      .def("step", &PySimulation::step, py::arg("n") = 1,
           "up to n physics steps (the GIL released); returns how many were taken, fewer only when the run ended")
      .def("_run", &PySimulation::run)
      .def("reset", &PySimulation::reset, "builds the run again from the scene (Python controllers get init() again)")
      .def_property_readonly("time", &PySimulation::time, "[s] simulated time, k dt")
      .def_property_readonly("steps", &PySimulation::steps, "physics steps taken, k")
      .def_property_readonly("dt", &PySimulation::dt, "[s] the physics step")
      .def_property_readonly("duration", &PySimulation::duration, "[s] the run's length")
      .def_property_readonly("ended", &PySimulation::ended, "no more steps: the duration reached, a failure, a stop")
      .def_property("state", &PySimulation::state, &PySimulation::set_state,
                    "the world's state vector, a (m,) float64 copy; assigning writes it (see state_names)")
      .def_property_readonly("state_names", &PySimulation::state_names, "one name per element of state")
      .def("channel", &PySimulation::channel, py::arg("name"), "the current value of a log channel")
      .def("channels", &PySimulation::channels, "{name: current value} of every log channel")
      .def_property_readonly("channel_units", &PySimulation::channel_units, "{name: unit} of every log channel")
      .def("plant", &PySimulation::plant, py::arg("name") = py::none(), "a plant by name (the first when None)")
      .def_property_readonly("plant_names", &PySimulation::plant_names, "the plants' names")
      .def("_log", &PySimulation::log);
}

}  // namespace tvsim::python
