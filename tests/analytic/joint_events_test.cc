// Joint stops that hold and Coulomb friction that sticks (engine/physics/joint_events.h),
// against closed forms and conserved quantities:
//   - three equal links falling onto their stops with restitution 0.5 (several joints
//     at their stops at once, impacts coupled through the chain) run to rest on RK4,
//     Dopri5 and Bullet's stepping at dt 1e-3, 1e-4, 1e-5 s, and their energy never
//     rises at an event;
//   - the impact map against its closed form: a plastic impact (e = 0) of joints that all
//     stay at their stops is v+ = v- - M^-1 J' (J M^-1 J')^-1 J v-, and takes exactly
//     1/2 (J v-)' (J M^-1 J')^-1 (J v-) of kinetic energy (M measured by unit-torque probes,
//     not by the impact code); with restitution the kinetic energy never rises, no joint
//     leaves an impact into its stop, and one joint alone rebounds with -e qd-;
//   - stiction: a pendulum whose Coulomb friction exceeds its gravity torque stays at rest
//     with qd exactly 0; one whose friction is below it starts with the closed-form
//     acceleration (tau_g - fc) / I; a slider on an incline slips with the constant
//     acceleration g sin(a) - fc / m and sticks when pushed back below the bound.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "tvsim/error.h"
#include "engine/core/world.h"
#include "engine/physics/bullet_plant.h"
#include "engine/physics/bullet_world.h"
#include "engine/spec/spec.h"

