// What the log writers still hold, for a fatal-signal handler (engine/sim/crash_guard.h):
// each log's writer thread keeps a count of the blocks handed to it and not yet in the
// file; the handler waits until every count is zero (or a timeout) before it writes the
// crash summary and lets the signal end the process, so a crash loses only the rows
// sampled since the last hand-over, and never cuts a row (docs/run-directory.md).
#pragma once

#include <atomic>

namespace tvsim {

// [s] wall time a sampled row waits at most before it goes to its log's writer.
constexpr double kLogHoldSeconds = 0.5;

// At most kLogBacklogSlots logs at once are waited for (more are not, and lose what
// their writer holds at a crash).
constexpr int kLogBacklogSlots = 32;

void register_log_backlog(const std::atomic<int>* pending);
void unregister_log_backlog(const std::atomic<int>* pending);

// Async-signal-safe: waits (nanosleep) until every registered count is zero or
// timeout_ms has passed; true when they all reached zero.
bool wait_for_log_writers(int timeout_ms);

}  // namespace tvsim
