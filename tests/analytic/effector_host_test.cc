// The narrow host effectors see (engine/physics/effector.h): reservoirs resolved by name
// whatever the order of the elements, mass parts of one link summed by the plant.
#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include <string>
#include <vector>

#include "tests/analytic/spacecraft_helpers.h"
#include "tvsim/error.h"

namespace tvsim {
namespace {

using test::element;
using test::hub_scene;
using test::plant_of;

ElementSpec tank(const std::string& name, const std::string& pos, const std::string& fill) {
  return element("tank", name, {{"shape", "sphere"}, {"radius", "0.2"}, {"density", "1000"}, {"fill_mass", fill},
                                {"pos", pos}});
}

// The whole state vector and the plant's mass state after n steps.
std::vector<double> run_states(const SceneSpec& s, int n) {
  auto w = make_bullet_world(s);
  BulletPlant& p = plant_of(*w);
  for (int k = 0; k < n; ++k) w->step(s.physics.dt);
  std::vector<double> y(p.state(), p.state() + p.state_size());
  const MassProperties c = p.composite();
  y.push_back(c.mass);
  for (int i = 0; i < 3; ++i) y.push_back(c.com[i]);
  for (int i = 0; i < 9; ++i) y.push_back(c.inertia(i / 3, i % 3));
  return y;
}

// A thruster, a pump and thruster couples name their tanks; the plant sums their flows
// into the tanks' masses at every stage. Declaring the consumers before the tanks gives
// the same run bit for bit (the tanks' states keep their places in the state vector).
TEST(EffectorHost, ConsumersMayComeBeforeTheirTanks) {
  const ElementSpec t1 = tank("t1", "0.3 0 0", "12"), t2 = tank("t2", "-0.3 0.1 0", "4");
  const ElementSpec th = element("thruster", "main", {{"direction", "1 0 0"}, {"pos", "-0.5 0 0.05"},
                                                      {"thrust", "40"}, {"isp", "150"}, {"tanks", "t1 t2"}});
  const ElementSpec pump = element("pump", "p", {{"from", "t1"}, {"to", "t2"}, {"law", "first_order"}, {"eta", "0.5"}});
  SceneSpec after = hub_scene(80, test::small_products(), 0.01, Vec3(0.01, -0.02, 0.03));
  SceneSpec before = after;
  after.elements = {t1, t2, th, pump};
  before.elements = {th, pump, t1, t2};
  // The state vector's effector part follows the element order: compare the parts.
  const std::vector<double> a = run_states(after, 300), b = run_states(before, 300);
  ASSERT_EQ(a.size(), b.size());
  const size_t n_multibody = a.size() - 13 - 4;  // 2 states per tank, 13 composite numbers
  for (size_t i = 0; i < n_multibody; ++i) EXPECT_EQ(a[i], b[i]) << "state " << i;
  // Tank states: after = [t1 m, t1 burnt, t2 m, t2 burnt]; before has them in the same order
  // (the thruster and pump have no ODE states).
  for (size_t i = n_multibody; i < a.size(); ++i) EXPECT_EQ(a[i], b[i]) << "entry " << i;
  // The fuel did burn (3 s at 40 N, Isp 150 s) and move (t2 gained from the pump).
  EXPECT_NEAR(a[n_multibody + 1] + a[n_multibody + 3], 3.0 * 40.0 / (150.0 * 9.80665), 1e-12);
  EXPECT_GT(a[n_multibody + 2], 5.0);
}

// Two tanks on the hub are two mass parts of the base: the composite is the hand sum of
// the hub and two uniform spheres of fuel (constant-density model: I = 2/5 m r^2).
TEST(EffectorHost, TwoTanksOnOneLinkAreItsMassParts) {
  const Mat3 Ihub = Vec3(30, 35, 25).asDiagonal();
  SceneSpec s = hub_scene(100, Ihub, 0.01);
  s.elements = {tank("a", "0.4 0 0", "10"), tank("b", "0 -0.5 0.1", "6")};
  auto w = make_bullet_world(s);
  BulletPlant& p = plant_of(*w);
  auto sphere = [](double m) { const double r = std::cbrt(3.0 * m / (4.0 * M_PI * 1000.0)); return 0.4 * m * r * r; };
  const Vec3 pa(0.4, 0, 0), pb(0, -0.5, 0.1);
  const double M = 116;
  const Vec3 c = (10 * pa + 6 * pb) / M;
  auto shift = [](double m, const Vec3& d) { return Mat3(m * (d.squaredNorm() * Mat3::Identity() - d * d.transpose())); };
  const Mat3 I = Ihub + shift(100, -c) + sphere(10) * Mat3::Identity() + shift(10, pa - c) +
                 sphere(6) * Mat3::Identity() + shift(6, pb - c);
  EXPECT_NEAR(p.composite().mass, M, 1e-12);
  EXPECT_LT((p.composite().com - c).norm(), 1e-14);
  EXPECT_LT((p.composite().inertia - I).norm(), 1e-12 * I.norm());
}

TEST(EffectorHost, UnknownTankIsAnErrorAtTheElementsLine) {
  SceneSpec s = hub_scene(80, test::small_products(), 0.01);
  ElementSpec th = element("thruster", "main", {{"direction", "1 0 0"}, {"thrust", "40"}, {"isp", "150"},
                                                {"tanks", "t1 nope"}});
  th.params.set("tanks", ParamValue{"t1 nope", SourceLoc{"test.xml", 7}});
  s.elements = {th, tank("t1", "0.3 0 0", "12")};
  try {
    make_bullet_world(s);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), testing::HasSubstr("test.xml:7"));
    EXPECT_THAT(e.what(), testing::HasSubstr("no tank named 'nope'"));
  }
}

}  // namespace
}  // namespace tvsim
