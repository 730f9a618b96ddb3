// log.csv: a header "time,arm.q1,..." (channel names; units in log_columns.json) and one row per logged sample. Numbers are
// written in the shortest form that reads back to the same double, so a log is exact and
// the same run gives the same bytes.
//
// Sampling only copies the channel values (through a ChannelSampler: one call per group of
// channels); a writer thread formats and writes them, so
// the text formatting (most of a logged row's cost) stays off the stepping thread. At most
// a few blocks of rows wait for the writer (memory stays bounded); flush() waits until
// every sampled row is in the file. A block goes to the writer when it holds
// kCsvRowsPerBlock rows or kLogHoldSeconds of wall time after the previous one, whichever
// comes first, so what a killed process loses is bounded (docs/run-directory.md).
//
// The file holds whole rows: blocks of complete lines go to the file in write(2) calls (no
// stdio buffer that a killed process would lose halfway), a fatal signal's handler waits
// for the writer (engine/io/log_backlog.h), and when a write fails (a full disk, a file
// size limit) the file is cut back to the end of its last complete row. Only SIGKILL,
// which no handler sees, can stop the kernel in the middle of a write: then the last line
// may be cut at a 4 kB page of the file (the readers drop a last line without its newline).
// After a failure nothing more is written; failed() turns true at once (the run loop polls
// it to stop the run), and flush() and close() throw IoError naming the file and the
// system's reason.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "engine/io/channel_table.h"
#include "engine/io/log_backlog.h"

namespace tvsim {

constexpr std::size_t kCsvRowsPerBlock = 64;  // rows handed to the writer at once
constexpr std::size_t kCsvMaxQueuedBlocks = 8;  // blocks that may wait for the writer

class CsvLog {
 public:
  // Creates (truncates) the file and writes the header; IoError when that fails.
  CsvLog(const std::string& path, std::vector<const Channel*> channels);
  ~CsvLog();  // closes without throwing (call close() to see errors)
  CsvLog(const CsvLog&) = delete;
  CsvLog& operator=(const CsvLog&) = delete;

  void sample(double t);  // reads every channel now (each group of channels once)
  void append(double t, const double* values);  // a row read elsewhere: one value per channel
  void flush();           // every row sampled so far is written to the file; IoError on failure
  void close();           // flush, then close the file; IoError on failure
  bool failed() const { return failed_.load(std::memory_order_relaxed); }
  std::string error() const;         // "" or what failed
  long rows() const { return rows_; }  // rows sampled
  long rows_written() const;           // complete rows in the file

 private:
  void row_added();  // counts the row just added; hands the block over when full or held too long
  void hand_over();  // queue the block being filled for the writer
  void writer_loop();
  void write_block(const std::vector<double>& block, std::string& text);
  void fail(int err, const std::string& what);

  int fd_ = -1;
  std::string path_;
  std::vector<const Channel*> channels_;
  ChannelSampler sampler_;
  size_t width_ = 1;  // numbers per row (time and the channels)
  std::vector<double> block_;
  long rows_ = 0;
  long rows_written_ = 0;     // guarded by m_
  long long bytes_good_ = 0;  // file length up to the last complete row (writer thread)

  mutable std::mutex m_;
  std::condition_variable work_, done_;
  std::deque<std::vector<double>> queue_;
  std::vector<std::vector<double>> spare_;
  bool busy_ = false, stop_ = false;
  std::atomic<bool> failed_{false};
  std::atomic<int> backlog_{0};  // blocks handed over and not yet written (engine/io/log_backlog.h)
  std::string error_;
  std::thread writer_;
  std::chrono::steady_clock::time_point last_hand_over_;
};

}  // namespace tvsim
