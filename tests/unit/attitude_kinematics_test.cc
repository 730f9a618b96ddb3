// Attitude library (tvsim/attitude.h): conversions round-trip, kinematic matrices
// invert, their rates match finite differences, and every representation integrated with
// the same body-rate history lands on the quaternion's attitude.
#include "tvsim/attitude.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <random>

namespace tvsim {
namespace {

using namespace tvsim::attitude;

// Random attitude with rotation angle in [0, max_angle] about a uniformly random axis.
Quat random_quat(std::mt19937_64& rng, double max_angle) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, max_angle);
  Vec3 axis(n(rng), n(rng), n(rng));
  axis.normalize();
  return Quat(Eigen::AngleAxisd(u(rng), axis));
}

Vec3 random_vec(std::mt19937_64& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  return Vec3(u(rng), u(rng), u(rng));
}

double quat_distance(const Quat& a, const Quat& b) {  // sign-invariant
  return std::min((a.coeffs() - b.coeffs()).norm(), (a.coeffs() + b.coeffs()).norm());
}

TEST(Attitude, DcmOfQuaternionMatchesEigen) {
  std::mt19937_64 rng(1);
  for (int i = 0; i < 200; ++i) {
    const Quat q = random_quat(rng, std::numbers::pi);
    EXPECT_LT((dcm_from_quat(q) - q.toRotationMatrix()).cwiseAbs().maxCoeff(), 1e-15 * 8);
  }
}

