// The plugin API for Python: the Plant a controller reads and commands, its context
// (parameters, log channels, stop), the metrics of finish(), and the adapter that runs a
// Python controller object on the step bus as a C++ controller.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cmath>
#include <cstring>
#include <sstream>

#include "engine/python/bindings.h"
#include "tvsim/error.h"
#include "tvsim/params.h"
#include "tvsim/plant.h"

namespace tvsim::python {

void check_alive(const LifetimePtr& life, const char* what) {
  if (!life || !life->alive)
    throw std::runtime_error(std::string("tvsim: this ") + what +
                             " belongs to a simulation that has ended or was reset; it is no longer valid");
}

std::string format_python_error(py::error_already_set& e) {
  try {
    py::module_ tb = py::module_::import("traceback");
    py::list lines = tb.attr("format_exception")(e.type(), e.value(), e.trace());
    std::string s;
    for (const auto& l : lines) s += l.cast<std::string>();
    while (!s.empty() && s.back() == '\n') s.pop_back();
    return s;
  } catch (...) {
    return e.what();
  }
}

std::string param_text(const py::handle& v) {
  if (py::isinstance<py::str>(v)) return v.cast<std::string>();
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? "true" : "false";
  if (py::isinstance<py::int_>(v)) return py::str(v).cast<std::string>();
  if (py::isinstance<py::float_>(v)) return number_to_string(v.cast<double>());
  if (py::hasattr(v, "__float__") && !py::hasattr(v, "__len__")) return number_to_string(v.cast<double>());
  if (py::isinstance<py::sequence>(v) || py::hasattr(v, "__array__")) {
    std::string s;
    for (const auto& x : py::iter(v.attr("__iter__")())) s += (s.empty() ? "" : " ") + param_text(x);
    return s;
  }
  throw py::type_error("tvsim: a parameter value must be a str, a number, a bool or a sequence of numbers, not " +
                       py::str(py::type::of(v)).cast<std::string>());
}

namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

// Copies an array-like into out (resized): a scalar is one number.
void to_vector(const Array& a, VecX& out, const char* what) {
  if (a.ndim() > 1) throw py::value_error(std::string("tvsim: ") + what + ": expected a 1-d array");
  out.resize(a.size());
  if (a.size()) std::memcpy(out.data(), a.data(), sizeof(double) * size_t(a.size()));
}

Vec3 to_vec3(const Array& a, const char* what) {
  if (a.size() != 3 || a.ndim() > 1)
    throw py::value_error(std::string("tvsim: ") + what + ": expected 3 numbers, got " + std::to_string(a.size()));
  return Vec3(a.data()[0], a.data()[1], a.data()[2]);
}

py::array_t<double> to_array(const VecX& v) {
  py::array_t<double> a(v.size());
  if (v.size()) std::memcpy(a.mutable_data(), v.data(), sizeof(double) * size_t(v.size()));
  return a;
}

// ---------------------------------------------------------------- the plant

struct PlantProxy {
  Plant* plant = nullptr;
  LifetimePtr life;
  VecX scratch;
  Plant& get() const {
    check_alive(life, "plant");
    return *plant;
  }
};

// Writes the plant's q or qd into a float64 array of dof() numbers (no allocation).
void read_into(PlantProxy& p, py::array_t<double, py::array::c_style> out, bool rates) {
  Plant& pl = p.get();
  if (out.ndim() != 1 || out.shape(0) != pl.dof())
    throw py::value_error("tvsim: read_q/read_qd: expected a float64 array of shape (" + std::to_string(pl.dof()) +
                          ",)");
  if (!out.writeable()) throw py::value_error("tvsim: read_q/read_qd: the array is read-only");
  p.scratch.resize(pl.dof());
  if (rates) pl.read_qd(p.scratch);
  else pl.read_q(p.scratch);
  std::memcpy(out.mutable_data(), p.scratch.data(), sizeof(double) * size_t(p.scratch.size()));
}

// ---------------------------------------------------------------- parameters, channels, metrics

struct ParamsProxy {
  const ParamMap* params = nullptr;
  LifetimePtr life;
  const ParamMap& get() const {
    check_alive(life, "parameter map");
    return *params;
  }
};

struct ChannelsProxy {
  Channels* channels = nullptr;
  LifetimePtr life;
  std::string owner;
};

struct MetricsProxy {
  Metrics* metrics = nullptr;
  LifetimePtr life;
};

struct ContextProxy {
  std::string name;
  double dt = 0, period = 0, duration = 0;
  std::uint64_t seed = 0;
  py::object plant, params, channels;
  std::function<void(RunStatus, const std::string&)> stop;
  LifetimePtr life;
};

RunStatus status_from(const std::string& s) {
  if (s == "done") return RunStatus::Done;
  if (s == "failed") return RunStatus::Failed;
  if (s == "interrupted") return RunStatus::Interrupted;
  throw py::value_error("tvsim: stop(status, reason): status is 'done', 'failed' or 'interrupted', not '" + s + "'");
}

// ---------------------------------------------------------------- the adapter

class PyController final : public Controller {
 public:
  PyController(PyHandle obj, std::shared_ptr<RunFlags> flags) : obj_(std::move(obj)), flags_(std::move(flags)) {}
  ~PyController() override { life_->alive = false; }

