#include "engine/sim/run_directory.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include <fmt/format.h>

#include "tvsim/error.h"
#include "engine/io/io_error.h"
#include "engine/io/json_file.h"
#include "engine/io/run_files.h"

namespace fs = std::filesystem;

namespace tvsim {

namespace {

constexpr const char* kLockName = ".tvsim.lock";
constexpr const char* kReserveName = ".tvsim.reserve";
constexpr const char* kUnfinishedSuffix = ".unfinished";  // a replacing run, until it is done
constexpr const char* kLegacyNextSuffix = ".tvsim-next";  // what tvsim 0.1 called it
constexpr const char* kOldSuffix = ".tvsim-old";

std::string host_name() {
  char buf[256] = {0};
  if (gethostname(buf, sizeof buf - 1) != 0) return "?";
  return buf;
}

[[noreturn]] void refuse(const std::string& what) { throw InputError({}, "--out", what); }

std::string read_small(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return "";
  char buf[256];
  std::size_t n = std::fread(buf, 1, sizeof buf - 1, f);
  std::fclose(f);
  std::string s(buf, n);
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  return s;
}

// Takes the lock of `dir`; refuses when another process holds it.
int lock_dir(const std::string& dir, const std::string& shown) {
  const std::string p = dir + "/" + kLockName;
  for (int attempt = 0; attempt < 20; ++attempt) {
    int fd = ::open(p.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) throw_io("create", p, errno);
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int err = errno;
      ::close(fd);
      if (err == EWOULDBLOCK) {
        std::string who = read_small(p);
        refuse(fmt::format("'{}' is being written by another tvsim ({}); wait for it to end or choose another "
                           "directory",
                           shown, who.empty() ? "a process that holds its lock" : who));
      }
      throw_io("lock", p, err);
    }
    // The lock file may have been removed or replaced between open and flock (its owner
    // ended): then this lock guards nothing; take the current file's lock instead.
    struct stat a {}, b {};
    if (::fstat(fd, &a) == 0 && ::stat(p.c_str(), &b) == 0 && a.st_ino == b.st_ino && a.st_dev == b.st_dev) {
      const std::string who = fmt::format("pid {} on host {}\n", ::getpid(), host_name());
      if (::ftruncate(fd, 0) == 0) (void)write_all(fd, who.data(), who.size());
      return fd;
    }
    ::close(fd);
  }
  refuse(fmt::format("cannot take the lock of '{}': its lock file keeps changing", shown));
}

void unlock_dir(int& fd, const std::string& dir) {
  if (fd < 0) return;
  const std::string p = dir + "/" + kLockName;
  struct stat a {}, b {};
  if (::fstat(fd, &a) == 0 && ::stat(p.c_str(), &b) == 0 && a.st_ino == b.st_ino && a.st_dev == b.st_dev)
    ::unlink(p.c_str());
  ::close(fd);
  fd = -1;
}

// Entries other than the lock and the space reserve.
std::vector<std::string> contents(const std::string& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string();
    if (n != kLockName && n != kReserveName && n != ".tvsim.log-reserve") out.push_back(n);
  }
  if (ec) throw_io("read", dir, ec.value());
  return out;
}

std::string status_of(const std::string& dir) {
  try {
    nlohmann::json j = read_json_file(dir + "/summary.json");
    if (j.is_object() && j.contains("status") && j["status"].is_string()) return j["status"].get<std::string>();
  } catch (const std::exception&) {
  }
  return "unknown";
}

void make_dir(const std::string& dir, bool* created) {
  if (::mkdir(dir.c_str(), 0755) == 0) {
    if (created) *created = true;
    return;
  }
  if (errno != EEXIST) throw_io("create", dir, errno);
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) refuse(fmt::format("'{}' exists and is not a directory", dir));
}

}  // namespace

DirectoryLock::DirectoryLock(const std::string& dir) : dir_(dir), fd_(lock_dir(dir, dir)) {}
DirectoryLock::~DirectoryLock() { unlock_dir(fd_, dir_); }

std::unique_ptr<RunDirectory> RunDirectory::managed(const std::string& path) {
  std::unique_ptr<RunDirectory> d(new RunDirectory());
  d->path_ = d->work_ = d->real_ = path;
  d->managed_ = true;
  std::error_code ec;
  fs::create_directories(path, ec);
  if (ec) throw_io("create", path, ec.value());
  return d;
}

