#include "engine/io/log_writer.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <stdexcept>

#include <fmt/format.h>

#include "engine/io/csv_log.h"
#include "engine/io/hdf5_log.h"

namespace tvsim {

namespace {

class CsvBackend : public LogWriter {
 public:
  CsvBackend(const std::string& path, std::vector<const Channel*> channels)
      : file_(std::filesystem::path(path).filename().string()), log_(path, std::move(channels)) {}
  void sample(double t) override { log_.sample(t); }
  void append(double t, const double* values) override { log_.append(t, values); }
  void flush() override { log_.flush(); }
  void close() override { log_.close(); }
  bool failed() const override { return log_.failed(); }
  std::string error() const override { return log_.error(); }
  long rows() const override { return log_.rows(); }
  long rows_written() const override { return log_.rows_written(); }
  std::vector<std::string> files() const override { return {file_}; }

 private:
  std::string file_;
  CsvLog log_;
};

// Several backends fed the same samples, read once.
class FanOut : public LogWriter {
 public:
  FanOut(std::vector<std::unique_ptr<LogWriter>> logs, const std::vector<const Channel*>& channels)
      : logs_(std::move(logs)), sampler_(channels), row_(channels.size()) {}
  void sample(double t) override {
    sampler_.sample(row_.data());
    for (auto& l : logs_) l->append(t, row_.data());
  }
  void append(double t, const double* values) override { for (auto& l : logs_) l->append(t, values); }
  void flush() override { for (auto& l : logs_) l->flush(); }
  void close() override {
    std::string first;
    for (auto& l : logs_) {
      try {
        l->close();
      } catch (const std::exception& e) {
        if (first.empty()) first = e.what();
      }
    }
    if (!first.empty()) throw std::runtime_error(first);
  }
  bool failed() const override {
    for (auto& l : logs_) if (l->failed()) return true;
    return false;
  }
  std::string error() const override {
    for (auto& l : logs_) if (l->failed()) return l->error();
    return "";
  }
  long rows() const override { return logs_.front()->rows(); }
  long rows_written() const override {
    long n = logs_.front()->rows_written();
    for (auto& l : logs_) n = std::min(n, l->rows_written());
    return n;
  }
  std::vector<std::string> files() const override {
    std::vector<std::string> out;
    for (auto& l : logs_) for (auto& f : l->files()) out.push_back(f);
    return out;
  }

 private:
  std::vector<std::unique_ptr<LogWriter>> logs_;
  ChannelSampler sampler_;
  std::vector<double> row_;
};

}  // namespace

std::vector<LogColumn> log_columns(const std::vector<const Channel*>& channels) {
  std::vector<LogColumn> out;
  out.push_back({"time", "s", "simulated time"});
  for (const Channel* c : channels) out.push_back({c->name, c->unit, c->description});
  return out;
}

std::unique_ptr<LogWriter> open_log(const std::string& dir, const std::vector<std::string>& formats,
                                    std::vector<const Channel*> channels, double rate_hz) {
  std::vector<std::unique_ptr<LogWriter>> logs;
  for (const auto& f : formats) {
    if (f == "csv") logs.push_back(std::make_unique<CsvBackend>(dir + "/log.csv", channels));
    else if (f == "hdf5") logs.push_back(std::make_unique<Hdf5Log>(dir + "/log.h5", channels, rate_hz));
    else throw std::invalid_argument(fmt::format("log format '{}' is not known (csv, hdf5)", f));
  }
  if (logs.empty()) throw std::invalid_argument("no log format given (csv, hdf5)");
  if (logs.size() == 1) return std::move(logs.front());
  return std::make_unique<FanOut>(std::move(logs), channels);
}

nlohmann::json log_columns_json(const std::vector<LogColumn>& cols, const std::vector<std::string>& files,
                                double rate_hz) {
  nlohmann::json c = nlohmann::json::array();
  for (const auto& col : cols) c.push_back({{"name", col.name}, {"unit", col.unit}, {"description", col.description}});
  return {{"format", "tvsim-log-columns/1"}, {"files", files}, {"rate", rate_hz}, {"columns", c}};
}

}  // namespace tvsim
