// log.h5: the run's log in HDF5 (libhdf5). One 1-D float64 dataset per column at the
// root, in the CSV's column order (the file tracks creation order): "/time" [s] and
// "/<channel>" (e.g. "/ctl.err.x"), each with the string attributes "unit" and
// "description"; the root has "format" = "tvsim-log/1" and "rate" [Hz]. Datasets are
// extendible, chunked (4096 samples) and compressed (shuffle + deflate level 4).
//
//   h5py:   f = h5py.File("log.h5"); f["ctl.err.x"][:], f["ctl.err.x"].attrs["unit"]
//   h5dump: h5dump -d /ctl.err.x -a /ctl.err.x/unit log.h5
//
// Like log.csv, sampling only copies values; a writer thread appends them to the datasets
// (HDF5 calls are serialised over the whole process: the library is not thread-safe).
// Values are written bit for bit, so the file reads back equal to the CSV.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "engine/io/log_writer.h"

namespace tvsim {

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
  std::vector<std::string> files() const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<const Channel*> channels_;
  ChannelSampler sampler_;
  std::vector<double> block_;
  long rows_ = 0;
  void hand_over();
};

// Reads log.h5 back: column names in file order, their units and descriptions, values.
struct Hdf5Columns {
  std::vector<std::string> names, units, descriptions;
  std::vector<std::vector<double>> values;
};
Hdf5Columns read_hdf5_log(const std::string& path);  // std::runtime_error naming the file

}  // namespace tvsim
