#include "engine/io/log_backlog.h"

#include <time.h>

namespace tvsim {

namespace {
std::atomic<const std::atomic<int>*> g_backlogs[kLogBacklogSlots];
}

void register_log_backlog(const std::atomic<int>* pending) {
  for (auto& s : g_backlogs) {
    const std::atomic<int>* expected = nullptr;
    if (s.compare_exchange_strong(expected, pending)) return;
  }
}

void unregister_log_backlog(const std::atomic<int>* pending) {
  for (auto& s : g_backlogs) {
    const std::atomic<int>* expected = pending;
    if (s.compare_exchange_strong(expected, nullptr)) return;
  }
}

bool wait_for_log_writers(int timeout_ms) {
  for (int waited = 0;; ++waited) {
    bool idle = true;
    for (auto& s : g_backlogs)
      if (const std::atomic<int>* p = s.load()) idle = idle && p->load() <= 0;
    if (idle) return true;
    if (waited >= timeout_ms) return false;
    struct timespec ms {0, 1000000};
    nanosleep(&ms, nullptr);
  }
}

}  // namespace tvsim
