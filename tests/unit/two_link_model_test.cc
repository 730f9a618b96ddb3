// The analytic two-link arm of seed 001 section 6 against independent references: the
// link-1 reduction of eqs. (34)-(35), the energy balance, the conserved momentum of the
// cyclic coordinate q1, and the single link's truth keys.
#include <gtest/gtest.h>

#include <random>

#include "engine/analytic/single_link.h"
#include "engine/analytic/two_link.h"
#include "tests/unit/analytic_loop.h"

namespace tvsim {
namespace {

using testing::make_model;

// Random states and torques; qdd from M^-1 (u - C qd) (the model's derivative), then link 1's
// reduced equation I(t) qdd1 = u1 + d must hold. Both sides are sums of O(100) terms in
// double precision: round-off is ~1e-14 relative, so 1e-12 of the magnitudes involved.
TEST(TwoLinkModel, Link1InertiaAndDisturbanceMatchEqs34And35) {
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const double u2 = 10.0 * U(gen);
    auto m = make_model("two_link", {{"fv", "0.3 0.2"}, {"fc", "1.5 0.5"}, {"u2", std::to_string(u2)}});
    auto& arm = dynamic_cast<TwoLinkModel&>(*m);
    VecX x(4);
    x << 3.0 * U(gen), 3.0 * U(gen), 5.0 * U(gen), 25.0 * U(gen);
    arm.set_state(0.0, x);
    VecX tau(2);
    tau << 100.0 * U(gen), 20.0 * U(gen);
    arm.set_joint_torques(tau);
    VecX dx;
    arm.derivative(0.0, x, dx);
    VecX I, d, f;
    ASSERT_TRUE(arm.truth("link1.I", I));
    ASSERT_TRUE(arm.truth("link1.d", d));
    ASSERT_TRUE(arm.truth("friction", f));
    const double u1 = tau[0] - f[0];
    const double scale = std::fabs(u1) + std::fabs(d[0]) + std::fabs(I[0] * dx[2]) + 1.0;
    EXPECT_NEAR(I[0] * dx[2], u1 + d[0], 1e-12 * scale) << "trial " << trial;
    // I(t) stays in [p1 - p2 - p3^2/p2, p1 - p2] = [2.775, 3.0] kg m^2 (docs/math.md section 4).
    EXPECT_GE(I[0], 2.775 - 1e-15);
    EXPECT_LE(I[0], 3.0 + 1e-15);
    // The oracle's keys: M qdd + bias = tau.
    VecX Mv, bias;
    ASSERT_TRUE(arm.truth("M", Mv));
    ASSERT_TRUE(arm.truth("bias", bias));
    const VecX r = Eigen::Map<const MatX>(Mv.data(), 2, 2) * dx.tail<2>() + bias - tau;
    EXPECT_LT(r.cwiseAbs().maxCoeff(), 1e-12 * (tau.cwiseAbs().maxCoeff() + 100.0));
  }
}

// dE/dt = qd^T M qdd + 1/2 qd^T Mdot qd must equal the power qd^T (tau + (0, u2) - f): this
// holds only because Mdot - 2C is skew-symmetric (Property III), so it checks C against M.
TEST(TwoLinkModel, InstantaneousPowerBalance) {
  std::mt19937 gen(11);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  TwoLinkParams p;
  p.fv = {0.3, 0.2};
  p.u2 = 4.0;
  for (int trial = 0; trial < 200; ++trial) {
    TwoLinkModel arm("arm", p);
    VecX x(4);
    x << 3.0 * U(gen), 3.0 * U(gen), 5.0 * U(gen), 25.0 * U(gen);
    arm.set_state(0.0, x);
    VecX tau(2);
    tau << 50.0 * U(gen), 10.0 * U(gen);
    arm.set_joint_torques(tau);
    VecX dx;
    arm.derivative(0.0, x, dx);
    const Eigen::Vector2d qd = x.tail<2>(), qdd = dx.tail<2>();
    const double s2 = std::sin(x[1]);
    Eigen::Matrix2d Mdot;  // d/dt of M(q): only c2 varies, dc2/dt = -s2 qd2
    Mdot << -2.0 * p.p3 * s2 * qd[1], -p.p3 * s2 * qd[1], -p.p3 * s2 * qd[1], 0.0;
    const double dEdt = qd.dot(two_link_mass(p, x.head<2>()) * qdd) + 0.5 * qd.dot(Mdot * qd);
    const double power = qd.dot(arm.applied_torque() - two_link_friction(p, qd));
    EXPECT_NEAR(dEdt, power, 1e-12 * (std::fabs(power) + 100.0));
  }
}

// The same balance integrated: E(t) - E(0) = integral of the power. The work is integrated
// by the same RK4 as the state (an extra state W' = power), so their difference is RK4's own
// truncation error; at dt = 1e-3 s over 3 s with link 2 spun up to ~20 rad/s it measures
// 4e-10 J on E ~ 40 J and shrinks ~16x when dt halves (checked below: fourth order).
class ArmWithWork : public AnalyticModel {
 public:
  explicit ArmWithWork(TwoLinkModel arm) : arm_(std::move(arm)), w_(0.0) {}
  const std::string& name() const override { return arm_.name(); }
  double time() const override { return arm_.time(); }
  int dof() const override { return 2; }
  VecX q() const override { return arm_.q(); }
  VecX qd() const override { return arm_.qd(); }
  std::vector<std::string> joint_names() const override { return arm_.joint_names(); }
  bool floating_base() const override { return false; }
  Pose base_pose() const override { return {}; }
  Vec3 base_linear_velocity() const override { return Vec3::Zero(); }
  Vec3 base_angular_velocity() const override { return Vec3::Zero(); }
  void set_joint_torques(const VecX& tau) override { arm_.set_joint_torques(tau); }
  MassProperties composite() const override { return {}; }
  Vec3 angular_momentum() const override { return Vec3::Zero(); }
  int state_size() const override { return 5; }
  VecX state() const override {
    VecX x(5);
    x << arm_.state(), w_;
    return x;
  }
  void set_state(double t, const VecX& x) override {
    arm_.set_state(t, x.head<4>());
    w_ = x[4];
  }
  void derivative(double t, const VecX& x, VecX& dx) const override {
    VecX da;
    arm_.derivative(t, x.head<4>(), da);
    const Eigen::Vector2d qd = x.segment<2>(2);
    dx.resize(5);
    dx << da, qd.dot(arm_.applied_torque() - two_link_friction(arm_.params(), qd));
  }
  void declare_channels(Channels&) override {}
  const TwoLinkModel& arm() const { return arm_; }
  double work() const { return w_; }

