// libFuzzer target past the reader: a fuzzed scene is read, its world built (Bullet
// multibodies and effectors, or an analytic plant), its controllers created and
// initialised, its log, plots and cameras checked (meshes, overlays), and a few steps
// taken, as `tvsim run` does without writing files. Bad input must be an InputError
// (file:line); a failed run (a non-finite state) is a result; a crash, a sanitizer report,
// a hang or any other exception is a bug.
//
// One input's work is bounded so that the fuzzer explores instead of simulating: at most
// 20 steps; inputs that ask for more than a few hundred bodies, links or particles are
// skipped (they are valid, only slow).
#include <cstddef>
#include <cstdint>
#include <string>

#include "tests/fuzz/world_input.h"
#include "tvsim/error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    tvsim::fuzzing::run_world_input(std::string(reinterpret_cast<const char*>(data), size));
  } catch (const tvsim::InputError& e) {
    (void)e.what();
  } catch (const tvsim::RunError& e) {
    (void)e.what();  // a run that cannot go on (e.g. dopri5's step size underflow) is a result
  }
  return 0;
}
