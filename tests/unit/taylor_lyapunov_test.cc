// Seed 001, Theorem 4.1: with parameters and disturbance exactly polynomial of order < p,
// < r on each interval (no residue, so U = 0), the Lyapunov function of eq. (18)
//   V = 1/2 ev^T M ev + sum_i 1/2 kt_i^T G_i^-1 kt_i + sum_j 1/2 lt_j^T Gd_j^-1 lt_j
// never increases inside an interval, and decreases at the rate ev^T Kv ev while the
// projection is idle. The law (TaylorAdaptiveLaw) and the plant are integrated together in
// continuous time by one RK4 at h = 1e-4 s, resets exactly on step boundaries, and the
// dissipation W = integral ev^T Kv ev dt as an extra state. The only error is then RK4's
// truncation (local O(h^5)), measured as the per-step residual of the balance
//   (V + W)(t_k+1) - (V + W)(t_k) = 0          (measured ~1e-11 and below),
// and "never increases" is checked with the margin 1e-9 per step, far above that residual
// and far below the per-step dissipation at the errors of this test (~1e-5).
#include <gtest/gtest.h>

#include <functional>

#include "controllers/basic/tracking.h"
#include "controllers/manipulator/taylor_law.h"
#include "engine/analytic/single_link.h"
#include "engine/analytic/two_link.h"
#include "tests/unit/analytic_loop.h"

