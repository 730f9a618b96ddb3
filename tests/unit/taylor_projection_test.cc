// The smooth projection (seed 001 eqs. 12-14) and the sampled taylor_adaptive controller:
// every estimate stays inside its set P(k) <= 1 (hence |k_j - rho_j| <= sigma_j (1+eps)^(1/q)),
// and the projection never adds to the Lyapunov function.
#include <gtest/gtest.h>

#include <random>

#include "controllers/manipulator/projection.h"
#include "controllers/manipulator/taylor_adaptive.h"
#include "tests/unit/analytic_loop.h"

namespace tvsim {
namespace {

// Property (14) of the seed, in the gain-weighted form of projection.h, at random points:
// (k - k_true)^T G^-1 (Proj(k, y) - y) <= 0 for every k_true inside P <= 0, and on P >= 1
// the projected rate does not point outward (dP^T Proj <= 0). Exact algebra: tolerance is
// round-off of O(1) numbers.
TEST(SmoothProjection, NeverHelpsTheErrorGrowAndNeverPointsOutward) {
  std::mt19937 gen(3);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const VecX rho = (VecX(3) << 1.0, -2.0, 0.5).finished(), sigma = (VecX(3) << 0.5, 2.0, 1.0).finished();
  const SmoothProjection P(rho, sigma, 4.0, 0.2);
  int active = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    VecX k(3), kt(3), y(3), G(3);
    for (int j = 0; j < 3; ++j) {
      k[j] = rho[j] + 1.1 * sigma[j] * U(gen);
      kt[j] = rho[j] + 0.8 * sigma[j] * U(gen);
      y[j] = U(gen);
      G[j] = std::exp(3.0 * U(gen));
    }
    if (P.P(kt) > 0.0) continue;  // the truth must lie where P <= 0
    const VecX pr = P.apply(k, y, G);
    if ((pr - y).norm() > 0.0) ++active;
    EXPECT_LE((k - kt).dot((pr - y).cwiseQuotient(G)), 1e-12);
    if (P.P(k) >= 1.0) {
      EXPECT_LE(P.gradient(k).dot(pr), 1e-12);
    }
  }
  EXPECT_GT(active, 100);  // the projection did act in many trials
}

// Why the correction is weighted by the gain (projection.h): for a block of several
// parameters with unequal gains, the unweighted correction y - P dP dP^T y / |dP|^2 (the
// seed's eq. 13 with G = I) breaks the Lyapunov property at some points, while the
// weighted one never does (same points, same tolerance as above). For a scalar block the
// two are the same formula.
TEST(SmoothProjection, UnweightedCorrectionBreaksTheLyapunovPropertyForUnequalGains) {
  std::mt19937 gen(4);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const VecX rho = (VecX(3) << 3.0, 0.4, 0.3).finished(), sigma = (VecX(3) << 1.0, 0.2, 0.2).finished();
  const SmoothProjection P(rho, sigma, 2.0, 0.5);
  int weighted_bad = 0, unweighted_bad = 0, active = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    VecX k(3), kt(3), y(3), G(3);
    for (int j = 0; j < 3; ++j) {
      k[j] = rho[j] + 1.2 * sigma[j] * U(gen);
      kt[j] = rho[j] + 0.6 * sigma[j] * U(gen);
      y[j] = U(gen);
      G[j] = std::pow(10.0, 2.0 * U(gen));  // 0.01 .. 100
    }
    if (P.P(kt) > 0.0 || P.P(k) <= 0.0 || P.gradient(k).dot(y) <= 0.0) continue;
    ++active;
    const VecX w = P.apply(k, y, G), u = P.apply(k, y, VecX::Ones(3));
    if ((k - kt).dot((w - y).cwiseQuotient(G)) > 1e-12) ++weighted_bad;
    if ((k - kt).dot((u - y).cwiseQuotient(G)) > 1e-12) ++unweighted_bad;
    // scalar gain: the two coincide
    const VecX g1 = VecX::Constant(3, G[0]);
    EXPECT_LT((P.apply(k, y, g1) - u).cwiseAbs().maxCoeff(), 1e-12);
  }
  std::printf("projection active at %d points: Lyapunov property broken by the weighted form at %d, by the "
              "unweighted form at %d\n", active, weighted_bad, unweighted_bad);
  EXPECT_GT(active, 1000);
  EXPECT_EQ(weighted_bad, 0);
  EXPECT_GT(unweighted_bad, 10);
}

// Continuous-time invariance: following Proj(k, y) with a rate that always pushes outward,
// integrated finely, the estimate stays in P <= 1 (to the integration error) and contain()
// puts any point outside back on P = 1.
TEST(SmoothProjection, KeepsEstimateInsideUnderOutwardPush) {
  const SmoothProjection P((VecX(2) << 0.0, 0.0).finished(), (VecX(2) << 1.0, 3.0).finished(), 2.0, 0.1);
  VecX k = VecX::Zero(2), y = (VecX(2) << 5.0, 4.0).finished(), G = VecX::Ones(2);
  double worst = -1e9;
  for (int i = 0; i < 20000; ++i) {
    k += 1e-4 * P.apply(k, y, G);
    worst = std::max(worst, P.P(k));
  }
  EXPECT_LE(worst, 1.0 + 1e-3);  // explicit Euler at 1e-4 s against a rate of |y| ~ 6
  EXPECT_GT(worst, 0.9);         // it did reach the boundary layer
  VecX far = (VecX(2) << 10.0, -10.0).finished();
  P.contain(far);
  EXPECT_NEAR(P.P(far), 1.0, 1e-12);
}

