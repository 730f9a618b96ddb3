// The two-link arm of docs/math.md section 4 on Bullet, against its closed form.
//
// Planar 2R arm, joints about z, gravity along -z (along the joint axes: no gravity torque).
// Link 1: mass m1, COM at lc1 from joint 1 along the link, inertia I1 about its COM (z);
// link 2: m2, lc2, I2; link 1 has length l1 (joint 2 sits at l1). The mass matrix is
//   M11 = I1 + m1 lc1^2 + I2 + m2 (l1^2 + lc2^2 + 2 l1 lc2 c2),
//   M12 = I2 + m2 (lc2^2 + l1 lc2 c2),   M22 = I2 + m2 lc2^2,
// so p2 = I2 + m2 lc2^2, p3 = m2 l1 lc2, p1 = I1 + m1 lc1^2 + m2 l1^2 + p2.
// With m2 = 1 kg, l1 = 1 m, lc2 = 0.3 m: p3 = 0.3, I2 = 0.4 - 0.09 = 0.31 kg m^2;
// with m1 = 2 kg, lc1 = 0.5 m: I1 = 3.4 - 0.4 - 1 - 0.5 = 1.5 kg m^2.
// (The x and y moments are free; they are chosen to satisfy the triangle inequality.)
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "engine/physics/bullet_plant.h"
#include "engine/physics/bullet_world.h"
#include "engine/spec/spec.h"

