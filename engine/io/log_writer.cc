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
  void sample_row(double t, const double* values) override { log_.sample_row(t, values); }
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

// Several backends fed the same samples.
class FanOut : public LogWriter {
 public:
  FanOut(std::vector<std::unique_ptr<LogWriter>> logs, std::vector<const Channel*> channels)
      : logs_(std::move(logs)), channels_(std::move(channels)), row_(channels_.size()) {}
  // One read of every channel for all the backends.
  void sample(double t) override {
    for (size_t i = 0; i < channels_.size(); ++i) row_[i] = channels_[i]->get();
    sample_row(t, row_.data());
  }
  void sample_row(double t, const double* values) override { for (auto& l : logs_) l->sample_row(t, values); }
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
  std::vector<const Channel*> channels_;
  std::vector<double> row_;
};

bool ends_with(const std::string& s, const char* suffix) {
  const std::string x(suffix);
  return s.size() >= x.size() && s.compare(s.size() - x.size(), x.size(), x) == 0;
}

std::string last_part(const std::string& name) {
  const auto dot = name.rfind('.');
  return dot == std::string::npos ? name : name.substr(dot + 1);
}

}  // namespace

std::string describe_channel(const std::string& name) {
  const std::string leaf = last_part(name);
  if (leaf.empty()) return "";
  const auto has = [&](const char* s) { return name.find(s) != std::string::npos; };
  const auto digit = [&](std::size_t i) { return leaf.size() > i && std::isdigit(static_cast<unsigned char>(leaf[i])); };
  // Attitude controllers (controllers/attitude): body axes.
  if (has(".rate_err.")) return "body rate error, " + leaf + " (body axes)";
  if (has(".err.")) return "attitude error, rotation vector component " + leaf + " (body axes)";
  if (ends_with(name, ".err")) return "attitude error angle (rotation from the desired attitude)";
  if (has(".xt.")) return "attitude error in the controller's representation (Gibbs or MRP), " + leaf;
  if (has(".s.")) return "sliding variable, " + leaf;
  if (has(".tau.")) return "commanded torque, " + leaf + " (body axes)";
  if (has(".ahat.")) return "estimated inertia parameter " + leaf;
  if (has(".aerr.")) return "error of the inertia parameter estimate " + leaf;
  if (ends_with(name, ".sigma")) return "adaptation term s^T Y ahat";
  if (ends_with(name, ".kappa")) return "switching gain";
  if (ends_with(name, ".V")) return "Lyapunov function";
  // Plants (engine/physics): base, composite mass properties, joints, effectors.
  if (has(".base.tau_")) return "torque delivered on the base, " + leaf.substr(4) + " (body axes)";
  if (has(".base.q") && leaf.size() == 2) return "base attitude quaternion, component " + leaf.substr(1);
  if (has(".base.w")) return "base angular velocity, " + leaf.substr(1) + " (body axes)";
  if (has(".base.v")) return "base velocity, " + leaf.substr(1) + " (world)";
  if (has(".base.")) return "base position, " + leaf + " (world)";
  if (has(".I.")) return "composite inertia about the centre of mass, " + leaf + " (body axes)";
  if (has(".L.")) return "angular momentum about the centre of mass, " + leaf + " (world)";
  if (has(".com.")) return "centre of mass, " + leaf + " (world)";
  if (ends_with(name, ".energy")) return "mechanical energy";
  if (ends_with(name, ".burnt")) return "fuel burnt so far";
  if (ends_with(name, ".mdot")) return "mass flow rate";
  if (ends_with(name, ".thrust")) return "thrust";
  if (ends_with(name, ".throttle")) return "throttle (fraction of the step the engine is on)";
  if (ends_with(name, ".omega")) return "slosh mode natural frequency";
  if (ends_with(name, ".k")) return "slosh spring stiffness";
  if (ends_with(name, ".length")) return "slosh pendulum length";
  if (ends_with(name, ".mass")) return "mass";
  if (leaf == "q") return "joint position";
  if (leaf == "qd") return "joint velocity";
  if (leaf == "tau") return "joint torque command";
  if (leaf.size() == 2 && leaf[0] == 'q') return "joint rotation quaternion, component " + leaf.substr(1);
  if (leaf.size() == 2 && leaf[0] == 'w') return "joint angular velocity, " + leaf.substr(1);
  // Manipulator controllers (controllers/basic, controllers/manipulator): per joint j.
  if (leaf[0] == 'e' && digit(1)) return "tracking error, joint " + leaf.substr(1);
  if (leaf.rfind("ev", 0) == 0 && digit(2)) return "reference velocity error, joint " + leaf.substr(2);
  if (leaf.rfind("tau", 0) == 0 && digit(3)) return "commanded torque, joint " + leaf.substr(3);
  if (leaf[0] == 'U') return "robustness gain";
  return "";
}

std::vector<LogColumn> log_columns(const std::vector<const Channel*>& channels) {
  std::vector<LogColumn> out;
  out.push_back({"time", "s", "simulated time"});
  for (const Channel* c : channels) out.push_back({c->name, c->unit, describe_channel(c->name)});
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
  return std::make_unique<FanOut>(std::move(logs), std::move(channels));
}

nlohmann::json log_columns_json(const std::vector<LogColumn>& cols, const std::vector<std::string>& files,
                                double rate_hz) {
  nlohmann::json c = nlohmann::json::array();
  for (const auto& col : cols) c.push_back({{"name", col.name}, {"unit", col.unit}, {"description", col.description}});
  return {{"format", "tvsim-log-columns/1"}, {"files", files}, {"rate", rate_hz}, {"columns", c}};
}

}  // namespace tvsim