// The sampled controller on the seed's single link with boxes that bind (d reaches 120 N m,
// lhat_0's box is +-60): at every update every block satisfies P <= 1 (to round-off, by
// contain()) and so each component is within sigma (1 + eps)^(1/q) of rho.
TEST(TaylorAdaptive, ProjectionKeepsEveryEstimateInsideItsBox) {
  auto plant = testing::make_model("single_link", {}, "link");
  auto pm = testing::make_params(
      "controller", {{"model", "single_link"}, {"fv", "0.01"}, {"fc", "3"}, {"Kv", "100"}, {"Lambda", "20"},
                     {"p", "2"}, {"r", "2"}, {"T", "0.002"}, {"gamma", "100 1e4"}, {"gamma_d", "1e5 1e7"},
                     {"K1", "0.002"}, {"K2", "1.9"}, {"K3", "0.085"}, {"robustness", "eq28"}, {"khat0_rho", "3"}, {"khat0_sigma", "0.5"},
                     {"khat1_sigma", "5"}, {"lhat0_sigma", "60"}, {"lhat1_sigma", "300"}, {"proj_q", "4"},
                     {"proj_eps", "0.1"}, {"amplitude", "0.5"}, {"frequency", "0.5"}});
  testing::Loop loop(std::move(plant), "taylor_adaptive", std::move(pm), 1e-4, 1e-3, 3.0);
  auto& ctl = dynamic_cast<TaylorAdaptiveController&>(*loop.controller);
  const auto& law = ctl.law();
  double worst_P = -1e9, worst_ratio = 0.0;
  int binding = 0;
  loop.run([&](double) {
    const VecX& th = ctl.theta();
    for (int i = 0; i < 2; ++i) {
      const SmoothProjection& P = law.settings().proj_k[size_t(i)];
      const VecX k = th.segment(law.k_offset(i), 1);
      worst_P = std::max(worst_P, P.P(k));
      worst_ratio = std::max(worst_ratio, ((k - P.rho()).cwiseAbs().cwiseQuotient(P.sigma())).maxCoeff());
    }
    for (int j = 0; j < 2; ++j) {
      const SmoothProjection& P = law.settings().proj_l[size_t(j)];
      const VecX l = th.segment(law.l_offset(j), 1);
      if (P.P(l) > 0.5) ++binding;
      worst_P = std::max(worst_P, P.P(l));
      worst_ratio = std::max(worst_ratio, ((l - P.rho()).cwiseAbs().cwiseQuotient(P.sigma())).maxCoeff());
    }
  });
  std::printf("projection: worst P %.12f, worst |k - rho|/sigma %.6f (bound %.6f), samples near the boundary %d\n",
              worst_P, worst_ratio, std::pow(1.1, 0.25), binding);
  EXPECT_LE(worst_P, 1.0 + 1e-12);
  EXPECT_LE(worst_ratio, std::pow(1.1, 0.25) + 1e-12);
  EXPECT_GT(binding, 100);  // the boxes did bind
}

// The multi-parameter case in the sampled controller: the two_link_payload model (3
// parameters in one block) on the analytic two-link arm, with unequal gains per parameter
// (khat0_gamma = 20 0.2 2) and a box that binds (p1 is started at 2.3 against the box
// 3 +- 0.8). At every update the block stays in P <= 1, i.e. inside the box.
TEST(TaylorAdaptive, ProjectionKeepsAMultiParameterBlockInsideItsBox) {
  auto plant = testing::make_model("two_link", {{"fv", "0.1 0.05"}, {"q0", "0.3 -0.5"}, {"qd0", "0 1"}});
  auto pm = testing::make_params(
      "controller", {{"model", "two_link_payload"}, {"fv", "0.1 0.05"}, {"Kv", "10"}, {"Lambda", "5"}, {"p", "1"},
                     {"r", "1"}, {"T", "0.001"}, {"khat0_gamma", "20 0.2 2"}, {"gamma_d", "100"},
                     {"khat0", "2.3 0.5 0.15"}, {"khat0_rho", "3 0.45 0.3"}, {"khat0_sigma", "0.8 0.15 0.2"},
                     {"proj_q", "2"}, {"proj_eps", "0.5"}, {"amplitude", "0.5 0.8"}, {"frequency", "0.5 0.3"}});
  testing::Loop loop(std::move(plant), "taylor_adaptive", std::move(pm), 1e-4, 1e-3, 4.0);
  auto& ctl = dynamic_cast<TaylorAdaptiveController&>(*loop.controller);
  const SmoothProjection& P = ctl.law().settings().proj_k[0];
  double worst_P = -1e9, worst_ratio = 0.0;
  int near = 0;
  loop.run([&](double) {
    const VecX k = ctl.theta().head(3);
    worst_P = std::max(worst_P, P.P(k));
    if (P.P(k) > 0.5) ++near;
    worst_ratio = std::max(worst_ratio, ((k - P.rho()).cwiseAbs().cwiseQuotient(P.sigma())).maxCoeff());
  });
  std::printf("3-parameter block: worst P %.12f, worst |k - rho|/sigma %.6f (bound %.6f), updates with P > 0.5: %d\n",
              worst_P, worst_ratio, std::sqrt(1.5), near);
  EXPECT_LE(worst_P, 1.0 + 1e-12);
  EXPECT_LE(worst_ratio, std::sqrt(1.5) + 1e-12);
  EXPECT_GT(near, 100);  // the box did bind
}

}  // namespace
}  // namespace tvsim
