// log.h5: the run's log in HDF5 (libhdf5). One 1-D float64 dataset per column at the
// root, in the CSV's column order (the file tracks creation order): "/time" [s] and
// "/<channel>" (e.g. "/ctl.err.x"), each with the string attributes "unit" and
// "description"; the root has "format" = "tvsim-log/1" and "rate" [Hz]. Datasets are
// extendible and chunked (4096 samples), not compressed: a chunk never moves once written,
// which is what lets the file survive a kill (below).
//
//   h5py:   f = h5py.File("log.h5"); f["ctl.err.x"][:], f["ctl.err.x"].attrs["unit"]
//   h5dump: h5dump -d /ctl.err.x -a /ctl.err.x/unit log.h5
//
// Like log.csv, sampling only copies values; a writer thread appends them to the datasets
// (HDF5 calls are serialised over the whole process: the library is not thread-safe).
// Values are written bit for bit, so the file reads back equal to the CSV.
//
// Faults (docs/run-directory.md): after every block of rows (kHdf5RowsPerBlock rows, or
// kLogHoldSeconds of wall time) the writer flushes the file, and HDF5 writes its metadata
// only then (the metadata cache keeps it until the flush; raw data is written through
// without a chunk cache), so the file on disk is always the one of the last flush plus raw
// data it does not yet point to. A killed process leaves a file that opens and holds every
// row up to the last flush. A write that fails (a full disk, a file size limit) stops the
// writer, the datasets are cut back to the rows of the last flush and the file is closed:
// it opens, and the run ends with an I/O error. HDF5's own clean-up at exit is turned off,
// so a file it could not close is not touched again when the process ends.
#pragma once

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "engine/io/log_backlog.h"
#include "engine/io/log_writer.h"

namespace tvsim {

constexpr const char* kLogReserveName = ".tvsim.log-reserve";  // beside log.h5 while it is written
constexpr std::size_t kHdf5RowsPerBlock = 1024;   // rows handed to the writer (and flushed) at once
constexpr std::size_t kHdf5MaxQueuedBlocks = 4;     // blocks that may wait for the writer

// Why a channel cannot be a dataset of log.h5 ("" when it can).
std::string hdf5_name_problem(const std::string& channel);

class Hdf5Log : public LogWriter {
 public:
  // Creates (truncates) the file and its datasets; IoError when that fails.
  Hdf5Log(const std::string& path, std::vector<const Channel*> channels, double rate_hz);
  ~Hdf5Log() override;
  Hdf5Log(const Hdf5Log&) = delete;
  Hdf5Log& operator=(const Hdf5Log&) = delete;

  void sample(double t) override;
  void append(double t, const double* values) override;
  void flush() override;
  void close() override;
  bool failed() const override;
  std::string error() const override;
  long rows() const override { return rows_; }
  long rows_written() const override;  // the rows of the last flush
  std::vector<std::string> files() const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<const Channel*> channels_;
  ChannelSampler sampler_;
  std::vector<double> block_;
  long rows_ = 0;
  std::chrono::steady_clock::time_point last_hand_over_;
  void row_added();  // counts the row just added; hands the block over when full or held too long
  void hand_over();
};

// Reads log.h5 back: column names in file order, their units and descriptions, values.
struct Hdf5Columns {
  std::vector<std::string> names, units, descriptions;
  std::vector<std::vector<double>> values;
};
// All columns have the same length: a file whose datasets differ (a kill during a flush)
// is read up to the shortest, and up to the last row whose time increases.
Hdf5Columns read_hdf5_log(const std::string& path);  // std::runtime_error naming the file

}  // namespace tvsim
