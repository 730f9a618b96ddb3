// Reads a run's log for the tools (plots, reports, tests): log.csv when the run has one,
// else log.h5. Units and descriptions come from log_columns.json (or log.h5's attributes);
// a log written before the sidecar existed ("time[s],arm.q1[rad],...") is read too.
#pragma once

#include <string>
#include <vector>

namespace tvsim {

struct RunLog {
  std::string file;  // the file read
  std::vector<std::string> names, units, descriptions;
  std::vector<std::vector<double>> cols;  // cols[c][row]; a cell that is not a number is NaN
  int column(const std::string& name) const;  // -1 when absent
};

// std::invalid_argument naming the run directory and the file when nothing can be read.
RunLog read_run_log(const std::string& run_dir);

// A log.csv alone (its header, and the sidecar beside it when there is one).
RunLog read_csv_log(const std::string& path);

}  // namespace tvsim
