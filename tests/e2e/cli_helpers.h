// Runs the tvsim binary as a user would, capturing its exit code and output.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tests/read_file.h"

namespace tvsim::testing {

struct CommandResult {
  int exit_code = -1;
  std::string out, err;
};

inline std::filesystem::path fresh_dir(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() / ("tvsim_e2e_" + std::to_string(::getpid())) / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

// The binary under test: TVSIM_BINARY, or $TVSIM_TEST_BINARY when set (to run these tests
// against another build, e.g. to see a new test fail on the code before a fix).
inline std::string tvsim_binary() {
  const char* other = std::getenv("TVSIM_TEST_BINARY");
  return other && *other ? other : TVSIM_BINARY;
}

// args are appended to the tvsim binary's path as they are (quote them yourself).
inline CommandResult run_tvsim(const std::string& args, const std::string& tag = "cmd") {
  auto d = fresh_dir("out_" + tag);
  std::string cmd = tvsim_binary() + " " + args + " >" + (d / "stdout").string() + " 2>" +
                    (d / "stderr").string();
  int status = std::system(cmd.c_str());
  CommandResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_file(d / "stdout");
  r.err = read_file(d / "stderr");
  return r;
}

// Starts tvsim with the given arguments (no shell), output to files in `d`.
inline pid_t spawn_tvsim(const std::vector<std::string>& args, const std::filesystem::path& d) {
  const std::string bin = tvsim_binary();
  pid_t pid = fork();
  if (pid == 0) {
    FILE* o = std::freopen((d / "stdout").c_str(), "w", stdout);
    FILE* e = std::freopen((d / "stderr").c_str(), "w", stderr);
    (void)o;
    (void)e;
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(bin.c_str()));
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(bin.c_str(), argv.data());
    _exit(127);
  }
  return pid;
}

// The exit code, or -1 when the process did not exit (killed by a signal: see wait_status).
inline int wait_exit(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

inline int wait_status(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return status;
}

inline std::vector<std::string> lines(const std::string& s) {
  std::vector<std::string> out;
  size_t b = 0;
  for (size_t e; (e = s.find('\n', b)) != std::string::npos; b = e + 1) out.push_back(s.substr(b, e - b));
  return out;
}

inline std::string scene(const std::string& rel) { return std::string(TVSIM_SOURCE_DIR) + "/" + rel; }
inline std::string fixture(const std::string& rel) { return std::string(TVSIM_TEST_DIR) + "/fixtures/" + rel; }

}  // namespace tvsim::testing
