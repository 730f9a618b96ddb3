#include "engine/io/csv_log.h"

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include <fmt/format.h>

namespace tvsim {

CsvLog::CsvLog(const std::string& path, std::vector<const Channel*> channels)
    : path_(path), channels_(std::move(channels)) {
  f_ = std::fopen(path.c_str(), "wb");
  if (!f_) throw std::runtime_error(fmt::format("cannot write {}: {}", path, std::strerror(errno)));
  std::setvbuf(f_, nullptr, _IOFBF, 1 << 16);
  line_ = "time[s]";
  for (const Channel* c : channels_) {
    line_ += ',';
    line_ += channel_header(c->name, c->unit);
  }
  line_ += '\n';
  std::fwrite(line_.data(), 1, line_.size(), f_);
}

CsvLog::~CsvLog() {
  if (f_) std::fclose(f_);
}

void CsvLog::sample(double t) {
  line_.clear();
  fmt::format_to(std::back_inserter(line_), "{}", t);
  for (const Channel* c : channels_) {
    line_ += ',';
    fmt::format_to(std::back_inserter(line_), "{}", c->get());
  }
  line_ += '\n';
  std::fwrite(line_.data(), 1, line_.size(), f_);
  ++rows_;
}

void CsvLog::flush() {
  if (f_) std::fflush(f_);
}

}  // namespace tvsim
