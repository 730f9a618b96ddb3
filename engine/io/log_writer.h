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
  virtual void sample(double t) = 0;  // reads every channel now (each group of channels once)
  virtual void append(double t, const double* values) = 0;  // a row read elsewhere, one value per channel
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

// The columns of a log of these channels: "time" [s] first, then each channel with the
// unit and the description its source declared (the element catalog for the physics,
// Channels::add for controllers; "" when a plugin gave none).
std::vector<LogColumn> log_columns(const std::vector<const Channel*>& channels);

// Formats: "csv", "hdf5"; std::invalid_argument for any other.
std::unique_ptr<LogWriter> open_log(const std::string& dir, const std::vector<std::string>& formats,
                                    std::vector<const Channel*> channels, double rate_hz);

// log_columns.json: {"format": "tvsim-log-columns/1", "files": [...], "rate": Hz (or null
// when it varies), "columns": [{"name", "unit", "description"}, ...]}.
nlohmann::json log_columns_json(const std::vector<LogColumn>& cols, const std::vector<std::string>& files,
                                double rate_hz);
constexpr const char* kLogColumnsFile = "log_columns.json";

}  // namespace tvsim