  void init(ControllerContext& ctx) override {
    py::gil_scoped_acquire gil;
    ctx_ = &ctx;
    const py::object& o = obj_.get();
    try {
      update_ = PyHandle(o.attr("update"));
      if (py::hasattr(o, "reset")) reset_ = PyHandle(o.attr("reset"));
      if (py::hasattr(o, "finish")) finish_ = PyHandle(o.attr("finish"));
      plant_ = PyHandle(plant_proxy(ctx.plant, life_));
      if (py::hasattr(o, "init")) {
        ContextProxy c;
        c.name = ctx.name;
        c.dt = ctx.dt;
        c.period = ctx.period;
        c.duration = ctx.duration;
        c.seed = ctx.seed;
        c.plant = plant_.get();
        c.params = py::cast(ParamsProxy{ctx.params, life_});
        c.channels = py::cast(ChannelsProxy{ctx.channels, life_, ctx.name});
        c.stop = ctx.stop;
        c.life = life_;
        o.attr("init")(py::cast(std::move(c)));
      }
    } catch (py::error_already_set& e) {
      setup_error(e, "init");
    }
    // A Python controller is not the type the scene names: the element's parameters are
    // offered to it (ctx.params), and those it does not read are no error.
    if (ctx.params)
      for (const auto& [k, v] : ctx.params->values()) (void)ctx.params->has(k), (void)ctx.params->string(k);
  }

  void reset() override {
    if (!reset_) return;
    py::gil_scoped_acquire gil;
    try {
      reset_.get()();
    } catch (py::error_already_set& e) {
      setup_error(e, "reset");
    }
  }

  void update(double t, Plant& plant) override {
    (void)plant;  // the same plant as ctx.plant, whose proxy is made once
    py::gil_scoped_acquire gil;
    try {
      update_.get()(t, plant_.get());
    } catch (py::error_already_set& e) {
      run_error(e, "update");
    }
  }

  void finish(Metrics& metrics) override {
    if (!finish_) return;
    py::gil_scoped_acquire gil;
    auto life = std::make_shared<Lifetime>();
    try {
      finish_.get()(py::cast(MetricsProxy{&metrics, life}));
    } catch (py::error_already_set& e) {
      life->alive = false;
      run_error(e, "finish");
    }
    life->alive = false;
  }

 private:
  std::string name() const { return ctx_ ? ctx_->name : std::string("?"); }

  // In init() or reset(): bad input at the controller's element. A tvsim.InputError raised
  // by ctx.params.fail() keeps the parameter's own line.
  [[noreturn]] void setup_error(py::error_already_set& e, const char* where) {
    if (e.matches(PyExc_KeyboardInterrupt)) throw;
    py::object input_error = py::module_::import("tvsim.errors").attr("InputError");
    if (e.matches(input_error)) {
      py::object v = e.value();
      SourceLoc loc{v.attr("file").cast<std::string>(), v.attr("line").cast<int>()};
      throw InputError(loc, v.attr("element").cast<std::string>(), v.attr("detail").cast<std::string>());
    }
    const SourceLoc loc = ctx_ && ctx_->params ? ctx_->params->loc() : SourceLoc{};
    throw InputError(loc, "controller",
                     "Python controller '" + name() + "' raised in " + where + "():\n" + format_python_error(e));
  }

  // In update() or finish(): the run fails with the traceback; Ctrl-C interrupts it.
  void run_error(py::error_already_set& e, const char* where) {
    if (e.matches(PyExc_KeyboardInterrupt)) {
      if (flags_) flags_->keyboard_interrupt = true;
      if (ctx_ && ctx_->stop) ctx_->stop(RunStatus::Interrupted, "KeyboardInterrupt");
      return;
    }
    throw RunError("Python controller '" + name() + "' raised in " + where + "():\n" + format_python_error(e));
  }

