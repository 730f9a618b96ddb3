// The tvsim command line: run, check, plot, sweep. Exit codes: 0 done, 1 the run failed
// (divergence, a controller's stop, interrupted), 2 bad input.
#pragma once

namespace tvsim {

int tvsim_main(int argc, char** argv);

}  // namespace tvsim
