// Floating bases with links on Bullet, integrated by tvsim: conservation laws, composite
// mass properties against hand-computed parallel-axis sums, loads against impulse laws.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "tvsim/error.h"
#include "engine/physics/bullet_plant.h"
#include "engine/physics/bullet_world.h"
#include "engine/spec/spec.h"

namespace tvsim {
namespace {

Mat3 sym(double xx, double yy, double zz, double xy, double xz, double yz) {
  Mat3 m;
  m << xx, xy, xz, xy, yy, yz, xz, yz, zz;
  return m;
}

// Base + a spherical link + a revolute link on it, no gravity, everything moving.
SceneSpec chain_scene(Integrator integ, double friction) {
  SceneSpec s;
  s.physics.integrator = integ;
  s.physics.gravity = Vec3::Zero();
  MultibodySpec b;
  b.name = "sat";
  b.fixed_base = false;
  b.base_inertial.mass = 50.0;
  b.base_inertial.com = Vec3(0.05, -0.02, 0.01);
  b.base_inertial.inertia = sym(20, 17, 15, 1.2, 0.9, 1.4);
  b.base_pose.q = Quat(Eigen::AngleAxisd(0.4, Vec3(0, 1, 1).normalized()));
  b.base_angular_velocity = Vec3(0.3, -0.2, 0.5);
  b.base_linear_velocity = Vec3(0.01, 0.02, 0.0);
  LinkSpec a;
  a.name = "boom";
  a.parent = -1;
  a.joint.name = "ball";
  a.joint.type = JointType::Spherical;
  a.joint.origin.p = Vec3(0.8, 0.1, 0.0);
  a.joint.origin.q = Quat(Eigen::AngleAxisd(0.2, Vec3::UnitZ()));
  a.joint.q0_spherical = Quat(Eigen::AngleAxisd(0.5, Vec3(1, 0, 1).normalized()));
  a.joint.w0_spherical = Vec3(0.4, 1.0, -0.3);
  a.joint.viscous = friction;
  a.inertial.mass = 4.0;
  a.inertial.com = Vec3(0.5, 0.0, 0.05);
  a.inertial.inertia = sym(0.1, 0.4, 0.45, 0.02, -0.01, 0.0);
  LinkSpec c;
  c.name = "panel";
  c.parent = 0;
  c.joint.name = "hinge";
  c.joint.type = JointType::Revolute;
  c.joint.origin.p = Vec3(1.0, 0.0, 0.0);
  c.joint.axis = Vec3(0, 1, 1);
  c.joint.qd0 = 2.0;
  c.joint.viscous = friction;
  c.joint.coulomb = friction;
  c.inertial.mass = 2.0;
  c.inertial.com = Vec3(0.3, 0.1, 0.0);
  c.inertial.inertia = sym(0.05, 0.2, 0.22, 0.01, 0.0, 0.0);
  b.links = {a, c};
  s.bodies.push_back(b);
  return s;
}

double energy(const Plant& p) { VecX e; p.truth("energy", e); return e[0]; }

TEST(FloatingChainBullet, AngularMomentumAndEnergyConservedWithSphericalAndRevoluteLinks) {
  auto world = make_bullet_world(chain_scene(Integrator::Rk4, 0.0));
  Plant& p = *world->plant("sat");
  const Vec3 L0 = p.angular_momentum();
  const double E0 = energy(p);
  VecX P0;
  p.truth("linear_momentum", P0);
  double wL = 0, wE = 0, wP = 0;
  for (int k = 0; k < 20000; ++k) {
    world->step(1e-3);
    VecX P;
    p.truth("linear_momentum", P);
    wL = std::max(wL, (p.angular_momentum() - L0).norm() / L0.norm());
    wE = std::max(wE, std::abs(energy(p) - E0) / E0);
    wP = std::max(wP, (P - P0).norm() / P0.norm());
  }
  std::printf("[ measured ] floating chain (spherical + revolute), rk4 1 ms, 20 s: |dL|/|L| %.3g, |dE|/E %.3g, |dP|/|P| %.3g\n",
              wL, wE, wP);
  EXPECT_LT(wL, 1e-8);
  EXPECT_LT(wE, 1e-8);
  EXPECT_LT(wP, 1e-8);
  EXPECT_TRUE(world->check_finite().empty());
}

TEST(FloatingChainBullet, JointFrictionIsInternalSoMomentumStaysAndEnergyFalls) {
  auto world = make_bullet_world(chain_scene(Integrator::Rk4, 0.05));
  Plant& p = *world->plant("sat");
  const Vec3 L0 = p.angular_momentum();
  double wL = 0, E = energy(p);
  const double E0 = E;
  for (int k = 0; k < 10000; ++k) {
    world->step(1e-3);
    wL = std::max(wL, (p.angular_momentum() - L0).norm() / L0.norm());
    const double En = energy(p);
    // Coulomb friction is explicit in sgn(qd): a step across qd = 0 may add energy of
    // the order fc * |qd| * dt; allow 1e-9 J.
    EXPECT_LE(En, E + 1e-9) << "step " << k;
    E = En;
  }
  std::printf("[ measured ] floating chain with joint friction, 10 s: |dL|/|L| %.3g, energy %.6f -> %.6f J\n", wL, E0, E);
  EXPECT_LT(wL, 1e-8);
  EXPECT_LT(E, 0.99 * E0);
}

// Base (2 kg, COM at (0.1, 0, 0), inertia diag(1, 2, 3)) with a link on a z hinge at (1, 0, 0)
// at q = pi/2 (mass 1 kg, COM (0.5, 0, 0) in the link frame, inertia about its COM
// [[0.1, 0.02, 0], [0.02, 0.3, 0], [0, 0, 0.35]] in link axes). Base pose: identity.
TEST(CompositeBullet, MatchesHandComputedParallelAxisSum) {
  SceneSpec s;
  s.physics.gravity = Vec3::Zero();
  MultibodySpec b;
  b.name = "c";
  b.fixed_base = false;
  b.base_inertial.mass = 2.0;
  b.base_inertial.com = Vec3(0.1, 0, 0);
  b.base_inertial.inertia = Vec3(1, 2, 3).asDiagonal();
  LinkSpec l;
  l.name = "l";
  l.joint.type = JointType::Revolute;
  l.joint.origin.p = Vec3(1, 0, 0);
  l.joint.q0 = M_PI / 2;
  l.inertial.mass = 1.0;
  l.inertial.com = Vec3(0.5, 0, 0);
  l.inertial.inertia = sym(0.1, 0.3, 0.35, 0.02, 0, 0);
  b.links = {l};
  s.bodies.push_back(b);
  auto world = make_bullet_world(s);
  Plant& p = *world->plant("c");
  const MassProperties mp = p.composite();
  // By hand: link COM at (1, 0.5, 0); system COM = (2 * (0.1, 0, 0) + (1, 0.5, 0)) / 3 = (0.4, 1/6, 0).
  // The link's axes are turned by 90 degrees about z: x_l = y, y_l = -x, so its inertia in
  // base axes is [[0.3, -0.02, 0], [-0.02, 0.1, 0], [0, 0, 0.35]].
  // Parallel axis: base offset d_b = (-0.3, -1/6, 0), link offset d_l = (0.6, 1/3, 0).
  //   xx: 1 + 2 (1/36) + 0.3 + 1 (1/9)            = 1.3 + 1/18 + 1/9  = 1.4666...
  //   yy: 2 + 2 (0.09) + 0.1 + 1 (0.36)           = 2.64
  //   zz: 3 + 2 (0.09 + 1/36) + 0.35 + (0.36 + 1/9)
  //   xy: 0 - 2 (-0.3)(-1/6) + (-0.02) - 1 (0.6)(1/3) = -0.1 - 0.02 - 0.2 = -0.32
  Mat3 hand;
  const double xx = 1.3 + 1.0 / 18 + 1.0 / 9, yy = 2.64, zz = 3.0 + 2 * (0.09 + 1.0 / 36) + 0.35 + 0.36 + 1.0 / 9;
  hand << xx, -0.32, 0, -0.32, yy, 0, 0, 0, zz;
  EXPECT_NEAR(mp.mass, 3.0, 1e-15);
  EXPECT_LT((mp.com - Vec3(0.4, 1.0 / 6, 0)).norm(), 1e-14);
  EXPECT_LT((mp.inertia - hand).norm(), 1e-13) << mp.inertia;
}

TEST(CompositeBullet, InertiaRateMatchesCentralDifferences) {
  auto world = make_bullet_world(chain_scene(Integrator::Rk4, 0.0));
  Plant& p = *world->plant("sat");
  for (int k = 0; k < 300; ++k) world->step(1e-3);
  const double h = 1e-4;
  const Mat3 rate = p.composite_inertia_rate();
  const Mat3 I0 = p.composite().inertia;
  world->step(h);
  const Mat3 Ip = p.composite().inertia;
  world->step(h);
  const Mat3 Ipp = p.composite().inertia;
  // Forward-difference formula of second order: (-3 I0 + 4 I(h) - I(2h)) / (2h), error O(h^2).
  const Mat3 fd = (-3.0 * I0 + 4.0 * Ip - Ipp) / (2 * h);
  std::printf("[ measured ] composite inertia rate vs differences: %.3g (|rate| %.3g)\n", (rate - fd).norm(), rate.norm());
  EXPECT_LT((rate - fd).norm(), 1e-5 * rate.norm());
}

TEST(LoadsBullet, ConstantWorldTorqueChangesMomentumLinearly) {
  SceneSpec s = chain_scene(Integrator::Rk4, 0.0);
  LoadSpec ld;
  ld.kind = LoadSpec::Kind::Torque;
  ld.body = "sat";
  ld.link = "panel";
  ld.frame = LoadSpec::Frame::World;
  ld.f.kind = TimeFunction::Kind::Constant;
  ld.f.offset = Vec3(0.2, -0.1, 0.3);
  s.loads.push_back(ld);
  auto world = make_bullet_world(s);
  Plant& p = *world->plant("sat");
  const Vec3 L0 = p.angular_momentum();
  for (int k = 0; k < 2000; ++k) world->step(1e-3);
  const Vec3 expect = L0 + 2.0 * Vec3(0.2, -0.1, 0.3);
  EXPECT_LT((p.angular_momentum() - expect).norm(), 1e-9 * expect.norm());
}

TEST(LoadsBullet, SineForceAtAPointGivesTheImpulse) {
  // A world-axes force 3 sin(pi t) N along y at a point of the boom: the linear impulse
  // over 1 s is exact, 3 * int_0^1 sin(pi t) dt = 6/pi N s, whatever the motion.
  SceneSpec s = chain_scene(Integrator::Rk4, 0.0);
  LoadSpec ld;
  ld.kind = LoadSpec::Kind::Force;
  ld.body = "sat";
  ld.link = "boom";
  ld.frame = LoadSpec::Frame::World;
  ld.point = Vec3(0.7, 0.0, 0.1);
  ld.f.kind = TimeFunction::Kind::Sine;
  ld.f.offset = Vec3(0, 0, 0);
  ld.f.amplitude = Vec3(0, 3.0, 0);
  ld.f.frequency = 0.5;
  s.loads.push_back(ld);
  auto world = make_bullet_world(s);
  Plant& p = *world->plant("sat");
  VecX P0, P1;
  p.truth("linear_momentum", P0);
  for (int k = 0; k < 1000; ++k) world->step(1e-3);
  p.truth("linear_momentum", P1);
  const Vec3 dP = P1 - P0;
  EXPECT_LT((dP - Vec3(0, 3.0 * 2.0 / M_PI, 0)).norm(), 1e-10);
}

TEST(MassPropertiesBullet, ChangingTheBaseComKeepsTheScenePoseAndRates) {
  auto world = make_bullet_world(chain_scene(Integrator::Rk4, 0.0));
  auto& p = dynamic_cast<BulletPlant&>(*world->plant("sat"));
  for (int k = 0; k < 100; ++k) world->step(1e-3);
  const Pose X = p.base_pose(), Xl = p.link_pose(1);
  const Vec3 w = p.base_angular_velocity(), v = p.base_linear_velocity();
  const VecX q = p.q(), qd = p.qd();
  MassProperties mp = p.link_mass_properties(-1);
  mp.com += Vec3(0.1, 0.05, -0.02);
  mp.inertia = sym(21, 16, 15.5, 0.5, 0.2, -0.3);
  mp.mass = 45.0;
  p.set_link_mass_properties(-1, mp);
  EXPECT_LT((p.base_pose().p - X.p).norm(), 1e-14);
  EXPECT_LT(p.base_pose().q.angularDistance(X.q), 1e-14);
  EXPECT_LT((p.link_pose(1).p - Xl.p).norm(), 1e-14);
  EXPECT_LT((p.base_angular_velocity() - w).norm(), 1e-14);
  EXPECT_LT((p.base_linear_velocity() - v).norm(), 1e-14);
  EXPECT_LT((p.q() - q).norm() + (p.qd() - qd).norm(), 1e-14);
  EXPECT_LT((p.link_mass_properties(-1).inertia - mp.inertia).norm(), 1e-15);
  // The new composite reflects the change.
  EXPECT_NEAR(p.composite().mass, 45.0 + 4.0 + 2.0, 1e-12);
}

TEST(BuildBullet, BadInputNamesTheLine) {
  SceneSpec s = chain_scene(Integrator::Rk4, 0.0);
  s.bodies[0].links[1].inertial.mass = -1.0;
  s.bodies[0].links[1].loc = {"scene.xml", 42};
  try {
    make_bullet_world(s);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().line, 42);
    EXPECT_NE(std::string(e.what()).find("panel"), std::string::npos) << e.what();
  }
  SceneSpec u = chain_scene(Integrator::Rk4, 0.0);
  ElementSpec el;
  el.kind = "no_such_thing";
  el.body = "sat";
  el.loc = {"scene.xml", 7};
  u.elements.push_back(el);
  try {
    make_bullet_world(u);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().line, 7);
  }
}

}  // namespace
}  // namespace tvsim
