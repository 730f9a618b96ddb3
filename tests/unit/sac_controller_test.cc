// Seed 000's switching adaptive control (controllers/attitude) and its regressor
// (controllers/common/attitude_regressor.h), against matrices, Euler's equations and the
// Lyapunov function, on the analytic plant of the seed (engine/analytic/spacecraft_paper).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "controllers/common/attitude_regressor.h"
#include "tvsim/attitude.h"
#include "tests/unit/sac_loop.h"

namespace tvsim {
namespace {

using namespace tvsim::attitude;
using namespace tvsim::sac_test;

Mat3 random_inertia(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Mat3 A;
  for (int i = 0; i < 9; ++i) A(i) = u(rng);
  return A * A.transpose() + 5.0 * Mat3::Identity();
}

Vec3 rvec(std::mt19937_64& rng, double s) {
  std::uniform_real_distribution<double> u(-s, s);
  return Vec3(u(rng), u(rng), u(rng));
}

TEST(SacRegressor, YaEqualsHstarXrddPlusCstarXrdFromMatrices) {
  std::mt19937_64 rng(7);
  for (Representation rep : {Representation::Gibbs, Representation::Mrp}) {
    for (int i = 0; i < 500; ++i) {
      const Mat3 H = random_inertia(rng);
      const KinematicState k = kinematic_state(rep, rvec(rng, 0.8), rvec(rng, 2.0));
      const Vec3 xr_dot = rvec(rng, 1.0), xr_ddot = rvec(rng, 1.0);
      const Vec3 ya = attitude_regressor(k, xr_dot, xr_ddot) * inertia_to_params(H);
      const Vec3 ref = h_star(k, H) * xr_ddot + c_star(k, H) * xr_dot;
      EXPECT_LT((ya - ref).norm(), 1e-12 * (1.0 + ref.norm()));
    }
  }
}

TEST(SacRegressor, GibbsDynamicsEqualEulersEquations) {
  // An independent reference for H* and C*: with xdot = J w and xddot = J wdot + Jdot w,
  // H* xddot + C* xdot must equal J^-T (H wdot + w x H w).
  std::mt19937_64 rng(8);
  for (Representation rep : {Representation::Gibbs, Representation::Mrp}) {
    for (int i = 0; i < 500; ++i) {
      const Mat3 H = random_inertia(rng);
      const Vec3 w = rvec(rng, 2.0), wdot = rvec(rng, 2.0);
      const KinematicState k = kinematic_state(rep, rvec(rng, 0.8), w);
      const Vec3 xddot = k.J * wdot + k.Jdot * w;
      const Vec3 lhs = h_star(k, H) * xddot + c_star(k, H) * k.xdot;
      const Vec3 rhs = k.Jinv.transpose() * (H * wdot + w.cross(H * w));
      EXPECT_LT((lhs - rhs).norm(), 1e-12 * (1.0 + rhs.norm()));
      // and the regressor with xr = x is the same thing
      const Vec3 ya = attitude_regressor(k, k.xdot, xddot) * inertia_to_params(H);
      EXPECT_LT((ya - rhs).norm(), 1e-12 * (1.0 + rhs.norm()));
    }
  }
}

TEST(SacRegressor, HstarDotMinusTwoCstarIsSkewSymmetric) {
  std::mt19937_64 rng(9);
  for (int i = 0; i < 500; ++i) {
    const Mat3 H = random_inertia(rng);
    const KinematicState k = kinematic_state(Representation::Gibbs, rvec(rng, 0.8), rvec(rng, 2.0));
    // d/dt (J^-T H J^-1) with d(J^-1)/dt = -J^-1 Jdot J^-1
    const Mat3 dJinv = -k.Jinv * k.Jdot * k.Jinv;
    const Mat3 hdot = dJinv.transpose() * H * k.Jinv + k.Jinv.transpose() * H * dJinv;
    const Mat3 N = hdot - 2.0 * c_star(k, H);
    EXPECT_LT((N + N.transpose()).norm(), 1e-13 * N.norm());
    // the analytic Hdot* against a central difference along x + t xdot (error O(h^2))
    const double h = 1e-5;
    auto hs = [&](double t) {
      return h_star(kinematic_state(Representation::Gibbs, k.x + t * k.xdot, k.w), H);
    };
    EXPECT_LT(((hs(h) - hs(-h)) / (2 * h) - hdot).norm(), 1e-7 * (1.0 + hdot.norm()));
  }
}

TEST(SacGain, SwitchingGainAddsThePositivePartOfSigmaAlongS) {
  // kappa s^T s = max(sigma, 0) for the sign law; the boundary layer is continuous in sigma and >= 0.
  EXPECT_DOUBLE_EQ(sac_kappa(2.0, 4.0, 0.0) * 4.0, 2.0);
  EXPECT_DOUBLE_EQ(sac_kappa(-2.0, 4.0, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(sac_kappa(1.0, 0.0, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(sac_kappa(2.0, 4.0, 1.0) * 4.0, 2.0);       // sat = 1 above phi
  EXPECT_DOUBLE_EQ(sac_kappa(0.5, 1.0, 1.0), 0.5 * 0.5);        // inside the boundary layer: sigma^2 / phi
  EXPECT_DOUBLE_EQ(sac_kappa(-2.0, 4.0, 1.0), 0.0);
  EXPECT_DOUBLE_EQ(sac_kappa(-0.5, 1.0, 1.0), 0.0);             // never negative (the seed's sat form: -0.125)
}

// ---------------------------------------------------------------- closed loop

// The scene's gains (scenes/paper_sac.xml): Lambda = 1, P = 30, Gamma = 200, ahat(0) = a / 2.
std::vector<std::pair<std::string, std::string>> scene_gains(const std::string& law) {
  return {{"Lambda", "1"}, {"P", "30"}, {"Gamma", "200"}, {"ahat0", kHalfAhat}, {"law", law}, {"phi", "0.01"}};
}

double max_increase(const std::vector<double>& V) {
  double inc = 0.0;
  for (size_t i = 1; i < V.size(); ++i) inc = std::max(inc, V[i] - V[i - 1]);
  return inc;
}

double rms_between(const LoopResult& r, double t0, double t1) {
  double s = 0.0;
  long n = 0;
  for (size_t i = 0; i < r.t.size(); ++i)
    if (r.t[i] >= t0 && r.t[i] <= t1) {
      s += r.err[i] * r.err[i];
      ++n;
    }
  return std::sqrt(s / double(n));
}

TEST(Sac, LyapunovNeverIncreasesOnAnalyticPlant) {
  // Continuous time: Vdot = [(1 - v) sigma - s^T kD s] / v <= -s^T P s / v (docs/math.md 3).
  // Sampled with a zero-order hold at the step h and Euler adaptation, V can rise by the
  // discretisation error only: O(h^2) per step. Measured largest one-step rise (40 s):
  // see the printout; the bound asserted is 1e-6 V(0) at h = 1 ms, and halving the step
  // must shrink it by at least 2.
  const LoopResult a = run_loop("spacecraft_paper", paper_plant(0.08), "sac", scene_gains("sign"), 40.0, 2e-3, 1);
  const LoopResult b = run_loop("spacecraft_paper", paper_plant(0.08), "sac", scene_gains("sign"), 40.0, 1e-3, 1);
  const double ia = max_increase(a.V), ib = max_increase(b.V);
  std::printf("V(0) = %.4f J, V(40 s) = %.4f J; largest one-step rise of V: %.3e J at h = 2 ms, %.3e J at h = 1 ms "
              "(ratio %.2f)\n", b.V.front(), b.V.back(), ia, ib, ia / ib);
  EXPECT_LT(ib, 1e-6 * b.V.front());
  EXPECT_GT(ia / ib, 2.0);
  EXPECT_LT(b.V.back(), 0.2 * b.V.front());
  // Overall, V(t) <= V(s) + (accumulated rises) for t > s: never more than 1e-5 V(0) above its running minimum.
  double vmin = b.V.front(), worst = 0.0;
  for (double v : b.V) {
    worst = std::max(worst, v - vmin);
    vmin = std::min(vmin, v);
  }
  EXPECT_LT(worst, 1e-5 * b.V.front());
}

TEST(Sac, TrackingErrorFallsBelow1e4RadAndEstimatesStayBounded) {
  // Stiffer gains than the scene (no torque limit here): Lambda = 2, P = 40, Gamma = 300.
  // Documented time: 50 s (measured last crossing of 1e-4 rad printed below).
  const std::vector<std::pair<std::string, std::string>> g = {
      {"Lambda", "2"}, {"P", "40"}, {"Gamma", "300"}, {"ahat0", kHalfAhat}, {"law", "sign"}};
  const LoopResult r = run_loop("spacecraft_paper", paper_plant(0.08), "sac", g, 70.0, 1e-3, 1);
  const double t_below = r.metrics.at("ctl.t_last_err_above_1e-4");
  std::printf("SAC (Lambda 2, P 40, Gamma 300): error last above 1e-4 rad at %.2f s; final %.2e rad; "
              "peak torque %.1f N m\n", t_below, r.metrics.at("ctl.err_final"), r.metrics.at("ctl.tau_peak"));
  EXPECT_LT(t_below, 50.0);
  // V >= 1/2 at^T Gamma^-1 at and V(t) <= V(0) (to the rise bound above): |at| <= sqrt(2 V(0) Gamma).
  const double bound = std::sqrt(2.0 * r.V.front() * 300.0) * (1.0 + 1e-5);
  const double worst = *std::max_element(r.aerr.begin(), r.aerr.end());
  std::printf("largest |ahat - a| = %.2f kg m^2, Lyapunov bound %.2f kg m^2\n", worst, bound);
  EXPECT_LT(worst, bound);
}

TEST(Sac, WithConstantInertiaSacAndSlotineLiBothDriveTheErrorToZero) {
  // m = 0: both laws have Vdot <= -s^T P s, so s is square integrable and (Barbalat) the
  // error goes to zero, but only as fast as x_d excites the parameter error: slowly for the
  // constant-gain law. Checked: V never rises beyond the sampling bound, and the RMS error
  // over successive 20 s windows falls strictly, for both laws.
  for (const char* c : {"sac", "adaptive_slotine_li"}) {
    const LoopResult r = run_loop("spacecraft_paper", paper_plant(0.0), c, scene_gains("sign"), 150.0, 2e-3, 1);
    double prev = 1e9;
    std::printf("m = 0, %s: RMS error in windows", c);
    for (double t0 : {10.0, 50.0, 90.0, 130.0}) {
      const double w = rms_between(r, t0, t0 + 20.0);
      std::printf(" [%g,%g] %.2e", t0, t0 + 20.0, w);
      EXPECT_LT(w, prev) << c << " window at " << t0;
      prev = w;
    }
    std::printf(" rad; final %.2e rad, peak torque %.2f N m, RMS torque %.3f N m\n", r.metrics.at("ctl.err_final"),
                r.metrics.at("ctl.tau_peak"), r.metrics.at("ctl.tau_rms"));
    EXPECT_LT(max_increase(r.V), 1e-6 * r.V.front()) << c;
    EXPECT_LT(r.metrics.at("ctl.err_final"), 0.02 * r.err.front()) << c;
  }
}

TEST(Sac, BeatsSlotineLiWithTimeVaryingInertia) {
  // m = 0.08, eta = 0.2: the same P, Lambda, Gamma and ahat(0) for both; RMS of the
  // attitude error after the 10 s transient over 60 s.
  const LoopResult sac = run_loop("spacecraft_paper", paper_plant(0.08), "sac", scene_gains("sign"), 60.0, 1e-3, 1);
  const LoopResult sl =
      run_loop("spacecraft_paper", paper_plant(0.08), "adaptive_slotine_li", scene_gains("sign"), 60.0, 1e-3, 1);
  const LoopResult sat = run_loop("spacecraft_paper", paper_plant(0.08), "sac", scene_gains("sat"), 60.0, 1e-3, 1);
  const double rs = sac.metrics.at("ctl.err_rms"), rl = sl.metrics.at("ctl.err_rms"), rt = sat.metrics.at("ctl.err_rms");
  std::printf("m = 0.08: RMS error after 10 s: SAC(sign) %.3e rad, SAC(sat) %.3e rad, Slotine-Li %.3e rad; "
              "ratio SAC/SL %.3f (sign), %.3f (sat)\n", rs, rt, rl, rs / rl, rt / rl);
  std::printf("  peak torque SAC %.2f, SAC(sat) %.2f, SL %.2f N m; torque TV rate %.1f, %.1f, %.1f N m/s\n",
              sac.metrics.at("ctl.tau_peak"), sat.metrics.at("ctl.tau_peak"), sl.metrics.at("ctl.tau_peak"),
              sac.metrics.at("ctl.tau_tv_rate"), sat.metrics.at("ctl.tau_tv_rate"), sl.metrics.at("ctl.tau_tv_rate"));
  EXPECT_LT(rs, rl);
  EXPECT_LT(rt, rl);
}

TEST(Sac, ComputedTorqueOracleTracksToTheZeroOrderHoldFloor) {
  // With the true H1(t) the loop is H1* sdot + C1* s = -P s: s and then xt decay
  // exponentially, down to the floor the zero-order hold leaves: the held torque lags the
  // trajectory's by ~tau_dot h / 2, an O(h) error (about 3e-5 rad at h = 1 ms here).
  // Checked: final error below 1e-4 rad and halving h halves it (ratio in [1.6, 2.4]).
  const LoopResult a =
      run_loop("spacecraft_paper", paper_plant(0.08), "computed_torque_attitude", scene_gains("sign"), 40.0, 2e-3, 1);
  const LoopResult b =
      run_loop("spacecraft_paper", paper_plant(0.08), "computed_torque_attitude", scene_gains("sign"), 40.0, 1e-3, 1);
  const double ea = a.metrics.at("ctl.err_final"), eb = b.metrics.at("ctl.err_final");
  std::printf("oracle: RMS error after 10 s %.3e rad; final %.3e rad at h = 2 ms, %.3e rad at 1 ms (ratio %.2f)\n",
              b.metrics.at("ctl.err_rms"), ea, eb, ea / eb);
  EXPECT_LT(eb, 1e-4);
  EXPECT_GT(ea / eb, 1.6);
  EXPECT_LT(ea / eb, 2.4);
  // V = 1/2 s^T H* s has Vdot = -s^T P s / v here too (H1* = v H*, C1* = v C*).
  EXPECT_LT(max_increase(b.V), 1e-6 * b.V.front());
}

}  // namespace
}  // namespace tvsim
