// The seed's section 5 comparison on its single link (eq. 21, I = 3 + 1.5 sin 4 pi t,
// d = 120 sin 3 pi t, q_d = 0.5 sin pi t), the settings of scenes/single_link_robust.xml and
// scenes/single_link_taylor.xml: control every 1 ms (zero-order hold), plant RK4 at 0.1 ms,
// 5 s, metrics after 0.5 s. The seed's claims: the robust law (eq. 22) chatters over about
// +-200 N m; the adaptive law (eq. 25) is smooth with a far smaller robustness term.
#include <gtest/gtest.h>

#include "tests/unit/analytic_loop.h"

namespace tvsim {
namespace {

using testing::Loop;
using testing::make_model;
using testing::make_params;

Loop run_robust() {
  Loop loop(make_model("single_link", {}, "link"), "robust_switching",
            make_params("controller", {{"Ihat", "3"}, {"fv", "0.01"}, {"fc", "3"}, {"Kv", "100"}, {"Lambda", "20"},
                                       {"Us_qrdd", "1.575"}, {"Us_qd", "19.79"}, {"Us_const", "126"},
                                       {"amplitude", "0.5"}, {"frequency", "0.5"}}),
            1e-4, 1e-3, 5.0);
  loop.run();
  return loop;
}

Loop run_taylor() {
  Loop loop(make_model("single_link", {}, "link"), "taylor_adaptive",
            make_params("controller", {{"model", "single_link"}, {"fv", "0.01"}, {"fc", "3"}, {"Kv", "100"},
                                       {"Lambda", "20"}, {"p", "2"}, {"r", "2"}, {"T", "0.002"},
                                       {"gamma", "100 1e4"}, {"gamma_d", "3e4 3e6"}, {"K1", "0.002"}, {"K2", "1.9"},
                                       {"K3", "0.085"}, {"robustness", "eq28"}, {"khat0_rho", "3"}, {"khat0_sigma", "2"},
                                       {"khat1_sigma", "30"}, {"lhat0_sigma", "200"}, {"lhat1_sigma", "2000"},
                                       {"amplitude", "0.5"}, {"frequency", "0.5"}}),
            1e-4, 1e-3, 5.0);
  double U_peak = 0.0;
  loop.run([&](double t) {
    if (t >= 0.5) U_peak = std::max(U_peak, loop.channels.get("ctl.U"));
  });
  std::printf("taylor_adaptive robustness term U: peak %.3f N m after the transient\n", U_peak);
  return loop;
}

void print(const char* what, const testing::MemoryMetrics& m) {
  std::printf("%-17s e_rms %.3e rad  e_peak %.3e rad  tau_peak %6.1f N m  tau_rms %6.1f N m  chatter %.4g N m/s\n",
              what, m.at("ctl.e1_rms"), m.at("ctl.e1_peak"), m.at("ctl.tau1_peak"), m.at("ctl.tau1_rms"),
              m.at("ctl.tau1_tv_rate"));
}

// Measured (this build): robust e_rms 1.6e-3 rad, chatter 1.6e5 N m/s, peak 193 N m;
// taylor e_rms 0.9e-3 rad, chatter 0.9e3 N m/s, peak 147 N m: a factor ~177. The test
// requires a factor of 50 at no worse than 1.5x the robust law's RMS error.
TEST(ManipulatorSingleLink, TaylorChattersFarLessThanRobustAtComparableError) {
  Loop robust = run_robust(), taylor = run_taylor();
  print("robust_switching", robust.metrics);
  print("taylor_adaptive", taylor.metrics);
  const double ratio = robust.metrics.at("ctl.tau1_tv_rate") / taylor.metrics.at("ctl.tau1_tv_rate");
  std::printf("chattering ratio robust / taylor = %.1f\n", ratio);
  EXPECT_GT(ratio, 50.0);
  EXPECT_LT(taylor.metrics.at("ctl.e1_rms"), 1.5 * robust.metrics.at("ctl.e1_rms"));
  // The seed's picture of the robust law: the effort swings over about +-200 N m.
  EXPECT_GT(robust.metrics.at("ctl.tau1_peak"), 150.0);
  // Both track: peak error after the transient well below 1 % of the 0.5 rad amplitude.
  EXPECT_LT(robust.metrics.at("ctl.e1_peak"), 0.005);
  EXPECT_LT(taylor.metrics.at("ctl.e1_peak"), 0.005);
}

// The oracle with the plant's true I, Idot, d (truth "M", "bias"): sampled at 1 ms it tracks
// to the hold error, far better than a PD with the same bandwidth that ignores d.
TEST(ManipulatorSingleLink, ComputedTorqueOracleBeatsPd) {
  Loop ct(make_model("single_link", {}, "link"), "computed_torque",
          make_params("controller", {{"Kp", "400"}, {"Kd", "40"}, {"amplitude", "0.5"}, {"frequency", "0.5"}}), 1e-4,
          1e-3, 3.0);
  ct.run();
  Loop pd(make_model("single_link", {}, "link"), "pd",
          make_params("controller", {{"Kp", "1200"}, {"Kd", "120"}, {"amplitude", "0.5"}, {"frequency", "0.5"}}), 1e-4,
          1e-3, 3.0);
  pd.run();
  print("computed_torque", ct.metrics);
  print("pd", pd.metrics);
  EXPECT_LT(ct.metrics.at("ctl.e1_peak"), 0.01);
  EXPECT_LT(ct.metrics.at("ctl.e1_rms"), 0.1 * pd.metrics.at("ctl.e1_rms"));
}

TEST(ManipulatorSingleLink, BadParametersNameTheLine) {
  try {
    Loop l(make_model("single_link", {}, "link"), "taylor_adaptive",
           make_params("controller", {{"model", "no_such_model"}, {"Kv", "1"}, {"Lambda", "1"}}), 1e-4, 1e-3,
           0.1);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("test.xml:2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("no_such_model"), std::string::npos) << e.what();
  }
  EXPECT_THROW(Loop(make_model("single_link", {}, "link"), "taylor_adaptive",
                    make_params("controller", {{"model", "two_link_payload"}, {"Kv", "1"}, {"Lambda", "1"}}), 1e-4,
                    1e-3, 0.1),
               InputError);  // a two-joint model on a one-joint plant
  EXPECT_THROW(Loop(make_model("single_link", {}, "link"), "robust_switching",
                    make_params("controller", {{"Ihat", "3"}, {"Kv", "1"}, {"Lambda", "1"}, {"switch", "maybe"}}),
                    1e-4, 1e-3, 0.1),
               InputError);
}

// The estimate metrics of taylor_adaptive (Ihat_err_rms against the plant's true I(t), and
// Ihat_final, _mean, _min, _max) against the same quantities accumulated here from the
// logged channels ctl.Ihat and link.I at every update after the transient.
TEST(ManipulatorSingleLink, EstimateMetricsMatchTheChannels) {
  Loop loop = run_taylor();  // already run; run again to collect the channels
  Loop again(make_model("single_link", {}, "link"), "taylor_adaptive", loop.params, 1e-4, 1e-3, 5.0);
  double sq = 0.0, sum = 0.0, lo = 1e300, hi = -1e300, last = 0.0;
  long n = 0;
  again.run([&](double t) {
    const double Ihat = again.channels.get("ctl.Ihat"), I = again.channels.get("link.I");
    last = Ihat;
    if (t < 0.5 - 1e-12) return;
    sq += (Ihat - I) * (Ihat - I);
    sum += Ihat;
    lo = std::min(lo, Ihat);
    hi = std::max(hi, Ihat);
    ++n;
  });
  const auto& m = again.metrics;
  std::printf("Ihat: RMS error %.4f kg m^2, mean %.4f, range %.4f .. %.4f, final %.4f (%ld updates)\n",
              m.at("ctl.Ihat_err_rms"), m.at("ctl.Ihat_mean"), m.at("ctl.Ihat_min"), m.at("ctl.Ihat_max"),
              m.at("ctl.Ihat_final"), n);
  EXPECT_NEAR(m.at("ctl.Ihat_err_rms"), std::sqrt(sq / double(n)), 1e-12);
  EXPECT_NEAR(m.at("ctl.Ihat_mean"), sum / double(n), 1e-12);
  EXPECT_EQ(m.at("ctl.Ihat_min"), lo);
  EXPECT_EQ(m.at("ctl.Ihat_max"), hi);
  EXPECT_EQ(m.at("ctl.Ihat_final"), last);
  EXPECT_EQ(again.metrics.at("ctl.e1_rms"), loop.metrics.at("ctl.e1_rms"));  // the same run twice
}

}  // namespace
}  // namespace tvsim
