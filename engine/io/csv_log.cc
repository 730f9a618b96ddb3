#include "engine/io/csv_log.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <fmt/compile.h>
#include <fmt/format.h>

#include "engine/io/io_error.h"
#include "engine/io/log_backlog.h"

namespace tvsim {

namespace {

constexpr size_t kRowsPerBlock = kCsvRowsPerBlock;
constexpr size_t kMaxQueuedBlocks = kCsvMaxQueuedBlocks;

// Shortest round-trip decimal form of v (fmt's "{}"), appended to text.
void append_number(std::string& text, double v) {
  char buf[40];  // the longest shortest form of a double is 24 characters
  const char* end = fmt::format_to(buf, FMT_COMPILE("{}"), v);
  text.append(buf, size_t(end - buf));
}

}  // namespace

CsvLog::CsvLog(const std::string& path, std::vector<const Channel*> channels)
    : path_(path), channels_(std::move(channels)), sampler_(channels_), width_(channels_.size() + 1) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw_io("write", path, errno);
  std::string header = "time";  // names only: units are in log_columns.json (engine/io/log_writer.h)
  for (const Channel* c : channels_) {
    header += ',';
    header += c->name;
  }
  header += '\n';
  if (int err = write_all(fd_, header.data(), header.size())) {
    (void)::ftruncate(fd_, 0);
    ::close(fd_);
    fd_ = -1;
    throw_io("write", path, err);
  }
  bytes_good_ = static_cast<long long>(header.size());
  block_.reserve(kRowsPerBlock * width_);
  last_hand_over_ = std::chrono::steady_clock::now();
  register_log_backlog(&backlog_);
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
  if (writer_.joinable()) writer_.join();
  unregister_log_backlog(&backlog_);
  if (fd_ >= 0) ::close(fd_);
}

void CsvLog::sample(double t) {
  const size_t at = block_.size();
  block_.resize(at + width_);  // within the block's reserve: no allocation
  block_[at] = t;
  sampler_.sample(block_.data() + at + 1);
  row_added();
}

void CsvLog::append(double t, const double* values) {
  block_.push_back(t);
  block_.insert(block_.end(), values, values + (width_ - 1));
  row_added();
}

void CsvLog::row_added() {
  ++rows_;
  if (block_.size() >= kRowsPerBlock * width_) {
    hand_over();
  } else if ((rows_ & 7) == 0 &&
             std::chrono::duration<double>(std::chrono::steady_clock::now() - last_hand_over_).count() >= kLogHoldSeconds) {
    hand_over();  // a slow run: its rows go to the file within kLogHoldSeconds
  }
}

void CsvLog::hand_over() {
  last_hand_over_ = std::chrono::steady_clock::now();
  if (block_.empty()) return;
  std::unique_lock<std::mutex> lk(m_);
  done_.wait(lk, [this] { return queue_.size() < kMaxQueuedBlocks; });
  queue_.push_back(std::move(block_));
  backlog_.fetch_add(1);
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

void CsvLog::fail(int err, const std::string& what) {
  std::lock_guard<std::mutex> lk(m_);
  if (error_.empty()) error_ = io_message(what, path_, err);
  failed_.store(true);
}

void CsvLog::write_block(const std::vector<double>& block, std::string& text) {
  if (failed() || fd_ < 0) return;  // after a failure nothing more is written
  text.clear();
  long rows = 0;
  for (size_t i = 0; i < block.size(); i += width_) {
    append_number(text, block[i]);
    for (size_t j = 1; j < width_; ++j) {
      text += ',';
      append_number(text, block[i + j]);
    }
    text += '\n';
    ++rows;
  }
  size_t written = 0;
  int err = write_all(fd_, text.data(), text.size(), &written);
  if (err == 0) {
    bytes_good_ += static_cast<long long>(text.size());
    std::lock_guard<std::mutex> lk(m_);
    rows_written_ += rows;
    return;
  }
  // Keep the complete rows that reached the file; cut the partial one.
  size_t keep = 0;
  long kept_rows = 0;
  for (size_t i = 0; i < written; ++i)
    if (text[i] == '\n') keep = i + 1, ++kept_rows;
  bytes_good_ += static_cast<long long>(keep);
  if (::ftruncate(fd_, bytes_good_) != 0) {
    // Cannot cut the partial row (very unusual): say so in the error.
    fail(err, fmt::format("write (and cut back to {} bytes)", bytes_good_));
  }
  {
    std::lock_guard<std::mutex> lk(m_);
    rows_written_ += kept_rows;
  }
  fail(err, "write");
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
    backlog_.fetch_sub(1);
    lk.lock();
    busy_ = false;
    spare_.push_back(std::move(block));
    done_.notify_all();
  }
}

std::string CsvLog::error() const {
  std::lock_guard<std::mutex> lk(m_);
  return error_;
}

long CsvLog::rows_written() const {
  std::lock_guard<std::mutex> lk(m_);
  return rows_written_;
}

void CsvLog::flush() {
  hand_over();
  std::unique_lock<std::mutex> lk(m_);
  done_.wait(lk, [this] { return queue_.empty() && !busy_; });
  if (!error_.empty()) throw IoError(error_);
}

void CsvLog::close() {
  flush();
  if (fd_ < 0) return;
  int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) {
    const int err = errno;
    fail(err, "close");
    throw IoError(error());
  }
}

}  // namespace tvsim
