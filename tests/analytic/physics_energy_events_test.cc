// The logged energy is the true total (slosh springs included), and the physics' events.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "tvsim/error.h"

#include "tests/analytic/spacecraft_helpers.h"

namespace tvsim {
namespace {

using test::element;
using test::hub_scene;
using test::plant_of;

// A tumbling hub with a cylinder tank of 15 kg holding one slosh mode.
SceneSpec hub_with_tank(const ElementSpec& slosh) {
  SceneSpec s = hub_scene(150, test::small_products(), 0.01, Vec3(0.05, -0.08, 0.2));
  s.elements.push_back(element("tank", "t1",
                               {{"shape", "cylinder"}, {"radius", "0.2"}, {"length", "0.4"}, {"density", "1000"},
                                {"fill_mass", "15"}, {"pos", "0.4 0.3 -0.1"}},
                               {slosh}));
  return s;
}

// An undamped spring slosh mode and a pendulum mode on a tumbling hub: no loads, so the
// total energy is constant; the logged body energy must be that total.
TEST(PhysicsEnergy, LoggedEnergyIncludesSloshSpringsAndIsConstant) {
  auto w = make_bullet_world(hub_with_tank(element("slosh", "s", {{"type", "spring"}, {"mass_fraction", "0.3"},
                                                                  {"frequency", "1.2"}, {"axis", "0 1 0"}, {"q0", "0.05"}})));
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

// The plant's one-pass finiteness check against std::isfinite entry by entry: every
// special value at every place of a floating plant's state (base, the slosh pendulum's
// spherical joint), and the world's quick answer against its worded one.
TEST(PhysicsChecks, FiniteAgreesWithIsfiniteAtEveryEntryOfTheState) {
  auto w = make_bullet_world(
      hub_with_tank(element("slosh", "s", {{"type", "pendulum"}, {"mass_fraction", "0.3"}, {"length", "0.12"}})));
  BulletPlant& p = plant_of(*w);
  const int n = p.state_size();
  ASSERT_GT(n, 13) << "base and slosh states";
  std::vector<double> y0(static_cast<size_t>(n)), y(static_cast<size_t>(n));
  p.get_state(y0.data());
  ASSERT_TRUE(p.finite());
  ASSERT_TRUE(w->state_ok());
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  const double specials[] = {nan, -nan, inf, -inf, std::numeric_limits<double>::max(), -std::numeric_limits<double>::max(),
                             std::numeric_limits<double>::denorm_min(), -0.0, 1e300};
  for (int k = 0; k < n; ++k)
    for (double v : specials) {
      y = y0;
      y[size_t(k)] = v;
      p.set_state(y.data());
      const bool all_finite = std::all_of(y.begin(), y.end(), [](double x) { return std::isfinite(x); });
      EXPECT_EQ(p.finite(), all_finite) << "entry " << k << " = " << v;
      EXPECT_EQ(w->state_ok(), w->check_finite().empty()) << "entry " << k << " = " << v;
      if (!all_finite) {
        EXPECT_FALSE(w->check_finite().empty()) << "entry " << k << " = " << v;
      }
    }
  p.set_state(y0.data());
  EXPECT_TRUE(w->state_ok());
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

// Plant::read_q and read_qd fill the caller's vector with what q() and qd() give,
// through the joint encoder's quantisation q = round(q / c) c, c = 2 pi / counts; the
// default of the interface (a plant that does not override them) gives the same.
TEST(PlantApi, ReadQIntoAVectorIsQThroughTheEncoder) {
  SceneSpec s = driven_link(Integrator::Rk4, false);
  ElementSpec enc = element("sensor", "enc", {{"type", "encoder"}, {"counts", "1000"}});
  enc.body = "arm";
  enc.link = "l1";
  s.elements.push_back(enc);
  auto w = make_bullet_world(s);
  for (int k = 0; k < 40; ++k) w->step(1e-3);
  Plant& p = *w->plant("arm");
  const double c = 2.0 * M_PI / 1000.0;
  const double q_true = static_cast<BulletPlant&>(p).joint_position(0);
  ASSERT_GT(std::abs(q_true), 10 * c) << "the torque has turned the joint";
  VecX q(7), qd;  // another size first: read_q resizes
  p.read_q(q);
  p.read_qd(qd);
  ASSERT_EQ(q.size(), 1);
  ASSERT_EQ(qd.size(), 1);
  EXPECT_EQ(q[0], std::round(q_true / c) * c);
  EXPECT_NE(q[0], q_true) << "quantised";
  EXPECT_EQ(q, p.q());
  EXPECT_EQ(qd, p.qd());
  EXPECT_EQ(qd[0], static_cast<BulletPlant&>(p).joint_rate(0));
  // The interface's own read_q, through a plant that only gives q() and qd().
  struct Forward : Plant {
    const Plant& p;
    explicit Forward(const Plant& to) : p(to) {}
    const std::string& name() const override { return p.name(); }
    double time() const override { return p.time(); }
    int dof() const override { return p.dof(); }
    VecX q() const override { return p.q(); }
    VecX qd() const override { return p.qd(); }
    std::vector<std::string> joint_names() const override { return p.joint_names(); }
    bool floating_base() const override { return false; }
    Pose base_pose() const override { return p.base_pose(); }
    Vec3 base_linear_velocity() const override { return Vec3::Zero(); }
    Vec3 base_angular_velocity() const override { return Vec3::Zero(); }
    void set_joint_torques(const VecX&) override {}
    MassProperties composite() const override { return p.composite(); }
    Vec3 angular_momentum() const override { return p.angular_momentum(); }
  } f(p);
  VecX q2, qd2;
  static_cast<const Plant&>(f).read_q(q2);
  static_cast<const Plant&>(f).read_qd(qd2);
  EXPECT_EQ(q2, q);
  EXPECT_EQ(qd2, qd);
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

// The driven link above a <ground> (scene.xml:7); with `touch` the link has a collision
// sphere (scene.xml:12), so the ground is something it can hit.
SceneSpec on_ground(Integrator integ, bool touch = true) {
  SceneSpec s = driven_link(integ, false);
  s.loads.clear();
  GeometrySpec g;
  g.kind = GeometrySpec::Kind::Plane;
  g.loc = {"scene.xml", 7};
  s.statics.push_back(g);
  if (touch) {
    GeometrySpec c;
    c.kind = GeometrySpec::Kind::Sphere;
    c.radius = 0.05;
    c.loc = {"scene.xml", 12};
    s.bodies[0].links[0].collisions.push_back(c);
  }
  return s;
}

TEST(PhysicsEvents, GroundWithAutoIntegratorSaysItRunsBulletStepping) {
  auto w = make_bullet_world(on_ground(Integrator::Auto));
  w->step(1e-3);
  const auto ev = w->take_events();
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_NE(ev[0].find("scene.xml:12"), std::string::npos) << ev[0];
  EXPECT_NE(ev[0].find("<collision> of link 'l1' and the <ground> at scene.xml:7"), std::string::npos) << ev[0];
  EXPECT_NE(ev[0].find("first-order"), std::string::npos) << ev[0];
  EXPECT_NE(w->stepper_description().find("stepSimulation"), std::string::npos) << w->stepper_description();
  EXPECT_NE(w->stepper_reason().find("needs contact"), std::string::npos) << w->stepper_reason();
}

TEST(PhysicsEvents, CollisionShapesWithRk4AreAnErrorNamingTheShape) {
  try {
    make_bullet_world(on_ground(Integrator::Rk4));
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("scene.xml:12: error: <collision>:"), std::string::npos) << e.what();
  }
}

// A ground that no collision shape can touch (a floor drawn under an arm without collision
// shapes, as MuJoCo and Gazebo users add by habit) changes nothing: auto keeps RK4, and the
// run says why. The reference is the same arm without the ground: the trajectories agree to
// the last bit, while Bullet's first-order stepping would differ from RK4 by O(dt).
TEST(PhysicsEvents, GroundNothingCanTouchKeepsRk4AndTheSameTrajectory) {
  SceneSpec bare = driven_link(Integrator::Auto, false);
  SceneSpec floor = on_ground(Integrator::Auto, /*touch=*/false);
  floor.loads = bare.loads;
  auto a = make_bullet_world(bare), b = make_bullet_world(floor);
  EXPECT_NE(b->stepper_description().find("rk4 over Bullet"), std::string::npos) << b->stepper_description();
  EXPECT_NE(b->stepper_reason().find("the <ground> at scene.xml:7 touches nothing"), std::string::npos)
      << b->stepper_reason();
  for (int k = 0; k < 200; ++k) {
    a->step(1e-3);
    b->step(1e-3);
  }
  EXPECT_TRUE(b->take_events().empty());
  EXPECT_EQ(a->plant("arm")->q()[0], b->plant("arm")->q()[0]);
  EXPECT_EQ(a->plant("arm")->qd()[0], b->plant("arm")->qd()[0]);
  // ... and asked for explicitly, rk4 with such a ground is accepted.
  auto c = make_bullet_world(on_ground(Integrator::Rk4, /*touch=*/false));
  EXPECT_NE(c->stepper_reason().find("integrator=\"rk4\""), std::string::npos) << c->stepper_reason();
}

}  // namespace
}  // namespace tvsim
