// The Python module tvsim._core (pybind11): what the parts of the binding share.
//
// Ownership and the GIL. Python objects that the engine keeps (a controller, a channel's
// getter) are held through PyHandle, whose last copy drops its reference with the GIL
// taken, so the engine may copy and destroy what holds them on any thread. Engine objects
// that Python sees only for a while (a plant, a controller's context, the metrics of
// finish) are given out as proxies that check a Lifetime first: a proxy kept past the
// simulation raises RuntimeError instead of reading freed memory.
#pragma once

#include <pybind11/pybind11.h>

#include <memory>
#include <string>

#include "engine/sim/simulation.h"
#include "tvsim/controller.h"

namespace tvsim::python {

namespace py = pybind11;

// A reference to a Python object that any thread may copy and release.
class PyHandle {
 public:
  PyHandle() = default;
  explicit PyHandle(py::object o)
      : p_(new py::object(std::move(o)), [](py::object* x) {
          py::gil_scoped_acquire gil;
          delete x;
        }) {}
  const py::object& get() const { return *p_; }
  explicit operator bool() const { return p_ && *p_; }

 private:
  std::shared_ptr<py::object> p_;
};

// Shared by the engine objects of one simulation and the proxies given to Python.
struct Lifetime {
  bool alive = true;
};
using LifetimePtr = std::shared_ptr<Lifetime>;
void check_alive(const LifetimePtr& life, const char* what);

// What a Python controller's run keeps outside the engine: a KeyboardInterrupt caught in a
// controller (the run then ends as "interrupted" and the call that ran it raises it again).
struct RunFlags {
  bool keyboard_interrupt = false;
};

// A ControllerFactory around a Python controller: `spec` is an instance (used for every
// run: init() is called again) or a class or other callable returning one (called once
// per run). `flags` may be null.
ControllerFactory python_controller_factory(py::object spec, std::shared_ptr<RunFlags> flags);
// True when `o` is something python_controller_factory takes (an object with update()).
bool is_python_controller(const py::handle& o);

// The text of the Python exception being handled: its traceback as Python prints it.
std::string format_python_error(py::error_already_set& e);

// Parameter values from Python: str as is, bool as true/false, numbers as their shortest
// text, sequences of numbers as "a b c".
std::string param_text(const py::handle& v);

// Proxies of the engine's plugin API for Python (engine/python/api.cc).
py::object plant_proxy(Plant* plant, LifetimePtr life);
void bind_api(py::module_& m);
void bind_testing(py::module_& m);
void bind_campaign(py::module_& m);
void bind_simulation(py::module_& m);

}  // namespace tvsim::python
