// Every test process writes its temporary files under a directory of its own, removed
// when the process's tests pass (kept, and named, when one fails): the suite leaves
// nothing behind in the system's temporary directory. std::filesystem::temp_directory_path()
// and googletest's TempDir() both follow TMPDIR and TEST_TMPDIR, and processes the tests
// start (the tvsim binary) inherit them.
#include <stdlib.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <system_error>

#include <gtest/gtest.h>

namespace {

class TempRoot : public ::testing::Environment {
 public:
  void SetUp() override {
    const char* base = std::getenv("TMPDIR");
    std::string tmpl = std::string(base && *base ? base : "/tmp") + "/tvsim_test_XXXXXX";
    if (!::mkdtemp(tmpl.data())) {
      std::perror("tvsim tests: mkdtemp");
      return;  // the tests then write where they did before
    }
    root_ = tmpl;
    ::setenv("TMPDIR", root_.c_str(), 1);
    ::setenv("TEST_TMPDIR", root_.c_str(), 1);
  }
  void TearDown() override {
    if (root_.empty()) return;
    if (::testing::UnitTest::GetInstance()->Failed()) {
      std::fprintf(stderr, "tvsim tests: a test failed; its files are kept in %s\n", root_.c_str());
      return;
    }
    std::error_code ec;
    std::filesystem::remove_all(root_, ec);
  }

 private:
  std::string root_;
};

[[maybe_unused]] ::testing::Environment* const kTempRoot = ::testing::AddGlobalTestEnvironment(new TempRoot);

}  // namespace
