// The run-directory contract (docs/run-directory.md): who may write a run directory, what
// happens when --out already exists, and how a new run replaces a previous one.
//
//  - The path is normalised first: a trailing slash or "." names the same directory, and a
//    symbolic link is followed: the run replaces what is inside its target (the link stays).
//  - A new or empty directory is written in place.
//  - A directory that holds a tvsim run (engine/io/run_files.h) and nothing else is refused,
//    unless the caller overwrites: then the new run is written into the sibling
//    "<dir>.unfinished" and, when it ends done, swapped into place (one atomic rename), so
//    until then the directory still holds the previous, complete run. A run that ends
//    otherwise (failed, interrupted, an I/O error, a crash, a kill) stays in
//    "<dir>.unfinished" and the previous run is left as it was.
//  - A directory holding anything tvsim did not write, a directory inside a run directory,
//    and a non-empty directory that holds no run are never written into, with or without
//    overwriting; the refusal names the first stranger.
//  - One writer at a time: a lock (flock on "<dir>/.tvsim.lock", released by the kernel
//    when the process ends however it ends) refuses a second writer.
//  - Space for the summary is reserved up front (".tvsim.reserve", freed just before the
//    final summary), so a full disk still gets a summary that says how the run ended.
#pragma once

#include <cstddef>
#include <memory>
#include <string>

namespace tvsim {

class RunDirectory {
 public:
  // Claims `path` for a new run. Refusals (a run is there and overwrite is off, a foreign
  // non-empty directory, another writer holds it, not a directory) throw InputError;
  // file-system failures throw IoError. Nothing of an existing run is touched.
  static std::unique_ptr<RunDirectory> claim(const std::string& path, bool overwrite);
  // A directory whose owner (a campaign, for its cases) already made it empty and writes
  // nothing else there: written in place, without a lock.
  static std::unique_ptr<RunDirectory> managed(const std::string& path);
  ~RunDirectory();  // releases the lock (and removes the lock file)
  RunDirectory(const RunDirectory&) = delete;
  RunDirectory& operator=(const RunDirectory&) = delete;

  const std::string& path() const { return path_; }           // where the run ends up (as given, normalised)
  const std::string& work_path() const { return work_; }      // where it is written now
  bool replacing() const { return replacing_; }
  // When replacing: where the new run stays if it does not end done ("<dir>.unfinished",
  // as shown to the user); "" otherwise.
  const std::string& unfinished_path() const { return unfinished_shown_; }

  // Keeps `bytes` of the file system for what is written last (`purpose`, for the
  // message); IoError when the space is not there.
  void reserve(std::size_t bytes, const std::string& purpose = "its summary");
  void release_reserve();
  // Puts a run that is done in place: when replacing, swaps it with the previous run and
  // removes that one. IoError on failure (the new run then stays in work_path()).
  void commit();
  // A run that did not end done: when replacing, it stays in work_path() and the previous
  // run is left as it was; otherwise the same as commit().
  void keep_unfinished();
  // Start-up failed before the run began: removes what the claim created (the new
  // directory or the staging directory); a previous run is left as it was.
  void abandon();

 private:
  RunDirectory() = default;
  std::string path_, real_, work_, unfinished_shown_;
  bool replacing_ = false, created_ = false, managed_ = false, done_ = false, swapped_ = false;
  int lock_fd_ = -1, work_lock_fd_ = -1;
  std::string reserve_file_;
};

// An exclusive lock on a directory (flock on "<dir>/.tvsim.lock") for as long as it lives
// (a campaign's directory); InputError when another process holds it.
class DirectoryLock {
 public:
  explicit DirectoryLock(const std::string& dir);
  ~DirectoryLock();
  DirectoryLock(const DirectoryLock&) = delete;
  DirectoryLock& operator=(const DirectoryLock&) = delete;

 private:
  std::string dir_;
  int fd_ = -1;
};


}  // namespace tvsim
