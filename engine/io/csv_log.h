// log.csv: a header "time,arm.q1,..." (channel names; units in log_columns.json) and one row per logged sample. Numbers are
// written in the shortest form that reads back to the same double, so a log is exact and
// the same run gives the same bytes.
//
// Sampling only copies the channel values; a writer thread formats and writes them, so
// the text formatting (most of a logged row's cost) stays off the stepping thread. At most
// a few blocks of rows wait for the writer (memory stays bounded); flush() waits until
// every sampled row is in the file.
#pragma once

#include <condition_variable>
#include <cstdio>
#include <deque>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "engine/io/channel_table.h"

namespace tvsim {

class CsvLog {
 public:
  CsvLog(const std::string& path, std::vector<const Channel*> channels);
  ~CsvLog();
  CsvLog(const CsvLog&) = delete;
  CsvLog& operator=(const CsvLog&) = delete;

  void sample(double t);  // reads every channel now
  void flush();           // every row sampled so far is written to the file
  long rows() const { return rows_; }

 private:
  void hand_over();  // queue the block being filled for the writer
  void writer_loop();
  void write_block(const std::vector<double>& block, std::string& text);

  std::FILE* f_ = nullptr;
  std::string path_;
  std::vector<const Channel*> channels_;
  size_t width_ = 1;  // numbers per row (time and the channels)
  std::vector<double> block_;
  long rows_ = 0;

  std::mutex m_;
  std::condition_variable work_, done_;
  std::deque<std::vector<double>> queue_;
  std::vector<std::vector<double>> spare_;
  bool busy_ = false, stop_ = false;
  std::string error_;
  std::thread writer_;
};

}  // namespace tvsim
