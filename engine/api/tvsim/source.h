// Where a value came from: every value parsed from a scene keeps its file and line.
#pragma once

#include <string>

namespace tvsim {

struct SourceLoc {
  std::string file;  // path as the user gave it (or as resolved for includes)
  int line = 0;      // 1-based; 0 when the value did not come from a file
  bool known() const { return !file.empty(); }
};

}  // namespace tvsim
