// tvsim._core: the engine for Python. The package tvsim (engine/python/tvsim/) wraps it;
// docs/python.md is the interface.
#include <pybind11/pybind11.h>

#include "engine/io/io_error.h"
#include "engine/python/bindings.h"
#include "engine/sim/version.h"
#include "tvsim/controller.h"
#include "tvsim/error.h"

namespace tvsim::python {
namespace {

// C++ errors as the package's exceptions (tvsim/errors.py), with the message the command
// line prints: InputError's text is "file:line: error: element: what"; the command prints
// "error: " before an IoError's and a RunError's.
void translate(std::exception_ptr p) {
  try {
    if (p) std::rethrow_exception(p);
  } catch (const InputError& e) {
    py::object cls = py::module_::import("tvsim.errors").attr("InputError");
    py::object err = cls(e.what(), e.where().file, e.where().known() ? py::object(py::int_(e.where().line)) : py::none(),
                         e.element(), e.detail());
    PyErr_SetObject(cls.ptr(), err.ptr());
  } catch (const IoError& e) {
    py::object cls = py::module_::import("tvsim.errors").attr("IoError");
    py::object err = cls(e.what());
    PyErr_SetObject(cls.ptr(), err.ptr());
  } catch (const RunError& e) {
    py::object cls = py::module_::import("tvsim.errors").attr("RunError");
    py::object err = cls(e.what());
    PyErr_SetObject(cls.ptr(), err.ptr());
  } catch (const ParamDeclarationError& e) {
    PyErr_SetString(PyExc_RuntimeError, e.what());
  }
}

}  // namespace
}  // namespace tvsim::python

PYBIND11_MODULE(_core, m) {
  namespace tp = tvsim::python;
  namespace py = pybind11;
  m.doc() = "tvsim's engine (the package tvsim wraps it; see docs/python.md)";
  m.attr("__version__") = tvsim::tvsim_version();
  m.attr("PLUGIN_API_VERSION") = TVSIM_PLUGIN_API_VERSION;
  py::register_exception_translator(&tp::translate);
  tp::bind_api(m);
  tp::bind_simulation(m);
  tp::bind_testing(m);
  tp::bind_campaign(m);
}
