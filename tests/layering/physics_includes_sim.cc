// Must not compile: physics sits below sim, so the run loop's headers are not on its path.
// The `layering_enforced_by_build` test builds this with tvsim_physics's include
// directories and expects the compiler to miss the header.
#include "engine/sim/simulation.h"
