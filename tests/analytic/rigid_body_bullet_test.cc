// A torque-free asymmetric rigid body on Bullet's floating base, integrated by tvsim,
// against conserved quantities (every sample) and an independent integration of Euler's
// equations with quaternion kinematics.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "engine/physics/bullet_plant.h"
#include "engine/physics/bullet_world.h"
#include "engine/spec/spec.h"

namespace tvsim {
namespace {

const Vec3 kMoments(10.0, 15.0, 20.0);  // [kg m^2]
const Vec3 kTumble(0.1, 2.0, 0.05);     // [rad/s] body axes, near the intermediate axis
const Vec3 kSpin(0.05, 0.02, 2.0);      // [rad/s] near the major axis: stable

SceneSpec body_scene(Integrator integ, const Mat3& inertia, const Vec3& w0, const Quat& q0) {
  SceneSpec s;
  s.physics.dt = 1e-3;
  s.physics.integrator = integ;
  s.physics.gravity = Vec3::Zero();
  MultibodySpec b;
  b.name = "body";
  b.fixed_base = false;
  b.base_inertial.mass = 3.0;
  b.base_inertial.inertia = inertia;
  b.base_pose.p = Vec3(1.0, -2.0, 0.5);
  b.base_pose.q = q0;
  b.base_linear_velocity = Vec3(0.1, 0.0, -0.2);
  b.base_angular_velocity = w0;
  s.bodies.push_back(b);
  return s;
}

// Independent reference: Euler's equations in principal axes and q' = 1/2 q (x) (0, w).
struct EulerRef {
  Vec3 w;
  Quat q;
  void rhs(const Vec3& w_, const Eigen::Vector4d& qv, Vec3& dw, Eigen::Vector4d& dq) const {
    const Vec3 Iw = kMoments.cwiseProduct(w_);
    dw = (-w_.cross(Iw)).cwiseQuotient(kMoments);
    const Quat qq(qv[0], qv[1], qv[2], qv[3]);
    const Quat d = qq * Quat(0.0, w_.x(), w_.y(), w_.z());
    dq = 0.5 * Eigen::Vector4d(d.w(), d.x(), d.y(), d.z());
  }
  void step(double h) {
    Eigen::Vector4d qv(q.w(), q.x(), q.y(), q.z());
    Vec3 k1w, k2w, k3w, k4w;
    Eigen::Vector4d k1q, k2q, k3q, k4q;
    rhs(w, qv, k1w, k1q);
    rhs(w + 0.5 * h * k1w, qv + 0.5 * h * k1q, k2w, k2q);
    rhs(w + 0.5 * h * k2w, qv + 0.5 * h * k2q, k3w, k3q);
    rhs(w + h * k3w, qv + h * k3q, k4w, k4q);
    w += h / 6 * (k1w + 2 * k2w + 2 * k3w + k4w);
    qv += h / 6 * (k1q + 2 * k2q + 2 * k3q + k4q);
    q = Quat(qv[0], qv[1], qv[2], qv[3]).normalized();
  }
};

double angle_deg(const Quat& a, const Quat& b) { return a.angularDistance(b) * 180.0 / M_PI; }

struct Drift {
  double L = 0, T = 0, att_deg = 0;
};

Drift run_body(Integrator integ, const Vec3& w0, double duration, double dt, int ref_sub) {
  const Quat q0 = Quat(Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized()));
  SceneSpec s = body_scene(integ, kMoments.asDiagonal(), w0, q0);
  auto world = make_bullet_world(s);
  auto& p = dynamic_cast<BulletPlant&>(*world->plant("body"));
  const Vec3 L0 = p.angular_momentum();
  VecX T0v;
  p.truth("kinetic", T0v);
  const double T0 = T0v[0] - 0.5 * 3.0 * (0.1 * 0.1 + 0.2 * 0.2);  // rotational part
  EulerRef ref{w0, q0};
  Drift d;
  const int n = int(std::lround(duration / dt));
  for (int k = 0; k < n; ++k) {
    world->step(dt);
    for (int j = 0; j < ref_sub; ++j) ref.step(dt / ref_sub);
    VecX Tv;
    p.truth("kinetic", Tv);
    const double T = Tv[0] - 0.5 * 3.0 * (0.1 * 0.1 + 0.2 * 0.2);
    d.L = std::max(d.L, (p.angular_momentum() - L0).norm() / L0.norm());
    d.T = std::max(d.T, std::abs(T - T0) / T0);
    d.att_deg = std::max(d.att_deg, angle_deg(p.base_pose().q, ref.q));
  }
  // The base translates uniformly (no force).
  EXPECT_LT((p.base_pose().p - (Vec3(1.0, -2.0, 0.5) + duration * Vec3(0.1, 0.0, -0.2))).norm(), 1e-9);
  return d;
}

TEST(RigidBodyBullet, TumbleConservesMomentumAndEnergyEverySampleOver100s) {
  const Drift d = run_body(Integrator::Rk4, kTumble, 100.0, 1e-3, 4);
  std::printf("[ measured ] tumble, rk4 dt=1ms, 100 s: |dL|/|L| = %.3g, |dT|/T = %.3g, attitude vs reference %.3g deg\n",
              d.L, d.T, d.att_deg);
  EXPECT_LT(d.L, 1e-8);  // target of issue 2 (MuJoCo's RK4: 1.2e-7)
  EXPECT_LT(d.T, 1e-8);
  // Attitude bound 1e-6 deg: 100 times tighter than MuJoCo's RK4 here (1e-4 deg). The
  // reference runs at 0.25 ms, so its own error is 1/256 of RK4's at 1 ms and the
  // difference measures tvsim's error; the order test below checks that it is RK4's own.
  EXPECT_LT(d.att_deg, 1e-6);
}

TEST(RigidBodyBullet, AttitudeErrorIsFourthOrder) {
  const Drift d1 = run_body(Integrator::Rk4, kTumble, 20.0, 2e-3, 8);
  const Drift d2 = run_body(Integrator::Rk4, kTumble, 20.0, 1e-3, 4);
  std::printf("[ measured ] tumble attitude error over 20 s: %.3g deg at 2 ms, %.3g deg at 1 ms (ratio %.1f)\n",
              d1.att_deg, d2.att_deg, d1.att_deg / d2.att_deg);
  EXPECT_GT(d1.att_deg / d2.att_deg, 12.0);  // 16 for a 4th-order method
}

TEST(RigidBodyBullet, StableSpinConservesMomentumAndEnergy) {
  const Drift d = run_body(Integrator::Rk4, kSpin, 100.0, 1e-3, 4);
  std::printf("[ measured ] stable spin, rk4 dt=1ms, 100 s: |dL|/|L| = %.3g, |dT|/T = %.3g, attitude %.3g deg\n", d.L,
              d.T, d.att_deg);
  EXPECT_LT(d.L, 1e-8);
  EXPECT_LT(d.T, 1e-8);
  EXPECT_LT(d.att_deg, 1e-6);
}

TEST(RigidBodyBullet, Dopri5TumbleConservesMomentumAndEnergy) {
  const Drift d = run_body(Integrator::Dopri5, kTumble, 100.0, 1e-3, 4);
  std::printf("[ measured ] tumble, dopri5 rtol 1e-10, 100 s: |dL|/|L| = %.3g, |dT|/T = %.3g, attitude %.3g deg\n",
              d.L, d.T, d.att_deg);
  EXPECT_LT(d.L, 1e-8);
  EXPECT_LT(d.T, 1e-8);
  EXPECT_LT(d.att_deg, 1e-6);  // rtol 1e-10 keeps the attitude at least as close as RK4's
}

TEST(RigidBodyBullet, BulletSteppingDriftsOnTheTumble) {
  const Drift d = run_body(Integrator::Bullet, kTumble, 100.0, 1e-3, 1);
  std::printf("[ measured ] tumble, Bullet's own stepping dt=1ms, 100 s: |dL|/|L| = %.3g, |dT|/T = %.3g, attitude %.3g deg\n",
              d.L, d.T, d.att_deg);
  EXPECT_GT(d.L, 1e-4);  // first order: far worse than the accurate integrators
}

// A full (non-diagonal) inertia in the scene: the same body described in a frame S'
// rotated by R against its principal frame (I' = R I R^T, w' = R w, world_R_S' = world_R_B R^T)
// moves exactly like the diagonal one.
TEST(RigidBodyBullet, RotatedFullInertiaTensorGivesTheSameMotion) {
  const Quat q0 = Quat(Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized()));
  const Mat3 R = Eigen::AngleAxisd(0.7, Vec3(-1, 0.5, 2).normalized()).toRotationMatrix();
  auto wa = make_bullet_world(body_scene(Integrator::Rk4, kMoments.asDiagonal(), kTumble, q0));
  const Mat3 Irot = R * kMoments.asDiagonal() * R.transpose();
  auto wb = make_bullet_world(body_scene(Integrator::Rk4, Irot, R * kTumble, (q0 * Quat(R).conjugate()).normalized()));
  Plant& a = *wa->plant("body");
  Plant& b = *wb->plant("body");
  double worst_att = 0, worst_w = 0, worst_L = 0;
  for (int k = 0; k < 20000; ++k) {
    wa->step(1e-3);
    wb->step(1e-3);
    worst_att = std::max(worst_att, a.base_pose().q.angularDistance((b.base_pose().q * Quat(R)).normalized()));
    worst_w = std::max(worst_w, (R * a.base_angular_velocity() - b.base_angular_velocity()).norm());
    worst_L = std::max(worst_L, (a.angular_momentum() - b.angular_momentum()).norm());
  }
  std::printf("[ measured ] rotated inertia vs diagonal, 20 s tumble: attitude %.3g rad, rate %.3g rad/s, L %.3g\n",
              worst_att, worst_w, worst_L);
  // Both runs differ only by the round-off of the eigen-decomposition (1e-15) amplified by
  // the tumble's sensitivity over 20 s; 1e-9 leaves a factor 1e6.
  EXPECT_LT(worst_att, 1e-9);
  EXPECT_LT(worst_w, 1e-9);
  EXPECT_LT(worst_L, 1e-9 * 30.0);
  // The composite inertia reads back in the scene's (rotated) frame.
  EXPECT_LT((b.composite().inertia - Irot).norm(), 1e-12 * Irot.norm());
}

}  // namespace
}  // namespace tvsim