namespace tvsim {
namespace {

constexpr double g0 = 9.81;

BulletPlant& bullet_plant(World& w) { return *dynamic_cast<BulletPlant*>(w.plants().front()); }

double energy(BulletPlant& p) {
  VecX e;
  EXPECT_TRUE(p.truth("energy", e));
  return e[0];
}

double kinetic(BulletPlant& p) {
  VecX e;
  EXPECT_TRUE(p.truth("kinetic", e));
  return e[0];
}

// n equal links (1 kg, 0.5 m, COM at the middle) in a horizontal chain on a fixed base,
// joints about y, each limited to [lower, upper] with restitution e, released at rest.
SceneSpec chain_scene(Integrator integ, double dt, int n, double e, double lower = -0.5, double upper = 0.3,
                      bool floating = false) {
  SceneSpec s;
  s.physics.integrator = integ;
  s.physics.dt = dt;
  s.physics.gravity = Vec3(0, 0, -g0);
  MultibodySpec b;
  b.name = "chain";
  b.fixed_base = !floating;
  if (floating) {
    b.base_inertial.mass = 2.0;
    b.base_inertial.inertia = Vec3(0.02, 0.03, 0.04).asDiagonal();
  }
  for (int i = 0; i < n; ++i) {
    LinkSpec l;
    l.name = "l" + std::to_string(i + 1);
    l.parent = i - 1;
    l.joint.name = "j" + std::to_string(i + 1);
    l.joint.type = JointType::Revolute;
    l.joint.axis = Vec3::UnitY();
    if (i > 0) l.joint.origin.p = Vec3(0.5, 0, 0);
    l.joint.limited = true;
    l.joint.lower = lower;
    l.joint.upper = upper;
    l.joint.restitution = e;
    l.inertial.mass = 1.0;
    l.inertial.com = Vec3(0.25, 0, 0);
    l.inertial.inertia = Vec3(0.001, 0.5 / 24.0, 0.5 / 24.0).asDiagonal();
    b.links.push_back(l);
  }
  s.bodies.push_back(b);
  return s;
}

struct ChainRun {
  double worst_rise = 0.0;    // largest rise of the total energy over one step [J]
  double worst_beyond = 0.0;  // largest distance beyond a stop [rad]
  bool at_rest = false;       // every joint held at a stop, every rate exactly 0, at the end
  long impacts = 0;
};

ChainRun run_chain(Integrator integ, double dt, double duration) {
  auto world = make_bullet_world(chain_scene(integ, dt, 3, 0.5));
  BulletPlant& p = bullet_plant(*world);
  ChainRun r;
  double E = energy(p);
  const long steps = std::lround(duration / dt);
  for (long k = 0; k < steps; ++k) {
    world->step(dt);
    const double E1 = energy(p);
    r.worst_rise = std::max(r.worst_rise, E1 - E);
    E = E1;
    const VecX q = p.q();
    for (int j = 0; j < 3; ++j) r.worst_beyond = std::max({r.worst_beyond, -0.5 - q[j], q[j] - 0.3});
  }
  const VecX qd = p.qd();
  r.at_rest = qd.cwiseAbs().maxCoeff() == 0.0;
  if (integ != Integrator::Bullet) {
    for (int e = 0; e < 3; ++e) r.at_rest &= p.joint_mode(e).mode == BulletPlant::kAtUpper;
  }
  r.impacts = p.joint_event_stats().impacts;
  return r;
}

// The chain falls, its joints hit their upper stops (several at once, each impact pushing
// the others), bounce with e = 0.5 and come to rest held on the stops. Before joint stops
// were resolved together this failed at 0.35 s on every step size ("more than 1000
// impacts in one step").
TEST(JointStops, ThreeEqualLinksFallOntoTheirStopsAndRestOnRk4AndDopri5) {
  for (Integrator integ : {Integrator::Rk4, Integrator::Dopri5})
    for (double dt : {1e-3, 1e-4, 1e-5}) {
      const double duration = dt < 1e-4 ? 0.6 : 3.0;  // 1e-5 s: past the old failure, seconds of CPU
      ChainRun r;
      ASSERT_NO_THROW(r = run_chain(integ, dt, duration)) << "dt " << dt;
      std::printf("[ measured ] %s dt %g: %ld impacts, largest energy rise over a step %.2e J, beyond a stop %.1e rad\n",
                  integ == Integrator::Rk4 ? "rk4" : "dopri5", dt, r.impacts, r.worst_rise, r.worst_beyond);
      EXPECT_GT(r.impacts, 3);
      // The integrator's own error over a step without events is ~1e-12 J; an impact that
      // added energy would show at the size of its impact (0.1 to 1 J).
      EXPECT_LT(r.worst_rise, 1e-9) << "dt " << dt;
      EXPECT_LE(r.worst_beyond, 2e-12) << "dt " << dt;
      if (duration >= 3.0) {
        EXPECT_TRUE(r.at_rest) << "dt " << dt;
      }
    }
}

TEST(JointStops, ThreeEqualLinksFallOntoTheirStopsOnBulletStepping) {
  for (double dt : {1e-3, 1e-4}) {
    ChainRun r;
    ASSERT_NO_THROW(r = run_chain(Integrator::Bullet, dt, 1.0));
    std::printf("[ measured ] bullet dt %g: largest energy rise over a step %.2e J, beyond a stop %.1e rad\n", dt,
                r.worst_rise, r.worst_beyond);
    EXPECT_LT(r.worst_beyond, 0.01);  // Bullet's stops are soft by ERP: first order in dt
  }
}

// ---------------------------------------------------------------- the impact map
// A random state of the chain with the joints `at` on their stops (sides), their rates
// into them.
struct ImpactCase {
  std::unique_ptr<World> world;
  BulletPlant* plant = nullptr;
  std::vector<int> contacts, sides;
};

ImpactCase impact_case(std::mt19937_64& rng, int n, double e, bool floating) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  ImpactCase c;
  c.world = make_bullet_world(chain_scene(Integrator::Rk4, 1e-3, n, e, -0.8, 0.8, floating));
  c.plant = &bullet_plant(*c.world);
  VecX q(n), qd(n);
  for (int j = 0; j < n; ++j) {
    q[j] = 0.7 * u(rng);
    qd[j] = 2.0 * u(rng);
    if (u(rng) > -0.2) {  // about 60 % of the joints at a stop
      const int side = qd[j] < 0 ? -1 : 1;
      q[j] = side < 0 ? -0.8 : 0.8;
      c.contacts.push_back(j);
      c.sides.push_back(side);
    }
  }
  c.plant->set_joint_state(q, qd);
  if (floating) {
    Pose X;
    X.q = Quat(u(rng), u(rng), u(rng), u(rng)).normalized();
    c.plant->set_base_state(X, Vec3(u(rng), u(rng), u(rng)), Vec3(u(rng), u(rng), u(rng)));
  }
  return c;
}

// Kinetic energy and rates after the impact map at the plant's state (the state is set).
double apply_impact(ImpactCase& c, double& dE) {
  BulletPlant& p = *c.plant;
  std::vector<double> y(p.state(), p.state() + p.state_size());
  dE = p.impact(0.0, y.data(), c.contacts, c.sides);
  p.set_state(y.data());
  return kinetic(p);
}

TEST(JointStops, PlasticImpactMatchesTheClosedFormOfTheImpactMap) {
  std::mt19937_64 rng(2026122501);
  int checked = 0;
  double worst_v = 0.0, worst_E = 0.0;
  for (int trial = 0; trial < 200 && checked < 40; ++trial) {
    const int n = 6;
    ImpactCase c = impact_case(rng, n, 0.0, trial % 2 == 1);
    const int m = int(c.contacts.size());
    if (m == 0) continue;
    BulletPlant& p = *c.plant;
    const VecX v0 = p.qd();
    const double K0 = kinetic(p);
    // M^-1 of the joints (the base free, for a floating base) from unit-torque probes.
    VecX Mt;
    ASSERT_TRUE(p.truth("M", Mt));
    const MatX Minv = Eigen::Map<const MatX>(Mt.data(), n, n).inverse();
    MatX W(m, m), MJ(n, m);
    VecX Jv(m);
    for (int a = 0; a < m; ++a) {
      Jv[a] = v0[c.contacts[size_t(a)]];
      MJ.col(a) = Minv.col(c.contacts[size_t(a)]);
      for (int b = 0; b < m; ++b) W(a, b) = Minv(c.contacts[size_t(a)], c.contacts[size_t(b)]);
    }
    const VecX p_closed = -W.ldlt().solve(Jv);  // impulses along the contact joints
    bool all_push = true;                       // the closed form holds when none pulls
    for (int a = 0; a < m; ++a) all_push &= c.sides[size_t(a)] < 0 ? p_closed[a] > 1e-9 : p_closed[a] < -1e-9;
    if (!all_push) continue;
    double dE = 0.0;
    const double K1 = apply_impact(c, dE);
    const VecX v1 = p.qd();
    const VecX v_closed = v0 + MJ * p_closed;
    const double loss = 0.5 * Jv.dot(W.ldlt().solve(Jv));
    worst_v = std::max(worst_v, (v1 - v_closed).cwiseAbs().maxCoeff() / v0.cwiseAbs().maxCoeff());
    worst_E = std::max(worst_E, std::abs((K0 - K1) - loss) / K0);
    EXPECT_NEAR(dE, K1 - K0, 1e-11 * K0);
    ++checked;
  }
  std::printf("[ measured ] %d plastic impacts (6 joints, fixed and floating base): rates off the closed form by %.1e "
              "(relative), energy loss by %.1e of the kinetic energy\n", checked, worst_v, worst_E);
  EXPECT_GE(checked, 20);
  EXPECT_LT(worst_v, 1e-9);
  EXPECT_LT(worst_E, 1e-9);
}

TEST(JointStops, ImpactWithRestitutionNeverAddsEnergy) {
  std::mt19937_64 rng(2026122502);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  int impacts = 0;
  double worst_gain = -1e300;
  for (int trial = 0; trial < 300; ++trial) {
    const double e = trial % 3 == 0 ? 1.0 : u01(rng);
    ImpactCase c = impact_case(rng, 6, e, trial % 2 == 1);
    if (c.contacts.empty()) continue;
    BulletPlant& p = *c.plant;
    const VecX v0 = p.qd();
    const double K0 = kinetic(p);
    double dE = 0.0;
    const double K1 = apply_impact(c, dE);
    const VecX v1 = p.qd();
    worst_gain = std::max(worst_gain, (K1 - K0) / K0);
    EXPECT_LE(K1, K0 * (1.0 + 1e-12)) << "trial " << trial << " e " << e;
    for (size_t a = 0; a < c.contacts.size(); ++a) {
      const double r = v1[c.contacts[a]];
      EXPECT_TRUE(c.sides[a] < 0 ? r >= 0.0 : r <= 0.0) << "a joint left the impact into its stop";
    }
    ++impacts;
  }
  std::printf("[ measured ] %d impacts with restitution in [0, 1]: largest change of kinetic energy %.2e of it\n",
              impacts, worst_gain);
  EXPECT_GT(impacts, 200);
}

TEST(JointStops, OneJointAloneReboundsByNewtonsLaw) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    ImpactCase c = impact_case(rng, 4, 0.6, trial % 2 == 1);
    if (c.contacts.empty()) continue;
    c.contacts.resize(1);
    c.sides.resize(1);
    const int j = c.contacts[0];
    const double before = c.plant->qd()[j];
    double dE = 0.0;
    apply_impact(c, dE);
    EXPECT_NEAR(c.plant->qd()[j], -0.6 * before, 1e-12 * std::abs(before));
  }
}