namespace tvsim {
namespace {

// Taylor coefficients of the polynomial c (in t) about t0: coefficient i = f^(i)(t0) / i!.
VecX shifted_poly(const VecX& c, double t0, int terms) {
  VecX out = VecX::Zero(terms);
  for (int i = 0; i < terms; ++i)
    for (Eigen::Index k = i; k < c.size(); ++k) out[i] += binomial(int(k), i) * std::pow(t0, double(k - i)) * c[k];
  return out;
}

struct Balance {
  double worst_increase = -1e300;  // largest V(t_k+1) - V(t_k) inside an interval
  double worst_residual = 0.0;     // largest |d(V + W)| over one step with the projection idle
  double V0 = 0.0, V_end = 0.0;
  double e_end = 0.0;
  int resets = 0;
  double reset_jumps = 0.0;  // sum of V(after reset) - V(before reset)
};

using TrueTheta = std::function<VecX(double t0)>;
using MassOf = std::function<MatX(double t, const VecX& x)>;

Balance integrate(AnalyticModel& plant, const TaylorAdaptiveLaw& law, VecX theta, const SineTrajectory& traj,
                  const TrueTheta& true_theta, const MassOf& mass, double h, double duration, bool check_idle,
                  const std::function<void(const VecX& theta)>& on_step = {}) {
  const int n = law.n(), nx = plant.state_size(), nth = law.theta_size();
  const double T = law.settings().T;
  const long per_interval = std::lround(T / h);
  double t0 = 0.0;
  TaylorEval ev_out;
  auto F = [&](double t, const VecX& z, VecX& dz) {
    const VecX x = z.head(nx), th = z.segment(nx, nth);
    VecX qdes, qddes, qdddes;
    traj.eval(t, qdes, qddes, qdddes);
    law.eval(t - t0, x.head(n), x.segment(n, n), qdes, qddes, qdddes, th, ev_out);
    plant.set_joint_torques(ev_out.tau);
    VecX dx;
    plant.derivative(t, x, dx);
    dz.resize(z.size());
    dz << dx, ev_out.theta_dot, ev_out.ev.dot(law.settings().Kv.cwiseProduct(ev_out.ev));
  };
  auto V = [&](double t, const VecX& z) {
    const VecX x = z.head(nx);
    VecX qdes, qddes, qdddes;
    traj.eval(t, qdes, qddes, qdddes);
    law.eval(t - t0, x.head(n), x.segment(n, n), qdes, qddes, qdddes, z.segment(nx, nth), ev_out);
    return 0.5 * ev_out.ev.dot(mass(t, x) * ev_out.ev) + law.estimate_energy(z.segment(nx, nth) - true_theta(t0));
  };
  VecX z(nx + nth + 1);
  z << plant.state(), theta, 0.0;
  Balance b;
  b.V0 = V(0.0, z);
  const long steps = std::lround(duration / h);
  VecX k1, k2, k3, k4;
  for (long k = 0; k < steps; ++k) {
    const double t = double(k) * h;
    if (k > 0 && k % per_interval == 0) {  // reset: Taylor shift of the estimates
      const double before = V(t, z);
      VecX th = z.segment(nx, nth);
      law.rebase(th, T);
      z.segment(nx, nth) = th;
      t0 += T;
      ++b.resets;
      b.reset_jumps += V(t, z) - before;
    }
    const double Va = V(t, z), Wa = z[nx + nth];
    F(t, z, k1);
    F(t + 0.5 * h, z + 0.5 * h * k1, k2);
    F(t + 0.5 * h, z + 0.5 * h * k2, k3);
    F(t + h, z + h * k3, k4);
    z += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    plant.set_state(t + h, z.head(nx));
    const double Vb = V(t + h, z), Wb = z[nx + nth];
    if (on_step) on_step(z.segment(nx, nth));
    b.worst_increase = std::max(b.worst_increase, Vb - Va);
    if (check_idle) b.worst_residual = std::max(b.worst_residual, std::fabs((Vb + Wb) - (Va + Wa)));
  }
  b.V_end = V(duration, z);
  b.e_end = ev_out.e.cwiseAbs().maxCoeff();
  return b;
}

// Single link with I(t) = 3 + 0.4 t - 0.05 t^2 (p = 3 terms), d(t) = 5 - 3 t + t^2 (r = 3):
// both exactly polynomial, so each interval's Taylor coefficients are exact. Friction is
// viscous only and compensated exactly (fc = 0 keeps the right-hand side smooth for RK4).
TEST(TaylorLyapunov, NeverIncreasesBetweenResetsSingleLink) {
  const VecX dpoly = (VecX(3) << 5.0, -3.0, 1.0).finished();
  auto plant = testing::make_model("single_link", {{"I0", "1e-300"}, {"I1", "0"}, {"I_poly", "2.999999 0.4 -0.05"},
                                                  {"d0", "0"}, {"d_poly", "5 -3 1"}, {"fc", "0"}, {"fv", "0.01"},
                                                  {"q0", "0.2"}});
  auto& link = dynamic_cast<SingleLinkModel&>(*plant);
  // I0 + I_poly[0] = 3 exactly up to 1e-6; the truth below uses the plant's own parameters.
  const VecX Ipoly_true = (VecX(3) << link.params().I0 + link.params().I_poly[0], 0.4, -0.05).finished();
  TaylorSettings s;
  s.p = 3;
  s.r = 3;
  s.T = 0.01;
  s.Kv = VecX::Constant(1, 20.0);
  s.Lambda = VecX::Constant(1, 10.0);
  s.gamma_k = {VecX::Constant(1, 50.0), VecX::Constant(1, 500.0), VecX::Constant(1, 5000.0)};
  s.gamma_l = {VecX::Constant(1, 2000.0), VecX::Constant(1, 2e4), VecX::Constant(1, 2e5)};
  auto model = std::make_shared<SingleLinkRegressor>(0.01, 0.0, true);
  TaylorAdaptiveLaw law(model, s);
  VecX theta = VecX::Zero(law.theta_size());
  theta[0] = 2.0;  // khat_0: I estimated at 2 instead of 3
  SineTrajectory traj{VecX::Zero(1), VecX::Constant(1, 0.5), VecX::Constant(1, 0.5), VecX::Zero(1)};
  auto truth = [&](double t0) {
    VecX th(law.theta_size());
    th << shifted_poly(Ipoly_true, t0, 3), shifted_poly(dpoly, t0, 3);
    return th;
  };
  auto mass = [&](double t, const VecX&) { return MatX::Constant(1, 1, link.params().inertia(t)); };
  const Balance b = integrate(*plant, law, theta, traj, truth, mass, 1e-4, 2.0, true);
  std::printf("single link: V %.4g -> %.4g over %d resets (sum of reset jumps %.4g); worst step increase %.3e, "
              "balance residual %.3e\n", b.V0, b.V_end, b.resets, b.reset_jumps, b.worst_increase, b.worst_residual);
  EXPECT_LT(b.worst_increase, 1e-9);
  EXPECT_LT(b.worst_residual, 1e-9);
  EXPECT_EQ(b.resets, 199);
  EXPECT_LT(b.V_end, b.V0);
}

// Two-link arm with the two_link_payload regressor (3 parameters, constant: polynomial of
// order 0 < p for any p) and no disturbance: V uses M(q), so this checks the n-DOF law, the
// regressors and Property III together. With p = 1, r = 1 a reset is the identity, so V
// never increases at all; with p = 2 the rate estimates khat_1 (true value 0) are carried
// into khat_0 at each reset (khat_0' = khat_0 + khat_1 T), V jumps there, and only the
// in-interval claim holds (printed: the sum of the jumps).
Balance run_two_link(int p) {
  auto plant = testing::make_model("two_link", {{"fv", "0.1 0.05"}, {"q0", "0.3 -0.5"}, {"qd0", "0 1"}});
  const auto& arm = dynamic_cast<TwoLinkModel&>(*plant);
  TaylorSettings s;
  s.p = p;
  s.r = 1;
  s.T = 0.005;
  s.Kv = VecX::Constant(2, 10.0);
  s.Lambda = VecX::Constant(2, 5.0);
  s.gamma_k = {VecX::Constant(3, 2.0)};
  if (p == 2) s.gamma_k.push_back(VecX::Constant(3, 20.0));
  s.gamma_l = {VecX::Constant(2, 100.0)};
  auto model = std::make_shared<TwoLinkPayloadRegressor>((VecX(2) << 0.1, 0.05).finished(), VecX::Zero(2));
  TaylorAdaptiveLaw law(model, s);
  VecX theta = VecX::Zero(law.theta_size());
  theta.head(3) << 2.0, 0.6, 0.1;  // true (3.4, 0.4, 0.3)
  SineTrajectory traj{VecX::Zero(2), (VecX(2) << 0.5, 0.8).finished(), (VecX(2) << 0.5, 0.3).finished(), VecX::Zero(2)};
  auto truth = [&](double) {
    VecX th = VecX::Zero(law.theta_size());
    th.head(3) << 3.4, 0.4, 0.3;
    return th;
  };
  auto mass = [&](double, const VecX& x) { return MatX(two_link_mass(arm.params(), x.head<2>())); };
  const Balance b = integrate(*plant, law, theta, traj, truth, mass, 1e-4, 2.0, true);
  std::printf("two link p = %d: V %.4g -> %.4g over %d resets (sum of reset jumps %.4g); worst step increase %.3e, "
              "balance residual %.3e\n", p, b.V0, b.V_end, b.resets, b.reset_jumps, b.worst_increase, b.worst_residual);
  return b;
}

TEST(TaylorLyapunov, NeverIncreasesTwoLinkConstantParameters) {
  const Balance b = run_two_link(1);
  EXPECT_LT(b.worst_increase, 1e-9);
  EXPECT_LT(b.worst_residual, 1e-9);
  EXPECT_NEAR(b.reset_jumps, 0.0, 1e-12);
  EXPECT_LT(b.V_end, 0.5 * b.V0);
}

TEST(TaylorLyapunov, NeverIncreasesBetweenResetsTwoLinkWithRateTerms) {
  const Balance b = run_two_link(2);
  EXPECT_LT(b.worst_increase, 1e-9);
  EXPECT_LT(b.worst_residual, 1e-9);
}

// A check that the check can fail: a wrong disturbance model (d has a t^3 term the law cannot
// represent with r = 3, and U = 0) must show V increasing somewhere.
TEST(TaylorLyapunov, ResidueWithoutRobustnessCanIncreaseV) {
  auto plant = testing::make_model("single_link", {{"I1", "0"}, {"d0", "0"}, {"d_poly", "0 0 0 400"}, {"fc", "0"}});
  auto& link = dynamic_cast<SingleLinkModel&>(*plant);
  TaylorSettings s;
  s.p = 1;
  s.r = 1;
  s.T = 0.05;
  s.Kv = VecX::Constant(1, 5.0);
  s.Lambda = VecX::Constant(1, 5.0);
  s.gamma_k = {VecX::Constant(1, 1.0)};
  s.gamma_l = {VecX::Constant(1, 10.0)};
  TaylorAdaptiveLaw law(std::make_shared<SingleLinkRegressor>(0.01, 0.0, true), s);
  VecX theta = VecX::Zero(law.theta_size());
  theta[0] = 3.0;
  SineTrajectory traj{VecX::Zero(1), VecX::Constant(1, 0.5), VecX::Constant(1, 0.5), VecX::Zero(1)};
  auto truth = [&](double t0) {
    VecX th(2);
    th << 3.0, 400.0 * t0 * t0 * t0;  // the order-0 coefficient of d about t0
    return th;
  };
  auto mass = [&](double t, const VecX&) { return MatX::Constant(1, 1, link.params().inertia(t)); };
  const Balance b = integrate(*plant, law, theta, traj, truth, mass, 1e-4, 1.0, false);
  EXPECT_GT(b.worst_increase, 1e-6);
}

// The multi-parameter projection in continuous time: the two-link arm with the 3-parameter
// two_link_payload block, unequal gains (20, 0.2, 2) and a box around the truth that the
// estimates run into (p = r = 1, constant parameters, no disturbance). With the
// gain-weighted projection (projection.h) Vdot = -ev^T Kv ev + kt^T G^-1 (Proj - y)
// <= -ev^T Kv ev, so V never increases, and the estimates stay in P <= 1 (to RK4's error).
TEST(TaylorLyapunov, MultiParameterProjectionNeverIncreasesVAndStaysInTheBox) {
  auto plant = testing::make_model("two_link", {{"fv", "0.1 0.05"}, {"q0", "0.3 -0.5"}, {"qd0", "0 1"}});
  const auto& arm = dynamic_cast<TwoLinkModel&>(*plant);
  TaylorSettings s;
  s.p = 1;
  s.r = 1;
  s.T = 0.005;
  s.Kv = VecX::Constant(2, 10.0);
  s.Lambda = VecX::Constant(2, 5.0);
  s.gamma_k = {(VecX(3) << 20.0, 0.2, 2.0).finished()};
  s.gamma_l = {VecX::Constant(2, 100.0)};
  const VecX rho = (VecX(3) << 3.0, 0.45, 0.3).finished(), sigma = (VecX(3) << 0.8, 0.15, 0.2).finished();
  s.proj_k = {SmoothProjection(rho, sigma, 2.0, 0.5)};
  auto model = std::make_shared<TwoLinkPayloadRegressor>((VecX(2) << 0.1, 0.05).finished(), VecX::Zero(2));
  TaylorAdaptiveLaw law(model, s);
  const SmoothProjection& P = law.settings().proj_k[0];
  VecX theta = VecX::Zero(law.theta_size());
  theta.head(3) << 2.3, 0.5, 0.15;  // true (3.4, 0.4, 0.3), inside P <= 0
  ASSERT_LE(P.P((VecX(3) << 3.4, 0.4, 0.3).finished()), 0.0);
  SineTrajectory traj{VecX::Zero(2), (VecX(2) << 0.5, 0.8).finished(), (VecX(2) << 0.5, 0.3).finished(), VecX::Zero(2)};
  auto truth = [&](double) {
    VecX th = VecX::Zero(law.theta_size());
    th.head(3) << 3.4, 0.4, 0.3;
    return th;
  };
  auto mass = [&](double, const VecX& x) { return MatX(two_link_mass(arm.params(), x.head<2>())); };
  double worst_P = -1e9;
  int near = 0;
  const Balance b = integrate(*plant, law, theta, traj, truth, mass, 1e-4, 4.0, false, [&](const VecX& th) {
    const double p = P.P(th.head(3));
    worst_P = std::max(worst_P, p);
    if (p > 0.5) ++near;
  });
  std::printf("two link, 3-parameter box: V %.4g -> %.4g, worst step increase %.3e, worst P %.9f, steps with "
              "P > 0.5: %d\n", b.V0, b.V_end, b.worst_increase, worst_P, near);
  EXPECT_LT(b.worst_increase, 1e-9);
  EXPECT_LE(worst_P, 1.0 + 1e-6);
  EXPECT_GT(near, 1000);  // the projection did act
  EXPECT_LT(b.V_end, b.V0);
}

// Friction estimated with the parameters (friction = "adapted", seed eq. 27): the single
// link of the first test with viscous friction fv = 0.5 N m s in the plant, estimated from
// 0 together with I(t) and d(t) (phi = (I, fv, fc), the fc entry estimating the plant's 0).
// The friction entries are constant: only their khat_0 adapts, their rate entries stay 0
// and are not in V. V never increases between resets.
TEST(TaylorLyapunov, NeverIncreasesBetweenResetsWithFrictionAdapted) {
  const VecX dpoly = (VecX(3) << 5.0, -3.0, 1.0).finished();
  auto plant = testing::make_model("single_link", {{"I0", "1e-300"}, {"I1", "0"}, {"I_poly", "2.999999 0.4 -0.05"},
                                                  {"d0", "0"}, {"d_poly", "5 -3 1"}, {"fc", "0"}, {"fv", "0.5"},
                                                  {"q0", "0.2"}});
  auto& link = dynamic_cast<SingleLinkModel&>(*plant);
  const VecX Ipoly_true = (VecX(3) << link.params().I0 + link.params().I_poly[0], 0.4, -0.05).finished();
  TaylorSettings s;
  s.p = 3;
  s.r = 3;
  s.T = 0.01;
  s.Kv = VecX::Constant(1, 20.0);
  s.Lambda = VecX::Constant(1, 10.0);
  s.gamma_k = {(VecX(3) << 50.0, 20.0, 20.0).finished(), (VecX(3) << 500.0, 0.0, 0.0).finished(),
               (VecX(3) << 5000.0, 0.0, 0.0).finished()};
  s.gamma_l = {VecX::Constant(1, 2000.0), VecX::Constant(1, 2e4), VecX::Constant(1, 2e5)};
  JointFriction f;
  f.adapted = true;
  f.fv = f.fc = VecX::Zero(1);
  auto model = std::make_shared<SingleLinkRegressor>(f);
  TaylorAdaptiveLaw law(model, s);
  VecX theta = VecX::Zero(law.theta_size());
  theta[0] = 2.0;
  SineTrajectory traj{VecX::Zero(1), VecX::Constant(1, 0.5), VecX::Constant(1, 0.5), VecX::Zero(1)};
  auto truth = [&](double t0) {
    VecX th = VecX::Zero(law.theta_size());
    const VecX I = shifted_poly(Ipoly_true, t0, 3);
    for (int i = 0; i < 3; ++i) th[law.k_offset(i)] = I[i];
    th[law.k_offset(0) + 1] = 0.5;  // fv
    th.segment(law.l_offset(0), 3) = shifted_poly(dpoly, t0, 3);
    return th;
  };
  auto mass = [&](double t, const VecX&) { return MatX::Constant(1, 1, link.params().inertia(t)); };
  VecX theta_end;
  const Balance b = integrate(*plant, law, theta, traj, truth, mass, 1e-4, 2.0, false,
                              [&](const VecX& th) { theta_end = th; });
  std::printf("friction adapted: V %.4g -> %.4g, worst step increase %.3e; fvhat %.4f (true 0.5), fchat %.4f (true 0), "
              "rate entries %.1e %.1e\n", b.V0, b.V_end, b.worst_increase, theta_end[1], theta_end[2],
              theta_end[law.k_offset(1) + 1], theta_end[law.k_offset(2) + 2]);
  EXPECT_LT(b.worst_increase, 1e-9);
  EXPECT_LT(b.V_end, b.V0);
  EXPECT_EQ(theta_end[law.k_offset(1) + 1], 0.0);
  EXPECT_EQ(theta_end[law.k_offset(2) + 2], 0.0);
}

}  // namespace
}  // namespace tvsim
