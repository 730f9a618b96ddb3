// The run's log, whatever the file format: log.csv (text, engine/io/csv_log.h) and/or
// log.h5 (HDF5, engine/io/hdf5_log.h), plus the column sidecar log_columns.json.
//
// Column names are the channel names alone ("time", "ctl.err.x"), so a tool indexes them
// as written (pandas: df["ctl.err.x"]). Units and descriptions live in the sidecar, which
// the manifest names ("log": {"columns": "log_columns.json", ...}), and, in log.h5, in
// each dataset's attributes "unit" and "description".
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/io/channel_table.h"

namespace tvsim {

// One log backend. sample() runs on the stepping thread and only copies values; the
// formatting and the writing happen on a writer thread of each backend.
class LogWriter {
 public:
  virtual ~LogWriter() = default;  // closes without throwing (call close() to see errors)
  virtual void sample(double t) = 0;  // reads every channel now
  // The same with the channels' values read already (one per channel, in order): several
  // backends and the run's other readers then hold the values of one read. A channel's
  // getter need not give the same value twice (an effector's force is that of the last
  // stage the physics evaluated, which a probe of the dynamics by another getter moves).
  virtual void sample_row(double t, const double* values) = 0;
  virtual void flush() = 0;           // every row sampled so far is in the file(s); throws on I/O errors
  virtual void close() = 0;           // flush, then close; throws on I/O errors
  virtual bool failed() const = 0;    // an I/O error happened (the run loop may stop)
  virtual std::string error() const = 0;
  virtual long rows() const = 0;      // rows sampled
  virtual long rows_written() const { return rows(); }  // complete rows in the file(s) (fewer after an I/O error)
  virtual std::vector<std::string> files() const = 0;  // file names in the run directory
};

struct LogColumn {
  std::string name, unit, description;
};

// The columns of a log of these channels: "time" [s] first. Descriptions come from the
// channel naming conventions of the engine and the built-in controllers (log_columns.cc);
// a channel without a known meaning gets "".
std::vector<LogColumn> log_columns(const std::vector<const Channel*>& channels);
std::string describe_channel(const std::string& name);

// Formats: "csv", "hdf5"; std::invalid_argument for any other.
std::unique_ptr<LogWriter> open_log(const std::string& dir, const std::vector<std::string>& formats,
                                    std::vector<const Channel*> channels, double rate_hz);

// log_columns.json: {"format": "tvsim-log-columns/1", "files": [...], "rate": Hz (or null
// when it varies), "columns": [{"name", "unit", "description"}, ...]}.
nlohmann::json log_columns_json(const std::vector<LogColumn>& cols, const std::vector<std::string>& files,
                                double rate_hz);
constexpr const char* kLogColumnsFile = "log_columns.json";

}  // namespace tvsim
