// The smoothed switching gain of SAC (controllers/attitude/attitude_controller.h): a
// boundary layer on sigma = s^T Y ahat that keeps kD = P + kappa I >= P (kappa >= 0), with
//   Vdot <= -s^T P s / v                 outside the layer (sigma <= 0 or sigma >= phi),
//   Vdot <= (m^2 phi / 4 - s^T P s) / v  inside it (0 < sigma < phi),
// checked against Vdot measured by a central difference of V along the closed-loop vector
// field of the paper's plant (an independent reference: no use of the formula for Vdot).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "controllers/attitude/attitude_controller.h"
#include "engine/analytic/spacecraft_paper.h"
#include "tests/unit/sac_loop.h"
#include "tvsim/attitude.h"

namespace tvsim {
namespace {

using namespace tvsim::sac_test;

std::string fmt_double(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

TEST(SacGain, BoundaryLayerKappaIsNeverNegative) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double phi = 0.01;
  long inside_negative = 0;
  for (int i = 0; i < 100000; ++i) {
    const double sigma = 0.03 * u(rng), s2 = std::pow(10.0, 4.0 * u(rng) - 2.0);
    const double k = sac_kappa(sigma, s2, phi);
    ASSERT_GE(k, 0.0) << "sigma " << sigma << " s^T s " << s2;
    if (sigma < 0.0 && sigma > -phi) ++inside_negative;
    // equal to the sign law outside the layer, below it inside
    if (sigma <= 0.0 || sigma >= phi) {
      EXPECT_DOUBLE_EQ(k, sac_kappa(sigma, s2, 0.0));
    }
    else EXPECT_LE(k, sac_kappa(sigma, s2, 0.0));
  }
  EXPECT_GT(inside_negative, 10000);  // the range where the seed's sat(sigma/phi) form goes negative was sampled
}

// The paper's plant (m = 0.08, eta = 0.2, no Hdot w term) with the sat law of
// scenes/paper_sac.xml, at random states near the desired trajectory so that sigma falls
// inside and outside the layer. For each state z at time t: tau and ahat_dot = -Gamma Y^T s
// from the controller, zdot = f(t, z) from the plant, and
//   Vdot = (V(t + e, z + e zdot) - V(t - e, z - e zdot)) / (2 e),   e = 1e-6 s,
// where V is the controller's own Lyapunov function (seed 000, eq. 10) at that state.
TEST(Sac, BoundaryLayerLawKeepsVdotNonPositiveOutsideTheLayer) {
  const double phi = 0.01, m = 0.08, P = 30.0, Gamma = 200.0;
  AnalyticSpec spec;
  spec.model = "spacecraft_paper";
  spec.name = "sc";
  spec.params = make_params("analytic", paper_plant(m));
  SceneSpec scene;
  auto plant = analytic_models().at("spacecraft_paper")(spec, scene);
  auto& sc = dynamic_cast<SpacecraftPaperModel&>(*plant);
  ControllerRegistry reg;
  register_attitude_controllers(reg);
  NullChannels ch;
  const DesiredAttitude xd = DesiredAttitude::paper_example();

  // V at (t, z) with z = (quaternion, w, ahat): a fresh controller whose ahat(0) is z's.
  auto evaluate = [&](double t, const VecX& x, const attitude::Vec6& ahat, Vec3* tau, attitude::Vec6* ahat_dot,
                      double* sigma, double* sTPs, double* kappa) {
    std::vector<std::pair<std::string, std::string>> kv = {
        {"Lambda", "1"}, {"P", fmt_double(P)}, {"Gamma", fmt_double(Gamma)}, {"law", "sat"}, {"phi", fmt_double(phi)}};
    std::string a;
    for (int j = 0; j < 6; ++j) a += (j ? " " : "") + fmt_double(ahat[j]);
    kv.push_back({"ahat0", a});
    const ParamMap cp = make_params("controller", kv);
    auto ctl = reg.create("sac");
    auto* att = dynamic_cast<AttitudeController*>(ctl.get());
    ControllerContext ctx;
    ctx.name = "ctl";
    ctx.plant = plant.get();
    ctx.params = &cp;
    ctx.channels = &ch;
    ctx.dt = ctx.period = 1e-3;
    ctl->init(ctx);
    ctl->reset();
    VecX xn = x;
    xn.head<4>().normalize();
    plant->set_state(t, xn);
    ctl->update(t, *plant);
    const auto& tr = att->tracking();
    if (tau) *tau = att->torque();
    if (ahat_dot) *ahat_dot = -Gamma * tr.Y.transpose() * tr.s;
    if (sigma) *sigma = tr.s.dot(tr.Y * ahat);
    if (sTPs) *sTPs = P * tr.s.squaredNorm();
    if (kappa) *kappa = att->kappa();
    return att->lyapunov();
  };

  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int n_in = 0, n_out = 0;
  double worst_out = -1e300, worst_in = -1e300, worst_formula = 0.0, kappa_min = 1e300;
  for (int trial = 0; trial < 4000; ++trial) {
    const double t = 40.0 * (0.5 + 0.5 * u(rng));
    // attitude near x_d(t), rate near the desired one: errors of 1e-4 .. 1e-2
    const double scale = std::pow(10.0, -3.0 + u(rng));
    const Vec3 x = xd.value(t) + scale * Vec3(u(rng), u(rng), u(rng));
    const Vec3 xdot = xd.rate(t) + scale * Vec3(u(rng), u(rng), u(rng));
    const Vec3 w = attitude::gibbs_kinematics_inverse(x) * xdot;
    const Quat q = attitude::quat_from_gibbs(x);
    VecX z(7);
    z << q.w(), q.x(), q.y(), q.z(), w;
    attitude::Vec6 ahat;
    const attitude::Vec6 a = attitude::inertia_to_params((Mat3() << 20, 1.2, 0.9, 1.2, 17, 1.4, 0.9, 1.4, 15).finished());
    for (int j = 0; j < 6; ++j) ahat[j] = a[j] * (1.0 + 0.5 * u(rng));
    Vec3 tau;
    attitude::Vec6 adot;
    double sigma, sTPs, kappa;
    evaluate(t, z, ahat, &tau, &adot, &sigma, &sTPs, &kappa);
    kappa_min = std::min(kappa_min, kappa);
    plant->set_state(t, z);
    plant->set_base_torque(tau);
    VecX dz;
    plant->derivative(t, z, dz);
    const double e = 1e-6;
    const double Vp = evaluate(t + e, z + e * dz, ahat + e * adot, nullptr, nullptr, nullptr, nullptr, nullptr);
    const double Vm = evaluate(t - e, z - e * dz, ahat - e * adot, nullptr, nullptr, nullptr, nullptr, nullptr);
    const double Vdot = (Vp - Vm) / (2.0 * e);
    const double v = sc.v(t);
    // the derivation's value, (1/v) [(1 - v) sigma - s^T kD s], as a check of the check
    const double formula = ((1.0 - v) * sigma - sTPs - kappa * sTPs / P) / v;
    const double tol = 1e-6 * (1.0 + std::fabs(sigma) + sTPs + kappa * sTPs / P);
    worst_formula = std::max(worst_formula, std::fabs(Vdot - formula) / tol);
    if (sigma <= 0.0 || sigma >= phi) {
      ++n_out;
      worst_out = std::max(worst_out, Vdot + sTPs / v - tol);
      EXPECT_LE(Vdot, -sTPs / v + tol) << "outside the layer: sigma " << sigma;
    } else {
      ++n_in;
      worst_in = std::max(worst_in, Vdot - (m * m * phi / 4.0 - sTPs) / v - tol);
      EXPECT_LE(Vdot, (m * m * phi / 4.0 - sTPs) / v + tol) << "inside the layer: sigma " << sigma;
    }
  }
  std::printf("states outside the layer %d, inside %d; largest Vdot + s'Ps/v outside %.3e, largest excess over "
              "(m^2 phi/4 - s'Ps)/v inside %.3e W; |Vdot - formula| <= %.3f tol; smallest kappa %.3e\n",
              n_out, n_in, worst_out, worst_in, worst_formula, kappa_min);
  EXPECT_GT(n_in, 200);
  EXPECT_GT(n_out, 200);
  EXPECT_LT(worst_formula, 1.0);
  EXPECT_GE(kappa_min, 0.0);
}

// The closed loop of scenes/paper_sac.xml with the sat law (1 ms, 40 s): kappa >= 0 at
// every update, so kD >= P throughout.
TEST(Sac, BoundaryLayerGainStaysNonNegativeInClosedLoop) {
  const std::vector<std::pair<std::string, std::string>> g = {
      {"Lambda", "1"}, {"P", "30"}, {"Gamma", "200"}, {"ahat0", kHalfAhat}, {"law", "sat"}, {"phi", "0.01"}};
  long negative = 0, n = 0;
  double kmin = 0.0;
  run_loop("spacecraft_paper", paper_plant(0.08), "sac", g, 40.0, 1e-3, 1, [&](const AttitudeController& att) {
    ++n;
    if (att.kappa() < 0.0) ++negative;
    kmin = std::min(kmin, att.kappa());
  });
  std::printf("closed loop: kappa < 0 at %ld of %ld updates (smallest %.3e N m s)\n", negative, n, kmin);
  EXPECT_EQ(negative, 0);
}

}  // namespace
}  // namespace tvsim
