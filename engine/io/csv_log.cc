#include "engine/io/csv_log.h"

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include <fmt/compile.h>
#include <fmt/format.h>

namespace tvsim {

namespace {

constexpr size_t kRowsPerBlock = 64;
constexpr size_t kMaxQueuedBlocks = 8;

// Shortest round-trip decimal form of v (fmt's "{}"), appended to text.
void append_number(std::string& text, double v) {
  char buf[40];  // the longest shortest form of a double is 24 characters
  const char* end = fmt::format_to(buf, FMT_COMPILE("{}"), v);
  text.append(buf, size_t(end - buf));
}

}  // namespace

CsvLog::CsvLog(const std::string& path, std::vector<const Channel*> channels)
    : path_(path), channels_(std::move(channels)), width_(channels_.size() + 1) {
  f_ = std::fopen(path.c_str(), "wb");
  if (!f_) throw std::runtime_error(fmt::format("cannot write {}: {}", path, std::strerror(errno)));
  std::setvbuf(f_, nullptr, _IOFBF, 1 << 16);
  std::string header = "time";  // names only: units are in log_columns.json (engine/io/log_writer.h)
  for (const Channel* c : channels_) {
    header += ',';
    header += c->name;
  }
  header += '\n';
  std::fwrite(header.data(), 1, header.size(), f_);
  block_.reserve(kRowsPerBlock * width_);
  writer_ = std::thread([this] { writer_loop(); });
}

CsvLog::~CsvLog() {
  try {
    flush();
  } catch (...) {
  }
  {
    std::lock_guard<std::mutex> lk(m_);
    stop_ = true;
  }
  work_.notify_all();
  writer_.join();
  if (f_) std::fclose(f_);
}

void CsvLog::sample(double t) {
  block_.push_back(t);
  for (const Channel* c : channels_) block_.push_back(c->get());
  ++rows_;
  if (block_.size() >= kRowsPerBlock * width_) hand_over();
}

void CsvLog::hand_over() {
  if (block_.empty()) return;
  std::unique_lock<std::mutex> lk(m_);
  done_.wait(lk, [this] { return queue_.size() < kMaxQueuedBlocks; });
  queue_.push_back(std::move(block_));
  if (!spare_.empty()) {
    block_ = std::move(spare_.back());
    spare_.pop_back();
  } else {
    block_ = {};
    block_.reserve(kRowsPerBlock * width_);
  }
  block_.clear();
  lk.unlock();
  work_.notify_one();
}

void CsvLog::write_block(const std::vector<double>& block, std::string& text) {
  text.clear();
  for (size_t i = 0; i < block.size(); i += width_) {
    append_number(text, block[i]);
    for (size_t j = 1; j < width_; ++j) {
      text += ',';
      append_number(text, block[i + j]);
    }
    text += '\n';
  }
  if (std::fwrite(text.data(), 1, text.size(), f_) != text.size() && error_.empty())
    error_ = fmt::format("cannot write {}: {}", path_, std::strerror(errno));
}

void CsvLog::writer_loop() {
  std::string text;
  std::unique_lock<std::mutex> lk(m_);
  for (;;) {
    work_.wait(lk, [this] { return stop_ || !queue_.empty(); });
    if (queue_.empty()) return;  // stop_ and nothing left
    std::vector<double> block = std::move(queue_.front());
    queue_.pop_front();
    busy_ = true;
    lk.unlock();
    write_block(block, text);
    lk.lock();
    busy_ = false;
    spare_.push_back(std::move(block));
    done_.notify_all();
  }
}

void CsvLog::flush() {
  hand_over();
  std::unique_lock<std::mutex> lk(m_);
  done_.wait(lk, [this] { return queue_.empty() && !busy_; });
  if (f_) std::fflush(f_);
  if (!error_.empty()) throw std::runtime_error(error_);
}

}  // namespace tvsim
