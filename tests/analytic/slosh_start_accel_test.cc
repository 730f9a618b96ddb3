// The acceleration a tank's slosh modes feel at t = 0, before any step has measured one
// (engine/physics/effectors/fuel_tank.h): the loads acting then, gravity aside, over the
// craft's mass. A 20 kg hub with a 10 kg sphere tank (a pendulum of 0.3 of the fill,
// L = 0.1 m) and an 8 kg cylinder tank (a derived spring mode, SP-106's first mode), under
// a 19 N thruster along x, a 3.8 N scene force along y and gravity 9.81 m/s^2 along -z
// (which accelerates every part alike and moves no liquid): a = |F| / M = 0.509902 m/s^2
// with M = 38 kg. The channels at t = 0 are then the closed forms of docs/math.md and
// scenes/README.md at that a,
//   pendulum  omega_fixed_hub = sqrt(a / L / (1 + e))            (e = 0.004, the bob's own inertia)
//   spring    omega_fixed_hub = sqrt(xi tanh(xi h / R) a / R),   h = m / (rho pi R^2), xi = 1.8412
//             k = m1 omega^2,   m1 = 2 tanh(xi h / R) / (xi (xi^2 - 1) h / R) m,
// for Bullet's stepping and both of tvsim's steppers; and what the first step measures from
// the change of the momentum (an independent path) agrees. A force a controller commands
// before the first step counts too; a scene's accel0 wins.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <ostream>
#include <string>

#include "tests/analytic/spacecraft_helpers.h"
#include "tvsim/controller.h"

namespace tvsim {

static const char* stepper_name(Integrator i) {
  return i == Integrator::Bullet ? "Bullet" : i == Integrator::Rk4 ? "Rk4" : "Dopri5";
}
// The steppers by name in the tests' names and messages (internal: another test may print them too).
static void PrintTo(Integrator i, std::ostream* os) { *os << stepper_name(i); }

namespace {

using test::ChannelGetters;
using test::element;
using test::hub_scene;
using test::plant_of;

constexpr double kXi = 1.8412, kE = 0.004;
constexpr double kThrust = 19.0, kSide = 3.8, kMass = 38.0, kL = 0.1, kR = 0.15, kRho = 1000.0, kFill2 = 8.0;

SceneSpec craft(Integrator integrator, const std::string& accel0) {
  SceneSpec s = hub_scene(20, Vec3(2.0, 2.5, 3.0).asDiagonal(), 0.002);
  s.physics.integrator = integrator;
  s.physics.gravity = Vec3(0, 0, -9.81);
  auto t1 = element("tank", "t1", {{"radius", "0.2"}, {"density", "1000"}, {"fill_mass", "10"}, {"settle_axis", "-1 0 0"}},
                    {element("slosh", "p", {{"type", "pendulum"}, {"mass_fraction", "0.3"}, {"length", "0.1"}})});
  if (!accel0.empty()) t1.params.set("accel0", ParamValue{accel0, t1.loc});
  s.elements.push_back(t1);
  s.elements.push_back(element("tank", "t2", {{"shape", "cylinder"}, {"radius", "0.15"}, {"length", "0.45"},
                                              {"density", "1000"}, {"fill_mass", "8"}, {"model", "uniform_burn_cylinder"}},
                               {element("slosh", "s", {{"type", "spring"}, {"derived", "true"}, {"axis", "1 0 0"}})}));
  // Isp so large that no fuel leaves: the mass stays 38 kg.
  s.elements.push_back(element("thruster", "main", {{"direction", "1 0 0"}, {"thrust", "19"}, {"isp", "1e30"},
                                                    {"tanks", "t1"}}));
  LoadSpec ld;
  ld.name = "side";
  ld.kind = LoadSpec::Kind::Force;
  ld.body = "sc";
  ld.frame = LoadSpec::Frame::World;
  ld.f.kind = TimeFunction::Kind::Constant;
  ld.f.offset = Vec3(0, kSide, 0);
  s.loads.push_back(ld);
  return s;
}

struct Closed {
  double pendulum, spring, spring_k;
};

Closed closed_form(double a) {
  const double h = kFill2 / (kRho * M_PI * kR * kR), th = std::tanh(kXi * h / kR);
  const double w2 = kXi * th / kR * a, m1 = 2.0 * th / (kXi * (kXi * kXi - 1.0) * h / kR) * kFill2;
  return {std::sqrt(a / kL / (1.0 + kE)), std::sqrt(w2), m1 * w2};
}

// The craft on the stepper under test, its channels, and the two modes' fixed-hub frequencies.
class SloshStartAccel : public ::testing::TestWithParam<Integrator> {
 protected:
  void build(const std::string& accel0) {
    w_ = make_bullet_world(craft(GetParam(), accel0));
    p_ = &plant_of(*w_);
    p_->declare_channels(ch_);
  }
  double pendulum() const { return ch_.get.at("sc.t1.p.omega_fixed_hub")(); }
  double spring() const { return ch_.get.at("sc.t2.s.omega_fixed_hub")(); }
  // What the first step measures from the momentum agrees with the start's value: to
  // round-off on tvsim's steppers, whose first stage sees exactly the loads of t = 0; to
  // 5e-7 on Bullet's semi-implicit Euler step (measured 3.5e-8, and 1.5e-7 with the
  // commanded force), whose velocity change over the step also carries the slosh's own
  // reaction as the mode starts to move.
  double first_step_tolerance() const { return GetParam() == Integrator::Bullet ? 5e-7 : 1e-12; }

