// A run's last word when the process dies of a fatal signal (SIGSEGV, SIGBUS, SIGFPE,
// SIGILL, SIGABRT: a crash in tvsim or in a plugin, an uncaught exception). While a guard
// lives, a signal handler replaces the run's summary.json with one whose status is
// "crashed", naming the signal and the last step reached, then lets the signal take its
// course (the previous handler, or the default action). First it waits (up to 2 s) for the
// log writers to write the blocks of rows they were handed (engine/io/log_backlog.h), so
// the log ends with a whole row. The handler only uses async-signal-safe calls (open,
// write, close, rename, nanosleep) on text prepared beforehand. A call of exit() while a
// guard lives (a plugin that calls exit(0)) gets the same summary, saying so, and the
// process ends with status 1.
#pragma once

#include <atomic>
#include <string>

namespace tvsim {

class CrashGuard {
 public:
  // summary_path: the run's summary.json. fields: the rest of the summary as JSON object
  // members ("\"scene\": ..., ..."), written after status, reason, steps and time.
  CrashGuard(const std::string& summary_path, const std::string& fields, double dt);
  ~CrashGuard();
  CrashGuard(const CrashGuard&) = delete;
  CrashGuard& operator=(const CrashGuard&) = delete;

  void set_step(long k) { steps_.store(k, std::memory_order_relaxed); }

  // Used by the signal handler (sig 0: exit() was called).
  void write_crash_summary(int sig) const;

 private:
  std::string path_, tmp_, fields_;
  double dt_;
  std::atomic<long> steps_{0};
  int slot_ = -1;
};

}  // namespace tvsim
