// tvsim.testing's C++ half: the plugin test kit (tvsim/testing.h) with Python controllers,
// histories as numpy arrays (views, no copies), and the comparisons.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "engine/python/bindings.h"
#include "tvsim/error.h"
#include "tvsim/testing.h"

namespace tvsim::python {

namespace {

namespace tt = tvsim::testing;
using HistoryPtr = std::shared_ptr<tt::History>;
constexpr double kInf = std::numeric_limits<double>::infinity();

// A read-only float64 view of a history's column; the array keeps the history alive.
py::array_t<double> view(const std::vector<double>& v, const py::object& owner) {
  py::array_t<double> a;
  if (v.empty()) {
    a = py::array_t<double>(0);
  } else {
    a = py::array_t<double>({py::ssize_t(v.size())}, {py::ssize_t(sizeof(double))}, v.data(), owner);
  }
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

const std::vector<double>& column(const tt::History& h, const std::string& c) {
  if (c == "time") return h.time();
  if (!h.has(c)) {
    std::string known = "time";
    for (const auto& n : h.channels()) known += ", " + n;
    throw py::key_error("tvsim: no channel '" + c + "' in this history (channels: " + known + ")");
  }
  return h[c];
}

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

HistoryPtr from_columns(const Array& time, const py::dict& columns, const py::object& units) {
  auto h = std::make_shared<tt::History>();
  std::vector<Array> cols;
  for (auto [k, v] : columns) {
    const std::string name = py::str(k).cast<std::string>();
    std::string unit;
    if (!units.is_none() && units.contains(k)) unit = units[k].cast<std::string>();
    h->add_channel(name, unit);
    Array a = py::cast<Array>(v);
    if (a.ndim() != 1 || a.size() != time.size())
      throw py::value_error("tvsim: History.from_columns: '" + name + "' has " + std::to_string(a.size()) +
                            " samples, time has " + std::to_string(time.size()));
    cols.push_back(a);
  }
  std::vector<double> row(cols.size());
  for (py::ssize_t i = 0; i < time.size(); ++i) {
    for (size_t c = 0; c < cols.size(); ++c) row[c] = cols[c].data()[i];
    h->append(time.data()[i], row);
  }
  return h;
}

// A Scenario and the flags of the Python controllers swapped into it.
struct PyScenario {
  tt::Scenario s;
  std::shared_ptr<RunFlags> flags = std::make_shared<RunFlags>();
};

std::map<std::string, std::string> params_of(const py::object& d) {
  std::map<std::string, std::string> out;
  if (d.is_none()) return out;
  for (auto [k, v] : d.cast<py::dict>()) out[py::str(k).cast<std::string>()] = param_text(v);
  return out;
}

struct KitOutput {
  std::string status, reason, stepper;
  long steps = 0;
  double time = 0.0;
  HistoryPtr history;
  py::dict metrics;  // name -> (value or None, unit)
  std::vector<std::string> events;
};

}  // namespace

void bind_testing(py::module_& m) {
  py::class_<tt::History, HistoryPtr>(m, "History", R"(Logged channels of one run: a time column and one
column per channel, all of one length. h[name] and h.time() are read-only float64 views (no copy).)")
      .def_static("from_columns", &from_columns, py::arg("time"), py::arg("columns"), py::arg("units") = py::none(),
                  "a history from arrays: time (n,) increasing and {name: (n,) values}, with {name: unit}")
      .def("time", [](py::object self) { return view(self.cast<const tt::History&>().time(), self); },
           "sample times [s], (n,) float64, read-only view")
      .def("__getitem__",
           [](py::object self, const std::string& c) { return view(column(self.cast<const tt::History&>(), c), self); })
      .def("__contains__", [](const tt::History& h, const std::string& c) { return c == "time" || h.has(c); })
      .def("has", &tt::History::has, py::arg("channel"))
      .def("size", &tt::History::size, "number of samples")
      .def("__len__", &tt::History::size)
      .def("channels", &tt::History::channels, "channel names in declaration order (without time)")
      .def("unit", [](const tt::History& h, const std::string& c) -> std::string {
        if (c == "time") return "s";
        column(h, c);
        return h.unit(c);
      }, py::arg("channel"))
      .def("at", &tt::History::at, py::arg("channel"), py::arg("t"), "linear interpolation at t [s]")
      .def("window", [](const tt::History& h, double t0, double t1) { return std::make_shared<tt::History>(h.window(t0, t1)); },
           py::arg("t0"), py::arg("t1"), "the samples of [t0, t1] only")
      .def("renamed",
           [](const tt::History& h, const std::string& from, const std::string& to) {
             return std::make_shared<tt::History>(h.renamed(from, to));
           },
           py::arg("prefix_from"), py::arg("prefix_to"), "channel names starting with one prefix renamed to another")
      .def("renamed",
           [](const tt::History& h, const std::map<std::string, std::string>& names) {
             return std::make_shared<tt::History>(h.renamed(names));
           },
           py::arg("names"), "whole names mapped {old: new}")
      .def("write_csv",
           [](const tt::History& h, const py::object& path) {
             h.write_csv(py::str(py::module_::import("os").attr("fspath")(path)).cast<std::string>());
           },
           py::arg("path"), "time,name,... and one row per sample, like log.csv")
      .def("__repr__", [](const tt::History& h) {
        return "<tvsim.testing.History " + std::to_string(h.channels().size()) + " channels, " +
               std::to_string(h.size()) + " samples>";
      });

  py::class_<tt::ChannelDiff>(m, "ChannelDiff", "The difference of one channel between two histories or a closed form.")
      .def_readonly("channel", &tt::ChannelDiff::channel)
      .def_readonly("max_abs", &tt::ChannelDiff::max_abs, "max |a - b| over the samples compared")
      .def_readonly("rms", &tt::ChannelDiff::rms, "sqrt(mean (a - b)^2)")
      .def_readonly("t_at_max", &tt::ChannelDiff::t_at_max, "[s] where max_abs is reached")
      .def_readonly("scale", &tt::ChannelDiff::scale, "max |b|, the reference's size")
      .def_readonly("samples", &tt::ChannelDiff::samples)
      .def("__repr__", [](const tt::ChannelDiff& d) {
        return "<ChannelDiff '" + d.channel + "' max_abs=" + number_to_string(d.max_abs) +
               " rms=" + number_to_string(d.rms) + " t_at_max=" + number_to_string(d.t_at_max) + ">";
      });

  py::class_<tt::Comparison>(m, "Comparison", "Per-channel differences over [t_begin, t_end].")
      .def_readonly("channels", &tt::Comparison::channels)
      .def_readonly("t_begin", &tt::Comparison::t_begin)
      .def_readonly("t_end", &tt::Comparison::t_end)
      .def("__getitem__", [](const tt::Comparison& c, const std::string& n) {
        for (const auto& d : c.channels) if (d.channel == n) return d;
        throw py::key_error("tvsim: channel '" + n + "' was not compared");
      })
      .def("max_abs", &tt::Comparison::max_abs, "the largest max_abs over the channels")
      .def("report", &tt::Comparison::report, "a table for a failure message")
      .def("__repr__", &tt::Comparison::report);

  m.def(
      "compare",
      [](const tt::History& a, const tt::History& b, std::vector<std::string> channels, double t0, double t1) {
        tt::CompareOptions o;
        o.channels = std::move(channels);
        o.t_begin = t0;
        o.t_end = t1;
        return tt::compare(a, b, o);
      },
      py::arg("a"), py::arg("b"), py::arg("channels") = std::vector<std::string>{}, py::arg("t_begin") = -kInf,
      py::arg("t_end") = kInf);
  m.def(
      "against",
      [](const tt::History& h, const std::string& channel, const std::function<double(double)>& f, double t0,
         double t1) { return tt::against(h, channel, f, t0, t1); },
      py::arg("history"), py::arg("channel"), py::arg("f"), py::arg("t_begin") = -kInf, py::arg("t_end") = kInf);
  m.def(
      "drift", [](const tt::History& h, const std::string& channel, double t0, double t1) { return tt::drift(h, channel, t0, t1); },
      py::arg("history"), py::arg("channel"), py::arg("t_begin") = -kInf, py::arg("t_end") = kInf);
  m.def(
      "derived",
      [](const tt::History& h, const std::string& name, const std::string& unit, py::function f) {
        return std::make_shared<tt::History>(tt::derived(
            h, name, unit, [&f](const std::function<double(const std::string&)>& get) {
              py::cpp_function getter([&get](const std::string& c) { return get(c); });
              return f(getter).cast<double>();
            }));
      },
      py::arg("history"), py::arg("name"), py::arg("unit"), py::arg("f"));

  py::class_<KitOutput>(m, "KitOutput")
      .def_readonly("status", &KitOutput::status)
      .def_readonly("reason", &KitOutput::reason)
      .def_readonly("stepper", &KitOutput::stepper)
      .def_readonly("steps", &KitOutput::steps)
      .def_readonly("time", &KitOutput::time)
      .def_readonly("history", &KitOutput::history)
      .def_readonly("metrics", &KitOutput::metrics)
      .def_readonly("events", &KitOutput::events);

  py::class_<PyScenario>(m, "Scenario")
      .def(py::init([](const py::object& scene) {
             return PyScenario{tt::Scenario(py::str(py::module_::import("os").attr("fspath")(scene)).cast<std::string>()), std::make_shared<RunFlags>()};
           }),
           py::arg("scene"))
      .def_static("installed", [](const std::string& name) { return PyScenario{tt::Scenario::installed(name), std::make_shared<RunFlags>()}; },
                  py::arg("name"))
      .def_static("data_dir", &tt::Scenario::data_dir)
      .def("set", [](PyScenario& s, const std::string& k, const py::object& v) -> PyScenario& { s.s.set(k, param_text(v)); return s; },
           py::arg("param"), py::arg("value"), py::return_value_policy::reference_internal)
      .def("plant", [](PyScenario& s, const std::string& w) -> PyScenario& { s.s.plant(w); return s; }, py::arg("which"),
           py::return_value_policy::reference_internal)
      .def("duration", [](PyScenario& s, double d) -> PyScenario& { s.s.duration(d); return s; }, py::arg("seconds"),
           py::return_value_policy::reference_internal)
      .def("seed", [](PyScenario& s, unsigned long v) -> PyScenario& { s.s.seed(v); return s; }, py::arg("seed"),
           py::return_value_policy::reference_internal)
      .def(
          "controller",
          [](PyScenario& s, const std::string& name, const py::object& c, const py::object& params) -> PyScenario& {
            if (py::isinstance<py::str>(c)) {
              s.s.controller(name, c.cast<std::string>(), params_of(params));
            } else {
              if (!is_python_controller(c))
                throw py::type_error("tvsim: Scenario.controller: expected a built-in type name, a controller object "
                                     "(with update(t, plant)) or a class");
              s.s.controller(name, python_controller_factory(c, s.flags), params_of(params));
            }
            return s;
          },
          py::arg("name"), py::arg("controller"), py::arg("params") = py::none(),
          py::return_value_policy::reference_internal)
      .def("controller_params",
           [](PyScenario& s, const std::string& name, const py::object& params) -> PyScenario& {
             s.s.controller_params(name, params_of(params));
             return s;
           },
           py::arg("name"), py::arg("params"), py::return_value_policy::reference_internal)
      .def("record", [](PyScenario& s, std::vector<std::string> p) -> PyScenario& { s.s.record(std::move(p)); return s; },
           py::arg("patterns"), py::return_value_policy::reference_internal)
      .def("every", [](PyScenario& s, long n) -> PyScenario& { s.s.every(n); return s; }, py::arg("steps"),
           py::return_value_policy::reference_internal)
      .def("out_dir", [](PyScenario& s, const py::object& d) -> PyScenario& {
             s.s.out_dir(py::str(py::module_::import("os").attr("fspath")(d)).cast<std::string>());
             return s;
           }, py::arg("dir"), py::return_value_policy::reference_internal)
      .def("allow_root", [](PyScenario& s, const py::object& d) -> PyScenario& {
             s.s.allow_root(py::str(py::module_::import("os").attr("fspath")(d)).cast<std::string>());
             return s;
           }, py::arg("dir"), py::return_value_policy::reference_internal)
      .def("_assign", [](PyScenario& s, const PyScenario& o) { s.s = o.s; })
      .def_property_readonly("scene_file", [](const PyScenario& s) { return s.s.scene_file(); })
      .def("_run", [](PyScenario& s) {
        tt::RunResult r;
        {
          py::gil_scoped_release nogil;
          r = s.s.run();
        }
        KitOutput o;
        o.status = r.status;
        o.reason = r.reason;
        o.stepper = r.stepper;
        o.steps = r.steps;
        o.time = r.time;
        o.history = std::make_shared<tt::History>(std::move(r.history));
        for (const auto& [k, v] : r.metrics)
          o.metrics[py::str(k)] = py::make_tuple(std::isnan(v.value) ? py::object(py::none()) : py::object(py::float_(v.value)), v.unit);
        o.events = r.events;
        if (s.flags->keyboard_interrupt) {
          s.flags->keyboard_interrupt = false;
          PyErr_SetNone(PyExc_KeyboardInterrupt);
          throw py::error_already_set();
        }
        return o;
      });
}

}  // namespace tvsim::python
