// What fuzz_world does with one input, shared with the regression test that replays the
// inputs it found (tests/unit/fuzz_regressions_test.cc): the scene is read from a root that
// does not exist (so no file of the machine is read and no library loaded), its world
// built, its controllers created, its log, plots and cameras checked, and at most 20 steps
// taken, as `tvsim run` does without writing files. Inputs that ask for more than a few
// hundred bodies, links or particles are skipped (valid, only slow).
// Throws what the engine throws: InputError for bad input, RunError for a run that cannot
// go on (a result); anything else is a bug.
#pragma once

#include <algorithm>
#include <cstddef>
#include <functional>
#include <string>

#include "controllers/builtin.h"
#include "engine/render/recorder.h"
#include "engine/scene/load.h"
#include "engine/sim/simulation.h"
#include "tvsim/params.h"

namespace tvsim::fuzzing {

inline bool too_big(const SceneSpec& spec) {
  std::size_t links = 0;
  for (const auto& b : spec.bodies) links += b.links.size() + 1;
  if (spec.bodies.size() > 64 || links > 256) return true;
  double particles = 0;
  std::function<void(const ElementSpec&)> visit = [&](const ElementSpec& e) {
    if (e.kind == "particles" && e.params.has("count"))
      if (auto n = parse_number(e.params.values().at("count").raw)) particles += *n;
    for (const auto& c : e.children) visit(c);
  };
  for (const auto& e : spec.elements) visit(e);
  return particles > 200;
}

inline void run_world_input(const std::string& text) {
  static const ControllerRegistry builtins = [] {
    ControllerRegistry r;
    register_builtin_controllers(r);
    return r;
  }();
  static const FrameCheck cameras = FrameRecorder::checker();
  LoadOptions opt;
  opt.allowed_roots.push_back("/nonexistent-tvsim-fuzz-root");
  SceneSpec spec = parse_scene_string(text, "/nonexistent-tvsim-fuzz-root/fuzz.xml", opt);
  if (too_big(spec)) return;
  spec.physics.duration = std::min(spec.physics.duration, 20 * spec.physics.dt);
  RunOptions ro;
  ro.quiet = true;
  ro.load_plugins = false;
  ro.frame_check = cameras;
  Simulation sim(spec, ro, &builtins);
  (void)sim.run();
}

}  // namespace tvsim::fuzzing
