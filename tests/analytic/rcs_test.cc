// Commanded thrusters (engine/physics/effectors/rcs.h): the impulse of a pulse-width
// modulated window is the commanded torque times the period, the minimum impulse bit
// drops or carries short pulses, the propellant is the jets' impulse over Isp g0 and leaves
// through the tank, and a set with dumping brings the reaction wheels' momentum down.
#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "tests/analytic/spacecraft_helpers.h"

namespace tvsim {
namespace {

using test::element;
using test::hub_scene;
using test::Params;
using test::plant_of;

constexpr double kG0 = 9.80665;

// Couples about +-z (jets at x = +-0.5 m firing along y, 1 N each: 1 N m a couple), about
// +-x (jets at z = +-0.4 m firing along y, 2 N: 1.6 N m) and about +-y (jets at z = +-0.4 m
// firing along x, 2 N: 1.6 N m).
ElementSpec rcs(Params params) {
  ElementSpec set = element("rcs", "rcs", params,
                            {element("jet", "zp1", {{"pos", "0.5 0 0"}, {"direction", "0 1 0"}, {"thrust", "1"}}),
                             element("jet", "zp2", {{"pos", "-0.5 0 0"}, {"direction", "0 -1 0"}, {"thrust", "1"}}),
                             element("jet", "zm1", {{"pos", "0.5 0 0"}, {"direction", "0 -1 0"}, {"thrust", "1"}}),
                             element("jet", "zm2", {{"pos", "-0.5 0 0"}, {"direction", "0 1 0"}, {"thrust", "1"}}),
                             element("jet", "xp1", {{"pos", "0 0 0.4"}, {"direction", "0 -1 0"}, {"thrust", "2"}}),
                             element("jet", "xp2", {{"pos", "0 0 -0.4"}, {"direction", "0 1 0"}, {"thrust", "2"}}),
                             element("jet", "xm1", {{"pos", "0 0 0.4"}, {"direction", "0 1 0"}, {"thrust", "2"}}),
                             element("jet", "xm2", {{"pos", "0 0 -0.4"}, {"direction", "0 -1 0"}, {"thrust", "2"}}),
                             element("jet", "yp1", {{"pos", "0 0 0.4"}, {"direction", "1 0 0"}, {"thrust", "2"}}),
                             element("jet", "yp2", {{"pos", "0 0 -0.4"}, {"direction", "-1 0 0"}, {"thrust", "2"}}),
                             element("jet", "ym1", {{"pos", "0 0 0.4"}, {"direction", "-1 0 0"}, {"thrust", "2"}}),
                             element("jet", "ym2", {{"pos", "0 0 -0.4"}, {"direction", "1 0 0"}, {"thrust", "2"}})});
  return set;
}

SceneSpec craft(double dt, Params rcs_params) {
  SceneSpec s = hub_scene(60, Vec3(8, 9, 10).asDiagonal(), dt);
  s.elements.push_back(element("tank", "t", {{"shape", "sphere"}, {"radius", "0.2"}, {"density", "1000"}, {"fill_mass", "10"}}));
  s.elements.push_back(rcs(rcs_params));
  return s;
}

// A torque command about z held over ten windows of 0.1 s: the +z couple fires for
// f = tau / (2 F arm) of each window (the jets' thrust is constant over each step, on for
// the fraction of the step inside the window), so the craft's angular momentum grows by
// tau x 0.1 s per window (about z, which the craft's turning keeps). Isp is large: the
// mass change is negligible here.
TEST(Rcs, WindowImpulseIsTheCommandedTorqueTimesThePeriod) {
  SceneSpec s = craft(0.003, {{"tanks", "t"}, {"isp", "1e9"}, {"period", "0.1"}});
  auto w = make_bullet_world(s);
  BulletPlant& p = plant_of(*w);
  const Vec3 tau(0, 0, 0.2);
  double t = 0.0;
  for (int win = 0; win < 10; ++win) {
    p.set_base_torque(tau);
    EXPECT_LT((p.applied_base_torque() - tau).norm(), 1e-12);
    // Steps of 3 ms do not divide the window: the last step of the window is partly on.
    while (t < 0.1 * (win + 1) - 1e-12) { w->step(0.003); t = w->time(); }
    // Without the next command the jets are off from the window's end.
  }
  // Windows start at each command; t overshoots each window's end by less than a step,
  // which only idles (no jet is on past its on-time).
  const Vec3 L = p.angular_momentum();
  EXPECT_LT((L - 10 * 0.1 * tau).norm(), 1e-12) << L.transpose();
  VecX P;
  p.truth("linear_momentum", P);
  EXPECT_LT(Vec3(P).norm(), 1e-9);  // couples: no net force
}

// The minimum impulse bit: a pulse shorter than min_impulse / F is dropped, or carried to
// the next window (remainder="true"), which then fires twice as long.
TEST(Rcs, MinimumImpulseBitDropsOrCarriesShortPulses) {
  for (bool carry : {false, true}) {
    SceneSpec s = craft(0.001, {{"tanks", "t"}, {"isp", "1e9"}, {"period", "0.1"}, {"min_impulse", "0.0015"},
                                {"remainder", carry ? "true" : "false"}});
    auto w = make_bullet_world(s);
    BulletPlant& p = plant_of(*w);
    const Vec3 tau(0, 0, 0.01);  // each jet of the +z couple on for 1 ms = 0.001 N s < 0.0015 N s
    for (int win = 0; win < 10; ++win) {
      p.set_base_torque(tau);
      for (int k = 0; k < 100; ++k) w->step(0.001);
    }
    const double Lz = p.angular_momentum().z();
    if (carry) {  // fired 2 ms every second window
      EXPECT_NEAR(Lz, 10 * 0.1 * 0.01, 1e-12);
    }
    else EXPECT_NEAR(Lz, 0.0, 1e-15);
  }
}

struct Collect : Metrics {
  std::map<std::string, double> values;
  void set(const std::string& n, double v, const std::string&) override { values[n] = v; }
};

// The jets draw from the tank: burnt mass = sum F_i on_i / (Isp g0) (the jets' impulses as
// the set counts them), through the tank's burn (the tank's burnt state, the craft's mass);
// each window delivers the commanded torque (no jet saturates here).
TEST(Rcs, PropellantIsTheImpulseOverIspG0) {
  SceneSpec s = craft(0.01, {{"tanks", "t"}, {"isp", "150"}, {"period", "0.2"}});
  auto w = make_bullet_world(s);
  BulletPlant& p = plant_of(*w);
  const double M0 = p.composite().mass;
  for (int win = 0; win < 50; ++win) {
    const Vec3 tau(0.3 * std::sin(0.3 * win), 0.1 * std::cos(0.5 * win), 0.4 * std::cos(0.2 * win));
    p.set_base_torque(tau);
    ASSERT_LT((p.applied_base_torque() - tau).norm(), 1e-12 * tau.norm()) << "window " << win;
    for (int k = 0; k < 20; ++k) w->step(0.01);
  }
  Collect m;
  w->finish(m);
  double impulse = 0.0;
  for (const char* j : {"zp1", "zp2", "zm1", "zm2", "xp1", "xp2", "xm1", "xm2", "yp1", "yp2", "ym1", "ym2"})
    impulse += m.values.at(std::string("rcs.") + j + ".impulse");
  const double burnt = impulse / (150 * kG0);
  EXPECT_NEAR(m.values.at("rcs.propellant"), burnt, 1e-15);
  auto* tank = test::effector<FuelTank>(p, "t");
  ASSERT_NE(tank, nullptr);
  EXPECT_NEAR(10.0 - tank->state_mass(), burnt, 1e-12);
  EXPECT_NEAR(M0 - p.composite().mass, burnt, 1e-12);
  EXPECT_GT(burnt, 0.005);  // the jets did fire (9 g)
}

// Dumping: the wheels start with momentum; the attitude command is zero (hold); the set
// fires -dump_gain h_w and the wheels absorb it (command="false": the wheels take the whole
// command less what the jets give), so h_w falls as exp(-dump_gain t) while the hub stays.
TEST(Rcs, DumpingBringsTheWheelsMomentumDown) {
  SceneSpec s = craft(0.01, {{"tanks", "t"}, {"isp", "200"}, {"period", "0.1"}, {"command", "false"}, {"dump_gain", "0.1"},
                             {"dump_start", "0.05"}, {"dump_stop", "0.01"}});
  // The wheels after the jets: they absorb what the jets do.
  std::vector<ElementSpec> wheels;
  const char* axes[3] = {"1 0 0", "0 1 0", "0 0 1"};
  const char* speeds[3] = {"20", "-10", "15"};
  ElementSpec set = element("reaction_wheels", "rwa", {});
  for (int i = 0; i < 3; ++i) {
    ElementSpec e = element("wheel", std::string("w") + "xyz"[i], {{"axis", axes[i]}, {"mass", "1"}, {"spin_inertia", "0.03"},
                                                                  {"speed0", speeds[i]}});
    e.body = "sc";
    e.link = "base";
    set.children.push_back(e);
  }
  s.elements.push_back(set);
  auto w = make_bullet_world(s);
  BulletPlant& p = plant_of(*w);
  VecX h;
  p.truth("rwa.h", h);
  const double h0 = h.norm();
  double w_max = 0.0;
  for (int win = 0; win < 400; ++win) {
    p.set_base_torque(Vec3::Zero());
    for (int k = 0; k < 10; ++k) w->step(0.01);
    w_max = std::max(w_max, p.base_angular_velocity().norm());
  }
  p.truth("rwa.h", h);
  std::printf("dumping: |h_w| from %.4g to %.4g N m s in 40 s, hub rate at most %.3g rad/s\n", h0, h.norm(), w_max);
  EXPECT_LT(h.norm(), 0.05);          // below dump_start: dumping stopped there or lower
  // The wheels make up each window's mean: within it the hub turns by at most the dump
  // torque's impulse over a window over its inertia, per axis.
  EXPECT_LT(w_max, std::sqrt(3.0) * 0.1 * h0 * 0.1 / 8.0);
  // (exp(-0.1 t) from 0.74 N m s passes 0.05 at 27 s: the jets' pulses are quantised, not
  // the closed form; the minimum is what the hysteresis leaves.)
  EXPECT_GT(h0, 0.5);
}

TEST(Rcs, BadSetsAreErrorsAtTheirLine) {
  auto fails = [](Params params, bool jets, const std::string& what) {
    SceneSpec s = hub_scene(60, Vec3(8, 9, 10).asDiagonal(), 0.01);
    s.elements.push_back(element("tank", "t", {{"shape", "sphere"}, {"radius", "0.2"}, {"density", "1000"}, {"fill_mass", "10"}}));
    ElementSpec r = jets ? rcs(params) : element("rcs", "rcs", params);
    s.elements.push_back(r);
    try {
      make_bullet_world(s);
      ADD_FAILURE() << "expected an InputError for " << what;
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), testing::HasSubstr(what));
    }
  };
  fails({{"tanks", "t"}, {"isp", "200"}, {"period", "0.1"}}, false, "needs at least one <jet>");
  fails({{"tanks", "nope"}, {"isp", "200"}, {"period", "0.1"}}, true, "no tank named 'nope'");
  fails({{"tanks", "t"}, {"isp", "200"}}, true, "period");
  fails({{"tanks", "t"}, {"isp", "200"}, {"period", "0.1"}, {"dump_start", "0.1"}, {"dump_stop", "0.2"}}, true, "dump_stop");
}

}  // namespace
}  // namespace tvsim
