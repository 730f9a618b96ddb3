#include "engine/io/log_reader.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "engine/io/hdf5_log.h"
#include "engine/io/log_writer.h"

namespace tvsim {

namespace fs = std::filesystem;

int RunLog::column(const std::string& name) const {
  for (std::size_t i = 0; i < names.size(); ++i) if (names[i] == name) return int(i);
  return -1;
}

RunLog read_csv_log(const std::string& path) {
  RunLog log;
  log.file = path;
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("cannot read " + path);
  std::string line;
  if (!std::getline(in, line)) throw std::invalid_argument(path + " is empty");
  std::stringstream hs(line);
  for (std::string cell; std::getline(hs, cell, ',');) {
    if (!cell.empty() && cell.back() == '\r') cell.pop_back();
    const auto lb = cell.find('[');
    std::string unit;
    if (lb != std::string::npos) {  // the old header form name[unit]
      const auto rb = cell.find(']', lb);
      unit = cell.substr(lb + 1, rb == std::string::npos ? std::string::npos : rb - lb - 1);
    }
    log.names.push_back(cell.substr(0, lb));
    log.units.push_back(unit);
    log.descriptions.emplace_back();
  }
  const fs::path side = fs::path(path).parent_path() / kLogColumnsFile;
  if (fs::exists(side)) {
    std::ifstream sin(side);
    nlohmann::json j;
    try {
      sin >> j;
    } catch (const std::exception& e) {
      throw std::invalid_argument(side.string() + ": " + e.what());
    }
    if (j.is_object() && j.contains("columns") && j["columns"].is_array()) {
      const auto text = [](const nlohmann::json& c, const char* key) {
        return c.is_object() && c.contains(key) && c[key].is_string() ? c[key].get<std::string>() : std::string();
      };
      for (const auto& c : j["columns"]) {
        const int i = log.column(text(c, "name"));
        if (i < 0) continue;
        log.units[std::size_t(i)] = text(c, "unit");
        log.descriptions[std::size_t(i)] = text(c, "description");
      }
    }
  }
  log.cols.resize(log.names.size());
  while (std::getline(in, line)) {
    if (in.eof()) break;  // a last line without its newline: cut by a killed writer
    if (line.empty()) continue;
    const char* p = line.c_str();
    for (std::size_t c = 0; c < log.cols.size(); ++c) {
      char* end = nullptr;
      const double v = std::strtod(p, &end);
      log.cols[c].push_back(end == p ? std::nan("") : v);
      p = end;
      while (*p && *p != ',') ++p;
      if (*p == ',') ++p;
    }
  }
  return log;
}

RunLog read_run_log(const std::string& dir) {
  const fs::path csv = fs::path(dir) / "log.csv", h5 = fs::path(dir) / "log.h5";
  RunLog log;
  try {
    if (fs::exists(csv) || !fs::exists(h5)) {
      log = read_csv_log(csv.string());
    } else {
      Hdf5Columns c = read_hdf5_log(h5.string());
      log.file = h5.string();
      log.names = std::move(c.names);
      log.units = std::move(c.units);
      log.descriptions = std::move(c.descriptions);
      log.cols = std::move(c.values);
    }
  } catch (const std::exception& e) {
    throw std::invalid_argument("run '" + dir + "': " + e.what());
  }
  if (log.names.empty() || log.cols[0].empty())
    throw std::invalid_argument("run '" + dir + "': " + log.file + " has no samples");
  return log;
}

}  // namespace tvsim
