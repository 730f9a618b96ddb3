// The free functions of engine/physics/mass_state.h against closed forms: a dumbbell of
// two equal bodies at +-r on x (parallel-axis theorem), one body with rotated principal
// axes, the dumbbell spinning about z (momentum, energy, inertia rate).
#include <gtest/gtest.h>

#include <cmath>

#include "engine/physics/mass_state.h"

using namespace tvsim;

namespace {

constexpr double kM = 2.0, kR = 0.5, kA = 0.1, kB = 0.2, kC = 0.25;  // [kg], [m], principal moments [kg m^2]

// The dumbbell with its centre at s, turned by angle th about z and spinning at W [rad/s] about z.
TreeKinematics dumbbell(const Vec3& s, double th, double W) {
  TreeKinematics k;
  k.resize(2);
  const Mat3 R = Eigen::AngleAxisd(th, Vec3::UnitZ()).toRotationMatrix();
  const Vec3 u = R * Vec3::UnitX();
  for (int b = 0; b < 2; ++b) {
    const double sign = b == 0 ? 1.0 : -1.0;
    k.R[size_t(b)] = R;
    k.p[size_t(b)] = s + sign * kR * u;
    k.w[size_t(b)] = W * Vec3::UnitZ();
    k.v[size_t(b)] = (W * Vec3::UnitZ()).cross(sign * kR * u);
  }
  return k;
}

const std::vector<BodyMass> kDumbbell = {{kM, Vec3(kA, kB, kC)}, {kM, Vec3(kA, kB, kC)}};

}  // namespace

TEST(MassState, CompositeOfADumbbellIsTheParallelAxisSum) {
  const Vec3 s(0.3, -1.0, 2.0);
  const MassProperties c = composite_world(kDumbbell, dumbbell(s, 0.0, 0.0));
  EXPECT_DOUBLE_EQ(c.mass, 2 * kM);
  EXPECT_LT((c.com - s).norm(), 1e-15);
  const Mat3 expect = Vec3(2 * kA, 2 * kB + 2 * kM * kR * kR, 2 * kC + 2 * kM * kR * kR).asDiagonal();
  EXPECT_LT((c.inertia - expect).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(MassState, RotatedPrincipalAxesGiveTheRotatedTensor) {
  const double th = 0.5, cs = std::cos(th), sn = std::sin(th);
  TreeKinematics k;
  k.resize(1);
  k.R[0] = Eigen::AngleAxisd(th, Vec3::UnitZ()).toRotationMatrix();
  k.p[0] = Vec3(1, 2, 3);
  k.v[0] = k.w[0] = Vec3::Zero();
  const MassProperties c = composite_world({{kM, Vec3(kA, kB, kC)}}, k);
  // R diag(a, b, c) R^T with R a rotation by th about z, written out.
  Mat3 expect;
  expect << kA * cs * cs + kB * sn * sn, (kA - kB) * cs * sn, 0, (kA - kB) * cs * sn, kA * sn * sn + kB * cs * cs, 0, 0,
      0, kC;
  EXPECT_LT((c.inertia - expect).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((c.com - k.p[0]).norm(), 1e-15);
}

TEST(MassState, SpinningDumbbellMomentumAndEnergy) {
  const double W = 1.7;
  const Vec3 s(0.3, -1.0, 2.0);
  const TreeKinematics k = dumbbell(s, 0.4, W);
  const double Izz = 2 * kC + 2 * kM * kR * kR;
  EXPECT_LT(linear_momentum(kDumbbell, k).norm(), 1e-15);
  EXPECT_LT((angular_momentum(kDumbbell, k, s) - Izz * W * Vec3::UnitZ()).norm(), 1e-14);
  // With no linear momentum the angular momentum is the same about every point.
  EXPECT_LT((angular_momentum(kDumbbell, k, Vec3(5, 6, 7)) - Izz * W * Vec3::UnitZ()).norm(), 1e-13);
  EXPECT_NEAR(kinetic_energy(kDumbbell, k), 0.5 * Izz * W * W, 1e-14);
}

TEST(MassState, LinearMomentumAndItsMomentAboutAPoint) {
  // The dumbbell translating at V, not spinning: P = M V, H_a = (c - a) x M V.
  TreeKinematics k = dumbbell(Vec3(1, 0, 0), 0.0, 0.0);
  const Vec3 V(0.2, -0.3, 0.5);
  for (auto& v : k.v) v = V;
  EXPECT_LT((linear_momentum(kDumbbell, k) - 2 * kM * V).norm(), 1e-15);
  const Vec3 a(0, 2, -1);
  EXPECT_LT((angular_momentum(kDumbbell, k, a) - (Vec3(1, 0, 0) - a).cross(2 * kM * V)).norm(), 1e-14);
  EXPECT_NEAR(kinetic_energy(kDumbbell, k), 0.5 * 2 * kM * V.squaredNorm(), 1e-15);
}

TEST(MassState, InertiaRateOfTheSpinningDumbbell) {
  // I(th) = Rz(th) I(0) Rz(th)^T with I(0) diagonal: dI/dt at th = 0 has only xy = yx =
  // W (Ixx(0) - Iyy(0)), the rest zero.
  const double W = 0.9;
  const Mat3 rate = composite_inertia_rate_world(kDumbbell, dumbbell(Vec3(0.1, 0.2, 0.3), 0.0, W));
  const double Ixx = 2 * kA, Iyy = 2 * kB + 2 * kM * kR * kR;
  Mat3 expect = Mat3::Zero();
  expect(0, 1) = expect(1, 0) = W * (Ixx - Iyy);
  EXPECT_LT((rate - expect).cwiseAbs().maxCoeff(), 1e-14);
  // And a second way: central differences of the composite along the motion.
  const double h = 1e-5;
  const Mat3 fd = (composite_world(kDumbbell, dumbbell(Vec3(0.1, 0.2, 0.3), W * h, W)).inertia -
                   composite_world(kDumbbell, dumbbell(Vec3(0.1, 0.2, 0.3), -W * h, W)).inertia) / (2 * h);
  EXPECT_LT((rate - fd).cwiseAbs().maxCoeff(), 1e-8);
}
