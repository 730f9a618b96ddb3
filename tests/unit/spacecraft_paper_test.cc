// The analytic rigid body and seed 000's plant with H1(t) = H (1 - m exp(-eta t)),
// against conserved quantities and closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "engine/analytic/spacecraft_paper.h"
#include "tvsim/attitude.h"
#include "tvsim/error.h"
#include "tests/unit/sac_loop.h"

namespace tvsim {
namespace {

using sac_test::make_params;

std::unique_ptr<AnalyticModel> make(const std::string& model, const std::vector<std::pair<std::string, std::string>>& kv) {
  AnalyticSpec spec;
  spec.model = model;
  spec.name = "sc";
  spec.params = make_params("analytic", kv);
  SceneSpec scene;
  return analytic_models().at(model)(spec, scene);
}

void run(AnalyticModel& m, double T, double h) {
  const long n = std::lround(T / h);
  for (long k = 0; k < n; ++k) rk4_step(m, double(k) * h, h);
}

TEST(RigidBody, TorqueFreeTumbleConservesEnergyAndWorldMomentum) {
  // Full (non-diagonal) inertia, tumbling near the intermediate axis: RK4 at 1 ms over
  // 100 s. Energy and world angular momentum are invariants; RK4's error per step is
  // O(h^5) |w|^5 ~ 1e-15, so after 1e5 steps 1e-10 relative is a safe bound.
  auto m = make("rigid_body", {{"inertia", "20 1.2 0.9 17 1.4 15"}, {"w0", "0.05 1.0 0.04"}, {"quat0", "0.9 0.1 -0.3 0.2"}});
  auto& rb = dynamic_cast<RigidBodyModel&>(*m);
  const double E0 = rb.kinetic_energy();
  const Vec3 L0 = rb.angular_momentum();
  double worstE = 0, worstL = 0;
  for (int k = 0; k < 100000; ++k) {
    rk4_step(*m, k * 1e-3, 1e-3);
    worstE = std::max(worstE, std::abs(rb.kinetic_energy() - E0) / E0);
    worstL = std::max(worstL, (rb.angular_momentum() - L0).norm() / L0.norm());
  }
  std::printf("rigid body, 100 s at 1 ms: worst relative energy error %.2e, momentum %.2e\n", worstE, worstL);
  EXPECT_LT(worstE, 1e-10);
  EXPECT_LT(worstL, 1e-10);
}

TEST(RigidBody, ConstantTorqueSpinsUpAboutAPrincipalAxis) {
  // H = diag(20, 17, 15), tau = (0, 0, 3): wz(t) = 3 t / 15, the attitude a rotation about z by 0.1 t^2.
  auto m = make("rigid_body", {{"inertia", "20 0 0 17 0 15"}});
  m->set_base_torque(Vec3(0, 0, 3));
  run(*m, 5.0, 1e-3);
  EXPECT_NEAR(m->base_angular_velocity().z(), 1.0, 1e-12);
  const Quat expect(Eigen::AngleAxisd(0.1 * 25.0, Vec3::UnitZ()));
  EXPECT_LT(attitude::angle_between(m->base_pose().q, expect), 1e-11);
}

TEST(SpacecraftPaper, SpinWithoutHdotTermKeepsItsRateAndWithItKeepsBodyMomentum) {
  // Spin about a principal axis, no torque. The seed's model (tau = H1 wdot + w x H1 w)
  // gives wdot = 0; with the Hdot w term d(H1 w)/dt = 0, so w(t) = w0 v(0) / v(t).
  const std::vector<std::pair<std::string, std::string>> base = {
      {"H", "20 0 0 17 0 15"}, {"m", "0.08"}, {"eta", "0.2"}, {"w0", "0 0 0.5"}};
  auto paper = make("spacecraft_paper", base);
  auto kv = base;
  kv.push_back({"hdot_term", "true"});
  auto full = make("spacecraft_paper", kv);
  run(*paper, 20.0, 1e-3);
  run(*full, 20.0, 1e-3);
  const double v0 = 1 - 0.08, v20 = 1 - 0.08 * std::exp(-0.2 * 20.0);
  EXPECT_NEAR(paper->base_angular_velocity().z(), 0.5, 1e-13);
  EXPECT_NEAR(full->base_angular_velocity().z(), 0.5 * v0 / v20, 1e-12);
}

TEST(SpacecraftPaper, TruthAndCompositeGiveTheInertiaOfTheSeed) {
  auto m = make("spacecraft_paper", {{"H", "20 1.2 0.9 17 1.4 15"}, {"m", "0.08"}, {"eta", "0.2"}, {"x0", "0.3 -0.2 0.1"}});
  run(*m, 3.0, 1e-2);
  const double t = m->time();
  EXPECT_NEAR(t, 3.0, 1e-12);
  const double v = 1 - 0.08 * std::exp(-0.2 * t);
  VecX H1, H, vv;
  ASSERT_TRUE(m->truth("H1", H1));
  ASSERT_TRUE(m->truth("H", H));
  ASSERT_TRUE(m->truth("v", vv));
  EXPECT_NEAR(vv[0], v, 1e-15);
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(H1[i], v * H[i], 1e-13);
  EXPECT_NEAR(m->composite().inertia(0, 1), 1.2 * v, 1e-13);
  EXPECT_NEAR(m->composite_inertia_rate()(2, 2), 15 * 0.08 * 0.2 * std::exp(-0.2 * t), 1e-13);
  // x0 is the Gibbs vector of the initial attitude
  auto m0 = make("spacecraft_paper", {{"H", "20 1.2 0.9 17 1.4 15"}, {"eta", "0.2"}, {"x0", "0.3 -0.2 0.1"}});
  EXPECT_LT((attitude::gibbs_from_quat(m0->base_pose().q) - Vec3(0.3, -0.2, 0.1)).norm(), 1e-15);
}

TEST(SpacecraftPaper, TorqueLimitSaturatesEachAxis) {
  auto m = make("spacecraft_paper", {{"H", "20 0 0 17 0 15"}, {"eta", "0.2"}, {"torque_limit", "10"}});
  m->set_base_torque(Vec3(25, -3, -40));
  EXPECT_EQ(m->applied_base_torque(), Vec3(10, -3, -10));
}

TEST(SpacecraftPaper, BadParametersNameTheirLine) {
  auto expect_error = [](const std::vector<std::pair<std::string, std::string>>& kv, const std::string& what) {
    try {
      make("spacecraft_paper", kv);
      ADD_FAILURE() << "no error for " << what;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("test.xml:"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  expect_error({{"H", "20 0 0 17 0 15"}, {"m", "1.0"}, {"eta", "0.2"}}, "'m'");
  expect_error({{"H", "20 0 0 -17 0 15"}, {"eta", "0.2"}}, "positive definite");
  expect_error({{"H", "20 0 0 17 0 15"}, {"eta", "0"}}, "'eta'");
  expect_error({{"H", "20 0 0 17 0 15"}, {"eta", "0.2"}, {"x0", "0 0 0"}, {"quat0", "1 0 0 0"}}, "not both");
  expect_error({{"H", "20 0 0 17 0 15"}, {"eta", "0.2"}, {"mass_typo", "3"}}, "mass_typo");
}

}  // namespace
}  // namespace tvsim