TEST(Attitude, ConversionsRoundTripForRandomAttitudes) {
  std::mt19937_64 rng(2);
  // Round-off grows with |x| = tan(theta/2) for the Gibbs vector: keep theta <= 0.9 pi
  // (|x| <= 6.3) and use a relative tolerance of 1e-14 (|x|^2 + 1) on it.
  for (int i = 0; i < 500; ++i) {
    const Quat q = random_quat(rng, 0.9 * std::numbers::pi);
    const Vec3 x = gibbs_from_quat(q);
    const double gtol = 1e-14 * (1.0 + x.squaredNorm());
    EXPECT_LT(quat_distance(quat_from_gibbs(x), q), gtol);
    EXPECT_LT(quat_distance(quat_from_dcm(dcm_from_quat(q)), q), 1e-14);
    EXPECT_LT((gibbs_from_dcm(dcm_from_gibbs(x)) - x).norm(), gtol * x.norm() + 1e-15);
    EXPECT_LT((dcm_from_gibbs(x) - dcm_from_quat(q)).cwiseAbs().maxCoeff(), 1e-14);

    const Vec3 p = mrp_from_quat(q);
    EXPECT_LE(p.norm(), 1.0 + 1e-15);
    EXPECT_LT(quat_distance(quat_from_mrp(p), q), 1e-15 * 8);
    EXPECT_LT((dcm_from_mrp(mrp_shadow(p)) - dcm_from_quat(q)).cwiseAbs().maxCoeff(), 1e-13);
    EXPECT_LT((mrp_from_gibbs(x) - p).norm(), 1e-14);
    EXPECT_LT((gibbs_from_mrp(p) - x).norm(), gtol * x.norm() + 1e-15);
    EXPECT_LT((mrp_from_dcm(dcm_from_mrp(p)) - p).norm(), 1e-14);

    const Vec3 r = rotvec_from_quat(q);
    EXPECT_LT(quat_distance(quat_from_rotvec(r), q), 1e-14);
    EXPECT_NEAR(angle_between(q, quat_from_rotvec(r)), 0.0, 1e-14);  // atan2-based: no acos round-off
  }
  // Euler 3-2-1 away from gimbal lock (|theta| <= 80 degrees).
  std::uniform_real_distribution<double> ang(-std::numbers::pi, std::numbers::pi);
  std::uniform_real_distribution<double> pitch(-80.0 * std::numbers::pi / 180.0, 80.0 * std::numbers::pi / 180.0);
  for (int i = 0; i < 500; ++i) {
    const Vec3 e(ang(rng), pitch(rng), ang(rng));
    const Quat q = quat_from_euler321(e);
    EXPECT_LT((dcm_from_euler321(e) - dcm_from_quat(q)).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_LT((euler321_from_quat(q) - e).norm(), 1e-12);
    EXPECT_LT((euler321_from_dcm(dcm_from_euler321(e)) - e).norm(), 1e-12);
    if (std::abs(q.w()) > 0.05) {
      EXPECT_LT((euler321_from_gibbs(gibbs_from_euler321(e)) - e).norm(), 1e-11);
    }
    EXPECT_LT((euler321_from_mrp(mrp_from_euler321(e)) - e).norm(), 1e-12);
  }
  // The 3-2-1 sequence: yaw about z, then pitch about the new y, then roll about the new x.
  const Vec3 e(0.3, -0.4, 1.1);
  const Mat3 R = Eigen::AngleAxisd(e[2], Vec3::UnitZ()).toRotationMatrix() *
                 Eigen::AngleAxisd(e[1], Vec3::UnitY()).toRotationMatrix() *
                 Eigen::AngleAxisd(e[0], Vec3::UnitX()).toRotationMatrix();
  EXPECT_LT((dcm_from_euler321(e) - R).cwiseAbs().maxCoeff(), 1e-15 * 8);
}

TEST(Attitude, KinematicMatricesTimesTheirInversesAreIdentity) {
  std::mt19937_64 rng(3);
  for (int i = 0; i < 500; ++i) {
    const Quat q = random_quat(rng, 0.9 * std::numbers::pi);
    const Vec3 x = gibbs_from_quat(q);
    const Vec3 p = mrp_from_quat(q);
    const double gs = 1.0 + x.squaredNorm();  // the conditioning of J(x) grows like this
    EXPECT_LT((gibbs_kinematics(x) * gibbs_kinematics_inverse(x) - Mat3::Identity()).norm(), 1e-14 * gs);
    EXPECT_LT((gibbs_kinematics_inverse(x) * gibbs_kinematics(x) - Mat3::Identity()).norm(), 1e-14 * gs);
    EXPECT_LT((mrp_kinematics(p) * mrp_kinematics_inverse(p) - Mat3::Identity()).norm(), 1e-14);
    EXPECT_LT((mrp_kinematics(mrp_shadow(p)) * mrp_kinematics_inverse(mrp_shadow(p)) - Mat3::Identity()).norm(),
              1e-12);
    EXPECT_LT((quat_kinematics_inverse(q) * quat_kinematics(q) - Mat3::Identity()).norm(), 1e-14);
    const Vec3 e = euler321_from_quat(q);
    if (std::cos(e[1]) > 0.2) {
      EXPECT_LT((euler321_kinematics(e) * euler321_kinematics_inverse(e) - Mat3::Identity()).norm(), 1e-13);
    }
  }
}

TEST(Attitude, KinematicMatrixRatesMatchCentralDifferences) {
  std::mt19937_64 rng(4);
  // Along x(t) = x0 + xdot t the central difference (J(h) - J(-h)) / 2h has error
  // h^2/6 |J'''|; J is quadratic in x (Gibbs, MRP, linear for the quaternion), so the
  // truncation error is zero and only round-off eps |J| / h ~ 1e-16 / 1e-5 remains.
  const double h = 1e-5;
  for (int i = 0; i < 200; ++i) {
    const Quat q = random_quat(rng, 0.8 * std::numbers::pi);
    const Vec3 w = random_vec(rng, 1.0);
    const Vec3 x = gibbs_from_quat(q), xd = gibbs_kinematics(x) * w;
    const Mat3 fdg = (gibbs_kinematics(x + h * xd) - gibbs_kinematics(x - h * xd)) / (2 * h);
    EXPECT_LT((fdg - gibbs_kinematics_rate(x, xd)).norm(), 1e-9 * (1.0 + xd.norm()) * (1.0 + x.norm()));
    const Vec3 p = mrp_from_quat(q), pd = mrp_kinematics(p) * w;
    const Mat3 fdm = (mrp_kinematics(p + h * pd) - mrp_kinematics(p - h * pd)) / (2 * h);
    EXPECT_LT((fdm - mrp_kinematics_rate(p, pd)).norm(), 1e-10);
    const Vec4 qv = quat_to_wxyz(q), qd = quat_derivative(q, w);
    auto G = [](const Vec4& v) { return quat_kinematics(Quat(v[0], v[1], v[2], v[3])); };
    const Mat43 fdq = (G(qv + h * qd) - G(qv - h * qd)) / (2 * h);
    EXPECT_LT((fdq - quat_kinematics_rate(qd)).norm(), 1e-10);
  }
}

// ---------------------------------------------------------------- side-by-side integration

template <int N>
using VecN = Eigen::Matrix<double, N, 1>;

template <int N>
VecN<N> rk4(const std::function<VecN<N>(double, const VecN<N>&)>& f, double t, const VecN<N>& x, double h) {
  const VecN<N> k1 = f(t, x), k2 = f(t + h / 2, x + h / 2 * k1), k3 = f(t + h / 2, x + h / 2 * k2),
                k4 = f(t + h, x + h * k3);
  return x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
}

struct SideBySide {
  double err_gibbs = 0, err_mrp = 0, err_euler = 0;  // worst angle to the quaternion [rad]
  int mrp_switches = 0;
};

SideBySide integrate_side_by_side(const std::function<Vec3(double)>& w, const Quat& q0, double T, double h,
                                  bool with_gibbs_and_euler) {
  VecN<4> q = quat_to_wxyz(q0);
  Vec3 x = gibbs_from_quat(q0), p = mrp_from_quat(q0), e = euler321_from_quat(q0);
  SideBySide r;
  const long n = std::lround(T / h);
  for (long k = 0; k < n; ++k) {
    const double t = k * h;
    q = rk4<4>([&](double s, const VecN<4>& v) { return VecN<4>(quat_derivative(Quat(v[0], v[1], v[2], v[3]), w(s))); },
               t, q, h);
    q.normalize();
    p = rk4<3>([&](double s, const Vec3& v) { return Vec3(mrp_kinematics(v) * w(s)); }, t, p, h);
    if (p.squaredNorm() > 1.0) {
      p = mrp_shadow(p);
      ++r.mrp_switches;
    }
    const Quat qq(q[0], q[1], q[2], q[3]);
    r.err_mrp = std::max(r.err_mrp, angle_between(qq, quat_from_mrp(p)));
    if (with_gibbs_and_euler) {
      x = rk4<3>([&](double s, const Vec3& v) { return Vec3(gibbs_kinematics(v) * w(s)); }, t, x, h);
      e = rk4<3>([&](double s, const Vec3& v) { return Vec3(euler321_kinematics(v) * w(s)); }, t, e, h);
      r.err_gibbs = std::max(r.err_gibbs, angle_between(qq, quat_from_gibbs(x)));
      r.err_euler = std::max(r.err_euler, angle_between(qq, quat_from_euler321(e)));
    }
  }
  return r;
}

TEST(Attitude, EveryRepresentationIntegratedSideBySideAgreesWithTheQuaternion) {
  // A tumbling history that stays below theta = 2.2 rad (Gibbs) and |pitch| < 60 deg (Euler).
  auto w = [](double t) {
    return Vec3(0.3 * std::sin(0.7 * t), 0.2 * std::cos(0.5 * t) + 0.05, -0.25 * std::sin(0.9 * t + 0.3));
  };
  const Quat q0 = quat_from_euler321(Vec3(0.2, -0.1, 0.4));
  // RK4's global error is O(h^4): 20 s at h = 1 ms gives ~1e-13 per representation, at
  // h = 10 ms ~1e-9. The bound is 1e-10 at 1 ms (round-off over 2e4 steps ~1e-12 plus
  // the truncation), and the error must fall by ~2^4 when h halves (checked >= 8).
  const SideBySide a = integrate_side_by_side(w, q0, 20.0, 1e-3, true);
  EXPECT_LT(a.err_gibbs, 1e-10);
  EXPECT_LT(a.err_mrp, 1e-10);
  EXPECT_LT(a.err_euler, 1e-10);
  const SideBySide c = integrate_side_by_side(w, q0, 20.0, 2e-2, true);
  const SideBySide d = integrate_side_by_side(w, q0, 20.0, 1e-2, true);
  EXPECT_GT(c.err_gibbs / d.err_gibbs, 8.0);
  EXPECT_GT(c.err_mrp / d.err_mrp, 8.0);
  EXPECT_GT(c.err_euler / d.err_euler, 8.0);
  std::printf("side by side, 20 s at 1 ms: max angle to quaternion gibbs %.2e mrp %.2e euler321 %.2e rad\n",
              a.err_gibbs, a.err_mrp, a.err_euler);
}

TEST(Attitude, MrpWithShadowSwitchingFollowsALargeSlew) {
  // 1.3 rad/s for 15 s about a wobbling axis: about 3 full turns, past the Gibbs
  // singularity (pi) and the MRP one (2 pi) several times; the shadow switch keeps |p| <= 1.
  auto w = [](double t) { return Vec3(1.2, 0.3 * std::sin(0.4 * t), 0.4 * std::cos(0.3 * t)); };
  const SideBySide a = integrate_side_by_side(w, Quat::Identity(), 15.0, 1e-3, false);
  EXPECT_GE(a.mrp_switches, 3);
  EXPECT_LT(a.err_mrp, 1e-10);
}

}  // namespace
}  // namespace tvsim
