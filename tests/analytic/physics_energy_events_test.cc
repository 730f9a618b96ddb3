// The logged energy is the true total (slosh springs included), and the physics' events.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "tvsim/error.h"

#include "tests/analytic/spacecraft_helpers.h"

namespace tvsim {
namespace {

using test::element;
using test::hub_scene;
using test::plant_of;

// An undamped spring slosh mode and a pendulum mode on a tumbling hub: no loads, so the
// total energy is constant; the logged body energy must be that total.
TEST(PhysicsEnergy, LoggedEnergyIncludesSloshSpringsAndIsConstant) {
  SceneSpec s = hub_scene(150, test::small_products(), 0.01, Vec3(0.05, -0.08, 0.2));
  s.elements.push_back(element(
      "tank", "t1",
      {{"shape", "cylinder"}, {"radius", "0.2"}, {"length", "0.4"}, {"density", "1000"}, {"fill_mass", "15"},
       {"pos", "0.4 0.3 -0.1"}},
      {element("slosh", "s", {{"type", "spring"}, {"mass_fraction", "0.3"}, {"frequency", "1.2"},
                              {"axis", "0 1 0"}, {"q0", "0.05"}})}));
  auto w = make_bullet_world(s);
  BulletPlant& p = plant_of(*w);
  VecX E0, K0;
  p.truth("energy", E0);
  p.truth("kinetic", K0);
  double worst = 0.0, swing = 0.0;
  for (int k = 0; k < 10000; ++k) {
    w->step(0.01);
    VecX E, K;
    p.truth("energy", E);
    p.truth("kinetic", K);
    worst = std::max(worst, std::abs(E[0] - E0[0]) / E0[0]);
    swing = std::max(swing, std::abs(K[0] - K0[0]) / E0[0]);
  }
  EXPECT_LT(worst, 1e-8) << "relative drift of the logged total energy over 100 s";
  EXPECT_GT(swing, 1e-3) << "the spring's energy does go back and forth with the kinetic energy";
}

// A fixed-base link driven by a huge joint torque: under Bullet's stepping its rate
// reaches the coordinate-velocity clamp and stays there.
SceneSpec driven_link(Integrator integ, bool fail) {
  SceneSpec s;
  s.physics.integrator = integ;
  s.physics.max_coordinate_velocity = 50.0;
  s.physics.velocity_clamp_fails = fail;
  MultibodySpec b;
  b.name = "arm";
  LinkSpec l;
  l.name = "l1";
  l.joint.name = "q1";
  l.inertial.com = Vec3(0.2, 0, 0);
  l.inertial.inertia = Vec3(0.01, 0.01, 0.01).asDiagonal();
  b.links = {l};
  s.bodies.push_back(b);
  LoadSpec ld;
  ld.kind = LoadSpec::Kind::JointTorque;
  ld.body = "arm";
  ld.link = "l1";
  ld.f.offset = VecX::Constant(1, 1e3);
  s.loads.push_back(ld);
  return s;
}

TEST(PhysicsEvents, ReachingBulletsVelocityClampIsAnEvent) {
  auto w = make_bullet_world(driven_link(Integrator::Bullet, false));
  std::vector<std::string> ev;
  for (int k = 0; k < 100; ++k) {
    w->step(1e-3);
    for (auto& e : w->take_events()) ev.push_back(e);
  }
  EXPECT_NEAR(std::abs(w->plant("arm")->qd()[0]), 50.0, 1e-9) << "held at the clamp";
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_NE(ev[0].find("joint 'q1'"), std::string::npos) << ev[0];
  EXPECT_NE(ev[0].find("coordinate-velocity clamp"), std::string::npos) << ev[0];
}

TEST(PhysicsEvents, ASceneMayMakeTheVelocityClampAFailure) {
  auto w = make_bullet_world(driven_link(Integrator::Bullet, true));
  EXPECT_THROW(for (int k = 0; k < 100; ++k) w->step(1e-3), RunError);
}

TEST(PhysicsEvents, RatesAboveTheClampValueOnRk4AreNoEvent) {
  auto w = make_bullet_world(driven_link(Integrator::Rk4, true));
  for (int k = 0; k < 100; ++k) w->step(1e-3);
  EXPECT_GT(std::abs(w->plant("arm")->qd()[0]), 50.0) << "tvsim's integrators do not clamp";
  EXPECT_TRUE(w->take_events().empty());
}

SceneSpec on_ground(Integrator integ) {
  SceneSpec s = driven_link(integ, false);
  s.loads.clear();
  GeometrySpec g;
  g.kind = GeometrySpec::Kind::Plane;
  g.loc = {"scene.xml", 7};
  s.statics.push_back(g);
  return s;
}

TEST(PhysicsEvents, GroundWithAutoIntegratorSaysItRunsBulletStepping) {
  auto w = make_bullet_world(on_ground(Integrator::Auto));
  w->step(1e-3);
  const auto ev = w->take_events();
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_NE(ev[0].find("scene.xml:7"), std::string::npos) << ev[0];
  EXPECT_NE(ev[0].find("<ground>"), std::string::npos) << ev[0];
  EXPECT_NE(ev[0].find("first-order"), std::string::npos) << ev[0];
}

TEST(PhysicsEvents, GroundWithRk4IsAnErrorNamingGround) {
  try {
    make_bullet_world(on_ground(Integrator::Rk4));
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("scene.xml:7: error: <ground>:"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace tvsim
