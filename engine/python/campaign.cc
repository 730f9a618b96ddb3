// Campaigns and reports from Python: `tvsim sweep` and `tvsim report` as the command runs
// them (engine/app/sweep_cmd.h, engine/app/report.h).
#include <pybind11/stl.h>

#include <array>
#include <csignal>

#include "engine/app/report.h"
#include "engine/app/sweep_cmd.h"
#include "engine/python/bindings.h"
#include "engine/sim/simulation.h"

namespace tvsim::python {

namespace {

// The campaign installs the command's handlers (SIGINT, SIGTERM and SIGHUP end it cleanly,
// SIGPIPE ignored); Python's are put back afterwards, and a Ctrl-C that stopped the
// campaign is raised as KeyboardInterrupt.
class SavedSignals {
 public:
  SavedSignals() {
    for (size_t i = 0; i < kSignals.size(); ++i) sigaction(kSignals[i], nullptr, &saved_[i]);
  }
  ~SavedSignals() {
    for (size_t i = 0; i < kSignals.size(); ++i) sigaction(kSignals[i], &saved_[i], nullptr);
  }

 private:
  static constexpr std::array<int, 4> kSignals{SIGINT, SIGTERM, SIGHUP, SIGPIPE};
  std::array<struct sigaction, 4> saved_{};
};

}  // namespace

void bind_campaign(py::module_& m) {
  m.def(
      "_sweep",
      [](const std::string& file, const std::string& out, int jobs, bool retry_failed, const std::string& keep,
         const std::vector<std::string>& allow_roots, bool quiet, bool list) {
        SweepArgs a;
        a.file = file;
        a.out = out;
        a.jobs = jobs;
        a.retry_failed = retry_failed;
        a.keep = keep;
        a.allow_roots = allow_roots;
        a.quiet = quiet;
        a.list = list;
        int rc = 0, sig = 0;
        {
          SavedSignals saved;
          py::gil_scoped_release nogil;
          interrupt_signal().store(0);
          rc = run_sweep_command(a, {"tvsim.sweep (Python)", file, "--out", out});
          sig = interrupt_signal().exchange(0);
        }
        if (sig == SIGINT) {
          PyErr_SetNone(PyExc_KeyboardInterrupt);
          throw py::error_already_set();
        }
        return rc;
      },
      py::arg("file"), py::arg("out"), py::arg("jobs") = 0, py::arg("retry_failed") = false, py::arg("keep") = "none",
      py::arg("allow_roots") = std::vector<std::string>{}, py::arg("quiet") = true, py::arg("list") = false);

  m.def(
      "_report",
      [](const std::vector<std::string>& dirs, const std::string& out) {
        ReportOptions o;
        o.out = out;
        return write_run_report(dirs, o);
      },
      py::arg("run_dirs"), py::arg("out") = "");
  m.def(
      "_campaign_report", [](const std::string& dir, const std::string& out) {
        ReportOptions o;
        o.out = out;
        return write_campaign_report(dir, o);
      },
      py::arg("campaign_dir"), py::arg("out") = "");
}

}  // namespace tvsim::python
