// The whole of a file as bytes ("" when it cannot be read), for tests that compare what
// tvsim wrote or read.
#pragma once

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace tvsim::testing {

inline std::string read_file(const std::filesystem::path& p) {
  std::ifstream is(p, std::ios::binary);
  std::ostringstream ss;
  ss << is.rdbuf();
  return ss.str();
}

}  // namespace tvsim::testing
