// A slosh mode's two frequencies (engine/physics/effectors/fuel_tank.h): `.omega_fixed_hub`
// (the mode on a hub held fixed) and `.omega_coupled` (the rest of the craft free), against
// the frequency measured from the simulated oscillation (zero crossings of the mode's joint)
// on a light hub, where the two differ by well over 10 %.
#include <gtest/gtest.h>

#include <BulletDynamics/Featherstone/btMultiBody.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <vector>

#include "tests/analytic/spacecraft_helpers.h"
#include "tvsim/controller.h"

namespace tvsim {
namespace {

using test::ChannelGetters;
using test::element;
using test::hub_scene;
using test::plant_of;

double crossing_frequency(const std::vector<double>& t, const std::vector<double>& y) {
  std::vector<double> z;
  for (size_t i = 1; i < y.size(); ++i)
    if ((y[i - 1] < 0) != (y[i] < 0)) z.push_back(t[i - 1] + (t[i] - t[i - 1]) * y[i - 1] / (y[i - 1] - y[i]));
  if (z.size() < 3) return 0.0;
  return M_PI * double(z.size() - 1) / (z.back() - z.front());
}

// Spring mode of 5 kg (half of a 10 kg fill) at 2 rad/s on the fixed hub, in a tank 0.5 m
// off the centre of a 20 kg hub, along x: the hub recoils and turns, and the mode runs
// faster. Small amplitude (1 cm), no damping, no gravity.
TEST(SloshFrequency, SpringModeOnALightHubRunsAtTheCoupledFrequency) {
  SceneSpec s = hub_scene(20, Vec3(2.0, 2.5, 3.0).asDiagonal(), 0.002);
  s.elements.push_back(element("tank", "t", {{"radius", "0.2"}, {"density", "1000"}, {"fill_mass", "10"},
                                             {"pos", "0 0.5 0"}},
                               {element("slosh", "s", {{"type", "spring"}, {"mass_fraction", "0.5"},
                                                       {"frequency", "2"}, {"axis", "1 0 0"}, {"q0", "0.01"}})}));
  auto w = make_bullet_world(s);
  BulletPlant& p = plant_of(*w);
  ChannelGetters ch;
  p.declare_channels(ch);
  const int link = p.link_index("t_s");
  ASSERT_GE(link, 0);
  std::vector<double> t, q;
  double w_fixed = 0, w_coupled = 0;
  for (int k = 1; k <= 15000; ++k) {
    w->step(0.002);
    t.push_back(0.002 * k);
    q.push_back(p.multibody()->getJointPos(link));
    if (k == 1) {
      w_fixed = ch.get.at("sc.t.s.omega_fixed_hub")();
      w_coupled = ch.get.at("sc.t.s.omega_coupled")();
    }
  }
  const double measured = crossing_frequency(t, q);
  std::printf("spring on a light hub: measured %.6f rad/s, coupled %.6f, fixed hub %.6f (%.1f %% below)\n", measured,
              w_coupled, w_fixed, 100.0 * (1.0 - w_fixed / w_coupled));
  EXPECT_NEAR(w_fixed, 2.0, 1e-12);
  EXPECT_NEAR(measured / w_coupled, 1.0, 2e-3);
  EXPECT_LT(w_fixed / w_coupled, 0.9);
}

// Pendulum of 3 kg (0.3 of 10 kg), L = 0.2 m, pivoting at the centre of a 20 kg hub (the
// tank at the hub's centre, so the rest of the craft has its centre of mass at the pivot),
// under a constant 0.5 m/s^2 thrust along x through that point (Isp so large that no fuel
// leaves). The rest is then pushed only through its centre of mass and never turns: the
// coupled frequency is sqrt(a / L) sqrt(1 + m1 / M_r), 5.4 % above the fixed-hub one, the
// same in both swing directions. (With the pivot off the rest's centre of mass the
// tension's moment arm and a thruster turning with the hub add couplings the channel
// leaves out; see fuel_tank.h.)
TEST(SloshFrequency, PendulumOnALightHubRunsAtTheCoupledFrequency) {
  SceneSpec s = hub_scene(20, Vec3(2.0, 3.0, 5.0).asDiagonal(), 0.002);
  s.elements.push_back(element("tank", "t", {{"radius", "0.2"}, {"density", "1000"}, {"fill_mass", "10"},
                                             {"settle_axis", "-1 0 0"}},
                               {element("slosh", "p", {{"type", "pendulum"}, {"mass_fraction", "0.3"},
                                                       {"length", "0.2"}, {"angle0", "0 0 0.02"}})}));
  s.elements.push_back(element("thruster", "main", {{"direction", "1 0 0"}, {"thrust", std::to_string(0.5 * 30.0)},
                                                    {"isp", "1e15"}, {"tanks", "t"}}));
  auto w = make_bullet_world(s);
  BulletPlant& p = plant_of(*w);
  ChannelGetters ch;
  p.declare_channels(ch);
  const int link = p.link_index("t_p");
  ASSERT_GE(link, 0);
  std::vector<double> t, y;
  double w_fixed = 0, w1 = 0, w2 = 0;
  for (int k = 1; k <= 15000; ++k) {
    w->step(0.002);
    const btScalar* qq = p.multibody()->getJointPosMultiDof(link);  // x y z w
    t.push_back(0.002 * k);
    y.push_back(qq[2]);  // swing about z: the bob moves along y
    if (k == 100) {
      w_fixed = ch.get.at("sc.t.p.omega_fixed_hub")();
      w1 = ch.get.at("sc.t.p.omega_coupled")();
      w2 = ch.get.at("sc.t.p.omega_coupled_2")();
    }
  }
  const double measured = crossing_frequency(t, y);
  // The bob is a small sphere (I_b = e m1 L^2 about its centre, e = 0.004) turning with the
  // rod: (I_b + m1 L^2 / (1 + m1 / M_r)) alpha'' = -m1 a L alpha.
  const double e = 0.004;
  const double closed_form = std::sqrt(0.5 / 0.2 / (e + 1.0 / (1.0 + 3.0 / 27.0)));
  std::printf("pendulum on a light hub: measured %.6f rad/s, coupled %.6f and %.6f (closed form %.6f), fixed hub "
              "%.6f (%.1f %% below)\n", measured, w1, w2, closed_form, w_fixed, 100.0 * (1.0 - w_fixed / w1));
  EXPECT_NEAR(w_fixed, std::sqrt(0.5 / 0.2 / (1.0 + e)), 1e-9);
  EXPECT_NEAR(w1 / closed_form, 1.0, 1e-9);
  EXPECT_NEAR(w2 / closed_form, 1.0, 1e-9);
  EXPECT_NEAR(measured / w1, 1.0, 2e-4);
  EXPECT_LT(w_fixed / w1, 0.96);
}

// A 3 kg pendulum (0.3 of 10 kg), L = 0.1 m, on a hub too heavy to move (1e12 kg) under
// 1 m/s^2 of thrust: both channels are the compound pendulum's sqrt(m a L / (m L^2 + I_b))
// = sqrt(a / L / 1.004) = 3.155972 rad/s (the point mass's sqrt(a / L) = 3.162278 is 0.2 %
// high), from t = 0 on, and so is the frequency of the simulated swing.
TEST(SloshFrequency, PendulumOnAStillHubCountsTheBobsOwnInertia) {
  const double M = 1e12, a = 1.0;
  SceneSpec s = hub_scene(M, Mat3::Identity() * M, 0.002);
  s.elements.push_back(element("tank", "t", {{"radius", "0.2"}, {"density", "1000"}, {"fill_mass", "10"},
                                             {"settle_axis", "-1 0 0"}},
                               {element("slosh", "p", {{"type", "pendulum"}, {"mass_fraction", "0.3"},
                                                       {"length", "0.1"}, {"angle0", "0 0 0.01"}})}));
  s.elements.push_back(element("thruster", "main", {{"direction", "1 0 0"}, {"thrust", "1e12"},
                                                    {"isp", "1e30"}, {"tanks", "t"}}));
  auto w = make_bullet_world(s);
  BulletPlant& p = plant_of(*w);
  ChannelGetters ch;
  p.declare_channels(ch);
  const int link = p.link_index("t_p");
  ASSERT_GE(link, 0);
  // At t = 0, before any step has measured the acceleration: the thrust that acts then
  // (the scene gives no accel0).
  const double start_fixed = ch.get.at("sc.t.p.omega_fixed_hub")(), start_coupled = ch.get.at("sc.t.p.omega_coupled")();
  std::vector<double> t, y;
  double w_fixed = 0, w1 = 0, w2 = 0;
  for (int k = 1; k <= 10000; ++k) {
    w->step(0.002);
    const btScalar* qq = p.multibody()->getJointPosMultiDof(link);  // x y z w
    t.push_back(0.002 * k);
    y.push_back(qq[2]);
    if (k == 100) {
      w_fixed = ch.get.at("sc.t.p.omega_fixed_hub")();
      w1 = ch.get.at("sc.t.p.omega_coupled")();
      w2 = ch.get.at("sc.t.p.omega_coupled_2")();
    }
  }
  const double measured = crossing_frequency(t, y), closed_form = std::sqrt(a / 0.1 / 1.004);
  std::printf("pendulum on a still hub: measured %.6f rad/s, fixed hub %.6f, coupled %.6f and %.6f, closed form %.6f\n",
              measured, w_fixed, w1, w2, closed_form);
  EXPECT_NEAR(w_fixed / closed_form, 1.0, 1e-9);
  EXPECT_NEAR(w1 / closed_form, 1.0, 1e-9);
  EXPECT_NEAR(w2 / closed_form, 1.0, 1e-9);
  EXPECT_NEAR(measured / closed_form, 1.0, 1e-4);
  std::printf("  at t = 0: fixed hub %.6f, coupled %.6f rad/s\n", start_fixed, start_coupled);
  EXPECT_NEAR(start_fixed / closed_form, 1.0, 1e-9);
  EXPECT_NEAR(start_coupled / closed_form, 1.0, 1e-9);
}

}  // namespace
}  // namespace tvsim
