// log.csv: a header "time[s],arm.q1[rad],..." and one row per logged sample. Numbers are
// written in the shortest form that reads back to the same double, so a log is exact and
// the same run gives the same bytes.
#pragma once

#include <cstdio>
#include <string>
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
  void flush();
  long rows() const { return rows_; }

 private:
  std::FILE* f_ = nullptr;
  std::string path_;
  std::vector<const Channel*> channels_;
  std::string line_;
  long rows_ = 0;
};

}  // namespace tvsim
