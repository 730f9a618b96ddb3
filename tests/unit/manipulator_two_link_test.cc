// The two_link_payload regressor against the matrices of the analytic arm, and the seed's
// section 6 experiment on the analytic arm: link 2 spun by 4 N m, link 1 tracking
// 0.5 sin(pi t) with taylor_adaptive every 2 ms (the settings of scenes/twolink_experiment.xml).
#include <gtest/gtest.h>

#include <random>

#include "controllers/manipulator/regressor.h"
#include "controllers/manipulator/taylor_adaptive.h"
#include "engine/analytic/two_link.h"
#include "tests/unit/analytic_loop.h"

namespace tvsim {
namespace {

// Y1 phi = M qr_ddot + C qr_dot and Y2(q, v) phidot = sum_k phidot_k M_k v, built from
// two_link_mass / two_link_coriolis with random parameters; sums of O(10) terms: 1e-12.
TEST(TwoLinkPayloadRegressor, MatchesMassAndCoriolisMatrices) {
  std::mt19937 gen(9);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  TwoLinkPayloadRegressor reg(VecX::Zero(2), VecX::Zero(2));
  for (int trial = 0; trial < 200; ++trial) {
    TwoLinkParams p;
    p.p1 = 3.4 + U(gen), p.p2 = 0.4 + 0.1 * U(gen), p.p3 = 0.3 * U(gen);
    VecX q(2), qd(2), qr(2), qrr(2), v(2), pdot(3);
    q << 3 * U(gen), 3 * U(gen);
    qd << 5 * U(gen), 20 * U(gen);
    qr << 5 * U(gen), 5 * U(gen);
    qrr << 10 * U(gen), 10 * U(gen);
    v << U(gen), U(gen);
    pdot << U(gen), U(gen), U(gen);
    const VecX phi = (VecX(3) << p.p1, p.p2, p.p3).finished();
    const VecX lhs = reg.Y1(q, qd, qr, qrr) * phi;
    const VecX rhs = two_link_mass(p, q) * qrr + two_link_coriolis(p, q, qd) * qr;
    EXPECT_LT((lhs - rhs).cwiseAbs().maxCoeff(), 1e-12 * (1.0 + rhs.cwiseAbs().maxCoeff()));
    // Y2(q, v) phi = M(q, phi) v (M is linear in phi), so Y2 phidot = dM/dt|_q v.
    EXPECT_LT((reg.Y2(q, v) * phi - two_link_mass(p, q) * v).cwiseAbs().maxCoeff(), 1e-12);
  }
}

// The experiment: joint 1 has fv = 0.01 N m s, fc = 3 N m (the single link's values,
// compensated by the controller), joint 2 fv = 0.2 N m s so that 4 N m spins it towards
// 20 rad/s. The seed reports a peak link-1 error below 0.04 rad; measured here (analytic
// arm, exact sensors): ~3e-3 rad peak after 3 s, with ~18.7 rad/s on link 2 and the
// disturbance of eq. (35) reaching ~125 N m.
TEST(TwoLinkExperiment, Link1PeakErrorBelowSeedsBound) {
  for (const char* counts : {"0", "156400"}) {
    testing::Loop loop(
        testing::make_model("two_link", {{"fv", "0.01 0.2"}, {"fc", "3 0"}, {"u2", "4"}, {"resolver_counts", counts}}),
        "taylor_adaptive",
        testing::make_params(
            "controller", {{"model", "single_link"}, {"joints", "1"}, {"fv", "0.01"}, {"fc", "3"}, {"Kv", "100"},
                           {"Lambda", "20"}, {"p", "2"}, {"r", "2"}, {"T", "0.002"}, {"gamma", "100 1e4"},
                           {"gamma_d", "3e4 3e6"}, {"K1", "0.002"}, {"K2", "1.9"}, {"K3", "0.085"}, {"robustness", "eq28"},
                           {"khat0_rho", "3"}, {"khat0_sigma", "2"}, {"khat1_sigma", "30"}, {"lhat0_sigma", "300"},
                           {"lhat1_sigma", "5000"}, {"amplitude", "0.5"}, {"frequency", "0.5"}, {"transient", "3"}}),
        1e-4, 2e-3, 10.0);
    double d_peak = 0.0;
    loop.run([&](double t) {
      if (t >= 3.0) d_peak = std::max(d_peak, std::fabs(loop.channels.get("arm.link1.d")));
    });
    const auto& m = loop.metrics;
    std::printf("resolver %s counts/rev: e1 peak %.3e rad, rms %.3e rad, tau1 peak %.1f N m, chatter %.4g N m/s, "
                "qd2 %.1f rad/s, |d| peak %.1f N m\n",
                counts, m.at("ctl.e1_peak"), m.at("ctl.e1_rms"), m.at("ctl.tau1_peak"), m.at("ctl.tau1_tv_rate"),
                loop.plant->qd()[1], d_peak);
    EXPECT_LT(m.at("ctl.e1_peak"), 0.04);
    EXPECT_GT(loop.plant->qd()[1], 15.0);  // link 2 is spinning
    EXPECT_GT(d_peak, 80.0);               // and link 1 does see a large disturbance
  }
}

// The experiment's reset at t = 15.968 s (update 7984) was once lost to round-off in an
// accumulated interval start, after which every update ran at s = T. With T = the 2 ms
// period, every update must start an interval (s = 0) and every update after the first
// is a reset: checked at each of the 8,251 updates from 0 to 16.5 s, on the real run loop.
TEST(TwoLinkExperiment, NoResetIsLostAndEveryUpdateStartsAnInterval) {
  testing::Loop loop(
      testing::make_model("two_link", {{"fv", "0.01 0.2"}, {"fc", "3 0"}, {"u2", "4"}, {"resolver_counts", "156400"}}),
      "taylor_adaptive",
      testing::make_params(
          "controller", {{"model", "single_link"}, {"joints", "1"}, {"fv", "0.01"}, {"fc", "3"}, {"Kv", "100"},
                         {"Lambda", "20"}, {"p", "2"}, {"r", "2"}, {"T", "0.002"}, {"gamma", "100 1e4"},
                         {"gamma_d", "3e4 3e6"}, {"K1", "0.002"}, {"K2", "1.9"}, {"K3", "0.085"}, {"robustness", "eq28"},
                         {"khat0_rho", "3"}, {"khat0_sigma", "2"}, {"khat1_sigma", "30"}, {"lhat0_sigma", "300"},
                         {"lhat1_sigma", "5000"}, {"amplitude", "0.5"}, {"frequency", "0.5"}, {"transient", "3"}}),
      1e-4, 2e-3, 16.5);
  const auto& ctl = dynamic_cast<const TaylorAdaptiveController&>(*loop.controller);
  long updates = 0, off = 0;
  double first_off = -1.0;
  loop.run([&](double t) {
    ++updates;
    if (std::fabs(t - ctl.interval_start()) > 1e-6 * 0.002) {
      if (off++ == 0) first_off = t;
    }
  });
  std::printf("%ld updates, %ld resets, %ld updates off an interval start (first at %.4f s)\n", updates, ctl.resets(),
              off, first_off);
  EXPECT_EQ(off, 0);
  EXPECT_EQ(ctl.resets(), updates - 1);
}

}  // namespace
}  // namespace tvsim