  PyHandle obj_, update_, reset_, finish_, plant_;
  std::shared_ptr<RunFlags> flags_;
  ControllerContext* ctx_ = nullptr;
  LifetimePtr life_ = std::make_shared<Lifetime>();
};

}  // namespace

py::object plant_proxy(Plant* plant, LifetimePtr life) { return py::cast(PlantProxy{plant, std::move(life), {}}); }

bool is_python_controller(const py::handle& o) { return py::hasattr(o, "update") || PyType_Check(o.ptr()); }

ControllerFactory python_controller_factory(py::object spec, std::shared_ptr<RunFlags> flags) {
  PyHandle h(std::move(spec));
  return [h, flags]() -> std::unique_ptr<Controller> {
    py::gil_scoped_acquire gil;
    py::object o = h.get();
    // A class (or a factory function) makes a new controller per run; an object is reused.
    if (PyType_Check(o.ptr()) || !py::hasattr(o, "update")) {
      try {
        o = o();
      } catch (py::error_already_set& e) {
        throw InputError({}, "controller", "making a Python controller raised:\n" + format_python_error(e));
      }
    }
    if (!py::hasattr(o, "update"))
      throw InputError({}, "controller",
                       "a Python controller needs an update(t, plant) method; got " +
                           py::str(py::type::of(o)).cast<std::string>());
    return std::make_unique<PyController>(PyHandle(o), flags);
  };
}