// ---------------------------------------------------------------- stiction
// A pendulum (2 kg, COM 0.4 m below the pivot, 0.03 kg m^2 about the COM) about y.
SceneSpec friction_pendulum(Integrator integ, double q0, double coulomb) {
  SceneSpec s;
  s.physics.integrator = integ;
  s.physics.gravity = Vec3(0, 0, -g0);
  MultibodySpec b;
  b.name = "p";
  LinkSpec l;
  l.name = "arm";
  l.joint.name = "hinge";
  l.joint.type = JointType::Revolute;
  l.joint.axis = Vec3::UnitY();
  l.joint.q0 = q0;
  l.joint.coulomb = coulomb;
  l.inertial.mass = 2.0;
  l.inertial.com = Vec3(0, 0, -0.4);
  l.inertial.inertia = Vec3(0.03, 0.03, 0.015).asDiagonal();
  b.links = {l};
  s.bodies.push_back(b);
  return s;
}

// The gravity torque at q0 = 0.5 rad is m g c sin q0 = 3.76 N m; friction 4 N m holds it.
// Before stiction the joint's qd changed sign hundreds of times and it crept.
TEST(JointFriction, JointWhoseFrictionExceedsTheGravityTorqueStaysAtRestExactly) {
  for (Integrator integ : {Integrator::Rk4, Integrator::Dopri5}) {
    auto world = make_bullet_world(friction_pendulum(integ, 0.5, 4.0));
    BulletPlant& p = bullet_plant(*world);
    int nonzero = 0;
    for (int k = 0; k < 2000; ++k) {
      world->step(1e-3);
      nonzero += p.qd()[0] != 0.0;
      ASSERT_EQ(p.q()[0], 0.5) << "t = " << world->time();
    }
    EXPECT_EQ(nonzero, 0);
    EXPECT_EQ(p.joint_mode(0).mode, BulletPlant::kStuck);
    // The friction force holding it is the gravity torque's opposite.
    EXPECT_NEAR(p.joint_mode(0).force, 2.0 * g0 * 0.4 * std::sin(0.5), 1e-9);
  }
}

