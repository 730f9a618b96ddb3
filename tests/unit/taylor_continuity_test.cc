// Re-basing at a reset (taylor_law.h): the estimated phi(t), d(t) (and their derivatives)
// are continuous across every reset, to round-off.
#include <gtest/gtest.h>

#include <random>

#include "controllers/manipulator/taylor_adaptive.h"
#include "tests/unit/analytic_loop.h"

namespace tvsim {
namespace {

TaylorSettings settings(int p, int r, int m, int n) {
  TaylorSettings s;
  s.p = p;
  s.r = r;
  s.T = 0.002;
  s.Kv = VecX::Ones(n);
  s.Lambda = VecX::Ones(n);
  for (int i = 0; i < p; ++i) s.gamma_k.push_back(VecX::Ones(m));
  for (int j = 0; j < r; ++j) s.gamma_l.push_back(VecX::Ones(n));
  return s;
}

// The Taylor shift against direct evaluation: for random estimates with p = 5, r = 4, the
// re-based polynomials evaluated at s equal the old ones at s + T, values and rates; and
// two shifts compose into one. Coefficients O(100), s and T O(1e-2): round-off ~1e-13.
TEST(TaylorRebase, ShiftIsExactAndComposes) {
  TaylorAdaptiveLaw law(std::make_shared<TwoLinkPayloadRegressor>(VecX::Zero(2), VecX::Zero(2)), settings(5, 4, 3, 2));
  std::mt19937 gen(5);
  std::uniform_real_distribution<double> U(-100.0, 100.0);
  for (int trial = 0; trial < 50; ++trial) {
    VecX th(law.theta_size());
    for (Eigen::Index k = 0; k < th.size(); ++k) th[k] = U(gen);
    const double T = 0.01 * (1.0 + 0.01 * U(gen)), s = 0.003;
    VecX shifted = th;
    law.rebase(shifted, T);
    EXPECT_LT((law.phi_hat(s + T, th) - law.phi_hat(s, shifted)).cwiseAbs().maxCoeff(), 1e-11);
    EXPECT_LT((law.phi_rate_hat(s + T, th) - law.phi_rate_hat(s, shifted)).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((law.d_hat(s + T, th) - law.d_hat(s, shifted)).cwiseAbs().maxCoeff(), 1e-11);
    VecX twice = th, once = th;
    law.rebase(twice, T);
    law.rebase(twice, 0.5 * T);
    law.rebase(once, 1.5 * T);
    EXPECT_LT((twice - once).cwiseAbs().maxCoeff(), 1e-9);
  }
}

// In the sampled controller on the seed's single link (control every 1 ms, T = 2 ms, so a
// reset every other call; p = 3, estimates moving fast under gains up to 1e7): the largest
// jump of Ihat or dhat across any of the 2500 resets is round-off of values O(100).
TEST(TaylorAdaptive, EstimatedFunctionsContinuousAtEveryReset) {
  auto plant = testing::make_model("single_link", {}, "link");
  auto pm = testing::make_params(
      "controller", {{"model", "single_link"}, {"fv", "0.01"}, {"fc", "3"}, {"Kv", "100"}, {"Lambda", "20"},
                     {"p", "3"}, {"r", "2"}, {"T", "0.002"}, {"gamma", "100 1e4 1e5"}, {"gamma_d", "1e5 1e7"},
                     {"khat0_rho", "3"}, {"khat0_sigma", "2"}, {"khat1_sigma", "30"}, {"khat2_sigma", "300"},
                     {"lhat0_sigma", "200"}, {"lhat1_sigma", "2000"}, {"amplitude", "0.5"}, {"frequency", "0.5"}});
  testing::Loop loop(std::move(plant), "taylor_adaptive", std::move(pm), 1e-4, 1e-3, 5.0);
  loop.run();
  const auto& ctl = dynamic_cast<const TaylorAdaptiveController&>(*loop.controller);
  std::printf("resets %ld, largest jump of an estimated function at a reset %.3e\n", ctl.resets(), ctl.reset_jump_max());
  EXPECT_EQ(loop.metrics.at("ctl.resets"), 2500.0);  // calls at t = 0, 1 ms, ..., 5 s: a reset at every 2 ms
  EXPECT_LT(ctl.reset_jump_max(), 1e-12 * 200.0);
  // ...while a re-basing that only kept khat_0 (no shift) would jump by |khat_1| T: show the
  // estimates did move enough for that to be visible.
  EXPECT_GT(std::fabs(ctl.theta()[ctl.law().l_offset(1)]) * 0.002, 1e-6);
}

}  // namespace
}  // namespace tvsim
