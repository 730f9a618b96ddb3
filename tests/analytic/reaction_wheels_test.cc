// Reaction wheels (engine/physics/effectors/reaction_wheels.h) against closed forms and
// conserved quantities: the spin is the integral of the motor torque, the total angular
// momentum of hub, wheels and slosh is conserved while the wheels are driven, friction
// decays as its closed form, the allocation is the pseudo-inverse, a saturated wheel is an
// event, and the imbalances push the hub as their rotating force and torque.
#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include <cmath>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "tests/analytic/spacecraft_helpers.h"

namespace tvsim {
namespace {

using test::element;
using test::hub_scene;
using test::Params;
using test::plant_of;

ElementSpec wheel(const std::string& name, Params params) {
  ElementSpec w = element("wheel", name, params);
  return w;
}

ElementSpec wheel_set(const std::string& name, std::initializer_list<ElementSpec> wheels, Params params = {}) {
  return element("reaction_wheels", name, params, wheels);
}

VecX truth(const BulletPlant& p, const std::string& key) {
  VecX v;
  EXPECT_TRUE(p.truth(key, v)) << key;
  return v;
}

std::string fmt3(const Vec3& v) { return fmt::format("{} {} {}", v.x(), v.y(), v.z()); }

// Four wheels in a pyramid of cant angle beta about the base z axis (at azimuths 45, 135,
// 225 and 315 degrees), with friction.
ElementSpec pyramid(double beta, double js, Params extra = {}) {
  std::vector<ElementSpec> w;
  for (int i = 0; i < 4; ++i) {
    const double a = M_PI / 4 + i * M_PI / 2;
    const Vec3 g(std::cos(beta) * std::cos(a), std::cos(beta) * std::sin(a), std::sin(beta));
    ElementSpec e = wheel("w" + std::to_string(i + 1), {{"axis", fmt3(g)}, {"pos", fmt3(0.3 * g)}, {"mass", "1.5"},
                                                       {"spin_inertia", std::to_string(js)}});
    for (const auto& [k, v] : extra) e.params.set(k, ParamValue{v, e.loc});
    w.push_back(e);
  }
  ElementSpec set = element("reaction_wheels", "rwa", {});
  set.children = w;
  for (auto& c : set.children) { c.body = "sc"; c.link = "base"; }
  return set;
}

// The inertial spin of each wheel, h / Js = Omega + g.w, is the integral of its motor
// torque over its spin inertia: the plant holds the torque over each step (the commands
// change every step), so the sum of u dt / Js is exact.
TEST(ReactionWheels, WheelSpeedIsTheIntegralOfItsTorqueOverItsInertia) {
  SceneSpec s = hub_scene(50, Vec3(10, 12, 8).asDiagonal(), 0.01, Vec3(0.01, -0.02, 0.015));
  const double js = 0.05;
  s.elements.push_back(wheel_set("rwa", {wheel("x", {{"axis", "1 0 0"}, {"pos", "0.2 0 0"}, {"mass", "1"}, {"spin_inertia", "0.05"}}),
                                         wheel("y", {{"axis", "0 1 0"}, {"pos", "0 0.2 0"}, {"mass", "1"}, {"spin_inertia", "0.05"}}),
                                         wheel("z", {{"axis", "0 0 1"}, {"pos", "0 0 0.2"}, {"mass", "1"}, {"spin_inertia", "0.05"},
                                                     {"speed0", "30"}})}));
  auto w = make_bullet_world(s);
  BulletPlant& p = plant_of(*w);
  const Vec3 spin0 = truth(p, "rwa.momenta") / js;
  EXPECT_NEAR(truth(p, "rwa.speeds")[2], 30.0, 1e-12);
  Vec3 integral = Vec3::Zero();
  double worst = 0.0;
  for (int k = 0; k < 3000; ++k) {
    const double t = 0.01 * k;
    p.set_base_torque(Vec3(0.02 * std::sin(0.1 * t), 0.01 * std::cos(0.07 * t), -0.015));
    integral += 0.01 * Vec3(truth(p, "rwa.torques"));
    w->step(0.01);
    // Omega + g.w from the plant's own speed and the hub's rate (base axes = wheel axes here).
    const Vec3 spin = Vec3(truth(p, "rwa.speeds")) + p.base_angular_velocity();
    worst = std::max(worst, (spin - (spin0 + integral / js)).cwiseAbs().maxCoeff() / (spin0.norm() + integral.norm() / js));
  }
  std::printf("wheel spin against the torque's integral, 30 s: max relative error %.3e\n", worst);
  EXPECT_LT(worst, 1e-12);
  EXPECT_GT(integral.norm(), 0.1);  // the wheels were driven
}

// Total angular momentum of the hub, four driven wheels (friction on) and two slosh modes,
// 1000 s. The motor torques, the wheels' friction and the slosh springs are internal.
TEST(ReactionWheels, AngularMomentumOfHubWheelsAndSloshIsConserved) {
  SceneSpec s = hub_scene(120, test::small_products(), 0.02, Vec3(0.02, -0.01, 0.03));
  s.elements.push_back(element("tank", "t", {{"shape", "sphere"}, {"radius", "0.25"}, {"density", "1000"}, {"fill_mass", "30"},
                                             {"pos", "0.4 0.1 -0.2"}},
                               {element("slosh", "p", {{"type", "pendulum"}, {"mass_fraction", "0.3"}, {"length", "0.12"},
                                                       {"damping", "0.05"}, {"angle0", "0.2 -0.1 0"}}),
                                element("slosh", "s", {{"type", "spring"}, {"mass_fraction", "0.2"}, {"frequency", "1.3"},
                                                       {"axis", "0 1 0"}, {"damping_ratio", "0.05"}, {"q0", "0.02"}})}));
  s.elements.push_back(pyramid(0.5, 0.04, {{"viscous", "1e-4"}, {"coulomb", "2e-4"}, {"max_torque", "0.05"}}));
  auto w = make_bullet_world(s);
  BulletPlant& p = plant_of(*w);
  const Vec3 L0 = p.angular_momentum();
  double worst = 0.0, hmax = 0.0;
  for (int k = 0; k < 50000; ++k) {
    const double t = 0.02 * k;
    if (k % 5 == 0) p.set_base_torque(Vec3(0.03 * std::sin(0.05 * t), 0.02 * std::cos(0.031 * t + 1), 0.025 * std::sin(0.017 * t)));
    w->step(0.02);
    worst = std::max(worst, (p.angular_momentum() - L0).norm() / L0.norm());
    hmax = std::max(hmax, Vec3(truth(p, "rwa.h")).norm());
  }
  std::printf("hub + 4 driven wheels + 2 slosh modes, 1000 s at dt = 0.02 s: |L - L0| / |L0| <= %.3e (|L0| = %.3g N m s, "
              "wheel momentum up to %.3g N m s)\n", worst, L0.norm(), hmax);
  RecordProperty("L_rel_error_1000s", std::to_string(worst));
  EXPECT_LT(worst, 1e-11);
  EXPECT_GT(hmax, 2.0 * L0.norm());  // the wheels carried more momentum than the whole craft has
}

// Without motor torque or friction the gyrostat is conservative: the kinetic energy of the
// links plus the wheels' h^2 / (2 Js) stays, while the hub tumbles about a non-principal axis.
TEST(ReactionWheels, KineticEnergyOfAFreeGyrostatIsConserved) {
  SceneSpec s = hub_scene(60, test::small_products(), 0.01, Vec3(0.3, -0.2, 0.25));
  s.elements.push_back(pyramid(0.6, 0.05, {{"speed0", "40"}}));
  auto w = make_bullet_world(s);
  BulletPlant& p = plant_of(*w);
  VecX e;
  p.truth("kinetic", e);
  const double T0 = e[0];
  double worst = 0.0;
  for (int k = 0; k < 10000; ++k) {
    w->step(0.01);
    p.truth("kinetic", e);
    worst = std::max(worst, std::fabs(e[0] - T0) / T0);
  }
  std::printf("free gyrostat, 100 s: |T - T0| / T0 <= %.3e (T0 = %.6g J)\n", worst, T0);
  EXPECT_LT(worst, 1e-10);
}

// The motor does work: one wheel along the hub's principal axis z, the hub at rest, a
// constant motor torque u. Then h = u t, the hub turns at w = -u t / Iz and the kinetic
// energy of hub and wheel is (u t)^2 / 2 (1 / Iz + 1 / Js), the motor's work u * integral
// of Omega (the wheel's spin is in it through Effector::kinetic_energy: without it the
// plant would report (u t)^2 / (2 Iz)).
TEST(ReactionWheels, KineticEnergyIsTheMotorsWork) {
  SceneSpec s = hub_scene(40, Vec3(6, 7, 5).asDiagonal(), 0.01);
  s.elements.push_back(wheel_set("rwa", {wheel("z", {{"axis", "0 0 1"}, {"mass", "0.8"}, {"spin_inertia", "0.02"}})}));
  auto w = make_bullet_world(s);
  BulletPlant& p = plant_of(*w);
  const double Iz = p.composite().inertia(2, 2), js = 0.02, u = 0.01;
  double worst = 0.0;
  for (int k = 1; k <= 1000; ++k) {
    p.set_base_torque(Vec3(0, 0, -u));  // the hub takes -u: the motor gives the wheel +u
    w->step(0.01);
    const double t = 0.01 * k, expect = 0.5 * u * u * t * t * (1.0 / Iz + 1.0 / js);
    VecX T;
    p.truth("kinetic", T);
    worst = std::max(worst, std::fabs(T[0] - expect) / expect);
  }
  std::printf("kinetic energy against the motor's work, 10 s: max relative error %.3e\n", worst);
  EXPECT_LT(worst, 1e-12);
}

// One wheel along the hub's principal axis z with the hub turning about z: the problem is
// one-dimensional, and viscous friction c makes dOmega/dt = -c (1/Js + 1/Iz) Omega
// exactly (Iz the hub with the wheels' transverse inertia: what the link holds).
TEST(ReactionWheels, ViscousAndCoulombFrictionFollowTheirClosedForms) {
  const double js = 0.02, c = 2e-3, fc = 1e-3;
  for (int law = 0; law < 2; ++law) {
    SceneSpec s = hub_scene(40, Vec3(6, 7, 5).asDiagonal(), 0.01, Vec3(0, 0, 0.1));
    ElementSpec z = wheel("z", {{"axis", "0 0 1"}, {"mass", "0.8"}, {"spin_inertia", "0.02"}, {"speed0", "100"}});
    z.params.set(law == 0 ? "viscous" : "coulomb", ParamValue{law == 0 ? "2e-3" : "1e-3", z.loc});
    s.elements.push_back(wheel_set("rwa", {z}));
    auto w = make_bullet_world(s);
    BulletPlant& p = plant_of(*w);
    const double Iz = p.composite().inertia(2, 2);
    EXPECT_NEAR(Iz, 5.0, 1e-12);  // the wheel's transverse inertia is across z; its spin is the wheel's own
    const double k = 1.0 / js + 1.0 / Iz;
    double worst = 0.0;
    for (int n = 1; n <= 2000; ++n) {
      w->step(0.01);
      const double t = 0.01 * n;
      const double omega = truth(p, "rwa.speeds")[0];
      const double expect = law == 0 ? 100.0 * std::exp(-c * k * t) : 100.0 - fc * k * t;
      worst = std::max(worst, std::fabs(omega - expect) / 100.0);
    }
    std::printf("%s friction, 20 s: max |Omega - closed form| / Omega0 = %.3e\n", law == 0 ? "viscous" : "Coulomb", worst);
    EXPECT_LT(worst, 1e-12);
  }
}

// Minimum-norm allocation: the pyramid's G G^T is diag(2 cos^2 b, 2 cos^2 b, 4 sin^2 b), so
// u_i = -(cos b cos a_i tx / (2 cos^2 b) + cos b sin a_i ty / (2 cos^2 b) + sin b tz / (4 sin^2 b)).
// Three orthogonal wheels take u = -tau. In both the hub starts to turn as a rigid body
// of the links' inertia under the commanded torque.
TEST(ReactionWheels, AllocationIsThePseudoInverseForThreeAndFourWheels) {
  const Vec3 tau(0.03, -0.02, 0.05);
  for (int n : {3, 4}) {
    SceneSpec s = hub_scene(80, test::small_products(), 0.01);
    const double b = 0.6;
    if (n == 4) s.elements.push_back(pyramid(b, 0.05));
    else
      s.elements.push_back(wheel_set("rwa", {wheel("x", {{"axis", "1 0 0"}, {"mass", "1"}, {"spin_inertia", "0.05"}}),
                                             wheel("y", {{"axis", "0 1 0"}, {"mass", "1"}, {"spin_inertia", "0.05"}}),
                                             wheel("z", {{"axis", "0 0 1"}, {"mass", "1"}, {"spin_inertia", "0.05"}})}));
    auto w = make_bullet_world(s);
    BulletPlant& p = plant_of(*w);
    p.set_base_torque(tau);
    const VecX u = truth(p, "rwa.torques");
    ASSERT_EQ(u.size(), n);
    for (int i = 0; i < n; ++i) {
      double expect = n == 3 ? -tau[i] : 0.0;  // three orthogonal wheels: u = -tau
      if (n == 4) {
        const double a = M_PI / 4 + i * M_PI / 2;
        expect = -(std::cos(b) * std::cos(a) * tau.x() / (2 * std::cos(b) * std::cos(b)) +
                   std::cos(b) * std::sin(a) * tau.y() / (2 * std::cos(b) * std::cos(b)) +
                   std::sin(b) * tau.z() / (4 * std::sin(b) * std::sin(b)));
      }
      EXPECT_NEAR(u[i], expect, 1e-15) << n << " wheels, wheel " << i;
    }
    EXPECT_LT((p.applied_base_torque() - tau).norm(), 1e-15);  // delivered (internally)
    // The hub's angular acceleration at rest is I^-1 tau (world = base axes here).
    const VecX acc = p.accelerations(0.0);
    const Vec3 alpha = acc.head<3>();
    EXPECT_LT((alpha - p.composite().inertia.inverse() * tau).norm(), 1e-13 * alpha.norm()) << n << " wheels";
  }
}

// A wheel driven at its torque limit reaches max_speed at t = Js max_speed / (u (1 + Js/I))
// (the hub turns the other way); the run's events say so once, and the wheel then takes
// no torque that would spin it faster.
TEST(ReactionWheels, SaturatedWheelIsReportedAsAnEvent) {
  SceneSpec s = hub_scene(40, Vec3(6, 7, 5).asDiagonal(), 0.01);
  s.elements.push_back(wheel_set("rwa", {wheel("z", {{"axis", "0 0 1"}, {"mass", "0.8"}, {"spin_inertia", "0.02"},
                                                     {"max_torque", "0.01"}, {"max_speed", "50"}})}));
  auto w = make_bullet_world(s);
  BulletPlant& p = plant_of(*w);
  const double Iz = p.composite().inertia(2, 2), js = 0.02;
  // Omega = h / Js - wz, h = u t, wz = -u t / Iz: Omega = u t (1/Js + 1/Iz).
  const double t_sat = 50.0 / (0.01 * (1.0 / js + 1.0 / Iz));
  std::vector<std::string> events;
  double peak = 0.0;
  for (int k = 0; k < 12000; ++k) {
    p.set_base_torque(Vec3(0, 0, 1.0));  // far beyond the limit: the wheel gives 0.01 N m
    w->step(0.01);
    for (auto& e : w->take_events()) events.push_back(e);
    peak = std::max(peak, std::fabs(truth(p, "rwa.speeds")[0]));
  }
  ASSERT_EQ(events.size(), 1u);
  EXPECT_THAT(events[0], testing::HasSubstr("reaction wheel 'z' of 'rwa' saturated"));
  const double t_event = std::stod(events[0].substr(events[0].find("t = ") + 4));
  EXPECT_GE(t_event, t_sat - 1e-9);
  EXPECT_LE(t_event, t_sat + 0.01 + 1e-9);
  // At most one step's worth of speed past the limit.
  EXPECT_LE(peak, 50.0 + 0.01 * 0.01 * (1.0 / js + 1.0 / Iz) + 1e-9);
  EXPECT_GE(peak, 50.0);
}

// Simple jitter. A wheel at the hub's centre of mass with a static imbalance Us spinning
// at Omega pushes the hub with Us Omega^2 along its turning direction w2: the linear
// momentum is Us Omega (sin(Omega t) m2 + (1 - cos(Omega t)) m3) (no torque about the COM,
// so Omega stays). A dynamic imbalance Ud turns the total angular momentum the same way
// (a heavy hub: the wobble does not change Omega at this tolerance).
TEST(ReactionWheels, ImbalancesPushTheHubAsTheirRotatingForceAndTorque) {
  const double us = 2e-5, ud = 3e-6, omega = 80.0;
  for (int kind = 0; kind < 2; ++kind) {
    SceneSpec s = hub_scene(kind == 0 ? 30 : 3000, Vec3(1e4, 1e4, 1e4).asDiagonal(), 1e-3);
    ElementSpec z = wheel("z", {{"axis", "0 0 1"}, {"mass", "1"}, {"spin_inertia", "0.01"}, {"speed0", "80"}});
    z.params.set(kind == 0 ? "static_imbalance" : "dynamic_imbalance", ParamValue{kind == 0 ? "2e-5" : "3e-6", z.loc});
    s.elements.push_back(wheel_set("rwa", {z}));
    auto w = make_bullet_world(s);
    BulletPlant& p = plant_of(*w);
    const Vec3 g = Vec3::UnitZ(), m2 = g.unitOrthogonal(), m3 = g.cross(m2);
    const Vec3 L0 = p.angular_momentum();
    double worst = 0.0, scale = 0.0;
    for (int k = 1; k <= 2000; ++k) {
      w->step(1e-3);
      const double t = 1e-3 * k;
      const double a = kind == 0 ? us : ud;
      const Vec3 expect = a * omega * (std::sin(omega * t) * m2 + (1.0 - std::cos(omega * t)) * m3);
      VecX P;
      p.truth("linear_momentum", P);
      const Vec3 got = kind == 0 ? Vec3(P) : Vec3(p.angular_momentum() - L0);
      worst = std::max(worst, (got - expect).norm());
      scale = std::max(scale, expect.norm());
    }
    std::printf("%s imbalance, 2 s at 80 rad/s: max |error| / max |expected| = %.3e\n", kind == 0 ? "static" : "dynamic",
                worst / scale);
    EXPECT_LT(worst / scale, kind == 0 ? 1e-7 : 1e-5);
  }
}

TEST(ReactionWheels, BadWheelsAreErrorsAtTheirLine) {
  auto fails = [](ElementSpec set, const std::string& what) {
    SceneSpec s = hub_scene(40, Vec3(6, 7, 5).asDiagonal(), 0.01);
    s.elements.push_back(set);
    try {
      make_bullet_world(s);
      ADD_FAILURE() << "expected an InputError for " << what;
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), testing::HasSubstr(what));
    }
  };
  fails(wheel_set("rwa", {}), "needs at least one <wheel>");
  fails(wheel_set("rwa", {wheel("a", {{"axis", "0 0 0"}, {"mass", "1"}, {"spin_inertia", "0.1"}})}), "must not be zero");
  fails(wheel_set("rwa", {wheel("a", {{"axis", "0 0 1"}, {"mass", "1"}})}), "spin_inertia");
  fails(wheel_set("rwa", {wheel("a", {{"axis", "0 0 1"}, {"mass", "1"}, {"spin_inertia", "0.1"}, {"spin", "3"}})}), "spin");
}

}  // namespace
}  // namespace tvsim