namespace {

// What a run directory's manifest says it holds (the fixed names of tvsim 0.1 without one).
RunOutputs outputs_of(const std::string& dir) {
  auto m = read_tvsim_manifest(dir);
  return m ? run_outputs(*m) : run_outputs(nlohmann::json());
}

// A directory left by an earlier replacing run of the same directory (this process holds
// that directory's lock, so no one writes it): removed when it holds a tvsim run and
// nothing else, refused otherwise.
void remove_stale(const std::string& dir, const std::string& shown, const std::string& target) {
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(dir, ec))) return;
  if (fs::is_symlink(fs::symlink_status(dir, ec)) || !fs::is_directory(dir, ec))
    refuse(fmt::format("'{}' is in the way (tvsim keeps an unfinished replacement of '{}' there) and is not a run "
                       "directory tvsim wrote; move it away",
                       shown, target));
  if (!fs::is_empty(dir, ec)) {
    if (!is_run_directory(dir))
      refuse(fmt::format("'{}' is in the way (tvsim keeps an unfinished replacement of '{}' there) and holds no "
                         "tvsim run; move it away",
                         shown, target));
    const std::string s = first_stranger(dir, outputs_of(dir));
    if (!s.empty())
      refuse(fmt::format("'{}' (an unfinished replacement of '{}') holds '{}', which tvsim did not write; move it "
                         "away",
                         shown, target, s));
  }
  fs::remove_all(dir, ec);
  if (ec) throw_io("remove the unfinished run", shown, ec.value());
}

}  // namespace

std::unique_ptr<RunDirectory> RunDirectory::claim(const std::string& path, bool overwrite) {
  if (path.empty()) refuse("an empty path");
  std::unique_ptr<RunDirectory> d(new RunDirectory());
  // "D/", "D/." and "D" are one directory; a symbolic link is followed to its target.
  const auto strip = [](fs::path p) {
    p = p.lexically_normal();
    while (!p.has_filename() && p.has_relative_path()) p = p.parent_path();
    return p.empty() ? fs::path(".") : p;
  };
  const fs::path given = strip(path);
  std::error_code ec;
  const fs::path abs = strip(fs::absolute(given, ec));
  if (ec) throw_io("resolve", path, ec.value());
  if (fs::is_symlink(fs::symlink_status(abs, ec)) && !fs::exists(abs, ec))
    refuse(fmt::format("'{}' is a symbolic link to '{}', which does not exist; create the target or choose "
                       "another directory",
                       path, fs::read_symlink(abs, ec).string()));
  const fs::path real = fs::weakly_canonical(abs, ec);
  if (ec) throw_io("resolve", path, ec.value());
  if (real == real.root_path()) refuse(fmt::format("'{}' is the root directory", path));
  // Shown as given, unless the last part is a link: then the place it leads to.
  const bool same_place = fs::weakly_canonical(abs.parent_path(), ec) / abs.filename() == real;
  const bool dots = given.filename() == "." || given.filename() == "..";
  const std::string shown = same_place && !dots ? given.string() : real.string();
  d->path_ = shown;
  d->real_ = real.string();
  if (fs::exists(real, ec) && !fs::is_directory(real, ec))
    refuse(fmt::format("'{}' exists and is not a directory", shown));
  // Never inside another run directory (one being written, or a finished one that a later
  // --overwrite of it would have to delete).
  for (fs::path p = real.parent_path(); !p.empty(); p = p.parent_path()) {
    if (is_run_directory(p.string()))
      refuse(fmt::format("'{}' is inside the run directory '{}'; tvsim does not write a run into another run: "
                         "choose a directory outside it",
                         shown, p.string()));
    if (p == p.root_path()) break;
  }
  const fs::path parent = real.parent_path();
  fs::create_directories(parent, ec);
  if (ec) throw_io("create", parent.string(), ec.value());
  make_dir(d->real_, &d->created_);
  try {
    d->lock_fd_ = lock_dir(d->real_, shown);
    const auto entries = contents(d->real_);
    if (entries.empty()) {
      d->work_ = d->real_;
      return d;
    }
    if (!is_run_directory(d->real_))
      refuse(fmt::format("'{}' is not empty and holds no tvsim run (it has '{}'{}); tvsim writes only into a new "
                         "or empty directory or replaces a run directory: choose another --out",
                         shown, entries.front(), entries.size() > 1 ? fmt::format(" and {} more", entries.size() - 1) : ""));
    const std::string stranger = first_stranger(d->real_, outputs_of(d->real_));
    if (!stranger.empty())
      refuse(fmt::format("'{}' holds a tvsim run and also '{}', which tvsim did not write; tvsim replaces only a "
                         "directory that holds nothing but a run (--overwrite included): move '{}' out, or choose "
                         "another --out",
                         shown, stranger, stranger));
    if (!overwrite)
      refuse(fmt::format("'{}' holds a previous run (status: {}); pass --overwrite to replace it (it stays until "
                         "the new run ends done), or choose another directory",
                         shown, status_of(d->real_)));
    d->replacing_ = true;
    d->work_ = d->real_ + kUnfinishedSuffix;
    d->unfinished_shown_ = shown + kUnfinishedSuffix;
    remove_stale(d->real_ + kLegacyNextSuffix, shown + kLegacyNextSuffix, shown);
    remove_stale(d->work_, d->unfinished_shown_, shown);
    make_dir(d->work_, nullptr);
    d->work_lock_fd_ = lock_dir(d->work_, d->unfinished_shown_);
  } catch (...) {
    unlock_dir(d->lock_fd_, d->real_);
    if (d->created_) ::rmdir(d->real_.c_str());
    d->done_ = true;
    throw;
  }
  return d;
}

