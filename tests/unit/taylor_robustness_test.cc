// Seed 001 as written: the robustness term U with the residue bounds at s = t - t0 (eq. 10;
// U = 0 at each window's start) or at s = T (eq. 28, constant over the window); and the
// identifiability metrics of the law's regressor (its Gram matrix) against a second
// computation of the same quantities.
#include <cmath>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "controllers/manipulator/taylor_adaptive.h"
#include "controllers/manipulator/taylor_law.h"
#include "tests/unit/analytic_loop.h"
#include "tvsim/error.h"

namespace tvsim {
namespace {

using testing::Loop;
using testing::make_model;
using testing::make_params;

TaylorSettings settings(ResidueBounds b) {
  TaylorSettings s;
  s.p = 2;
  s.r = 2;
  s.T = 0.02;
  s.Kv = VecX::Constant(1, 100.0);
  s.Lambda = VecX::Constant(1, 20.0);
  s.gamma_k = {VecX::Constant(1, 100.0), VecX::Constant(1, 1e4)};
  s.gamma_l = {VecX::Constant(1, 3e4), VecX::Constant(1, 3e6)};
  // The seed's section 3 with cp = 236.87, cd = 10658 at T = 20 ms: K1 = cp T^2/2, K2 = cp T, K3 = cd T^2/2.
  s.K1 = 236.87 * 0.02 * 0.02 / 2;
  s.K2 = 236.87 * 0.02;
  s.K3 = VecX::Constant(1, 10658 * 0.02 * 0.02 / 2);
  s.bounds = b;
  return s;
}

TEST(TaylorRobustness, TheBoundsAtSStartEachWindowAtZeroAndReachTheConstantFormAtT) {
  auto model = std::make_shared<SingleLinkRegressor>(0.01, 3.0, true);
  TaylorAdaptiveLaw eq10(model, settings(ResidueBounds::WindowTime)), eq28(model, settings(ResidueBounds::WindowEnd));
  const VecX q = VecX::Constant(1, 0.1), qd = VecX::Constant(1, 0.7), qdes = VecX::Constant(1, 0.09),
             qd_des = VecX::Constant(1, 0.72), qdd_des = VecX::Constant(1, -1.3);
  VecX theta = VecX::Zero(eq10.theta_size());
  theta[0] = 3.0;
  // Y1 = qr_ddot, 1/2 Y2 = (qd + qr_dot)/2 for the single link, by hand:
  const double e = 0.01, e_dot = -0.02, qr_dot = 0.72 - 20 * e, qr_ddot = -1.3 - 20 * e_dot;
  const double Y1 = std::fabs(qr_ddot), Y2h = std::fabs(0.5 * (0.7 + qr_dot));
  const auto& st = eq10.settings();
  for (double s : {0.0, 0.005, 0.01, 0.02}) {
    TaylorEval a, b;
    eq10.eval(s, q, qd, qdes, qd_des, qdd_des, theta, a);
    eq28.eval(s, q, qd, qdes, qd_des, qdd_des, theta, b);
    // eq. 10: |dphi| <= cp s^2/2, |dphi_dot| <= cp s, |dd| <= cd s^2/2.
    const double U10 = 236.87 * s * s / 2 * Y1 + 236.87 * s * Y2h + 10658 * s * s / 2;
    const double U28 = st.K1 * Y1 + st.K2 * Y2h + st.K3[0];
    EXPECT_NEAR(a.U[0], U10, 1e-12 * (1 + U28)) << "s = " << s;
    EXPECT_NEAR(b.U[0], U28, 1e-12 * (1 + U28)) << "s = " << s;
    // Everything else is the same law.
    EXPECT_NEAR(a.tau[0] + a.U[0] * (a.ev[0] > 0 ? 1 : -1), b.tau[0] + b.U[0] * (b.ev[0] > 0 ? 1 : -1), 1e-9);
  }
}

// The seed's single link (or the one `plant` describes) under taylor_adaptive with these
// parameters besides the common ones (model, gains, T = 10 periods, the trajectory).
Loop taylor_loop(std::vector<std::pair<const char*, std::string>> extra, double duration = 0.2,
                 testing::KeyValues plant = {}, const char* T = "0.01") {
  std::vector<std::pair<const char*, std::string>> kv = {
      {"model", "single_link"}, {"Kv", "100"}, {"Lambda", "20"}, {"T", T},
      {"amplitude", "0.5"}, {"frequency", "0.5"}, {"transient", "0"}};
  kv.insert(kv.end(), extra.begin(), extra.end());
  ParamMap pm("controller", SourceLoc{"test.xml", 1});
  int line = 2;
  for (const auto& [k, v] : kv) pm.set(k, ParamValue{v, SourceLoc{"test.xml", line++}});
  return Loop(make_model("single_link", plant, "link"), "taylor_adaptive", pm, 1e-4, 1e-3, duration);
}

Loop taylor_on_single_link(std::vector<std::pair<const char*, std::string>> extra, double duration = 0.2) {
  extra.insert(extra.end(), {{"fv", "0.01"}, {"fc", "3"}, {"gamma_d", "3e4 3e6"}, {"cp", "236.87"}, {"cd", "10658"}});
  return taylor_loop(extra, duration);
}

TEST(TaylorRobustness, TheControllerUsesEq10ByDefaultAndEq28OnRequest) {
  // With T = 10 periods, U at the window starts (every 10th update) is 0 with eq. 10.
  for (const char* form : {"", "eq10", "eq28"}) {
    Loop loop = form[0] ? taylor_on_single_link({{"p", "2"}, {"gamma", "100 1e4"}, {"robustness", form}})
                        : taylor_on_single_link({{"p", "2"}, {"gamma", "100 1e4"}});
    double U_at_start = -1, U_max = 0;
    loop.run([&](double t) {
      const double U = loop.channels.get("ctl.U");
      U_max = std::max(U_max, U);
      // The channel holds the last update's U; the update at t = 0.05 starts a window.
      if (std::fabs(t - 0.05) < 1e-9) U_at_start = U;
    });
    if (std::string(form) == "eq28") {
      EXPECT_GT(U_at_start, 0.1) << "constant over the window";
    } else {
      EXPECT_EQ(U_at_start, 0.0) << "eq. 10 starts each window at 0 (form '" << form << "')";
      EXPECT_GT(U_max, 0.1);
    }
  }
  try {
    (void)taylor_on_single_link({{"p", "2"}, {"gamma", "100 1e4"}, {"robustness", "eq11"}});
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("robustness"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("eq10"));
  }
}

TEST(TaylorParams, OneTermTakesOneNumberAndSaysSo) {
  // p = 1 with two gains used to say "expected 1 or 1 numbers, got 2".
  try {
    (void)taylor_on_single_link({{"p", "1"}, {"gamma", "100 1e4"}});
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("gamma"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("expected 1 number, got 2"));
    EXPECT_THAT(e.what(), ::testing::Not(::testing::HasSubstr("1 or 1")));
  }
  try {
    (void)taylor_on_single_link({{"p", "3"}, {"gamma", "100 1e4"}});
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("expected 1 (for all) or 3 numbers, got 2"));
  }
}

// The identifiability metrics against a second computation from the Gram matrix itself:
// the condition number from a singular value decomposition of the normalised matrix, and
// each VIF as the diagonal entry of its inverse (the classical identity VIF_k = (N^-1)_kk).
// On a constant inertia without disturbance, the regressor (I, fv, fc) alone (p = 1, r = 0)
// is well conditioned; the seed's (p = r = 2) adds khat1's column s qr_ddot + (qd + qr_dot)/2,
// which is qd - ev/2 at s = 0: the viscous column qd is then a combination of it, fv is not
// identifiable.
TEST(TaylorIdentifiability, GramConditionAndVifAgreeWithASecondComputation) {
  const testing::KeyValues still = {{"I1", "0"}, {"d0", "0"}};
  const std::vector<std::pair<const char*, std::string>> friction = {
      {"friction", "adapted"}, {"khat0", "3 0 0"}, {"khat0_gamma", "100 10 1000"}, {"K1", "0"}, {"K2", "0"},
      {"khat0_rho", "3 0 0"}, {"khat0_sigma", "2 1 10"}};
  auto with = [&](std::vector<std::pair<const char*, std::string>> more) {
    more.insert(more.end(), friction.begin(), friction.end());
    return more;
  };
  // The seed's window, T = 2 ms (the gains are tuned for it).
  Loop few = taylor_loop(with({{"p", "1"}, {"r", "0"}}), 4.0, still, "0.002");
  few.run();
  Loop seed = taylor_loop(with({{"p", "2"}, {"r", "2"}, {"khat1_gamma", "1e4 0 0"}, {"gamma_d", "3e4 3e6"},
                                {"khat1_sigma", "30"}, {"lhat0_sigma", "200"}, {"lhat1_sigma", "2000"}}),
                          4.0, still, "0.002");
  ASSERT_FALSE(seed.stopped);
  seed.run();
  for (Loop* l : {&few, &seed}) {
    const auto& c = dynamic_cast<const TaylorAdaptiveController&>(*l->controller);
    const MatX& G = c.gram();
    std::vector<int> idx = c.adapted_entries();
    MatX N(idx.size(), idx.size());
    for (size_t a = 0; a < idx.size(); ++a)
      for (size_t b = 0; b < idx.size(); ++b)
        N(Eigen::Index(a), Eigen::Index(b)) = G(idx[a], idx[b]) / std::sqrt(G(idx[a], idx[a]) * G(idx[b], idx[b]));
    Eigen::JacobiSVD<MatX> svd(N);
    const VecX sv = svd.singularValues();
    const double cond = sv[0] / sv[sv.size() - 1];
    EXPECT_NEAR(l->metrics.at("ctl.gram_cond") / cond, 1.0, 1e-6);
    const MatX Ninv = N.inverse();
    const char* names[3] = {"ctl.Ihat_vif", "ctl.fvhat_vif", "ctl.fchat_vif"};
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(l->metrics.at(names[k]) / Ninv(k, k), 1.0, 1e-6) << names[k];
  }
  EXPECT_LT(few.metrics.at("ctl.fvhat_vif"), 100.0);
  EXPECT_LT(few.metrics.at("ctl.fchat_vif"), 100.0);
  EXPECT_GT(seed.metrics.at("ctl.fvhat_vif"), 1e3) << "fv qd is khat1's column up to ev/2";
  EXPECT_GT(seed.metrics.at("ctl.gram_cond"), 100.0 * few.metrics.at("ctl.gram_cond"));
  // Without the friction columns the seed's regressor is far better conditioned.
  EXPECT_LT(seed.metrics.at("ctl.gram_cond_no_friction"), 1e-2 * seed.metrics.at("ctl.gram_cond"));
}

}  // namespace
}  // namespace tvsim
