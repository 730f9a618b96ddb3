// scenes/spacecraft_wheels.xml through the run loop (its controller reading the IMU's
// gyro, the wheels delivering its torque, the jets dumping the wheels' momentum): the
// total angular momentum changes only by the jets, the dumping ends below its threshold,
// the propellant is what the jets burnt, and the attitude holds.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "controllers/builtin.h"
#include "engine/physics/bullet_plant.h"
#include "engine/scene/load.h"
#include "engine/sim/simulation.h"

namespace tvsim {
namespace {

struct Trace {
  std::vector<Vec3> L, h;
  double err_final = 0.0, tank0 = 0.0, tank = 0.0, propellant = 0.0, dumping_final = 1.0;
  std::vector<std::string> events;
};

Trace run_scene(const std::map<std::string, std::string>& set) {
  LoadOptions opt;
  for (const auto& [k, v] : set) opt.overrides[k] = v;
  const SceneSpec spec = load_scene(std::string(TVSIM_SOURCE_DIR) + "/scenes/spacecraft_wheels.xml", opt);
  RunOptions ro;
  ro.quiet = true;
  ro.frames = false;
  ro.plots = false;
  ControllerRegistry reg;
  register_builtin_controllers(reg);
  Simulation sim(spec, ro, &reg);
  auto& p = dynamic_cast<BulletPlant&>(*sim.world().plants().front());
  Trace tr;
  VecX v;
  p.truth("rwa.h", v);
  tr.L.push_back(p.angular_momentum());
  tr.h.push_back(v);
  sim.bus().subscribe_every("trace", Phase::PostStep, 10, [&](const StepInfo&) {
    VecX h;
    p.truth("rwa.h", h);
    tr.L.push_back(p.angular_momentum());
    tr.h.push_back(h);
  });
  const RunResult r = sim.run();
  EXPECT_EQ(r.status, RunStatus::Done) << r.reason;
  tr.err_final = r.summary["metrics"]["ctl.err_final"]["value"].get<double>();
  tr.propellant = r.summary["metrics"]["rcs.propellant"]["value"].get<double>();
  for (const auto& e : r.summary["events"]) tr.events.push_back(e.dump());
  return tr;
}

TEST(SpacecraftWheelsScene, WithoutDumpingTheTotalAngularMomentumIsConserved) {
  const Trace tr = run_scene({{"dump_gain", "0"}});
  double worst = 0.0;
  for (const Vec3& L : tr.L) worst = std::max(worst, (L - tr.L.front()).norm() / tr.L.front().norm());
  std::printf("spacecraft_wheels.xml without dumping, 300 s closed loop (IMU gyro, 4 wheels, slosh): "
              "|L - L0| / |L0| <= %.3e, |L0| = %.4g N m s\n", worst, tr.L.front().norm());
  EXPECT_LT(worst, 1e-11);
  EXPECT_NEAR(tr.propellant, 0.0, 1e-15);
  EXPECT_TRUE(tr.events.empty());
}

TEST(SpacecraftWheelsScene, JetsDumpTheWheelsMomentumWhileTheAttitudeHolds) {
  const Trace tr = run_scene({});
  const double h0 = tr.h.front().norm(), h_end = tr.h.back().norm();
  std::printf("spacecraft_wheels.xml: wheels' momentum %.4g -> %.4g N m s, total %.4g -> %.4g N m s, propellant %.4g kg, "
              "final attitude error %.3g rad\n", h0, h_end, tr.L.front().norm(), tr.L.back().norm(), tr.propellant,
              tr.err_final);
  EXPECT_GT(h0, 8.0);
  EXPECT_LT(h_end, 0.3);  // dumping stops at 0.2 N m s; the slew's momentum goes back to the hub afterwards
  EXPECT_LT(tr.L.back().norm(), 0.3);
  EXPECT_GT(tr.propellant, 0.005);
  EXPECT_LT(tr.err_final, 5e-3);  // the hold after the slew, on the IMU's noisy, biased gyro
  EXPECT_TRUE(tr.events.empty());  // no wheel saturated, the tank did not run dry
}

}  // namespace
}  // namespace tvsim
