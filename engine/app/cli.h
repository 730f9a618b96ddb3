// The tvsim command line: run, check, plot, sweep, compare. Exit codes: 0 done, 1 the run
// failed (divergence, a controller's stop, interrupted), 2 bad input (also a refused run
// directory), 3 an I/O error (a full disk, a read-only folder).
#pragma once

#include <string>

#include "tvsim/export.h"

namespace tvsim {

TVSIM_API int tvsim_main(int argc, char** argv);  // the tvsim command (engine/app/main.cc)

// SIGINT, SIGTERM and SIGHUP set interrupt_signal() (runs and campaigns end cleanly);
// SIGPIPE and SIGXFSZ are ignored (a write then fails: an I/O error).
void install_interrupt_handlers();

// InputError naming `what` when text is not valid UTF-8.
void require_utf8(const std::string& what, const std::string& text);

}  // namespace tvsim
