// A small tmpfs for a test's lifetime, to fill a disk without filling the machine's.
#pragma once

#include <sys/mount.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "tests/e2e/cli_helpers.h"

namespace tvsim::testing {

// A 2 MB tmpfs for the test's lifetime (root only: skipped where mounting is not allowed).
class SmallDisk {
 public:
  explicit SmallDisk(const std::string& name, const char* size = "size=2m") : dir_(fresh_dir(name)) {
    if (::mount("tmpfs", dir_.c_str(), "tmpfs", 0, size) == 0) mounted_ = true;
    else error_ = std::strerror(errno);
  }
  ~SmallDisk() {
    if (mounted_) ::umount2(dir_.c_str(), MNT_DETACH);
  }
  bool mounted() const { return mounted_; }
  const std::string& error() const { return error_; }
  const std::filesystem::path& dir() const { return dir_; }
  // Fills the disk but `free_kb` kB.
  void fill_leaving(long free_kb) {
    std::error_code ec;
    std::filesystem::remove(dir_ / "filler", ec);
    std::ofstream f(dir_ / "filler", std::ios::binary);
    std::string block(4096, 'x');
    for (;;) {
      f.write(block.data(), long(block.size()));
      f.flush();
      if (!f) break;
    }
    f.close();
    // Now the disk is full: shrink the filler to leave the room asked for.
    const auto size = std::filesystem::file_size(dir_ / "filler", ec);
    const std::uintmax_t keep = size > std::uintmax_t(free_kb) * 1024 ? size - std::uintmax_t(free_kb) * 1024 : 0;
    std::filesystem::resize_file(dir_ / "filler", keep, ec);
  }

 private:
  std::filesystem::path dir_;
  bool mounted_ = false;
  std::string error_;
};

#define REQUIRE_SMALL_DISK(disk)                                                                               \
  if (!(disk).mounted())                                                                                       \
  GTEST_SKIP() << "cannot mount a 2 MB tmpfs here (" << (disk).error()                                          \
               << "); the full-disk tests need root and permission to mount"

}  // namespace tvsim::testing
