// Slosh modes whose mass and length follow the fill (derived modes of a cylinder tank,
// NASA SP-106) while a burn drains the tank, under both ways the tank splits its exhaust
// (exhaust="proportional": every part of the fuel in proportion to its mass; "losses": first
// what each mode loses as the fill falls), against the convention of docs/math.md
// (section 8, "Slosh modes whose parameters follow the fill"):
//   * on a free craft, craft + exhaust linear and angular momentum are conserved to
//     round-off, and the energy is never created;
//   * on a hub too heavy to move, the mode's momentum about its joint and its kinetic
//     energy follow the closed forms of the convention, and the exhaust carries the energy
//     the closed form says.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "tests/analytic/spacecraft_helpers.h"

namespace tvsim {
namespace {

using test::element;
using test::hub_scene;
using test::plant_of;

constexpr double kXi = 1.8412;  // SP-106's first antisymmetric mode of a cylinder
constexpr double kR = 0.15, kRho = 1000.0, kM0 = 15.0, kMdot = 0.1, kDt = 0.01;
constexpr int kSteps = 10000;   // 10 kg of the 15 kg fill in 100 s

std::string num(double x) {
  char b[64];
  std::snprintf(b, sizeof b, "%.17g", x);
  return b;
}

// SP-106's first mode of the fill m (what the tank derives, computed here from the closed
// form): slosh mass [kg] and pendulum length [m].
struct Sp106 { double mass, length; };
Sp106 sp106(double m) {
  const double h = m / (kRho * M_PI * kR * kR), x = kXi * h / kR, th = std::tanh(x);
  return {std::min(0.9, 2.0 * th / (kXi * (kXi * kXi - 1.0) * h / kR)) * m, kR / (kXi * th)};
}

enum class Mode { Pendulum, Spring };

// A hub (free: 150 kg with products of inertia; still: 1e12 kg) with a 15 kg cylinder tank
// holding one derived mode in motion: a pendulum turning about an axis across its rod at
// 0.5 rad/s, or a spring mass moving at 5 mm/s. A thruster of negligible thrust drains
// 0.1 kg/s (a torque-free burn); min_accel 1e-20 m/s^2 makes the derived spring's
// stiffness negligible, so that the mode's own momentum changes only by the fill.
SceneSpec craft(Mode mode, const std::string& split, bool still) {
  SceneSpec s = still ? hub_scene(1e12, Mat3::Identity() * 1e12, kDt) : hub_scene(150, test::small_products(), kDt);
  const ElementSpec slosh =
      mode == Mode::Pendulum
          ? element("slosh", "p", {{"type", "pendulum"}, {"derived", "true"}, {"w0", "0.5 0 0"}})
          : element("slosh", "p", {{"type", "spring"}, {"derived", "true"}, {"axis", "1 0 0"}, {"qd0", "0.005"}});
  s.elements.push_back(element("tank", "t1",
                               {{"shape", "cylinder"}, {"radius", num(kR)}, {"length", "0.3"}, {"density", num(kRho)},
                                {"fill_mass", num(kM0)}, {"pos", "0.4 0.3 -0.1"}, {"min_accel", "1e-20"}},
                               {slosh}));
  if (split != "proportional")  // the default
    s.elements.back().params.set("exhaust", ParamValue{split, s.elements.back().loc});
  const double thrust = 1e-15;
  s.elements.push_back(element("thruster", "leak",
                               {{"direction", "1 0 0"}, {"thrust", num(thrust)},
                                {"isp", num(thrust / (kMdot * 9.80665))}, {"tanks", "t1"}}));
  return s;
}

Vec3 craft_P(BulletPlant& p) { VecX v; p.truth("linear_momentum", v); return v; }
Vec3 craft_H_origin(BulletPlant& p) { return p.angular_momentum() + p.composite().com.cross(craft_P(p)); }
double kinetic(BulletPlant& p) { VecX v; p.truth("kinetic", v); return v[0]; }

// The mode's momentum about its joint, from the link's state: angular momentum about the
// pivot relative to the pivot (pendulum), or m qdot along the axis (spring).
double mode_momentum(BulletPlant& p, Mode mode, int link) {
  const MassProperties mp = p.link_mass_properties(link);
  if (mode == Mode::Spring) return mp.mass * p.joint_rate(link);
  const Pose X = p.link_pose(link);
  const Mat3 R = X.q.toRotationMatrix();
  const Vec3 r = X.apply(mp.com) - X.p;
  const Vec3 v = p.link_point_velocity(link, mp.com) - p.link_point_velocity(link, Vec3::Zero());
  return (mp.mass * r.cross(v) + R * mp.inertia * R.transpose() * p.link_angular_velocity(link)).x();
}

struct FreeRun { double H = 0, P = 0, mass = 0, energy = 0, hub_rate = 0; };

FreeRun free_burn(Mode mode, const std::string& split) {
  auto w = make_bullet_world(craft(mode, split, false));
  BulletPlant& p = plant_of(*w);
  const Vec3 H0 = craft_H_origin(p), P0 = craft_P(p);
  const double M0 = p.composite().mass, E0 = kinetic(p);
  FreeRun r;
  for (int k = 0; k < kSteps; ++k) {
    w->step(kDt);
    const auto& ex = p.exhaust_total();
    r.H = std::max(r.H, (craft_H_origin(p) + ex.angular - H0).norm() / H0.norm());
    r.P = std::max(r.P, (craft_P(p) + ex.linear - P0).norm());
    r.mass = std::max(r.mass, std::abs(p.composite().mass + ex.mass - M0));
    r.energy = std::max(r.energy, (kinetic(p) + ex.energy) / E0 - 1.0);
    r.hub_rate = std::max(r.hub_rate, p.link_angular_velocity(-1).norm());
  }
  EXPECT_NEAR(test::effector<FuelTank>(p, "t1")->state_mass(), kM0 - kMdot * kDt * kSteps, 1e-6);
  std::printf("free craft, derived %s, exhaust=%s: craft + exhaust |dH|/|H0| %.2e, |dP| %.2e kg m/s, |dm| %.2e kg, "
              "max (T + T_ex) / T0 - 1 = %.3e, max hub rate %.3e rad/s\n",
              mode == Mode::Pendulum ? "pendulum" : "spring", split.c_str(), r.H, r.P, r.mass, r.energy, r.hub_rate);
  return r;
}

void expect_free_burn_closes(Mode mode, const std::string& split) {
  const FreeRun r = free_burn(mode, split);
  EXPECT_LT(r.H, 1e-9) << "craft + exhaust angular momentum, relative";
  EXPECT_LT(r.P, 1e-10) << "craft + exhaust linear momentum [kg m/s]";
  EXPECT_LT(r.mass, 1e-11) << "craft + exhaust mass [kg]";
  // Never more energy than at the start (before the convention: +111 % for the pendulum).
  EXPECT_LT(r.energy, 1e-9) << "craft + exhaust kinetic energy, relative to the start";
}

TEST(SloshFillChange, FreeCraftDerivedPendulumProportionalExhaust) { expect_free_burn_closes(Mode::Pendulum, "proportional"); }
TEST(SloshFillChange, FreeCraftDerivedPendulumLossesExhaust) { expect_free_burn_closes(Mode::Pendulum, "losses"); }
TEST(SloshFillChange, FreeCraftDerivedSpringProportionalExhaust) { expect_free_burn_closes(Mode::Spring, "proportional"); }
TEST(SloshFillChange, FreeCraftDerivedSpringLossesExhaust) { expect_free_burn_closes(Mode::Spring, "losses"); }

// On a still hub the pivot (the spring's slot) is inertial and no force acts on the mode
// but the fill's: the convention's closed forms, step by step from SP-106's mass and
// length at the fill m_k = m0 - mdot dt k (a linear flow, which RK4 integrates exactly):
//   proportional: the exhaust takes the fraction f = dm / m of the bob with its momentum,
//     and the bob then gains mass from the rigid fuel (SP-106's m1 / m rises as the tank
//     drains), which is still: h_k = h0 m_k / m0;
//   losses: the bob's loss m1(m_k) - m1(m_k+1) (between 0 and dm here) leaves as exhaust
//     with its momentum share: h_k = h0 m1(m_k) / m1(m0).
// Kinetic energy: T = h^2 / (2 I) with I = m1 L^2 (1 + 0.004) for the pendulum (the bob is a
// sphere of radius L / 10 about an axis across the rod) and I = m1 for the spring; the
// exhaust carries, per step, its share of the bob's energy (the rigid fuel is still).
void expect_still_hub_closed_forms(Mode mode, const std::string& split) {
  auto w = make_bullet_world(craft(mode, split, true));
  BulletPlant& p = plant_of(*w);
  const int link = p.link_index("t1_p");
  ASSERT_GE(link, 0);
  const bool losses = split == "losses";
  auto inertia = [&](double m) {
    const Sp106 s = sp106(m);
    return mode == Mode::Pendulum ? s.mass * s.length * s.length * 1.004 : s.mass;
  };
  const double h0 = mode_momentum(p, mode, link), T0 = kinetic(p);
  EXPECT_NEAR(T0 / (h0 * h0 / (2.0 * inertia(kM0))), 1.0, 1e-10) << "the start's energy";
  double ex_energy = 0.0, err_h = 0.0, err_T = 0.0, err_ex = 0.0;
  for (int k = 0; k < kSteps; ++k) {
    const double m = kM0 - kMdot * kDt * k, m1 = kM0 - kMdot * kDt * (k + 1);
    const double h = losses ? h0 * sp106(m).mass / sp106(kM0).mass : h0 * m / kM0;
    const double lost = sp106(m).mass - sp106(m1).mass, burnt = m - m1;
    ASSERT_GT(lost, 0.0);
    ASSERT_LT(lost, burnt);
    ASSERT_GT(sp106(m1).mass / m1, sp106(m).mass / m);
    ex_energy += (losses ? lost / sp106(m).mass : burnt / m) * h * h / (2.0 * inertia(m));
    w->step(kDt);
    const double h1 = losses ? h0 * sp106(m1).mass / sp106(kM0).mass : h0 * m1 / kM0;
    err_h = std::max(err_h, std::abs(mode_momentum(p, mode, link) / h1 - 1.0));
    err_T = std::max(err_T, std::abs(kinetic(p) / (h1 * h1 / (2.0 * inertia(m1))) - 1.0));
    err_ex = std::max(err_ex, std::abs(p.exhaust_total().energy / ex_energy - 1.0));
  }
  const double T1 = kinetic(p);
  std::printf("still hub, derived %s, exhaust=%s: relative errors h %.2e, T %.2e, exhaust energy %.2e; T0 %.4e J, "
              "T %.4e J, exhaust %.4e J, left with the fill's changes %.4e J\n",
              mode == Mode::Pendulum ? "pendulum" : "spring", split.c_str(), err_h, err_T, err_ex, T0, T1,
              p.exhaust_total().energy, T0 - T1 - p.exhaust_total().energy);
  EXPECT_LT(err_h, 1e-9) << "the mode's momentum about its joint";
  EXPECT_LT(err_T, 1e-9) << "the craft's kinetic energy";
  EXPECT_LT(err_ex, 1e-9) << "the exhaust's kinetic energy";
  EXPECT_LE(T1 + p.exhaust_total().energy, T0) << "energy created";
}

TEST(SloshFillChange, StillHubDerivedPendulumProportionalExhaust) { expect_still_hub_closed_forms(Mode::Pendulum, "proportional"); }
TEST(SloshFillChange, StillHubDerivedPendulumLossesExhaust) { expect_still_hub_closed_forms(Mode::Pendulum, "losses"); }
TEST(SloshFillChange, StillHubDerivedSpringProportionalExhaust) { expect_still_hub_closed_forms(Mode::Spring, "proportional"); }
TEST(SloshFillChange, StillHubDerivedSpringLossesExhaust) { expect_still_hub_closed_forms(Mode::Spring, "losses"); }

}  // namespace
}  // namespace tvsim