  std::unique_ptr<World> w_;
  BulletPlant* p_ = nullptr;
  ChannelGetters ch_;
};

TEST_P(SloshStartAccel, ChannelsAtTheStartAreThoseOfTheLoadsActingThen) {
  build("");
  const double a = std::hypot(kThrust, kSide) / kMass;
  const Closed c = closed_form(a);
  const double p0 = pendulum(), s0 = spring();
  const double k0 = ch_.get.at("sc.t2.s.k")();
  std::printf("t = 0: pendulum %.9f rad/s (closed form %.9f), derived spring %.9f rad/s (%.9f), k %.9f N/m (%.9f)\n",
              p0, c.pendulum, s0, c.spring, k0, c.spring_k);
  EXPECT_NEAR(p0 / c.pendulum, 1.0, 1e-12);
  EXPECT_NEAR(s0 / c.spring, 1.0, 1e-12);
  EXPECT_NEAR(k0 / c.spring_k, 1.0, 1e-12);
  // The coupled channel at t = 0 is above the fixed-hub one (the hub recoils), not the
  // floor's 0.0316 rad/s.
  EXPECT_GT(ch_.get.at("sc.t1.p.omega_coupled")(), p0);
  // The first step measures the acceleration from the change of the momentum.
  w_->step(0.002);
  const double p1 = pendulum(), s1 = spring();
  std::printf("t = dt: pendulum %.9f rad/s, derived spring %.9f rad/s\n", p1, s1);
  EXPECT_NEAR(p1 / p0, 1.0, first_step_tolerance());
  EXPECT_NEAR(s1 / s0, 1.0, first_step_tolerance());
}

// A controller's base force command at t = 0 (as a controller's first call gives it, after
// the world is built): 7.6 N along z, so a = |(19, 3.8, 7.6)| / 38 = 0.556794 m/s^2 from
// then on, in the channels of t = 0 and in what the first step measures.
TEST_P(SloshStartAccel, AForceCommandedBeforeTheFirstStepCounts) {
  build("");
  p_->set_base_force(Vec3(0, 0, 7.6));
  const Closed c = closed_form(Vec3(kThrust, kSide, 7.6).norm() / kMass);
  const double p0 = pendulum(), s0 = spring();
  std::printf("commanded at t = 0: pendulum %.9f rad/s (closed form %.9f), derived spring %.9f rad/s (%.9f)\n", p0,
              c.pendulum, s0, c.spring);
  EXPECT_NEAR(p0 / c.pendulum, 1.0, 1e-12);
  EXPECT_NEAR(s0 / c.spring, 1.0, 1e-12);
  w_->step(0.002);
  const double p1 = pendulum();
  EXPECT_NEAR(p1 / p0, 1.0, first_step_tolerance());
  // After the first step a command changes nothing until a step measures it.
  p_->set_base_force(Vec3::Zero());
  EXPECT_EQ(pendulum(), p1);
}

TEST_P(SloshStartAccel, TheScenesAccel0Wins) {
  build("2.5");
  EXPECT_NEAR(pendulum() / closed_form(2.5).pendulum, 1.0, 1e-12);
  // The other tank gives none: the loads'.
  EXPECT_NEAR(spring() / closed_form(std::hypot(kThrust, kSide) / kMass).spring, 1.0,
              1e-12);
}

INSTANTIATE_TEST_SUITE_P(Steppers, SloshStartAccel,
                         ::testing::Values(Integrator::Bullet, Integrator::Rk4, Integrator::Dopri5),
                         [](const ::testing::TestParamInfo<Integrator>& i) { return std::string(stepper_name(i.param)); });

}  // namespace
}  // namespace tvsim
