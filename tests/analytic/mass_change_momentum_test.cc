// Mass that changes between steps changes the velocities so that what remains has the
// momentum physics says: a torque-free burn from a tank whose derived pendulum slosh mode
// follows the fill (its bob moves with the fill level, its mass fraction changes) keeps
// craft + exhaust angular and linear momentum, at every sample.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "tests/analytic/spacecraft_helpers.h"

namespace tvsim {
namespace {

using test::element;
using test::hub_scene;
using test::plant_of;

std::string num(double x) {
  char b[64];
  std::snprintf(b, sizeof b, "%.17g", x);
  return b;
}

// Angular momentum about the world origin [kg m^2/s] and linear momentum of the craft.
Vec3 craft_P(BulletPlant& p) { VecX v; p.truth("linear_momentum", v); return v; }
Vec3 craft_H_origin(BulletPlant& p) { return p.angular_momentum() + p.composite().com.cross(craft_P(p)); }

// A spinning hub with a cylinder tank holding a swinging pendulum mode; a thruster of
// negligible thrust (1e-12 N) drains 10 kg in 100 s: a torque-free burn.
SceneSpec draining_craft(bool derived) {
  SceneSpec s = hub_scene(150, test::small_products(), 0.01, Vec3(0.05, -0.08, 0.2));
  // Built inside the call: an initializer_list's array lives only to the end of its
  // full expression, so it cannot be chosen by ?: into a named variable.
  const ElementSpec slosh =
      derived ? element("slosh", "p", {{"type", "pendulum"}, {"derived", "true"}, {"angle0", "0.3 0.1 0"},
                                      {"w0", "0 0 0.5"}})
              : element("slosh", "p", {{"type", "pendulum"}, {"mass_fraction", "0.3"}, {"length", "0.12"},
                                      {"angle0", "0.3 0.1 0"}, {"w0", "0 0 0.5"}});
  s.elements.push_back(element("tank", "t1",
                               {{"shape", "cylinder"}, {"radius", "0.2"}, {"length", "0.4"}, {"density", "1000"},
                                {"fill_mass", "15"}, {"pos", "0.4 0.3 -0.1"}},
                               {slosh}));
  const double mdot = 0.1, thrust = 1e-15;
  s.elements.push_back(element("thruster", "leak",
                               {{"direction", "1 0 0"}, {"thrust", num(thrust)},
                                {"isp", num(thrust / (mdot * 9.80665))}, {"tanks", "t1"}}));
  return s;
}

struct Closure { double H = 0.0, P = 0.0, mass = 0.0; };

Closure burn(bool derived) {
  auto w = make_bullet_world(draining_craft(derived));
  BulletPlant& p = plant_of(*w);
  auto* tank = test::effector<FuelTank>(p, "t1");
  const Vec3 H0 = craft_H_origin(p), P0 = craft_P(p);
  const double M0 = p.composite().mass;
  Closure c;
  for (int k = 0; k < 10000; ++k) {
    w->step(0.01);
    const auto& ex = p.exhaust_total();
    c.H = std::max(c.H, (craft_H_origin(p) + ex.angular - H0).norm() / H0.norm());
    c.P = std::max(c.P, (craft_P(p) + ex.linear - P0).norm());
    c.mass = std::max(c.mass, std::abs(p.composite().mass + ex.mass - M0));
  }
  EXPECT_NEAR(tank->state_mass(), 5.0, 1e-6);  // the fuel did drain
  std::printf("burn (%s pendulum): craft + exhaust |dH|/|H| %.3e, |dP| %.3e kg m/s, |dm| %.3e kg\n",
              derived ? "derived" : "given", c.H, c.P, c.mass);
  return c;
}

TEST(MassChangeMomentum, DerivedPendulumBurnClosesCraftPlusExhaustMomentum) {
  const Closure c = burn(true);
  // Measured 3e-11 and 2e-10 kg m/s; with the joint rates kept through the fill changes
  // (before the engine's bookkeeping) 2.2e-2 and 3.1e-2 in this 10 kg burn.
  EXPECT_LT(c.H, 1e-9) << "relative angular momentum of craft + exhaust";
  EXPECT_LT(c.P, 1e-9) << "linear momentum [kg m/s] (|P| of the parts ~ 1 kg m/s)";
  EXPECT_LT(c.mass, 1e-11) << "craft + exhaust mass [kg]";
}

TEST(MassChangeMomentum, GivenPendulumBurnClosesCraftPlusExhaustMomentum) {
  const Closure c = burn(false);
  // The same level as the multibody's own round-off over 10^4 RK4 steps (6e-11 kg m/s
  // with or without the bookkeeping, which changes nothing here).
  EXPECT_LT(c.H, 1e-10);
  EXPECT_LT(c.P, 1e-9);
}

// The exhaust of a rigid tank on a spinning, translating craft leaves with the tank's
// velocity: its linear momentum is the burnt mass times the tank centre's velocity.
TEST(MassChangeMomentum, RigidTankExhaustTakesTheTankCentresVelocity) {
  SceneSpec s = hub_scene(150, test::small_products(), 0.01, Vec3(0.0, 0.0, 0.3));
  s.bodies[0].base_linear_velocity = Vec3(0.2, 0.0, 0.0);
  s.elements.push_back(element("tank", "t1", {{"radius", "0.25"}, {"density", "1000"}, {"fill_mass", "15"},
                                              {"pos", "0.5 0 0"}}));
  s.elements.push_back(element("thruster", "leak", {{"direction", "1 0 0"}, {"thrust", "1e-12"},
                                                    {"isp", num(1e-12 / (0.1 * 9.80665))}, {"tanks", "t1"}}));
  auto w = make_bullet_world(s);
  BulletPlant& p = plant_of(*w);
  Vec3 expect = Vec3::Zero();
  for (int k = 0; k < 1000; ++k) {
    const double before = test::effector<FuelTank>(p, "t1")->state_mass();
    w->step(0.01);
    const double dm = before - test::effector<FuelTank>(p, "t1")->state_mass();
    // The tank centre's velocity at the step's end (rigid fuel: the craft's velocities
    // do not change when it leaves).
    expect += dm * p.link_point_velocity(-1, Vec3(0.5, 0, 0));
  }
  EXPECT_LT((p.exhaust_total().linear - expect).norm(), 1e-12);
  EXPECT_GT(expect.norm(), 0.1);
}

}  // namespace
}  // namespace tvsim
