// The IMU (engine/physics/effectors/imu.h): the Allan deviation of long static runs
// against the closed forms of its noise terms (angle random walk, Gauss-Markov bias
// instability, rate random walk, velocity random walk), the accelerometer's specific force
// against closed forms (a spinning hub's centripetal acceleration seen off the axis,
// gravity on a fixed base), each instrument at its own rate, seeded streams.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "engine/physics/effectors/imu.h"
#include "tests/analytic/spacecraft_helpers.h"

namespace tvsim {
namespace {

using test::element;
using test::hub_scene;
using test::Params;
using test::plant_of;

// Overlapping Allan deviation of samples y (period T) at clusters of m samples.
double adev(const std::vector<double>& y, long m) {
  const long n = long(y.size());
  std::vector<double> S(size_t(n + 1), 0.0);
  for (long i = 0; i < n; ++i) S[size_t(i + 1)] = S[size_t(i)] + y[size_t(i)];
  double sum = 0.0;
  long count = 0;
  for (long k = 0; k + 2 * m <= n; ++k) {
    const double d = (S[size_t(k + 2 * m)] - 2.0 * S[size_t(k + m)] + S[size_t(k)]) / double(m);
    sum += d * d;
    ++count;
  }
  return std::sqrt(sum / (2.0 * double(count)));
}

// A static hub (no gravity) with an IMU sampled at every step: the x axis of the gyro
// (or accelerometer) over `seconds`.
std::vector<double> static_run(Params imu, double dt, double seconds, bool accel, std::uint64_t seed = 11) {
  SceneSpec s = hub_scene(20, Vec3(1, 1, 1).asDiagonal(), dt);
  s.physics.seed = seed;
  s.elements.push_back(element("imu", "imu", imu));
  auto w = make_bullet_world(s);
  BulletPlant& p = plant_of(*w);
  std::vector<double> y;
  const long n = std::lround(seconds / dt);
  y.reserve(size_t(n));
  VecX v;
  for (long k = 0; k < n; ++k) {
    w->step(dt);
    p.truth(accel ? "imu.imu.f" : "imu.imu.w", v);
    if (!(accel && k == 0)) y.push_back(v[0]);  // the accelerometer's first sample is after one interval
  }
  return y;
}

// Angle random walk N: Allan variance N^2 / tau (a white rate noise of variance N^2 / T per
// sample), over three decades of tau.
TEST(Imu, AllanDeviationOfTheGyroMatchesItsAngleRandomWalk) {
  const double dt = 0.01, N = 2e-4;
  const std::vector<double> y = static_run({{"gyro_arw", "2e-4"}}, dt, 1000.0, false);
  for (long m : {1L, 10L, 100L, 1000L}) {
    const double tau = m * dt, expect = N / std::sqrt(tau), got = adev(y, m);
    std::printf("ARW: tau = %7.2f s  adev %.4e  model %.4e  ratio %.4f\n", tau, got, expect, got / expect);
    EXPECT_NEAR(got / expect, 1.0, 0.10) << "tau = " << tau;
  }
}

// Bias instability as a first-order Gauss-Markov bias of correlation time Tc: Allan
// variance 2 s^2 Tc / tau (1 - Tc / (2 tau) (3 - 4 e^-x + e^-2x)), x = tau / Tc, whose square
// root peaks at the given bias instability at tau = 1.89 Tc.
TEST(Imu, AllanDeviationOfTheGyroMatchesItsBiasInstability) {
  // 4000 bias correlation times: the estimate at tau = 8 Tc scatters by about 5 % between seeds.
  const double dt = 0.02, B = 3e-5, Tc = 1.0, s = B / kGaussMarkovAdevPeak;
  const std::vector<double> y = static_run({{"gyro_bias_instability", "3e-5"}, {"gyro_bias_time", "1"}, {"gyro_rate", "50"}},
                                           dt, 4000.0, false);
  double peak = 0.0;
  for (double tau : {0.2, 0.5, 1.8926 * Tc, 4.0, 8.0}) {
    const long m = std::lround(tau / dt);
    const double x = tau / Tc;
    const double avar = 2.0 * s * s * Tc / tau * (1.0 - (3.0 - 4.0 * std::exp(-x) + std::exp(-2.0 * x)) / (2.0 * x));
    const double expect = std::sqrt(avar), got = adev(y, m);
    peak = std::max(peak, got);
    std::printf("bias instability: tau = %6.2f s  adev %.4e  model %.4e  ratio %.4f\n", tau, got, expect, got / expect);
    EXPECT_NEAR(got / expect, 1.0, 0.10) << "tau = " << tau;
  }
  EXPECT_NEAR(peak / B, 1.0, 0.10);  // the datasheet's number: the minimum of the curve a flicker floor would have
}

// Rate random walk K: Allan variance K^2 tau / 3.
TEST(Imu, AllanDeviationOfTheGyroMatchesItsRateRandomWalk) {
  const double dt = 0.02, K = 1e-5;
  const std::vector<double> y = static_run({{"gyro_rrw", "1e-5"}, {"gyro_rate", "50"}}, dt, 4000.0, false);
  for (double tau : {1.0, 4.0, 16.0, 40.0}) {
    const long m = std::lround(tau / dt);
    const double expect = K * std::sqrt(tau / 3.0), got = adev(y, m);
    std::printf("RRW: tau = %6.2f s  adev %.4e  model %.4e  ratio %.4f\n", tau, got, expect, got / expect);
    EXPECT_NEAR(got / expect, 1.0, 0.10) << "tau = " << tau;
  }
}

// The accelerometer's bias and velocity random walk: the mean of a static run is the bias,
// its Allan deviation VRW / sqrt(tau).
TEST(Imu, AccelerometerBiasAndNoiseMatchTheirParameters) {
  const double dt = 0.01, vrw = 3e-3, bias = 0.02;
  const std::vector<double> y = static_run({{"accel_noise", "3e-3"}, {"accel_bias", "0.02 -0.01 0"}}, dt, 500.0, true);
  double mean = 0.0;
  for (double v : y) mean += v;
  mean /= double(y.size());
  const double sigma = vrw / std::sqrt(dt);
  EXPECT_NEAR(mean, bias, 4.0 * sigma / std::sqrt(double(y.size())));
  for (long m : {1L, 10L, 100L, 1000L}) {
    const double tau = m * dt, expect = vrw / std::sqrt(tau), got = adev(y, m);
    std::printf("VRW: tau = %6.2f s  adev %.4e  model %.4e  ratio %.4f\n", tau, got, expect, got / expect);
    EXPECT_NEAR(got / expect, 1.0, 0.10) << "tau = " << tau;
  }
}

// A hub spinning at w about its principal axis z; an IMU at r off the axis (sensor axes
// turned by yaw psi) reads the gyro w in its axes and the specific force averaged over its
// interval T: f_S = R_S^T (I - Rz(-w T)) (w x r) / T in body axes, which tends to the
// centripetal -w^2 r_perp. No noise: to round-off.
TEST(Imu, AccelerometerReadsTheLeverArmsCentripetalAcceleration) {
  const double w = 2.0, psi = 0.5, T = 0.04;
  SceneSpec s = hub_scene(20, Vec3(3, 4, 5).asDiagonal(), 0.01, Vec3(0, 0, w));
  s.elements.push_back(element("imu", "imu", {{"pos", "0.3 0.1 0.2"}, {"rpy", "0 0 0.5"}, {"accel_rate", "25"}}));
  auto world = make_bullet_world(s);
  BulletPlant& p = plant_of(*world);
  const Vec3 r(0.3, 0.1, 0.2), wv(0, 0, w);
  const Mat3 Rs = Eigen::AngleAxisd(psi, Vec3::UnitZ()).toRotationMatrix();
  const Mat3 Rback = Eigen::AngleAxisd(-w * T, Vec3::UnitZ()).toRotationMatrix();
  const Vec3 f_expect = Rs.transpose() * ((Mat3::Identity() - Rback) * wv.cross(r) / T);
  double worst_f = 0.0, worst_w = 0.0;
  for (int k = 1; k <= 400; ++k) {
    world->step(0.01);
    VecX f, g;
    p.truth("imu.imu.f", f);
    p.truth("imu.imu.w", g);
    worst_w = std::max(worst_w, (Vec3(g) - Rs.transpose() * wv).norm());
    if (k >= 4) worst_f = std::max(worst_f, (Vec3(f) - f_expect).norm());
  }
  EXPECT_LT(worst_w, 1e-13);
  EXPECT_LT(worst_f, 1e-10 * f_expect.norm());
  // and the interval average is close to the centripetal acceleration itself
  EXPECT_NEAR(f_expect.norm(), w * w * std::hypot(0.3, 0.1), 1e-3 * w * w * 0.32);
}

// On a fixed base in gravity the accelerometer reads -g in its axes.
TEST(Imu, AccelerometerOnAFixedBaseReadsMinusGravity) {
  SceneSpec s;
  s.file = "test.xml";
  s.physics.dt = 0.01;
  s.physics.integrator = Integrator::Rk4;
  MultibodySpec mb;
  mb.name = "sc";
  mb.fixed_base = true;
  mb.base_inertial.mass = 1;
  mb.base_inertial.inertia = Mat3::Identity();
  mb.base_pose.q = Quat(Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized()));
  s.bodies.push_back(mb);
  s.elements.push_back(element("imu", "imu", {{"rpy", "0.1 0.2 0.3"}}));
  auto world = make_bullet_world(s);
  BulletPlant& p = plant_of(*world);
  for (int k = 0; k < 10; ++k) world->step(0.01);
  const Mat3 Rs = (mb.base_pose.q * Quat(Eigen::AngleAxisd(0.3, Vec3::UnitZ()) * Eigen::AngleAxisd(0.2, Vec3::UnitY()) *
                                          Eigen::AngleAxisd(0.1, Vec3::UnitX()))).toRotationMatrix();
  VecX f;
  p.truth("imu.imu.f", f);
  EXPECT_LT((Vec3(f) - Rs.transpose() * -s.physics.gravity).norm(), 1e-12);
}

// The gyro at 100 Hz and the accelerometer at 25 Hz over dt = 10 ms: their outputs change
// at their own samples only; the streams are seeded by the scene's seed and the IMU's name.
TEST(Imu, EachInstrumentSamplesAtItsOwnRateFromItsOwnStream) {
  auto run = [](std::uint64_t seed, bool second_imu) {
    SceneSpec s = hub_scene(20, Vec3(1, 1, 1).asDiagonal(), 0.01);
    s.physics.seed = seed;
    if (second_imu) s.elements.push_back(element("imu", "other", {{"gyro_arw", "1e-3"}}));
    s.elements.push_back(element("imu", "imu", {{"gyro_arw", "1e-3"}, {"accel_noise", "1e-3"}, {"gyro_rate", "100"},
                                                {"accel_rate", "25"}}));
    auto w = make_bullet_world(s);
    BulletPlant& p = plant_of(*w);
    std::vector<double> g, a;
    VecX v;
    for (int k = 0; k < 100; ++k) {
      w->step(0.01);
      p.truth("imu.imu.w", v);
      g.push_back(v[0]);
      p.truth("imu.imu.f", v);
      a.push_back(v[0]);
    }
    return std::make_pair(g, a);
  };
  const auto [g, a] = run(5, false);
  int g_changes = 0, a_changes = 0;
  for (size_t k = 1; k < g.size(); ++k) { g_changes += g[k] != g[k - 1]; a_changes += a[k] != a[k - 1]; }
  EXPECT_EQ(g_changes, 99);
  EXPECT_EQ(a_changes, 25);  // at 0.04, 0.08, ..., 1 s (the sample at 0 only starts the interval)
  EXPECT_EQ(run(5, true), run(5, false));   // another IMU draws from its own streams
  EXPECT_NE(run(6, false).first, g);        // another seed, other noise
}

}  // namespace
}  // namespace tvsim
