// Joint stops, springs, armature and actuator limits on both steppers, against closed
// forms: a compound pendulum released against a stop (rebound energy and the time of the
// rebound's apex from complete elliptic integrals), a slider hitting its limit (piecewise
// linear motion), a bouncing slider that comes to rest (geometric series of flight times),
// an impact on a floating base (momentum kept, relative rate reversed), spring-mass periods
// with and without armature, armature against the equivalent added link inertia and
// against M + diag(armature), effort clipping and the velocity-limit event.
#include <gtest/gtest.h>

#include <cmath>

#include "tvsim/error.h"
#include "engine/core/world.h"
#include "engine/physics/bullet_plant.h"
#include "engine/physics/bullet_world.h"
#include "engine/scene/load.h"
#include "engine/spec/spec.h"

namespace tvsim {
namespace {

constexpr double g0 = 9.81;

// Complete elliptic integral of the first kind K(k) by the arithmetic-geometric mean.
double ellipk(double k) {
  double a = 1.0, b = std::sqrt(1.0 - k * k);
  for (int i = 0; i < 40; ++i) { const double an = 0.5 * (a + b); b = std::sqrt(a * b); a = an; }
  return M_PI / (2.0 * a);
}

struct Pendulum {
  double m = 2.0, c = 0.4, Izz = 0.03;  // mass [kg], pivot -> COM [m], inertia about the COM [kg m^2]
  double Ip() const { return Izz + m * c * c; }
  double tau() const { return std::sqrt(Ip() / (m * g0 * c)); }  // [s]
};

// A link hanging from a revolute joint about y (q = 0: COM straight below the pivot).
SceneSpec pendulum_scene(Integrator integ, const Pendulum& P, double q0, JointSpec j = {}) {
  SceneSpec s;
  s.physics.integrator = integ;
  s.physics.gravity = Vec3(0, 0, -g0);
  MultibodySpec b;
  b.name = "p";
  b.fixed_base = true;
  LinkSpec l;
  l.name = "arm";
  j.name = "hinge";
  j.type = JointType::Revolute;
  j.axis = Vec3::UnitY();
  j.q0 = q0;
  l.joint = j;
  l.inertial.mass = P.m;
  l.inertial.com = Vec3(0, 0, -P.c);
  l.inertial.inertia = Vec3(P.Izz, P.Izz, 0.5 * P.Izz).asDiagonal();
  b.links = {l};
  s.bodies.push_back(b);
  return s;
}

// A slider along the link's z axis (gravity along it when g is given), on a fixed base.
SceneSpec slider_scene(Integrator integ, double m, Vec3 gravity, JointSpec j) {
  SceneSpec s;
  s.physics.integrator = integ;
  s.physics.gravity = gravity;
  MultibodySpec b;
  b.name = "s";
  LinkSpec l;
  l.name = "carriage";
  j.name = "slide";
  j.type = JointType::Prismatic;
  j.axis = Vec3::UnitZ();
  l.joint = j;
  l.inertial.mass = m;
  l.inertial.inertia = Vec3(0.01, 0.01, 0.01).asDiagonal();
  b.links = {l};
  s.bodies.push_back(b);
  return s;
}

// Energy relative to the hanging rest: 1/2 Ip qd^2 + m g c (1 - cos q).
double pendulum_energy(const Pendulum& P, double q, double qd) {
  return 0.5 * P.Ip() * qd * qd + P.m * g0 * P.c * (1.0 - std::cos(q));
}

struct Apex { double t, q; };

// Released at q0 > 0 against a stop at 0 with restitution e: the first rebound's energy
// and the time of its apex, measured on the stepped world.
void pendulum_rebound(Integrator integ, double dt, double e, double& energy_ratio_err, double& apex_time_err,
                      double& apex_angle_err) {
  const Pendulum P;
  const double q0 = 1.0;
  JointSpec j;
  j.limited = true; j.lower = 0.0; j.upper = 2.0; j.restitution = e;
  auto world = make_bullet_world(pendulum_scene(integ, P, q0, j));
  Plant& p = *world->plant("p");
  // Closed forms: the impact at T/4 of the free pendulum of amplitude q0, the rebound at
  // e times the impact rate, its apex q_r with 1 - cos q_r = e^2 (1 - cos q0), reached a
  // quarter period of the amplitude-q_r pendulum later.
  const double t1 = P.tau() * ellipk(std::sin(q0 / 2));
  const double qr = std::acos(1.0 - e * e * (1.0 - std::cos(q0)));
  const double t_apex = t1 + P.tau() * ellipk(std::sin(qr / 2));
  const double E_rebound = e * e * pendulum_energy(P, q0, 0.0);
  double worst_E = 0.0, apex_t = -1.0, apex_q = 0.0;
  double prev_qd = 0.0, prev_t = 0.0, prev_q = 0.0;
  bool rebounded = false;
  while (world->time() < t_apex + 0.3) {
    world->step(dt);
    const double q = p.q()[0], qd = p.qd()[0], t = world->time();
    if (!rebounded && qd > 0.0) rebounded = true;
    if (rebounded && apex_t < 0.0) {
      if (t > t1 + 2 * dt) worst_E = std::max(worst_E, std::abs(pendulum_energy(P, q, qd) - E_rebound) / E_rebound);
      if (prev_qd > 0.0 && qd <= 0.0) {  // apex between the samples: interpolate qd = 0
        const double s = prev_qd / (prev_qd - qd);
        apex_t = prev_t + s * dt;
        apex_q = std::max(prev_q, q);
      }
    }
    prev_qd = qd; prev_t = t; prev_q = q;
  }
  energy_ratio_err = worst_E;
  apex_time_err = std::abs(apex_t - t_apex);
  apex_angle_err = std::abs(apex_q - qr);
}

TEST(JointStops, PendulumReboundMatchesClosedFormOnRk4) {
  double eE, eT, eQ;
  pendulum_rebound(Integrator::Rk4, 1e-3, 0.6, eE, eT, eQ);
  EXPECT_LT(eE, 1e-9) << "energy after the rebound (relative)";
  EXPECT_LT(eT, 1e-6) << "apex time [s] (qd interpolated linearly between samples)";
  EXPECT_LT(eQ, 1e-5) << "apex angle [rad] (the sample nearest the apex)";
}

TEST(JointStops, PendulumReboundMatchesClosedFormOnDopri5) {
  double eE, eT, eQ;
  pendulum_rebound(Integrator::Dopri5, 1e-3, 0.3, eE, eT, eQ);
  EXPECT_LT(eE, 1e-8);
  EXPECT_LT(eT, 1e-6);
  EXPECT_LT(eQ, 1e-5);
}

TEST(JointStops, PendulumReboundOnBulletSteppingIsFirstOrder) {
  double eE1, eT1, eQ1, eE2, eT2, eQ2;
  pendulum_rebound(Integrator::Bullet, 1e-3, 0.6, eE1, eT1, eQ1);
  pendulum_rebound(Integrator::Bullet, 2.5e-4, 0.6, eE2, eT2, eQ2);
  EXPECT_LT(eE2, 2e-2);
  EXPECT_LT(eT2, 5e-3);
  EXPECT_LT(eQ2, 1e-2);
  // Four times smaller steps, errors at least about twice smaller (first order, noisy).
  EXPECT_LT(eT2, 0.5 * eT1 + 1e-12);
  EXPECT_LT(eQ2, 0.5 * eQ1 + 1e-12);
}

// No gravity: a slider moving at v0 toward its upper stop: q(t) is piecewise linear.
void slider_hits_limit(Integrator integ, double dt, double& worst) {
  JointSpec j;
  j.limited = true; j.lower = -0.1; j.upper = 0.25; j.restitution = 0.5;
  j.q0 = 0.0; j.qd0 = 0.8;
  auto world = make_bullet_world(slider_scene(integ, 3.0, Vec3::Zero(), j));
  Plant& p = *world->plant("s");
  const double t1 = (j.upper - j.q0) / j.qd0;                // 0.3125 s
  const double t2 = t1 + (j.upper - j.lower) / (0.5 * j.qd0);  // hits the lower stop
  worst = 0.0;
  while (world->time() < t2 + 0.2) {
    world->step(dt);
    const double t = world->time();
    double q;
    if (t <= t1) q = j.q0 + j.qd0 * t;
    else if (t <= t2) q = j.upper - 0.5 * j.qd0 * (t - t1);
    else q = j.lower + 0.25 * j.qd0 * (t - t2);
    worst = std::max(worst, std::abs(p.q()[0] - q));
  }
}

TEST(JointStops, SliderHitsItsLimitsOnRk4) {
  double w;
  slider_hits_limit(Integrator::Rk4, 1e-3, w);
  EXPECT_LT(w, 1e-12) << "max |q - closed form| [m]";
}

TEST(JointStops, SliderHitsItsLimitsOnDopri5) {
  double w;
  slider_hits_limit(Integrator::Dopri5, 1e-3, w);
  EXPECT_LT(w, 1e-10);
}

TEST(JointStops, SliderHitsItsLimitsOnBulletStepping) {
  double w;
  slider_hits_limit(Integrator::Bullet, 1e-3, w);
  EXPECT_LT(w, 2 * 0.8 * 1e-3) << "within the travel of two steps";
  EXPECT_GT(w, 1e-6) << "the impact is at a step boundary, so not exact";
}

// A slider falling onto its lower stop: flights of 2 e^k v1 / g shrink geometrically and
// it comes to rest at t1 + 2 e v1 / (g (1 - e)), then stays held exactly at the stop.
TEST(JointStops, BouncingSliderComesToRestAtTheSeriesLimitOnRk4) {
  JointSpec j;
  j.limited = true; j.lower = 0.0; j.upper = 1.0; j.restitution = 0.5; j.q0 = 0.2;
  auto world = make_bullet_world(slider_scene(Integrator::Rk4, 1.5, Vec3(0, 0, -g0), j));
  Plant& p = *world->plant("s");
  const double v1 = std::sqrt(2 * g0 * j.q0), t1 = std::sqrt(2 * j.q0 / g0);
  const double e = j.restitution, t_rest = t1 + 2 * e * v1 / (g0 * (1 - e));
  // Apex heights and times of the first three bounces.
  std::vector<Apex> expect;
  double tk = t1, vk = v1;
  for (int k = 0; k < 3; ++k) {
    vk *= e;
    expect.push_back({tk + vk / g0, vk * vk / (2 * g0)});
    tk += 2 * vk / g0;
  }
  std::vector<Apex> seen;
  const double dt = 1e-3;
  double prev_qd = 0.0;
  while (world->time() < t_rest + 0.5) {
    const double t0 = world->time(), qd0 = prev_qd;
    world->step(dt);
    const double q = p.q()[0], qd = p.qd()[0];
    if (qd0 > 0.0 && qd <= 0.0 && seen.size() < 3) {
      // Free flight is a parabola: its apex follows from the end sample exactly.
      seen.push_back({t0 + dt + qd / g0, q + qd * qd / (2 * g0)});
    }
    prev_qd = qd;
    if (world->time() > t_rest + 2 * dt) {
      ASSERT_EQ(p.q()[0], 0.0) << "held at the stop at t = " << world->time();
      ASSERT_EQ(p.qd()[0], 0.0);
    }
  }
  ASSERT_EQ(seen.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(seen[size_t(k)].t, expect[size_t(k)].t, 1e-10) << "apex " << k;
    EXPECT_NEAR(seen[size_t(k)].q, expect[size_t(k)].q, 1e-10) << "apex " << k;
  }
}

// A slider on a free-floating base hits its stop: the impact is internal, so the total
// linear momentum is kept, and the relative rate turns into -e times itself.
TEST(JointStops, ImpactOnFloatingBaseKeepsMomentumAndReversesRelativeRate) {
  SceneSpec s = slider_scene(Integrator::Rk4, 2.0, Vec3::Zero(), [] {
    JointSpec j;
    j.limited = true; j.lower = -0.5; j.upper = 0.1; j.restitution = 0.7; j.qd0 = 0.4;
    return j;
  }());
  s.bodies[0].fixed_base = false;
  s.bodies[0].base_inertial.mass = 6.0;
  s.bodies[0].base_inertial.inertia = Vec3(1, 1, 1).asDiagonal();
  auto world = make_bullet_world(s);
  Plant& p = *world->plant("s");
  VecX P0;
  p.truth("linear_momentum", P0);
  // Base velocity from momentum: 6 vb + 2 (vb + qd) = 0 initially (qd0 relative).
  const double vb0 = p.base_linear_velocity().z();
  const double qd_minus = 0.4, qd_plus = -0.7 * 0.4;
  double worst_P = 0.0;
  for (int k = 0; k < 600; ++k) {
    world->step(1e-3);
    VecX P;
    p.truth("linear_momentum", P);
    worst_P = std::max(worst_P, (P - P0).norm());
  }
  EXPECT_LT(worst_P, 1e-13);
  EXPECT_NEAR(p.qd()[0], qd_plus, 1e-13);
  // The base takes the reaction: 8 vb + 2 qd = 8 vb0 + 2 qd-.
  EXPECT_NEAR(p.base_linear_velocity().z(), vb0 + 2.0 * (qd_minus - qd_plus) / 8.0, 1e-13);
}

// ---------------------------------------------------------------- springs and armature
// q(t) = ref + A cos(w t), w^2 = k / (m + armature): worst error over 3 periods.
double spring_mass_error(Integrator integ, double dt, double armature, double& energy_drift) {
  JointSpec j;
  j.stiffness = 40.0; j.spring_ref = 0.05; j.q0 = 0.05 + 0.1; j.armature = armature;
  const double m = 2.5, w = std::sqrt(j.stiffness / (m + armature));
  auto world = make_bullet_world(slider_scene(integ, m, Vec3::Zero(), j));
  Plant& p = *world->plant("s");
  VecX E0;
  p.truth("energy", E0);
  double worst = 0.0;
  energy_drift = 0.0;
  while (world->time() < 3 * 2 * M_PI / w) {
    world->step(dt);
    worst = std::max(worst, std::abs(p.q()[0] - (0.05 + 0.1 * std::cos(w * world->time()))));
    VecX E;
    p.truth("energy", E);
    energy_drift = std::max(energy_drift, std::abs(E[0] - E0[0]));
  }
  return worst;
}

TEST(JointSprings, SpringMassPeriodOnRk4) {
  double dE;
  EXPECT_LT(spring_mass_error(Integrator::Rk4, 1e-3, 0.0, dE), 1e-10);
  EXPECT_LT(dE, 1e-9) << "energy includes the spring's potential";
}

TEST(JointArmature, ArmatureLengthensTheSpringMassPeriodByTheAddedInertia) {
  double dE;
  EXPECT_LT(spring_mass_error(Integrator::Rk4, 1e-3, 1.5, dE), 1e-10);
  EXPECT_LT(dE, 1e-9) << "energy includes the rotor's kinetic energy";
  // The same closed form with the armature left out must fail: the test can tell.
  EXPECT_GT(std::abs(std::sqrt(40.0 / 2.5) - std::sqrt(40.0 / 4.0)), 0.5);
}

TEST(JointArmature, ArmatureOnBulletSteppingIsFirstOrderAccurate) {
  double dE;
  const double e1 = spring_mass_error(Integrator::Bullet, 1e-3, 1.5, dE);
  const double e2 = spring_mass_error(Integrator::Bullet, 2.5e-4, 1.5, dE);
  EXPECT_LT(e2, 2e-3);
  EXPECT_LT(e2, 0.5 * e1);
}

// One link: armature a is the same as a link inertia larger by a about the joint axis.
TEST(JointArmature, PendulumWithArmatureEqualsPendulumWithAddedAxisInertia) {
  Pendulum P;
  const double a = 0.012;  // the tensor below must stay a rigid body's (triangle inequality)
  JointSpec j;
  j.armature = a;
  auto w1 = make_bullet_world(pendulum_scene(Integrator::Rk4, P, 1.2, j));
  Pendulum P2 = P;
  P2.Izz += a;  // about y: the tensor below is diag(Izz, Izz, Izz/2) and the axis is y
  SceneSpec s2 = pendulum_scene(Integrator::Rk4, P2, 1.2);
  s2.bodies[0].links[0].inertial.inertia = Vec3(P.Izz, P.Izz + a, 0.5 * P.Izz).asDiagonal();
  auto w2 = make_bullet_world(s2);
  double worst = 0.0;
  for (int k = 0; k < 3000; ++k) {
    w1->step(1e-3);
    w2->step(1e-3);
    worst = std::max(worst, std::abs(w1->plant("p")->q()[0] - w2->plant("p")->q()[0]));
  }
  EXPECT_LT(worst, 1e-12);
  // Small-amplitude period: 2 pi sqrt((Ip + a) / (m g c)) differs from the bare one.
  EXPECT_GT(std::sqrt((P.Ip() + a) / P.Ip()) - 1.0, 0.01);
}

// MuJoCo's semantics: the joint-space mass matrix is M + diag(armature), at any state,
// fixed or floating base.
void armature_adds_to_mass_matrix(bool floating) {
  auto arm = [&](double a1, double a2) {
    SceneSpec s;
    s.physics.integrator = Integrator::Rk4;
    MultibodySpec b;
    b.name = "arm";
    b.fixed_base = !floating;
    b.base_inertial.mass = 4.0;
    b.base_inertial.inertia = Vec3(0.3, 0.4, 0.5).asDiagonal();
    b.base_angular_velocity = Vec3(0.1, 0.2, -0.3);
    for (int i = 0; i < 3; ++i) {
      LinkSpec l;
      l.name = "l" + std::to_string(i);
      l.parent = i - 1;
      l.joint.name = "q" + std::to_string(i);
      l.joint.type = i == 1 ? JointType::Prismatic : JointType::Revolute;
      l.joint.axis = i == 0 ? Vec3(0, 0, 1) : Vec3(0.3, 1, 0.2);
      l.joint.origin.p = Vec3(0.2, 0.1 * i, 0.3);
      l.joint.q0 = 0.3 + 0.2 * i;
      l.joint.qd0 = 0.5 - 0.4 * i;
      l.joint.armature = i == 0 ? a1 : (i == 2 ? a2 : 0.0);
      l.inertial.mass = 1.0 + i;
      l.inertial.com = Vec3(0.1, 0.02, -0.05);
      l.inertial.inertia << 0.02, 0.001, 0.0, 0.001, 0.03, 0.002, 0.0, 0.002, 0.025;
      b.links.push_back(l);
    }
    s.bodies.push_back(b);
    return s;
  };
  auto w0 = make_bullet_world(arm(0.0, 0.0));
  auto w1 = make_bullet_world(arm(0.7, 0.02));
  VecX M0, M1, b0, b1;
  ASSERT_TRUE(w0->plant("arm")->truth("M", M0));
  ASSERT_TRUE(w1->plant("arm")->truth("M", M1));
  Eigen::Map<MatX> A0(M0.data(), 3, 3), A1(M1.data(), 3, 3);
  MatX D = A1 - A0;
  MatX expect = MatX::Zero(3, 3);
  expect(0, 0) = 0.7; expect(2, 2) = 0.02;
  EXPECT_LT((D - expect).cwiseAbs().maxCoeff(), 1e-12) << "M(armature) - M(0):\n" << D;
  // Bias forces (gravity, Coriolis) do not depend on the armature.
  ASSERT_TRUE(w0->plant("arm")->truth("bias", b0));
  ASSERT_TRUE(w1->plant("arm")->truth("bias", b1));
  EXPECT_LT((b1 - b0).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(JointArmature, MassMatrixIsMPlusDiagonalArmatureFixedBase) { armature_adds_to_mass_matrix(false); }
TEST(JointArmature, MassMatrixIsMPlusDiagonalArmatureFloatingBase) { armature_adds_to_mass_matrix(true); }

// ---------------------------------------------------------------- actuator limits
class Sink final : public Metrics {
 public:
  void set(const std::string& name, double value, const std::string&) override { m[name] = value; }
  std::map<std::string, double> m;
};

TEST(JointActuatorLimits, EffortLimitClipsTheCommandAndVelocityLimitIsAnEvent) {
  JointSpec j;
  j.effort_limit = 2.0; j.velocity_limit = 1.0;
  auto world = make_bullet_world(slider_scene(Integrator::Rk4, 4.0, Vec3::Zero(), j));
  Plant& p = *world->plant("s");
  p.set_joint_torques(VecX::Constant(1, 10.0));
  for (int k = 0; k < 1000; ++k) world->step(1e-3);
  // Clipped to 2 N on 4 kg: q = 1/2 (2/4) t^2 at t = 1 s.
  EXPECT_NEAR(p.q()[0], 0.25, 1e-12);
  EXPECT_NEAR(p.qd()[0], 0.5, 1e-12);
  for (int k = 0; k < 1500; ++k) world->step(1e-3);  // qd reaches 1 m/s at t = 2 s
  auto ev = world->take_events();
  ASSERT_EQ(ev.size(), 2u);
  EXPECT_NE(ev[0].find("effort limit"), std::string::npos) << ev[0];
  EXPECT_NE(ev[1].find("velocity limit"), std::string::npos) << ev[1];
  Sink s;
  world->finish(s);
  EXPECT_NEAR(s.m.at("s.slide.effort_limited_time"), 2.5, 1e-9);
  EXPECT_NEAR(s.m.at("s.slide.over_velocity_limit_time"), 0.5, 2e-3);
  EXPECT_NEAR(s.m.at("s.slide.peak_speed_over_velocity_limit"), 1.25, 1e-9);
}

// ---------------------------------------------------------------- the scene reader
TEST(JointSceneAttributes, JointAttributesReachTheSpec) {
  const std::string xml = R"(<tvsim><physics dt="0.001" duration="0.01"/>
<multibody name="arm"><base/>
 <link name="l1"><joint type="revolute" axis="0 1 0" lower="-0.5" upper="0.7" restitution="0.3"
   stiffness="4" spring_ref="0.1" armature="0.02" effort_limit="3" velocity_limit="5" viscous="0.1" coulomb="0.2"/>
  <inertial mass="1" com="0 0 -0.3" diag="0.01 0.01 0.01"/></link></multibody></tvsim>)";
  SceneSpec s = parse_scene_string(xml, "joint.xml");
  const JointSpec& j = s.bodies.at(0).links.at(0).joint;
  EXPECT_TRUE(j.limited);
  EXPECT_EQ(j.lower, -0.5); EXPECT_EQ(j.upper, 0.7); EXPECT_EQ(j.restitution, 0.3);
  EXPECT_EQ(j.stiffness, 4.0); EXPECT_EQ(j.spring_ref, 0.1); EXPECT_EQ(j.armature, 0.02);
  EXPECT_EQ(j.effort_limit, 3.0); EXPECT_EQ(j.velocity_limit, 5.0);
  EXPECT_NO_THROW(make_bullet_world(s));
}

TEST(JointSceneAttributes, BadJointAttributesNameTheLine) {
  auto err = [](const std::string& joint) {
    const std::string xml = "<tvsim><multibody name=\"arm\"><base/>\n<link name=\"l1\">\n" + joint +
                            "\n<inertial mass=\"1\"/></link></multibody></tvsim>";
    try {
      parse_scene_string(xml, "bad.xml");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(err(R"(<joint type="revolute" restitution="0.5"/>)").find("bad.xml:3: error: <joint>"), std::string::npos);
  EXPECT_NE(err(R"(<joint type="revolute" lower="0" upper="1" restitution="1.5"/>)").find("[0, 1]"), std::string::npos);
  EXPECT_NE(err(R"(<joint type="fixed" armature="0.1"/>)").find("bad.xml:3"), std::string::npos);
  EXPECT_NE(err(R"(<joint type="spherical" stiffness="1"/>)").find("bad.xml:3"), std::string::npos);
  EXPECT_NE(err(R"(<joint type="revolute" effort_limit="-1"/>)").find("bad.xml:3"), std::string::npos);
}

}  // namespace
}  // namespace tvsim