namespace tvsim {
namespace {

constexpr double p1 = 3.4, p2 = 0.4, p3 = 0.3;
constexpr double kViscous2 = 0.2;  // [N m s]: 4 N m / 0.2 = 20 rad/s at steady state

SceneSpec two_link_scene(Integrator integ, double viscous2) {
  SceneSpec s;
  s.physics.dt = 1e-3;
  s.physics.integrator = integ;
  MultibodySpec b;
  b.name = "arm";
  b.fixed_base = true;
  b.base_inertial.mass = 10.0;
  b.base_inertial.inertia = Mat3::Identity();
  LinkSpec l1;
  l1.name = "l1";
  l1.parent = -1;
  l1.joint.name = "q1";
  l1.joint.type = JointType::Revolute;
  l1.joint.axis = Vec3::UnitZ();
  l1.inertial.mass = 2.0;
  l1.inertial.com = Vec3(0.5, 0, 0);
  l1.inertial.inertia = Vec3(1.0, 1.0, 1.5).asDiagonal();
  LinkSpec l2;
  l2.name = "l2";
  l2.parent = 0;
  l2.joint.name = "q2";
  l2.joint.type = JointType::Revolute;
  l2.joint.origin.p = Vec3(1.0, 0, 0);
  l2.joint.axis = Vec3::UnitZ();
  l2.joint.viscous = viscous2;
  l2.inertial.mass = 1.0;
  l2.inertial.com = Vec3(0.3, 0, 0);
  l2.inertial.inertia = Vec3(0.2, 0.2, 0.31).asDiagonal();
  b.links = {l1, l2};
  s.bodies.push_back(b);
  return s;
}

// Closed form: qdd = M^-1 (u - C qd - F qd).
Eigen::Vector2d closed_form_qdd(const Eigen::Vector2d& q, const Eigen::Vector2d& qd, const Eigen::Vector2d& u,
                                double viscous2) {
  const double c2 = std::cos(q[1]), s2 = std::sin(q[1]);
  Eigen::Matrix2d M, C;
  M << p1 + 2 * p3 * c2, p2 + p3 * c2, p2 + p3 * c2, p2;
  C << -p3 * qd[1] * s2, -p3 * (qd[0] + qd[1]) * s2, p3 * qd[0] * s2, 0.0;
  const Eigen::Vector2d f(0.0, viscous2 * qd[1]);
  return M.ldlt().solve(u - C * qd - f);
}

using State = Eigen::Vector4d;  // q1, q2, qd1, qd2
State reference_rhs(const State& x, const Eigen::Vector2d& u) {
  State d;
  d.head<2>() = x.tail<2>();
  d.tail<2>() = closed_form_qdd(x.head<2>(), x.tail<2>(), u, kViscous2);
  return d;
}
void reference_rk4(State& x, const Eigen::Vector2d& u, double h) {
  const State k1 = reference_rhs(x, u), k2 = reference_rhs(x + 0.5 * h * k1, u),
              k3 = reference_rhs(x + 0.5 * h * k2, u), k4 = reference_rhs(x + h * k3, u);
  x += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
}

BulletPlant& arm(World& w) { return dynamic_cast<BulletPlant&>(*w.plant("arm")); }

TEST(TwoLinkBullet, AccelerationsEqualClosedFormToRoundOff) {
  auto world = make_bullet_world(two_link_scene(Integrator::Rk4, kViscous2));
  BulletPlant& p = arm(*world);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> ang(-M_PI, M_PI), rate(-25.0, 25.0), torque(-20.0, 20.0);
  double worst = 0.0;
  for (int n = 0; n < 1000; ++n) {
    const Eigen::Vector2d q(ang(rng), ang(rng)), qd(rate(rng), rate(rng)), u(torque(rng), torque(rng));
    p.set_joint_state(q, qd);
    p.set_joint_torques(u);
    const VecX a = p.joint_accelerations(0.0);
    const Eigen::Vector2d ref = closed_form_qdd(q, qd, u, kViscous2);
    // Tolerance: a backward-error bound. The right-hand side b = u - C qd - F qd is formed
    // with terms of size |u| + |C qd| + |F qd|; an algorithm that is backward stable
    // perturbs b by a few hundred ulps of that at most, so |da| <= |M^-1| * 1e-12 * |b|_terms
    // (1e-12 = 4500 eps, room for the articulated-body algorithm's operation count).
    const double c2 = std::cos(q[1]);
    Eigen::Matrix2d M;
    M << p1 + 2 * p3 * c2, p2 + p3 * c2, p2 + p3 * c2, p2;
    const double s2 = std::abs(std::sin(q[1]));
    const double terms = u.norm() + p3 * s2 * (qd.squaredNorm() + std::abs(qd[0] + qd[1]) * qd.norm()) +
                         kViscous2 * std::abs(qd[1]) + 1.0;
    const double bound = 1e-12 * M.inverse().norm() * terms;
    const double err = (a - ref).norm();
    worst = std::max(worst, err / bound);
    ASSERT_LE(err, bound) << "q = " << q.transpose() << " qd = " << qd.transpose() << " u = " << u.transpose();
  }
  std::printf("[ measured ] two-link accelerations: worst error / bound = %.3g\n", worst);
}

// The two-link spin-up for 5 s at step dt against a reference RK4 at 1e-5 s; returns the
// largest joint-angle error over the run.
double run_spinup(Integrator integ, double* worst_out, double dt = 1e-3) {
  SceneSpec s = two_link_scene(integ, kViscous2);
  auto world = make_bullet_world(s);
  BulletPlant& p = arm(*world);
  const Eigen::Vector2d u(0.0, 4.0);
  p.set_joint_torques(u);
  State ref = State::Zero();
  const double href = 1e-5;
  const int sub = int(std::lround(dt / href));
  const int steps = int(std::lround(5.0 / dt));
  double worst = 0.0;
  for (int k = 0; k < steps; ++k) {
    world->step(dt);
    for (int j = 0; j < sub; ++j) reference_rk4(ref, u, href);
    const VecX q = p.q();
    worst = std::max(worst, std::max(std::abs(q[0] - ref[0]), std::abs(q[1] - ref[1])));
  }
  if (worst_out) *worst_out = worst;
  EXPECT_NEAR(ref[3], 20.0, 2.5) << "link 2 should spin at about 20 rad/s";
  std::printf("[ measured ] final qd2 = %.4f rad/s (reference %.4f)\n", p.qd()[1], ref[3]);
  return worst;
}

TEST(TwoLinkBullet, Rk4TrajectoryFollowsReferenceOverFiveSeconds) {
  double worst = 0.0;
  run_spinup(Integrator::Rk4, &worst);
  std::printf("[ measured ] two-link spin-up, tvsim rk4 dt=1ms vs reference rk4 1e-5 s: max |dq| = %.3g rad\n", worst);
  EXPECT_LE(worst, 1e-8);  // target of issue 2 (MuJoCo's RK4: 3.5e-10 rad)
}

TEST(TwoLinkBullet, Dopri5TrajectoryFollowsReferenceOverFiveSeconds) {
  double worst = 0.0;
  run_spinup(Integrator::Dopri5, &worst);
  std::printf("[ measured ] two-link spin-up, tvsim dopri5 (rtol 1e-10) vs reference: max |dq| = %.3g rad\n", worst);
  EXPECT_LE(worst, 1e-8);
}

TEST(TwoLinkBullet, BulletSteppingIsFirstOrderAndWorse) {
  double worst_bullet = 0.0, worst_rk4 = 0.0;
  run_spinup(Integrator::Bullet, &worst_bullet);
  run_spinup(Integrator::Rk4, &worst_rk4);
  std::printf("[ measured ] two-link spin-up, Bullet's own stepping dt=1ms: max |dq| = %.3g rad\n", worst_bullet);
  EXPECT_GT(worst_bullet, 100.0 * worst_rk4);
  // The order itself: halving the step of a first-order method halves its error, so
  // log2(e(dt) / e(dt / 2)) is 1 (RK4 would give 4). Measured at 2 ms, 1 ms and 0.5 ms.
  double e2 = 0.0, e05 = 0.0;
  run_spinup(Integrator::Bullet, &e2, 2e-3);
  run_spinup(Integrator::Bullet, &e05, 5e-4);
  const double p1 = std::log2(e2 / worst_bullet), p2 = std::log2(worst_bullet / e05);
  std::printf("[ measured ] Bullet stepping order: %.3f (2 ms -> 1 ms), %.3f (1 ms -> 0.5 ms)\n", p1, p2);
  EXPECT_NEAR(p1, 1.0, 0.2);
  EXPECT_NEAR(p2, 1.0, 0.2);
}

TEST(TwoLinkBullet, StepperDescriptionNamesTheIntegrator) {
  auto world = make_bullet_world(two_link_scene(Integrator::Auto, 0.0));
  EXPECT_NE(world->stepper_description().find("rk4 over Bullet"), std::string::npos) << world->stepper_description();
}

}  // namespace
}  // namespace tvsim
