#include "engine/sim/crash_guard.h"

#include "engine/io/log_backlog.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>

namespace tvsim {

namespace {

constexpr int kSlots = 16;
constexpr int kSignals[] = {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT};
constexpr int kSignalCount = int(sizeof kSignals / sizeof kSignals[0]);

std::atomic<CrashGuard*> g_slots[kSlots];
struct sigaction g_previous[kSignalCount];
std::atomic<bool> g_installed{false};
std::mutex g_install_mutex;

// A small text buffer for the handler: no allocation.
struct Buf {
  char data[512];
  std::size_t n = 0;
  void put(const char* s) {
    while (*s && n < sizeof data) data[n++] = *s++;
  }
  void put_long(long v) {
    char tmp[24];
    int k = 0;
    bool neg = v < 0;
    unsigned long u = neg ? 0UL - static_cast<unsigned long>(v) : static_cast<unsigned long>(v);
    do {
      tmp[k++] = char('0' + u % 10);
      u /= 10;
    } while (u && k < 23);
    if (neg && n < sizeof data) data[n++] = '-';
    while (k > 0 && n < sizeof data) data[n++] = tmp[--k];
  }
  // Fixed point with up to 9 decimals, trailing zeros dropped (enough for a time in s).
  void put_time(double t) {
    if (!(t >= 0) || t > 1e15) {
      put("null");
      return;
    }
    long whole = long(t);
    long frac = std::lround((t - double(whole)) * 1e9);
    if (frac >= 1000000000L) ++whole, frac -= 1000000000L;
    put_long(whole);
    if (frac == 0) return;
    char digits[10];
    for (int i = 8; i >= 0; --i) digits[i] = char('0' + frac % 10), frac /= 10;
    int last = 8;
    while (last > 0 && digits[last] == '0') --last;
    if (n < sizeof data) data[n++] = '.';
    for (int i = 0; i <= last && n < sizeof data; ++i) data[n++] = digits[i];
  }
};

const char* signal_label(int sig) {
  switch (sig) {
    case SIGSEGV: return "SIGSEGV, a memory access violation";
    case SIGBUS: return "SIGBUS, a bus error";
    case SIGFPE: return "SIGFPE, an arithmetic exception";
    case SIGILL: return "SIGILL, an illegal instruction";
    case SIGABRT: return "SIGABRT, an abort (an uncaught exception or a failed assertion)";
  }
  return "a fatal signal";
}

// How long a crash waits for the log writers to write what they were handed [ms].
constexpr int kLogWaitMs = 2000;

extern "C" void on_fatal_signal(int sig, siginfo_t* info, void* context) {
  // The writer threads are still running: let them finish the blocks they hold, so the
  // log ends with a whole row and loses only what was not handed over yet.
  wait_for_log_writers(kLogWaitMs);
  for (auto& s : g_slots)
    if (const CrashGuard* g = s.load()) g->write_crash_summary(sig);
  // Let the signal do what it would have done without us.
  int idx = -1;
  for (int i = 0; i < kSignalCount; ++i)
    if (kSignals[i] == sig) idx = i;
  if (idx >= 0) {
    const struct sigaction& prev = g_previous[idx];
    if ((prev.sa_flags & SA_SIGINFO) && prev.sa_sigaction) {
      prev.sa_sigaction(sig, info, context);
      return;
    }
    if (!(prev.sa_flags & SA_SIGINFO) && prev.sa_handler != SIG_DFL && prev.sa_handler != SIG_IGN && prev.sa_handler) {
      prev.sa_handler(sig);
      return;
    }
  }
  signal(sig, SIG_DFL);
  raise(sig);
}

// exit() called while a run is going (a plugin that calls exit(0), a library that gives
// up): the run's summary says so and the process ends with status 1, not 0 over a
// summary that says "running".
extern "C" void on_exit_during_run() {
  bool any = false;
  for (auto& s : g_slots) any = any || s.load() != nullptr;
  if (!any) return;
  wait_for_log_writers(kLogWaitMs);
  for (auto& s : g_slots)
    if (const CrashGuard* g = s.load()) g->write_crash_summary(0);
  _exit(1);
}

void install_once() {
  std::lock_guard<std::mutex> lk(g_install_mutex);
  if (g_installed.load()) return;
  std::atexit(on_exit_during_run);
  struct sigaction sa {};
  sa.sa_sigaction = on_fatal_signal;
  sa.sa_flags = SA_SIGINFO | SA_RESETHAND | SA_NODEFER;
  sigemptyset(&sa.sa_mask);
  for (int i = 0; i < kSignalCount; ++i) sigaction(kSignals[i], &sa, &g_previous[i]);
  g_installed.store(true);
}

}  // namespace

CrashGuard::CrashGuard(const std::string& summary_path, const std::string& fields, double dt)
    : path_(summary_path), tmp_(summary_path + ".crash"), fields_(fields), dt_(dt) {
  install_once();
  for (int i = 0; i < kSlots; ++i) {
    CrashGuard* expected = nullptr;
    if (g_slots[i].compare_exchange_strong(expected, this)) {
      slot_ = i;
      break;
    }
  }
}

CrashGuard::~CrashGuard() {
  if (slot_ >= 0) g_slots[slot_].store(nullptr);
}

void CrashGuard::write_crash_summary(int sig) const {
  const long k = steps_.load(std::memory_order_relaxed);
  Buf b;
  if (sig == 0) {
    b.put("{\n  \"status\": \"crashed\",\n  \"reason\": \"the process called exit() during the run (a plugin or a "
          "library it uses) after step ");
  } else {
    b.put("{\n  \"status\": \"crashed\",\n  \"reason\": \"the process died of signal ");
    b.put_long(sig);
    b.put(" (");
    b.put(signal_label(sig));
    b.put(") after step ");
  }
  b.put_long(k);
  b.put("; the log may end a little earlier\",\n  \"steps\": ");
  b.put_long(k);
  b.put(",\n  \"simulated_time\": ");
  b.put_time(double(k) * dt_);
  b.put(",\n  ");
  int fd = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return;
  bool ok = ::write(fd, b.data, b.n) == ssize_t(b.n);
  std::size_t done = 0;
  while (ok && done < fields_.size()) {
    ssize_t w = ::write(fd, fields_.data() + done, fields_.size() - done);
    if (w <= 0) ok = false;
    else done += std::size_t(w);
  }
  ok = ::write(fd, "\n}\n", 3) == 3 && ok;
  ok = ::close(fd) == 0 && ok;
  if (ok) ::rename(tmp_.c_str(), path_.c_str());
  else ::unlink(tmp_.c_str());
}

}  // namespace tvsim
