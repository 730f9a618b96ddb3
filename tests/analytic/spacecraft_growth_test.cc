// scenes/spacecraft_growth.xml: a Bullet craft whose composite inertia, computed from its
// links, grows exactly in seed 000's form H(t) = H (1 - m exp(-eta t)) for every level of m the
// study uses (the hub's inertia and the pumped mass of scenes/studies/seed000_growth.xml).
// References: H(0) = (1 - m) H and H(inf) = H from the closed form of the layout, the pump's
// least-squares fit of the logged inertia, and the growth between them at one time.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "controllers/builtin.h"
#include "engine/physics/bullet_world.h"
#include "engine/scene/load.h"
#include "engine/sim/simulation.h"
#include "tvsim/plant.h"

namespace tvsim {
namespace {

struct Level {
  double m;
  const char* target;
  const char* hub;
};

// The levels of scenes/studies/seed000_growth.xml.
const Level kLevels[] = {
    {0.08, "1.33333333", "42.5811696 2.92627363 1.38622551 38.0874167 2.49770303 32.5914137"},
    {0.3, "5", "32.0400203 2.22651254 1.0547368 28.6208606 1.90042622 24.4391191"},
    {0.6, "10", "17.6657259 1.27229288 0.602706742 15.7119203 1.08595784 13.3223538"},
};

// H, the final inertia (the scene's description), body axes.
Mat3 final_inertia() {
  Mat3 H;
  H << 47.914315, 3.180732, 1.506767, 3.180732, 43.029801, 2.714895, 1.506767, 2.714895, 37.055884;
  return H;
}

SceneSpec scene(const Level& l, double duration) {
  LoadOptions o;
  o.overrides = {{"m", std::to_string(l.m)}, {"target", l.target}, {"hub_inertia", l.hub},
                 {"controller", "pd_attitude"}, {"duration", std::to_string(duration)}};
  return load_scene(std::string(TVSIM_SOURCE_DIR) + "/scenes/spacecraft_growth.xml", o);
}

TEST(SpacecraftGrowth, TheCompositeInertiaStartsAtOneMinusMTimesHAndGrowsInTheSeedsForm) {
  const Mat3 H = final_inertia();
  for (const Level& l : kLevels) {
    SceneSpec spec = scene(l, 10.0);
    auto w = make_bullet_world(spec);
    const Plant& p = *w->plant("sc");
    EXPECT_LT((p.composite().inertia - (1.0 - l.m) * H).cwiseAbs().maxCoeff(), 1e-5) << "H(0), m = " << l.m;
    // The pumps alone (no controller here): after 5 s, H (1 - m e^(-1)).
    for (int k = 0; k < 500; ++k) w->step(0.01);
    const Mat3 expect = H * (1.0 - l.m * std::exp(-0.2 * 5.0));
    EXPECT_LT((p.composite().inertia - expect).cwiseAbs().maxCoeff(), 1e-5 * H.norm()) << "H(5 s), m = " << l.m;
    EXPECT_LT((p.composite().com).norm(), 1e-12) << "the layout keeps the centre of mass at the hub's centre";
  }
}

TEST(SpacecraftGrowth, ThePumpsFitGivesTheLevelsMAndEtaBack) {
  ControllerRegistry reg;
  register_builtin_controllers(reg);
  for (const Level& l : kLevels) {
    SceneSpec spec = scene(l, 20.0);
    spec.cameras.clear();
    RunOptions ro;
    ro.quiet = true;
    ro.frames = false;
    ro.plots = false;
    Simulation sim(spec, ro, &reg);
    const RunResult r = sim.run();
    ASSERT_EQ(r.status, RunStatus::Done) << r.reason;
    const auto& m = r.summary["metrics"];
    EXPECT_NEAR(m["pump_p0.fit.trace.m"]["value"].get<double>(), l.m, 1e-8);
    EXPECT_NEAR(m["pump_p0.fit.trace.eta"]["value"].get<double>(), 0.2, 1e-8);
    EXPECT_NEAR(m["pump_p0.fit.trace.Hinf"]["value"].get<double>(), final_inertia().trace(), 1e-5);
    for (const char* ax : {"xx", "yy", "zz"})
      EXPECT_NEAR(m[std::string("pump_p0.fit.") + ax + ".m"]["value"].get<double>(), l.m, 1e-8) << ax;
    EXPECT_LT(m["pump_p0.fit.trace.rel_rms"]["value"].get<double>(), 1e-12);
  }
}

}  // namespace
}  // namespace tvsim
