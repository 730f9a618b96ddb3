// The contact solver settings of a scene under Bullet's stepping: <physics broadphase
// broadphase_margin broadphase_extent solver_iterations> and the particles' sleeping
// (scenes/README.md).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "tvsim/error.h"
#include "engine/core/world.h"
#include "engine/scene/load.h"
#include "engine/sim/build_world.h"

namespace tvsim {
namespace {

std::string expect_error(const std::string& xml) {
  try {
    SceneSpec s = parse_scene_string(xml, "contact.xml");
    auto w = build_world(s);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "accepted:\n" << xml;
  return "";
}

std::string physics_scene(const std::string& physics_attrs) {
  return "<tvsim>\n<physics dt=\"0.001\" integrator=\"bullet\" " + physics_attrs +
         "/>\n<ground height=\"0\"/>\n<multibody name=\"ball\" base=\"floating\"><base pos=\"0 0 1\">"
         "<inertial mass=\"1\" diag=\"1 1 1\"/><collision type=\"sphere\" radius=\"0.1\"/></base></multibody>\n</tvsim>\n";
}

TEST(ContactSettings, ReaderTakesAndChecksTheSolverSettings) {
  SceneSpec d = parse_scene_string(physics_scene(""), "contact.xml");
  EXPECT_EQ(d.physics.broadphase_margin, 0.02);  // Bullet's gContactBreakingThreshold
  EXPECT_EQ(d.physics.solver_iterations, 10);    // Bullet's default
  SceneSpec s = parse_scene_string(physics_scene("broadphase_margin=\"0.002\" solver_iterations=\"4\""), "contact.xml");
  EXPECT_EQ(s.physics.broadphase_margin, 0.002);
  EXPECT_EQ(s.physics.solver_iterations, 4);
  EXPECT_EQ(d.physics.broadphase, Broadphase::Tree);  // Bullet's default, btDbvtBroadphase
  SceneSpec w = parse_scene_string(physics_scene("broadphase=\"sweep\" broadphase_extent=\"50\""), "contact.xml");
  EXPECT_EQ(w.physics.broadphase, Broadphase::Sweep);
  EXPECT_EQ(w.physics.broadphase_extent, 50.0);
  for (const std::string bad : {"broadphase_margin=\"0\"", "broadphase_margin=\"-0.01\"", "solver_iterations=\"0\"",
                                "solver_iterations=\"2.5\"", "solver_iterations=\"1e6\"", "broadphase=\"sap\"",
                                "broadphase_extent=\"10\"", "broadphase=\"sweep\" broadphase_extent=\"0\""}) {
    const std::string e = expect_error(physics_scene(bad));
    EXPECT_NE(e.find("contact.xml:2:"), std::string::npos) << bad << ": " << e;
    EXPECT_NE(e.find(bad.substr(0, bad.find('='))), std::string::npos) << bad << ": " << e;
  }
}

// A 0.1 kg ball (radius 0.05 m) dropped from 0.15 m onto the ground.
std::string drop_scene(double margin, const std::string& more = "") {
  return "<tvsim>\n<physics dt=\"0.001\" integrator=\"bullet\" broadphase_margin=\"" + std::to_string(margin) +
         "\" " + more + "/>\n<ground height=\"0\"/>\n<multibody name=\"ball\" base=\"floating\">\n"
         "<base pos=\"0 0 0.15\"><inertial mass=\"0.1\" diag=\"1e-4 1e-4 1e-4\"/>"
         "<collision type=\"sphere\" radius=\"0.05\"/></base>\n</multibody>\n</tvsim>\n";
}

std::vector<double> drop_heights(double margin, long steps, const std::string& more = "") {
  SceneSpec s = parse_scene_string(drop_scene(margin, more), "drop.xml");
  auto w = build_world(s);
  std::vector<double> z;
  std::vector<LinkPose> poses;
  for (long k = 0; k < steps; ++k) {
    w->step(s.physics.dt);
    poses.clear();
    w->link_poses(poses);
    z.push_back(poses.at(0).world_T_link.p.z());
  }
  return z;
}

// The margin only decides when the broadphase pairs two objects, not the contact: a
// margin larger than the contact-breaking distance plus one step's approach (1.7 m/s x
// 1 ms at impact) gives the same contact, bit for bit. Before the impact the fall is
// semi-implicit Euler's closed form z_n = z_0 - g dt^2 n (n + 1) / 2.
TEST(ContactSettings, BroadphaseMarginKeepsTheContact) {
  const long steps = 400;
  const auto ref = drop_heights(0.02, steps);
  const double g = 9.81, dt = 1e-3;
  long free_steps = 0;
  for (long n = 1; n <= steps; ++n) {
    const double closed = 0.15 - g * dt * dt * double(n) * double(n + 1) / 2;
    if (closed < 0.06) break;  // 1 cm above the ground: contact may begin
    EXPECT_NEAR(ref[size_t(n - 1)], closed, 1e-12) << "step " << n;
    ++free_steps;
  }
  EXPECT_GT(free_steps, 100);
  EXPECT_NEAR(ref.back(), 0.05, 2e-3);  // at rest on the ground
  for (double m : {0.005, 0.003}) {
    const auto z = drop_heights(m, steps);
    double worst = 0;
    for (long k = 0; k < steps; ++k) worst = std::max(worst, std::abs(z[size_t(k)] - ref[size_t(k)]));
    std::printf("[ measured ] margin %g m: largest height difference to 0.02 m over %ld steps: %.3g m\n", m, steps,
                worst);
    EXPECT_EQ(worst, 0.0) << "margin " << m;
  }
}

// The sweep-and-prune broadphase finds the same pair (ball, ground) as the tree, so the
// drop is the same bit for bit, with Bullet's default margin and with a small one.
TEST(ContactSettings, SweepBroadphaseKeepsTheContact) {
  const long steps = 400;
  for (double m : {0.02, 0.003}) {
    const auto tree = drop_heights(m, steps), sweep = drop_heights(m, steps, "broadphase=\"sweep\"");
    double worst = 0;
    for (long k = 0; k < steps; ++k) worst = std::max(worst, std::abs(sweep[size_t(k)] - tree[size_t(k)]));
    EXPECT_EQ(worst, 0.0) << "margin " << m;
    EXPECT_NEAR(sweep.back(), 0.05, 2e-3);  // at rest on the ground
  }
}

// A ball that starts outside the sweep's cube (half-width 0.12 m, the ball's box reaches
// 0.2 m) is still paired with the ground once it falls, and the world says once that an
// object left the cube.
TEST(ContactSettings, LeavingTheSweepCubeIsAnEventAndKeepsTheContact) {
  const long steps = 400;
  const auto tree = drop_heights(0.02, steps);
  SceneSpec s = parse_scene_string(drop_scene(0.02, "broadphase=\"sweep\" broadphase_extent=\"0.12\""), "drop.xml");
  auto w = build_world(s);
  std::vector<std::string> events;
  std::vector<LinkPose> poses;
  double worst = 0;
  for (long k = 0; k < steps; ++k) {
    w->step(s.physics.dt);
    for (auto& e : w->take_events()) events.push_back(e);
    poses.clear();
    w->link_poses(poses);
    worst = std::max(worst, std::abs(poses.at(0).world_T_link.p.z() - tree[size_t(k)]));
  }
  EXPECT_EQ(worst, 0.0);
  std::size_t left = 0;
  for (const auto& e : events)
    if (e.find("left the sweep broadphase's cube") != std::string::npos) {
      ++left;
      EXPECT_NE(e.find("drop.xml:2"), std::string::npos) << e;
      EXPECT_NE(e.find("broadphase_extent = 0.12 m"), std::string::npos) << e;
    }
  EXPECT_EQ(left, 1u);
}

// 61 particles spawned in two layers (36 + 25, each upper one right above a lower one) and
// dropped on the ground: if the broadphase missed a pair between particles, the upper
// ones would fall through to the ground. Under either broadphase they end in columns at
// rest: centres at r (lower) and 3r (upper).
TEST(ContactSettings, ParticleStacksRestOnEachOtherUnderBothBroadphases) {
  const double r = 0.008, upper = 3 * r;
  for (const std::string bp : {"tree", "sweep"}) {
    const std::string xml = "<tvsim>\n<physics dt=\"0.001\" integrator=\"bullet\" broadphase=\"" + bp +
                            "\" broadphase_margin=\"0.002\"/>\n<ground height=\"0\"/>\n"
                            "<multibody name=\"pad\" base=\"fixed\">\n<base pos=\"0 0 0\"/>\n"
                            "<particles name=\"water\" count=\"61\" radius=\"0.008\" size=\"0.1 0.1 0.04\"/>\n"
                            "</multibody>\n</tvsim>\n";
    SceneSpec s = parse_scene_string(xml, "stack.xml");
    auto w = build_world(s);
    for (long k = 0; k < 1500; ++k) w->step(s.physics.dt);
    Drawables d;
    w->drawables(d);
    ASSERT_EQ(d.spheres.size(), 1u);
    long low = 0, high = 0;
    double worst = 0;
    for (const Vec3& c : d.spheres[0].centers) {
      const bool is_low = c.z() < 2 * r;
      (is_low ? low : high)++;
      worst = std::max(worst, std::abs(c.z() - (is_low ? r : upper)));
    }
    std::printf("[ measured ] %s: %ld particles in the lower layer, %ld in the upper; largest height error %.3g m\n",
                bp.c_str(), low, high, worst);
    EXPECT_EQ(low, 36) << bp;
    EXPECT_EQ(high, 25) << bp;
    EXPECT_LT(worst, 1e-6) << bp;  // measured 4.8e-8 m (resting penetration); a missed pair is off by 2r
  }
}

// 27 particles on the bottom of an open box welded to a fixed base.
std::string box_scene(const std::string& particle_attrs) {
  return "<tvsim>\n<physics dt=\"0.001\" integrator=\"bullet\"/>\n<multibody name=\"box\" base=\"fixed\">\n"
         "<base pos=\"0 0 1\"/>\n<link name=\"cup\"><joint name=\"weld\" type=\"fixed\"/>"
         "<inertial mass=\"1\" diag=\"0.01 0.01 0.01\"/>\n"
         "<collision type=\"box\" size=\"0.12 0.12 0.01\" pos=\"0 0 -0.005\"/>\n"
         "<collision type=\"box\" size=\"0.01 0.12 0.13\" pos=\"0.055 0 0.06\"/>\n"
         "<collision type=\"box\" size=\"0.01 0.12 0.13\" pos=\"-0.055 0 0.06\"/>\n"
         "<collision type=\"box\" size=\"0.1 0.01 0.13\" pos=\"0 0.055 0.06\"/>\n"
         "<collision type=\"box\" size=\"0.1 0.01 0.13\" pos=\"0 -0.055 0.06\"/>\n"
         "<particles name=\"water\" count=\"27\" radius=\"0.008\" size=\"0.1 0.1 0.12\" " +
         particle_attrs + "/>\n</link>\n</multibody>\n</tvsim>\n";
}

// One layer of 36 particles (6 x 6, 0.4 mm apart) spawned 0.08 mm above the ground: they
// drop onto it and stay, touching nothing else.
std::string layer_scene(const std::string& particle_attrs) {
  return "<tvsim>\n<physics dt=\"0.001\" integrator=\"bullet\"/>\n<ground height=\"0\"/>\n"
         "<multibody name=\"pad\" base=\"fixed\">\n<base pos=\"0 0 0\"/>\n"
         "<particles name=\"water\" count=\"36\" radius=\"0.008\" size=\"0.1 0.1 0.02\" " +
         particle_attrs + "/>\n</multibody>\n</tvsim>\n";
}

struct Settle { double asleep_max = 0, asleep_end = 0, inside_min = 1e9; };

Settle settle(const std::string& xml, double seconds) {
  SceneSpec s = parse_scene_string(xml, "contact.xml");
  auto w = build_world(s);
  Plant& p = *w->plants().front();
  Settle out;
  VecX v;
  for (long k = 0; k < std::lround(seconds / s.physics.dt); ++k) {
    w->step(s.physics.dt);
    EXPECT_TRUE(p.truth("water.asleep", v));
    out.asleep_max = std::max(out.asleep_max, v[0]);
    out.asleep_end = v[0];
    EXPECT_TRUE(p.truth("water.inside", v));
    out.inside_min = std::min(out.inside_min, v[0]);
  }
  EXPECT_EQ(w->check_finite(), "");
  return out;
}

// Bullet's rule: a body below both thresholds for 2 s (its deactivation time) sleeps,
// with its island. The layer is at rest at once, so all 36 sleep before 2.5 s; by default
// none ever does, and sleeping loses none of them.
TEST(ContactSettings, RestingParticlesSleepOnlyWhenAsked) {
  const Settle off = settle(layer_scene(""), 2.5), on = settle(layer_scene("sleep=\"true\""), 2.5);
  std::printf("[ measured ] 2.5 s on the ground: asleep at the end %.0f (sleep) and %.0f (default) of 36\n",
              on.asleep_end, off.asleep_end);
  EXPECT_EQ(off.asleep_max, 0.0);
  EXPECT_EQ(on.asleep_end, 36.0);
  EXPECT_EQ(on.inside_min, 36.0);
  EXPECT_EQ(off.inside_min, 36.0);
}

// A particle touching a multibody shares the island of the body, which never sleeps.
TEST(ContactSettings, ParticlesInTheContainerStayAwake) {
  const Settle on = settle(box_scene("sleep=\"true\""), 2.5);
  EXPECT_EQ(on.asleep_max, 0.0);
  EXPECT_EQ(on.inside_min, 27.0);
}

TEST(ContactSettings, SleepThresholdsNeedSleep) {
  for (const std::string bad : {"sleep_speed=\"0.01\"", "sleep=\"true\" sleep_rate=\"0\"", "sleep=\"maybe\""}) {
    const std::string e = expect_error(box_scene(bad));
    EXPECT_NE(e.find("contact.xml:"), std::string::npos) << bad << ": " << e;
    EXPECT_NE(e.find("sleep"), std::string::npos) << bad << ": " << e;
  }
}

}  // namespace
}  // namespace tvsim