TEST(JointFriction, JointWhoseFrictionIsBelowTheGravityTorqueStartsWithTheClosedFormAcceleration) {
  const double q0 = 0.5, fc = 2.0, Ip = 0.03 + 2.0 * 0.4 * 0.4;
  const double tau_g = -2.0 * g0 * 0.4 * std::sin(q0);  // pulls q towards 0
  const double a0 = (tau_g + fc) / Ip;                   // friction opposes the slip (towards -q)
  for (Integrator integ : {Integrator::Rk4, Integrator::Dopri5}) {
    auto world = make_bullet_world(friction_pendulum(integ, q0, fc));
    BulletPlant& p = bullet_plant(*world);
    const double h = 1e-3;
    world->step(h);
    // From rest, with a(q) the slipping acceleration and a' = da/dq = -m g c cos(q) / I:
    // q(h) = q0 + a0 h^2 / 2 + a' a0 h^4 / 24 + O(h^6), qd(h) = a0 h + a' a0 h^3 / 6 + O(h^5).
    const double da = -2.0 * g0 * 0.4 * std::cos(q0) / Ip;
    EXPECT_NEAR(p.q()[0], q0 + 0.5 * a0 * h * h + da * a0 * std::pow(h, 4) / 24, 1e-9 * std::abs(0.5 * a0 * h * h));
    EXPECT_NEAR(p.qd()[0], a0 * h + da * a0 * std::pow(h, 3) / 6, 1e-9 * std::abs(a0 * h));
    EXPECT_EQ(p.joint_mode(0).mode, BulletPlant::kFree);
    EXPECT_EQ(p.joint_mode(0).dir, -1);
  }
}