 private:
  TwoLinkModel arm_;
  double w_;
};

double energy_balance_error(double dt) {
  TwoLinkParams p;
  p.fv = {0.05, 0.2};
  p.u2 = 4.0;
  p.qd0 = {0.5, 0.0};
  ArmWithWork sys{TwoLinkModel("arm", p)};
  const double E0 = sys.arm().energy();
  double worst = 0.0;
  const long steps = std::lround(3.0 / dt);
  for (long k = 0; k < steps; ++k) {
    const double t = double(k) * dt;
    VecX tau(2);
    tau << 20.0 * std::sin(M_PI * t), 0.0;  // held over the step
    sys.set_joint_torques(tau);
    rk4_step(sys, t, dt);
    worst = std::max(worst, std::fabs(sys.arm().energy() - E0 - sys.work()));
  }
  EXPECT_GT(std::fabs(sys.arm().qd()[1]), 10.0);  // link 2 is spinning up (time constant ~2 s)
  return worst;
}

TEST(TwoLinkModel, EnergyBalanceOverASpinUp) {
  const double e1 = energy_balance_error(1e-3), e2 = energy_balance_error(5e-4);
  std::printf("energy balance error: %.3e J at dt = 1 ms, %.3e J at 0.5 ms (ratio %.1f)\n", e1, e2, e1 / e2);
  EXPECT_LT(e1, 1e-8);        // measured 4e-10 J; E ~ 40 J, so 2.5e-10 relative
  EXPECT_GT(e1 / e2, 10.0);   // fourth order: ~16
}

// Without torque or friction q1 is cyclic: (M qd)_1, the angular momentum about the base
// axis, is conserved; RK4 at 1 ms keeps it to ~1e-10 over 2 s at these rates.
TEST(TwoLinkModel, MomentumOfCyclicCoordinateConserved) {
  auto m = make_model("two_link", {{"qd0", "1.0 -20"}, {"q0", "0.2 0.3"}});
  const double L0 = m->angular_momentum()[2];
  double worst = 0.0;
  for (int k = 0; k < 2000; ++k) {
    rk4_step(*m, k * 1e-3, 1e-3);
    worst = std::max(worst, std::fabs(m->angular_momentum()[2] - L0));
  }
  EXPECT_LT(worst, 1e-8 * std::fabs(L0) + 1e-10);
}

TEST(TwoLinkModel, ResolverQuantisesPositionsOnly) {
  auto m = make_model("two_link", {{"q0", "0.123456789 -1"}, {"qd0", "0.1 0.2"}, {"resolver_counts", "156400"}});
  const double count = 2.0 * M_PI / 156400.0;
  EXPECT_NEAR(std::remainder(m->q()[0], count), 0.0, 1e-12);
  EXPECT_LE(std::fabs(m->q()[0] - 0.123456789), 0.5 * count + 1e-15);
  EXPECT_DOUBLE_EQ(m->qd()[0], 0.1);
}

TEST(TwoLinkModel, BadParametersNameTheLine) {
  try {
    make_model("two_link", {{"p1", "1"}, {"p2", "0.4"}, {"p3", "0.9"}});
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("test.xml:4"), std::string::npos) << e.what();
  }
  EXPECT_THROW(make_model("two_link", {{"fv", "1 2 3"}}), InputError);
  EXPECT_THROW(make_model("two_link", {{"typo", "1"}}), InputError);
}

// Single link (seed 001 eq. 21): truth keys give M qdd + bias = tau exactly, and I, Idot, d
// are the seed's functions.
TEST(SingleLinkModel, TruthAndEquation21) {
  auto m = make_model("single_link", {{"q0", "0.1"}, {"qd0", "0.7"}});
  const double t = 0.37;
  m->set_state(t, m->state());
  VecX tau(1);
  tau << 12.0;
  m->set_joint_torques(tau);
  VecX dx;
  m->derivative(t, m->state(), dx);
  VecX I, Id, d, Mv, bias;
  ASSERT_TRUE(m->truth("I", I) && m->truth("Idot", Id) && m->truth("d", d) && m->truth("M", Mv) && m->truth("bias", bias));
  EXPECT_NEAR(I[0], 3.0 + 1.5 * std::sin(4 * M_PI * t), 1e-14);
  EXPECT_NEAR(Id[0], 1.5 * 4 * M_PI * std::cos(4 * M_PI * t), 1e-13);
  EXPECT_NEAR(d[0], 120.0 * std::sin(3 * M_PI * t), 1e-12);
  // eq. (21): I qdd + Idot qd + fc sgn(qd) + fv qd = tau + d
  EXPECT_NEAR(I[0] * dx[1] + Id[0] * 0.7 + 3.0 + 0.01 * 0.7, 12.0 + d[0], 1e-12);
  EXPECT_NEAR(Mv[0] * dx[1] + bias[0], 12.0, 1e-12);
}

}  // namespace
}  // namespace tvsim