void bind_api(py::module_& m) {
  py::class_<Pose>(m, "Pose", "A rigid transform: position p [m] and orientation q (w, x, y, z) in the parent frame.")
      .def(py::init([](const Array& p, const Array& q) {
             Pose x;
             x.p = to_vec3(p, "Pose(p, q): p");
             if (q.size() != 4) throw py::value_error("tvsim: Pose(p, q): q is 4 numbers w, x, y, z");
             x.q = Quat(q.data()[0], q.data()[1], q.data()[2], q.data()[3]).normalized();
             return x;
           }),
           py::arg("p"), py::arg("q"))
      .def_property_readonly("p", [](const Pose& x) { return to_array(x.p); }, "position [m], shape (3,)")
      .def_property_readonly(
          "q", [](const Pose& x) { return to_array(Vec4(x.q.w(), x.q.x(), x.q.y(), x.q.z())); },
          "orientation quaternion (w, x, y, z), shape (4,)")
      .def("rotation", [](const Pose& x) { return Mat3(x.q.toRotationMatrix()); },
           "the rotation matrix parent_R_frame, shape (3, 3)")
      .def("__repr__", [](const Pose& x) {
        std::ostringstream s;
        s << "Pose(p=[" << x.p.x() << ", " << x.p.y() << ", " << x.p.z() << "], q=[" << x.q.w() << ", " << x.q.x()
          << ", " << x.q.y() << ", " << x.q.z() << "])";
        return s.str();
      });

  py::class_<MassProperties>(m, "MassProperties", "Mass [kg], centre of mass com [m] and inertia [kg m^2] about it.")
      .def_readonly("mass", &MassProperties::mass, "[kg]")
      .def_property_readonly("com", [](const MassProperties& x) { return to_array(x.com); }, "[m], shape (3,)")
      .def_property_readonly("inertia", [](const MassProperties& x) { return Mat3(x.inertia); },
                             "[kg m^2] about com, shape (3, 3)");

  py::class_<PlantProxy>(m, "Plant", R"(The plant a controller reads and commands (the C++ tvsim::Plant).

Sizes: n = dof(). q, qd: (n,) float64 [rad or m], [rad/s or m/s], in the order of
joint_names(). base_pose(): world_T_base. base_angular_velocity(): body axes [rad/s].
Commands are held (zero-order hold) until the controller's next update.)")
      .def("name", [](const PlantProxy& p) { return p.get().name(); }, "the body's name in the scene")
      .def("time", [](const PlantProxy& p) { return p.get().time(); }, "[s]")
      .def("dof", [](const PlantProxy& p) { return p.get().dof(); }, "number of actuated joint coordinates n")
      .def("q", [](const PlantProxy& p) { return to_array(p.get().q()); },
           "actuated joint coordinates [rad or m], a new (n,) float64 array")
      .def("qd", [](const PlantProxy& p) { return to_array(p.get().qd()); },
           "actuated joint rates [rad/s or m/s], a new (n,) float64 array")
      .def("read_q", [](PlantProxy& p, py::array_t<double, py::array::c_style> out) { read_into(p, out, false); },
           py::arg("out"), "q into an existing (n,) float64 array (no allocation)")
      .def("read_qd", [](PlantProxy& p, py::array_t<double, py::array::c_style> out) { read_into(p, out, true); },
           py::arg("out"), "qd into an existing (n,) float64 array (no allocation)")
      .def("joint_names", [](const PlantProxy& p) { return p.get().joint_names(); }, "n names, tree order")
      .def("floating_base", [](const PlantProxy& p) { return p.get().floating_base(); })
      .def("base_pose", [](const PlantProxy& p) { return p.get().base_pose(); }, "world_T_base (Pose)")
      .def("base_linear_velocity", [](const PlantProxy& p) { return to_array(p.get().base_linear_velocity()); },
           "the base origin's velocity [m/s], world axes, (3,)")
      .def("base_angular_velocity", [](const PlantProxy& p) { return to_array(p.get().base_angular_velocity()); },
           "the base's angular velocity [rad/s], body axes, (3,)")
      .def(
          "set_joint_torques",
          [](PlantProxy& p, const Array& tau) {
            Plant& pl = p.get();
            to_vector(tau, p.scratch, "set_joint_torques");
            if (p.scratch.size() != pl.dof())
              throw py::value_error("tvsim: set_joint_torques: " + std::to_string(p.scratch.size()) +
                                    " torques for a plant of " + std::to_string(pl.dof()) + " actuated joints");
            pl.set_joint_torques(p.scratch);
          },
          py::arg("tau"), "n joint torques [N m, or N for prismatic joints], held until the next update")
      .def("set_base_torque", [](PlantProxy& p, const Array& t) { p.get().set_base_torque(to_vec3(t, "set_base_torque")); },
           py::arg("torque_body"), "[N m], body axes (through the attitude actuator)")
      .def("set_base_force", [](PlantProxy& p, const Array& f) { p.get().set_base_force(to_vec3(f, "set_base_force")); },
           py::arg("force_world"), "[N], world axes, at the base origin")
      .def("applied_base_torque", [](const PlantProxy& p) { return to_array(p.get().applied_base_torque()); },
           "the torque the actuators deliver after limits [N m], body axes, (3,)")
      .def("composite", [](const PlantProxy& p) { return p.get().composite(); },
           "MassProperties of the whole system: com world [m], inertia about it in base axes [kg m^2]")
      .def("composite_inertia_rate", [](const PlantProxy& p) { return Mat3(p.get().composite_inertia_rate()); },
           "d/dt of composite().inertia [kg m^2/s], (3, 3)")
      .def("angular_momentum", [](const PlantProxy& p) { return to_array(p.get().angular_momentum()); },
           "about the centre of mass, world axes [kg m^2/s], (3,)")
      .def(
          "truth",
          [](const PlantProxy& p, const std::string& key) -> py::object {
            VecX v;
            if (!p.get().truth(key, v)) return py::none();
            return to_array(v);
          },
          py::arg("key"), "a named ground-truth quantity as a float64 array (docs/plugins.md), None when unknown")
      .def("__repr__", [](const PlantProxy& p) {
        if (!p.life || !p.life->alive) return std::string("<tvsim.Plant (ended)>");
        return "<tvsim.Plant '" + p.plant->name() + "' dof=" + std::to_string(p.plant->dof()) + ">";
      });

  py::class_<ParamsProxy>(m, "Params", R"(A controller's parameters (the C++ tvsim::ParamMap): text values with
the file and line they were written at; the typed getters raise tvsim.InputError at that line.)")
      .def("has", [](const ParamsProxy& p, const std::string& n) { return p.get().has(n); }, py::arg("name"))
      .def("__contains__", [](const ParamsProxy& p, const std::string& n) { return p.get().has(n); })
      .def("keys", [](const ParamsProxy& p) {
        std::vector<std::string> k;
        for (const auto& [name, v] : p.get().values()) k.push_back(name);
        return k;
      })
      .def("__getitem__", [](const ParamsProxy& p, const std::string& n) {
        auto it = p.get().values().find(n);
        if (it == p.get().values().end()) throw py::key_error(n);
        return it->second.raw;
      })
      .def("number", [](const ParamsProxy& p, const std::string& n) { return p.get().number(n); }, py::arg("name"))
      .def("number", [](const ParamsProxy& p, const std::string& n, double d) { return p.get().number(n, d); },
           py::arg("name"), py::arg("default"))
      .def("integer", [](const ParamsProxy& p, const std::string& n) { return p.get().integer(n); }, py::arg("name"))
      .def("integer", [](const ParamsProxy& p, const std::string& n, long d) { return p.get().integer(n, d); },
           py::arg("name"), py::arg("default"))
      .def("boolean", [](const ParamsProxy& p, const std::string& n) { return p.get().boolean(n); }, py::arg("name"))
      .def("boolean", [](const ParamsProxy& p, const std::string& n, bool d) { return p.get().boolean(n, d); },
           py::arg("name"), py::arg("default"))
      .def("string", [](const ParamsProxy& p, const std::string& n) { return p.get().string(n); }, py::arg("name"))
      .def("string", [](const ParamsProxy& p, const std::string& n, const std::string& d) { return p.get().string(n, d); },
           py::arg("name"), py::arg("default"))
      .def("vector", [](const ParamsProxy& p, const std::string& n, int size) { return to_array(p.get().vector(n, size)); },
           py::arg("name"), py::arg("size") = -1, "numbers separated by spaces or commas, (size,) float64")
      .def("positive", [](const ParamsProxy& p, const std::string& n) { return p.get().positive(n); }, py::arg("name"))
      .def("positive", [](const ParamsProxy& p, const std::string& n, double d) { return p.get().positive(n, d); },
           py::arg("name"), py::arg("default"))
      .def("non_negative", [](const ParamsProxy& p, const std::string& n) { return p.get().non_negative(n); },
           py::arg("name"))
      .def("non_negative",
           [](const ParamsProxy& p, const std::string& n, double d) { return p.get().non_negative(n, d); },
           py::arg("name"), py::arg("default"))
      .def("loc_of", [](const ParamsProxy& p, const std::string& n) {
        SourceLoc l = p.get().loc_of(n);
        return py::make_tuple(l.file, l.line);
      }, py::arg("name"), "(file, line) where the parameter was written (the element's when absent)")
      .def("fail", [](const ParamsProxy& p, const std::string& n, const std::string& what) { p.get().fail(n, what); },
           py::arg("name"), py::arg("what"), "raises tvsim.InputError at the parameter's line");

  py::class_<ChannelsProxy>(m, "Channels", "Where a controller declares its log channels (in init()).")
      .def(
          "add",
          [](ChannelsProxy& c, const std::string& name, const std::string& unit, py::object getter) {
            check_alive(c.life, "channel table");
            if (!PyCallable_Check(getter.ptr())) throw py::type_error("tvsim: channels.add: the getter must be callable");
            PyHandle h(std::move(getter));
            const std::string n = name;
            c.channels->add(name, unit, [h, n]() -> double {
              py::gil_scoped_acquire gil;
              try {
                return h.get()().cast<double>();
              } catch (py::error_already_set& e) {
                throw RunError("log channel '" + n + "': its getter raised:\n" + format_python_error(e));
              } catch (const py::cast_error&) {
                throw RunError("log channel '" + n + "': its getter did not return a number");
              }
            });
          },
          py::arg("name"), py::arg("unit"), py::arg("getter"),
          "a channel `name` [unit] whose getter() -> float is called at every logged sample");

  py::class_<MetricsProxy>(m, "Metrics", "The summary's metrics, in a controller's finish().")
      .def(
          "set",
          [](MetricsProxy& x, const std::string& name, double value, const std::string& unit) {
            check_alive(x.life, "metrics table");
            x.metrics->set(name, value, unit);
          },
          py::arg("name"), py::arg("value"), py::arg("unit") = "", "a metric; a non-finite value is null in summary.json")
      .def(
          "unavailable",
          [](MetricsProxy& x, const std::string& name, const std::string& unit, const std::string& reason) {
            check_alive(x.life, "metrics table");
            x.metrics->unavailable(name, unit, reason);
          },
          py::arg("name"), py::arg("unit"), py::arg("reason"), "a metric that has no value, with the reason");

  py::class_<ContextProxy>(m, "Context", "What init(ctx) gets: the controller's name, plant, parameters, channels, times.")
      .def_readonly("name", &ContextProxy::name, "the controller's name in the scene")
      .def_readonly("dt", &ContextProxy::dt, "physics step [s]")
      .def_readonly("period", &ContextProxy::period, "this controller's period [s]")
      .def_readonly("duration", &ContextProxy::duration, "run length [s]")
      .def_readonly("seed", &ContextProxy::seed, "this controller's stream seed")
      .def_readonly("plant", &ContextProxy::plant, "the Plant it controls")
      .def_readonly("params", &ContextProxy::params, "its parameters (Params)")
      .def_readonly("channels", &ContextProxy::channels, "declare log channels here (Channels)")
      .def(
          "stop",
          [](ContextProxy& c, const std::string& status, const std::string& reason) {
            check_alive(c.life, "context");
            c.stop(status_from(status), reason);
          },
          py::arg("status"), py::arg("reason"),
          "ends the run after the current step: status 'done', 'failed' or 'interrupted'");
}

}  // namespace tvsim::python