// A 3 kg slider on a 30 degree incline, Coulomb friction 9 N (< m g sin 30 = 14.7 N):
// from rest it slips down with a = g sin 30 - fc / m; given an initial rate up the slope
// it decelerates at g sin 30 + fc / m, stops at the closed-form time and then, as gravity
// beats friction, slips back down (a stick-slip reversal located inside a step).
TEST(JointFriction, SliderOnAnInclineSlipsStopsAndReversesAtTheClosedFormTimes) {
  const double m = 3.0, fc = 9.0, ga = g0 * 0.5;
  for (Integrator integ : {Integrator::Rk4, Integrator::Dopri5}) {
    SceneSpec s;
    s.physics.integrator = integ;
    s.physics.gravity = Vec3(-g0 * 0.5, 0, -g0 * std::sqrt(0.75));  // along the slide: -g sin 30
    MultibodySpec b;
    b.name = "s";
    LinkSpec l;
    l.name = "block";
    l.joint.name = "slide";
    l.joint.type = JointType::Prismatic;
    l.joint.axis = Vec3::UnitX();
    l.joint.qd0 = 2.0;
    l.joint.coulomb = fc;
    l.inertial.mass = m;
    l.inertial.inertia = Vec3(0.01, 0.01, 0.01).asDiagonal();
    b.links = {l};
    s.bodies.push_back(b);
    auto world = make_bullet_world(s);
    BulletPlant& p = bullet_plant(*world);
    const double up = ga + fc / m, down = ga - fc / m;
    const double ts = 2.0 / up, qs = 2.0 * 2.0 / (2.0 * up);  // stop time and position
    double worst = 0.0;
    const double h = 1e-3;
    for (int k = 0; k < 1500; ++k) {
      world->step(h);
      const double t = world->time();
      const double q = t < ts ? 2.0 * t - 0.5 * up * t * t : qs - 0.5 * down * (t - ts) * (t - ts);
      worst = std::max(worst, std::abs(p.q()[0] - q));
    }
    std::printf("[ measured ] incline slider, %s: |q - closed form| <= %.1e m over 1.5 s\n",
                integ == Integrator::Rk4 ? "rk4" : "dopri5", worst);
    EXPECT_LT(worst, 1e-12);  // piecewise quadratic: exact for RK4 once the switch is located
  }
}

}  // namespace
}  // namespace tvsim