RunDirectory::~RunDirectory() {
  release_reserve();
  unlock_dir(work_lock_fd_, replacing_ && swapped_ ? real_ : work_);
  unlock_dir(lock_fd_, real_.empty() ? path_ : real_);
}

void RunDirectory::reserve(std::size_t bytes, const std::string& purpose) {
  reserve_file_ = work_ + "/" + kReserveName;
  int fd = ::open(reserve_file_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    const int err = errno;
    reserve_file_.clear();
    throw_io("create", work_ + "/" + kReserveName, err);
  }
  int err = ::posix_fallocate(fd, 0, off_t(bytes));
  if (err == EOPNOTSUPP || err == EINVAL) {  // the file system cannot preallocate: write zeros
    std::string zeros(64 * 1024, '\0');
    err = 0;
    for (std::size_t done = 0; done < bytes && err == 0; done += zeros.size())
      err = write_all(fd, zeros.data(), std::min(zeros.size(), bytes - done));
  }
  if (::close(fd) != 0 && err == 0) err = errno;
  if (err != 0) {
    ::unlink(reserve_file_.c_str());
    reserve_file_.clear();
    throw IoError(fmt::format("no room in '{}': cannot reserve {} kB for {}: {}", work_, bytes / 1024, purpose,
                              std::strerror(err)));
  }
}

void RunDirectory::release_reserve() {
  if (reserve_file_.empty()) return;
  ::unlink(reserve_file_.c_str());
  reserve_file_.clear();
}

void RunDirectory::commit() {
  release_reserve();
  if (!replacing_ || done_) {
    done_ = true;
    return;
  }
  if (::renameat2(AT_FDCWD, work_.c_str(), AT_FDCWD, real_.c_str(), RENAME_EXCHANGE) != 0) {
    const int err = errno;
    if (err != EINVAL && err != ENOSYS && err != ENOTSUP) throw_io("move the new run into", path_, err);
    // No atomic exchange on this file system: two renames (a crash between them leaves
    // the previous run in <dir>.tvsim-old and the new one in <dir>.unfinished).
    const std::string old = real_ + kOldSuffix;
    std::error_code ec;
    fs::remove_all(old, ec);
    if (std::rename(real_.c_str(), old.c_str()) != 0) throw_io("move the previous run out of", path_, errno);
    if (std::rename(work_.c_str(), real_.c_str()) != 0) {
      const int e2 = errno;
      (void)std::rename(old.c_str(), real_.c_str());
      throw_io("move the new run into", path_, e2);
    }
    done_ = swapped_ = true;
    unlock_dir(lock_fd_, old);
    fs::remove_all(old, ec);
    return;
  }
  done_ = swapped_ = true;
  // work_ now holds the previous run (and the lock file this process holds on it).
  unlock_dir(lock_fd_, work_);
  std::error_code ec;
  fs::remove_all(work_, ec);
}

void RunDirectory::keep_unfinished() {
  if (!replacing_) return commit();
  release_reserve();
  done_ = true;  // the new run stays in work_, the previous one in real_
}

void RunDirectory::abandon() {
  release_reserve();
  if (done_ || managed_) {
    done_ = true;
    return;
  }
  done_ = true;
  std::error_code ec;
  if (replacing_) {
    unlock_dir(work_lock_fd_, work_);
    fs::remove_all(work_, ec);
    return;
  }
  // A new directory (or one that was empty): remove what the run wrote.
  for (const char* f : {"summary.json", "manifest.json", "log.csv", "log.h5", "log_columns.json", "summary.json.tmp",
                        "manifest.json.tmp", "log_columns.json.tmp"})
    fs::remove(fs::path(work_) / f, ec);
  fs::remove_all(fs::path(work_) / "frames", ec);
  fs::remove_all(fs::path(work_) / "scene", ec);
  unlock_dir(lock_fd_, real_);
  if (created_) ::rmdir(real_.c_str());
}

}  // namespace tvsim
