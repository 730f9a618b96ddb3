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
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>

#include "controllers/builtin.h"
#include "engine/render/recorder.h"
#include "engine/scene/load.h"
#include "engine/sim/simulation.h"
#include "tvsim/error.h"
#include "tvsim/params.h"

namespace {

bool too_big(const tvsim::SceneSpec& spec) {
  std::size_t links = 0;
  for (const auto& b : spec.bodies) links += b.links.size() + 1;
  if (spec.bodies.size() > 64 || links > 256) return true;
  double particles = 0;
  std::function<void(const tvsim::ElementSpec&)> visit = [&](const tvsim::ElementSpec& e) {
    if (e.kind == "particles" && e.params.has("count"))
      if (auto n = tvsim::parse_number(e.params.values().at("count").raw)) particles += *n;
    for (const auto& c : e.children) visit(c);
  };
  for (const auto& e : spec.elements) visit(e);
  return particles > 200;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const tvsim::ControllerRegistry builtins = [] {
    tvsim::ControllerRegistry r;
    tvsim::register_builtin_controllers(r);
    return r;
  }();
  static const tvsim::FrameCheck cameras = tvsim::FrameRecorder::checker();
  const std::string text(reinterpret_cast<const char*>(data), size);
  tvsim::LoadOptions opt;
  // Includes, meshes and plugins may only come from a directory that does not exist, so
  // the fuzzer never reads the machine's files nor loads a library.
  opt.allowed_roots.push_back("/nonexistent-tvsim-fuzz-root");
  try {
    tvsim::SceneSpec spec = tvsim::parse_scene_string(text, "/nonexistent-tvsim-fuzz-root/fuzz.xml", opt);
    if (too_big(spec)) return 0;
    spec.physics.duration = std::min(spec.physics.duration, 20 * spec.physics.dt);
    tvsim::RunOptions ro;
    ro.quiet = true;
    ro.load_plugins = false;
    ro.frame_check = cameras;
    tvsim::Simulation sim(spec, ro, &builtins);
    (void)sim.run();
  } catch (const tvsim::InputError& e) {
    (void)e.what();
  } catch (const tvsim::RunError& e) {
    (void)e.what();  // a run that cannot go on (e.g. dopri5's step size underflow) is a result
  }
  return 0;
}
