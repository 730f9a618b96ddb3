// The genuine spacecraft against closed forms and conserved quantities, every sample.
#include <gtest/gtest.h>

#include <BulletDynamics/Featherstone/btMultiBody.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "tests/analytic/spacecraft_helpers.h"

namespace tvsim {
namespace {

using test::element;
using test::hub_scene;
using test::plant_of;

constexpr double kG0 = 9.80665;

Vec3 world_L(BulletPlant& p) { return p.angular_momentum(); }
Vec3 world_P(BulletPlant& p) { VecX v; p.truth("linear_momentum", v); return v; }
double kinetic(BulletPlant& p) { VecX v; p.truth("kinetic", v); return v[0]; }

// Mean period from the zero crossings of a sampled signal (linear interpolation).
double crossing_frequency(const std::vector<double>& t, const std::vector<double>& y) {
  std::vector<double> z;
  for (size_t i = 1; i < y.size(); ++i)
    if ((y[i - 1] < 0) != (y[i] < 0)) z.push_back(t[i - 1] + (t[i] - t[i - 1]) * y[i - 1] / (y[i - 1] - y[i]));
  if (z.size() < 3) return 0.0;
  const double half_period = (z.back() - z.front()) / double(z.size() - 1);
  return M_PI / half_period;
}

// ---------------------------------------------------------------- composite inertia
// Hand-computed parallel-axis composite of a hub (COM at its origin) and a uniform-burn
// cylinder of fuel mass m at p, rotated by R.
Mat3 hand_inertia(double m, const Mat3& Ihub, double Mhub, const Vec3& p, const Mat3& R, double Rc, double Lc,
                  Vec3* com = nullptr) {
  const double M = Mhub + m;
  const Vec3 c = m * p / M;
  if (com) *com = c;
  auto pa = [](double mass, const Vec3& d) { return Mat3(mass * (d.squaredNorm() * Mat3::Identity() - d * d.transpose())); };
  const double t = m * (Rc * Rc / 4 + Lc * Lc / 12);
  const Mat3 Ic = R * Vec3(t, t, 0.5 * m * Rc * Rc).asDiagonal() * R.transpose();
  return Ihub + pa(Mhub, -c) + Ic + pa(m, p - c);
}

TEST(SpacecraftTank, CompositeInertiaMatchesParallelAxisForRotatedOffsetTank) {
  const Mat3 Ihub = test::small_products();
  SceneSpec s = hub_scene(150, Ihub, 0.01);
  s.elements.push_back(element("tank", "t1",
                               {{"shape", "cylinder"}, {"radius", "0.2"}, {"length", "0.5"}, {"density", "1000"},
                                {"fill_mass", "20"}, {"model", "uniform_burn_cylinder"}, {"pos", "0.5 -0.3 0.2"},
                                {"rpy", "0.3 -0.4 0.7"}}));
  // A thruster burning the tank at 50 N, Isp 200 s (through the composite COM is not needed:
  // the inertia is in body axes).
  s.elements.push_back(element("thruster", "th", {{"direction", "1 0 0"}, {"thrust", "50"}, {"isp", "200"}, {"tanks", "t1"}}));
  auto w = make_bullet_world(s);
  BulletPlant& p = plant_of(*w);
  const Mat3 R = (Eigen::AngleAxisd(0.7, Vec3::UnitZ()) * Eigen::AngleAxisd(-0.4, Vec3::UnitY()) *
                  Eigen::AngleAxisd(0.3, Vec3::UnitX())).toRotationMatrix();
  const Vec3 pos(0.5, -0.3, 0.2);
  Vec3 c;
  const Mat3 I0 = hand_inertia(20, Ihub, 150, pos, R, 0.2, 0.5, &c);
  // Round-off only: sums of a few terms of size ~40 kg m^2.
  EXPECT_LT((p.composite().inertia - I0).norm(), 1e-12 * I0.norm());
  EXPECT_NEAR(p.composite().mass, 170.0, 1e-12);
  EXPECT_LT((p.composite().com - p.base_pose().apply(c)).norm(), 1e-12);

  const double mdot = 50.0 / (200 * kG0);
  FuelTank* tank = test::effector<FuelTank>(p, "t1");
  ASSERT_NE(tank, nullptr);
  double worst_I = 0, worst_rate = 0, worst_fd = 0, rate_scale = 0, lag_bound = 0;
  Mat3 prev = p.composite().inertia;
  for (int k = 0; k < 1000; ++k) {
    w->step(0.01);
    const double m = tank->state_mass();
    const Mat3 I = p.composite().inertia;
    const Mat3 Ih = hand_inertia(m, Ihub, 150, pos, R, 0.2, 0.5);
    worst_I = std::max(worst_I, (I - Ih).norm() / Ih.norm());
    // Analytic rate dI/dm * (-mdot) by central differences in m (h = 1e-3 kg: error ~1e-9).
    const Mat3 dI = -mdot * (hand_inertia(m + 1e-3, Ihub, 150, pos, R, 0.2, 0.5) -
                             hand_inertia(m - 1e-3, Ihub, 150, pos, R, 0.2, 0.5)) / 2e-3;
    rate_scale = std::max(rate_scale, dI.norm());
    // d2I/dt2 = I''(m) mdot^2, by a second difference of the hand formula (h = 1e-2 kg).
    const Mat3 ddI = mdot * mdot * (hand_inertia(m + 1e-2, Ihub, 150, pos, R, 0.2, 0.5) - 2 * Ih +
                                    hand_inertia(m - 1e-2, Ihub, 150, pos, R, 0.2, 0.5)) / 1e-4;
    lag_bound = std::max(lag_bound, 0.5 * 0.01 * ddI.norm());
    worst_rate = std::max(worst_rate, (p.composite_inertia_rate() - dI).norm());
    worst_fd = std::max(worst_fd, (p.composite_inertia_rate() - (I - prev) / 0.01).norm());
    prev = I;
  }
  EXPECT_LT(worst_I, 1e-12);
  // The logged rate is the effectors' change over the step divided by dt: a backward
  // difference, which lags the analytic rate by dt/2, i.e. differs by |d2I/dt2| dt / 2
  // (1.1e-8 kg m^2/s here, 1e-6 of |Idot|); 1.5 x that bound leaves room for the
  // reference's own O(h^2) differencing error (~1e-12).
  EXPECT_LT(worst_rate, 1.5 * lag_bound);
  EXPECT_GT(worst_rate, 0.5 * lag_bound);  // and it is that lag, nothing else
  // Against the finite difference of the logged inertia: round-off of I (1e-14 |I|, from
  // rotating world-axes sums into body axes) divided by dt.
  EXPECT_LT(worst_fd, 1e-13 * I0.norm() / 0.01);
  RecordProperty("composite_rel_error", std::to_string(worst_I));
}

// ---------------------------------------------------------------- fuel burn
// Fraction of [0, t] inside the on-intervals.
double on_time(double t, const std::vector<std::pair<double, double>>& on) {
  double s = 0;
  for (auto [a, b] : on) s += std::max(0.0, std::min(b, t) - a);
  return s;
}

TEST(SpacecraftBurn, TankMassIsTheIntegralOfTheFlowAndTheCraftObeysTheRocketEquation) {
  SceneSpec s = hub_scene(150, test::small_products(), 0.01);
  s.elements.push_back(element("tank", "t1", {{"radius", "0.25"}, {"density", "1010"}, {"fill_mass", "15"}}));
  // Off-grid switching times: the throttle of a step is the scheduled fraction of it.
  s.elements.push_back(element("thruster", "main", {{"direction", "1 0 0"}, {"thrust", "22"}, {"isp", "220"},
                                                    {"tanks", "t1"}, {"schedule", "1 21.0037 30.005 40.0012"}}));
  auto w = make_bullet_world(s);
  BulletPlant& p = plant_of(*w);
  FuelTank* tank = test::effector<FuelTank>(p, "t1");
  const std::vector<std::pair<double, double>> on{{1, 21.0037}, {30.005, 40.0012}};
  const double mdot = 22.0 / (220 * kG0), M0 = 165.0, ve = 220 * kG0;
  double exhaust = 0, worst_m = 0, worst_P = 0, worst_v = 0;
  for (int k = 1; k <= 5000; ++k) {
    const double before = tank->state_mass();
    w->step(0.01);
    const double t = 0.01 * k;
    const double m = tank->state_mass();
    worst_m = std::max(worst_m, std::fabs(m - (15 - mdot * on_time(t, on))));
    // The burnt mass left at the step's end with the tank's velocity (= the craft's: no spin).
    const double vx = p.base_linear_velocity().x();
    exhaust += (before - m) * vx;
    const double impulse = 22.0 * on_time(t, on);
    worst_P = std::max(worst_P, std::fabs(world_P(p).x() + exhaust - impulse) / std::max(impulse, 1.0));
    const double v_rocket = ve * std::log(M0 / p.composite().mass);
    worst_v = std::max(worst_v, std::fabs(vx - v_rocket) / std::max(v_rocket, 1e-3));
  }
  // Mass: sums of exact per-step flows, round-off of ~5000 additions of 1e-4 kg.
  EXPECT_LT(worst_m, 1e-12);
  // Momentum of craft + exhaust = thrust impulse: round-off (RK4 is exact for a constant force).
  EXPECT_LT(worst_P, 1e-12);
  // Tsiolkovsky: the mass is held over each step, a left-sum of dv = F dt / m whose relative
  // error is mdot dt / (2 m) = 3e-7.
  EXPECT_LT(worst_v, 1e-6);
  EXPECT_GT(p.base_linear_velocity().x(), 1.0);
  RecordProperty("rocket_rel_error", std::to_string(worst_v));
}

TEST(SpacecraftBurn, TankRunsDryStopsAtZeroAndSaysSo) {
  SceneSpec s = hub_scene(150, test::small_products(), 0.01);
  s.elements.push_back(element("tank", "t1", {{"radius", "0.25"}, {"density", "1010"}, {"fill_mass", "1"}}));
  s.elements.push_back(element("thruster", "main", {{"direction", "1 0 0"}, {"thrust", "22"}, {"isp", "220"}, {"tanks", "t1"}}));
  auto w = make_bullet_world(s);
  BulletPlant& p = plant_of(*w);
  FuelTank* tank = test::effector<FuelTank>(p, "t1");
  const double t_dry = 1.0 / (22.0 / (220 * kG0));  // 98.07 s
  std::vector<std::string> events;
  double v_at_dry = 0;
  for (int k = 1; k <= 11000; ++k) {
    w->step(0.01);
    for (auto& e : w->take_events()) events.push_back(e);
    ASSERT_GE(tank->state_mass(), 0.0) << "t = " << 0.01 * k;
    if (0.01 * k < t_dry - 0.01) { EXPECT_GT(tank->state_mass(), 0.0); }
    if (std::fabs(0.01 * k - 100.0) < 1e-9) v_at_dry = p.base_linear_velocity().x();
  }
  EXPECT_LT(tank->state_mass(), 1e-12);
  EXPECT_EQ(p.base_linear_velocity().x(), v_at_dry);  // no thrust after the tank is empty
  bool said = false;
  for (auto& e : events) if (e.find("ran dry") != std::string::npos || e.find("run dry") != std::string::npos) said = true;
  EXPECT_TRUE(said);
}

// ---------------------------------------------------------------- transfer
TEST(SpacecraftTransfer, SpinRateChangesAsInertiaTimesRateStaysConstant) {
  const Vec3 w0(0.1, -0.2, 0.5);
  SceneSpec s = hub_scene(150, test::small_products(), 0.01, w0);
  s.elements.push_back(element("tank", "c", {{"radius", "0.3"}, {"density", "1000"}, {"fill_mass", "20"}}));
  s.elements.push_back(element("tank", "px", {{"radius", "0.2"}, {"density", "1000"}, {"fill_mass", "0"}, {"pos", "0.8 0 0"}}));
  s.elements.push_back(element("tank", "mx", {{"radius", "0.2"}, {"density", "1000"}, {"fill_mass", "0"}, {"pos", "-0.8 0 0"}}));
  s.elements.push_back(element("pump", "p1", {{"from", "c"}, {"to", "px"}, {"eta", "0.2"}, {"target", "10"}}));
  s.elements.push_back(element("pump", "p2", {{"from", "c"}, {"to", "mx"}, {"eta", "0.2"}, {"target", "10"}}));
  auto w = make_bullet_world(s);
  BulletPlant& p = plant_of(*w);
  auto Hw = [&] { return Vec3(p.base_pose().q * (p.composite().inertia * p.base_angular_velocity())); };
  const Vec3 L0 = Hw();
  const double M0 = p.composite().mass;
  const Vec3 c0 = p.composite().com;
  double worst = 0;
  for (int k = 0; k < 3000; ++k) {
    w->step(0.01);
    worst = std::max(worst, (Hw() - L0).norm() / L0.norm());
    ASSERT_NEAR(p.composite().mass, M0, 1e-12 * M0);
    ASSERT_LT((p.composite().com - c0).norm(), 1e-12);
  }
  // H w: RK4 truncation of the torque-free motion (~1e-13 at dt = 10 ms) plus round-off.
  EXPECT_LT(worst, 1e-11);
  std::printf("transfer: max |H w - H0 w0| / |H0 w0| = %.3e, |w| %.4f -> %.4f rad/s\n", worst, w0.norm(),
              p.base_angular_velocity().norm());
  // The fuel moved out: the rates fell (Iyy, Izz grew by 2 * 10 kg * 0.64 m^2 = 12.8 kg m^2).
  EXPECT_LT(p.base_angular_velocity().norm(), 0.85 * w0.norm());
  RecordProperty("transfer_Hw_rel_error", std::to_string(worst));
}

// Two pumps fill two tanks at +-x from a central one at the same first-order rate. The
// tanks' inertia is linear in their masses and the COM stays at the centre, so the
// composite inertia is exactly H(t) = Hinf (1 - m exp(-eta t)) with the pumps' eta: the
// first pump's fit must find it, which it does only if it sees the step's changes of both
// pumps (every effector's changes are applied together, before observe).
TEST(SpacecraftTransfer, PumpFitSeesEveryPumpsChangesOfTheStep) {
  struct Record final : Metrics {
    std::map<std::string, double> v;
    void set(const std::string& name, double value, const std::string&) override { v[name] = value; }
  };
  SceneSpec s = hub_scene(150, test::small_products(), 0.01, Vec3(0.05, -0.1, 0.2));
  const std::string sphere = "constant_volume_sphere";
  s.elements.push_back(element("tank", "c", {{"radius", "0.3"}, {"density", "1000"}, {"fill_mass", "20"}, {"model", sphere}}));
  s.elements.push_back(element("tank", "px", {{"radius", "0.2"}, {"density", "1000"}, {"fill_mass", "0"}, {"pos", "0.8 0 0"}, {"model", sphere}}));
  s.elements.push_back(element("tank", "mx", {{"radius", "0.2"}, {"density", "1000"}, {"fill_mass", "0"}, {"pos", "-0.8 0 0"}, {"model", sphere}}));
  s.elements.push_back(element("pump", "p1", {{"from", "c"}, {"to", "px"}, {"eta", "0.2"}, {"target", "8"}, {"fit", "true"}}));
  s.elements.push_back(element("pump", "p2", {{"from", "c"}, {"to", "mx"}, {"eta", "0.2"}, {"target", "8"}}));
  auto w = make_bullet_world(s);
  for (int k = 0; k < 3000; ++k) w->step(0.01);
  Record m;
  w->finish(m);
  for (const char* which : {"xx", "yy", "zz", "trace"}) {
    const std::string b = std::string("p1.fit.") + which + ".";
    ASSERT_TRUE(m.v.count(b + "eta")) << b;
    // RK4 on the tanks' exponential fill (eta dt = 2e-3) and round-off: ~1e-14.
    EXPECT_NEAR(m.v[b + "eta"], 0.2, 1e-10) << which;
    EXPECT_LT(m.v[b + "rel_rms"], 1e-12) << which;
  }
  // xx: only the central tank's own inertia changes (0.4 m R^2 per sphere); yy and zz also
  // take the two tanks' 2 * 8 kg * 0.64 m^2 at the end.
  EXPECT_GT(m.v["p1.fit.yy.m"], m.v["p1.fit.xx.m"]);
}

// ---------------------------------------------------------------- slosh
// A craft with a spring-mass mode in a cylinder and a pendulum in a sphere, both damped,
// spinning about a non-principal axis; optionally a pump moves fuel from one to the other.
SceneSpec sloshing_craft(bool pump) {
  SceneSpec s = hub_scene(150, test::small_products(), 0.01, Vec3(0.05, -0.08, 0.2));
  s.elements.push_back(element(
      "tank", "t1",
      {{"shape", "cylinder"}, {"radius", "0.2"}, {"length", "0.4"}, {"density", "1000"}, {"fill_mass", "15"},
       {"pos", "0.4 0.3 -0.1"}, {"rpy", "0 1.5707963267948966 0"}},
      {element("slosh", "s", {{"type", "spring"}, {"mass_fraction", "0.3"}, {"frequency", "1.2"},
                              {"damping", "0.5"}, {"axis", "0 1 0"}, {"q0", "0.03"}})}));
  s.elements.push_back(element(
      "tank", "t2", {{"radius", "0.25"}, {"density", "1000"}, {"fill_mass", "15"}, {"pos", "-0.4 -0.2 0.1"}},
      {element("slosh", "p", {{"type", "pendulum"}, {"mass_fraction", "0.2"}, {"length", "0.15"},
                              {"damping", "0.02"}, {"angle0", "0.2 0.1 0"}, {"w0", "0 0 0.3"}})}));
  if (pump) s.elements.push_back(element("pump", "pp", {{"from", "t1"}, {"to", "t2"}, {"eta", "0.2"}, {"target", "30"}}));
  return s;
}

TEST(SpacecraftSlosh, AngularMomentumConservedOver1000sWithSloshAndTransfer) {
  auto w = make_bullet_world(sloshing_craft(true));
  BulletPlant& p = plant_of(*w);
  const Vec3 L0 = world_L(p), P0 = world_P(p);
  const double M0 = p.composite().mass;
  double worst = 0, worstP = 0;
  for (int k = 0; k < 100000; ++k) {
    w->step(0.01);
    worst = std::max(worst, (world_L(p) - L0).norm() / L0.norm());
    worstP = std::max(worstP, (world_P(p) - P0).norm());
  }
  FuelTank* t2 = test::effector<FuelTank>(p, "t2");
  EXPECT_GT(t2->state_mass(), 29.0);  // the fuel did move
  EXPECT_NEAR(p.composite().mass, M0, 1e-8);  // t1's drained slosh link keeps 1e-9 kg
  // |L| ~ 8 kg m^2/s. What limits it: RK4's truncation error of the slosh oscillations
  // (omega dt = 0.012: local error ~ (omega dt)^5 / 120 per step) and round-off of the
  // momentum restorations after each of the 1e5 transfer steps. Measured 2e-12 at dt = 10 ms
  // and at 5 ms alike (round-off, not truncation); the bound leaves a factor of 50.
  EXPECT_LT(worst, 1e-10);
  EXPECT_LT(worstP, 1e-10);
  RecordProperty("L_rel_error_1000s", std::to_string(worst));
  std::printf("angular momentum, 1000 s, slosh + transfer: max relative error %.3e, |P| error %.3e\n", worst, worstP);
}

double slosh_energy(BulletPlant& p) {
  double e = kinetic(p);
  for (const auto& eff : p.effectors())
    if (auto* t = dynamic_cast<FuelTank*>(eff.get())) e += t->slosh_potential();
  return e;
}

TEST(SpacecraftSlosh, DampedSloshEnergyNeverRisesAndFalls) {
  auto w = make_bullet_world(sloshing_craft(false));
  BulletPlant& p = plant_of(*w);
  const double E0 = slosh_energy(p);
  double prev = E0, worst_rise = 0;
  for (int k = 0; k < 20000; ++k) {
    w->step(0.01);
    const double E = slosh_energy(p);
    worst_rise = std::max(worst_rise, (E - prev) / E0);
    prev = E;
  }
  // Round-off of an energy summed over a few bodies: 1e-13 relative per step; RK4 on a
  // damped oscillator removes energy, never adds it beyond that.
  EXPECT_LT(worst_rise, 1e-12);
  EXPECT_LT(prev, 0.99 * E0);
  std::printf("damped slosh: energy %.6f -> %.6f J, largest rise in a step %.3e of E0\n", E0, prev, worst_rise);
}

TEST(SpacecraftSlosh, FrequenciesUnderConstantThrustMatchPendulumAndSpringFormulas) {
  // A massive hub (1e5 kg, 1e5 kg m^2) so that the modes' reaction on it (m / M ~ 1e-4)
  // does not shift the frequencies; thrust through the COM gives a = F / M.
  SceneSpec s = hub_scene(1e5, Mat3::Identity() * 1e5, 0.005);
  s.elements.push_back(element("tank", "tp", {{"radius", "0.3"}, {"density", "1000"}, {"fill_mass", "50"},
                                              {"settle_axis", "-1 0 0"}},
                               {element("slosh", "p", {{"type", "pendulum"}, {"mass_fraction", "0.2"},
                                                       {"length", "0.2"}, {"angle0", "0 0 0.02"}})}));
  s.elements.push_back(element("tank", "ts", {{"radius", "0.3"}, {"density", "1000"}, {"fill_mass", "50"}},
                               {element("slosh", "s", {{"type", "spring"}, {"mass_fraction", "0.2"},
                                                       {"stiffness", "40"}, {"axis", "0 1 0"}, {"q0", "0.01"}})}));
  s.elements.push_back(element("tank", "tc", {{"shape", "cylinder"}, {"radius", "0.2"}, {"length", "0.6"},
                                              {"density", "1000"}, {"fill_mass", "30"}, {"settle_axis", "-1 0 0"},
                                              {"rpy", "0 -1.5707963267948966 0"}},
                               {element("slosh", "d", {{"type", "spring"}, {"derived", "true"}, {"axis", "0 1 0"},
                                                       {"q0", "0.005"}})}));
  // Isp so large that no fuel leaves: a constant acceleration of 0.5 m/s^2.
  const double M = 1e5 + 130;
  s.elements.push_back(element("thruster", "main", {{"direction", "1 0 0"}, {"thrust", std::to_string(0.5 * M)},
                                                    {"isp", "1e15"}, {"tanks", "tp"}}));
  auto w = make_bullet_world(s);
  BulletPlant& p = plant_of(*w);
  const int lp = p.link_index("tp_p"), ls = p.link_index("ts_s"), ld = p.link_index("tc_d");
  ASSERT_GE(lp, 0);
  std::vector<double> t, yp, ys, yd;
  for (int k = 1; k <= 8000; ++k) {
    w->step(0.005);
    const btScalar* q = p.multibody()->getJointPosMultiDof(lp);  // x y z w
    t.push_back(0.005 * k);
    yp.push_back(q[2]);  // swing about z (the bob moves along y)
    ys.push_back(p.multibody()->getJointPos(ls));
    yd.push_back(p.multibody()->getJointPos(ld));
  }
  const double a = 0.5;
  const double wp = crossing_frequency(t, yp), ws = crossing_frequency(t, ys), wd = crossing_frequency(t, yd);
  const double wp_ref = std::sqrt(a / 0.2), ws_ref = std::sqrt(40.0 / (0.2 * 50));
  // Derived cylinder mode (SP-106): omega^2 = a xi tanh(xi h / R) / R, h = m / (rho pi R^2).
  const double h = 30.0 / (1000 * M_PI * 0.04), xi = 1.8412;
  const double wd_ref = std::sqrt(a * xi * std::tanh(xi * h / 0.2) / 0.2);
  std::printf("pendulum %.6f vs %.6f, spring %.6f vs %.6f, derived %.6f vs %.6f rad/s\n", wp, wp_ref, ws, ws_ref, wd, wd_ref);
  EXPECT_NEAR(wp / wp_ref, 1.0, 0.01);
  // Tighter: the bob is a small sphere (radius 0.1 L, I = 0.004 m L^2), a compound pendulum
  // omega^2 = a m L / (m L^2 + I_bob); the rest is the hub's reaction (m / M ~ 1e-4).
  EXPECT_NEAR(wp / (wp_ref / std::sqrt(1.004)), 1.0, 5e-4);
  EXPECT_NEAR(ws / ws_ref, 1.0, 0.01);
  EXPECT_NEAR(wd / wd_ref, 1.0, 0.01);
}

TEST(SpacecraftSlosh, StiffnessFollowsTheDrainingMassSoTheFrequencyStays) {
  SceneSpec s = hub_scene(150, test::small_products(), 0.01);
  s.elements.push_back(element("tank", "t", {{"radius", "0.3"}, {"density", "1000"}, {"fill_mass", "20"}},
                               {element("slosh", "s", {{"type", "spring"}, {"mass_fraction", "0.3"},
                                                       {"frequency", "1.5"}})}));
  s.elements.push_back(element("thruster", "main", {{"direction", "1 0 0"}, {"thrust", "50"}, {"isp", "100"}, {"tanks", "t"}}));
  auto w = make_bullet_world(s);
  BulletPlant& p = plant_of(*w);
  FuelTank* t = test::effector<FuelTank>(p, "t");
  for (int k = 0; k < 2000; ++k) {
    w->step(0.01);
    const SloshNow m = t->slosh_now(0);
    ASSERT_NEAR(m.mass, 0.3 * t->state_mass(), 1e-12);
    ASSERT_NEAR(m.stiffness / m.mass, 1.5 * 1.5, 1e-12);
  }
  EXPECT_LT(t->state_mass(), 19.5);  // 20 s at 50 N / (100 s g0) = 1.02 kg burnt
}

// ---------------------------------------------------------------- sensors
TEST(SpacecraftSensor, RateSensorAddsBiasAndSeededNoiseAtItsPeriod) {
  SceneSpec s = hub_scene(150, test::small_products(), 0.01, Vec3(0.1, 0.2, 0.3));
  s.physics.seed = 7;
  s.elements.push_back(element("sensor", "gyro", {{"type", "rate"}, {"noise", "0.01"}, {"bias", "0.001 0 -0.002"}, {"period", "0.05"}}));
  s.elements.push_back(element("sensor", "st", {{"type", "attitude"}, {"bias", "0 0 0.001"}}));
  auto w = make_bullet_world(s);
  BulletPlant& p = plant_of(*w);
  Vec3 sum = Vec3::Zero(), sq = Vec3::Zero();
  int n = 0;
  VecX prev;
  for (int k = 1; k <= 20000; ++k) {
    w->step(0.01);
    VecX m, q;
    ASSERT_TRUE(p.truth("sensor.gyro.w", m));
    ASSERT_TRUE(p.truth("sensor.st.q", q));
    if (k % 5 != 0 && prev.size()) { ASSERT_EQ(m, prev); }  // held between samples
    if (k % 5 == 0) {
      const Vec3 e = Vec3(m) - p.base_angular_velocity();
      sum += e; sq += e.cwiseProduct(e); ++n;
    }
    prev = m;
    const Quat qm(q[0], q[1], q[2], q[3]);
    ASSERT_NEAR(p.base_pose().q.angularDistance(qm), 0.001, 1e-9);
  }
  const Vec3 mean = sum / n;
  const Vec3 sd = (sq / n - mean.cwiseProduct(mean)).cwiseSqrt();
  // 4000 samples: the mean's standard error is 0.01 / sqrt(4000) = 1.6e-4 (5 sigma: 8e-4);
  // the sd's relative standard error is 1 / sqrt(2 * 4000) = 1.1 % (5 sigma: 6 %).
  EXPECT_LT((mean - Vec3(0.001, 0, -0.002)).cwiseAbs().maxCoeff(), 8e-4);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(sd[c], 0.01, 6e-4);
}

}  // namespace
}  // namespace tvsim
