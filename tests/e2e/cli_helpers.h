// Runs the tvsim binary as a user would, capturing its exit code and output.
#pragma once

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace tvsim::testing {

struct CommandResult {
  int exit_code = -1;
  std::string out, err;
};

inline std::string read_file(const std::filesystem::path& p) {
  std::ifstream is(p, std::ios::binary);
  std::ostringstream ss;
  ss << is.rdbuf();
  return ss.str();
}

inline std::filesystem::path fresh_dir(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() / ("tvsim_e2e_" + std::to_string(::getpid())) / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

// args are appended to the tvsim binary's path as they are (quote them yourself).
inline CommandResult run_tvsim(const std::string& args, const std::string& tag = "cmd") {
  auto d = fresh_dir("out_" + tag);
  std::string cmd = std::string(TVSIM_BINARY) + " " + args + " >" + (d / "stdout").string() + " 2>" +
                    (d / "stderr").string();
  int status = std::system(cmd.c_str());
  CommandResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_file(d / "stdout");
  r.err = read_file(d / "stderr");
  return r;
}

inline std::string scene(const std::string& rel) { return std::string(TVSIM_SOURCE_DIR) + "/" + rel; }
inline std::string fixture(const std::string& rel) { return std::string(TVSIM_TEST_DIR) + "/fixtures/" + rel; }

}  // namespace tvsim::testing
