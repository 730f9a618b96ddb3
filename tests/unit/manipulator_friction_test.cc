// Friction estimated as constant parameters of the regressor (regressor.h, JointFriction;
// seed 001 eq. 27): the adapted columns reproduce the known compensation, the friction
// entries are constant (no Taylor terms beyond khat0), and bad settings name their line.
#include <gtest/gtest.h>

#include <random>

#include "controllers/manipulator/regressor.h"
#include "tests/unit/analytic_loop.h"

namespace tvsim {
namespace {

double sgn(double v) { return (v > 0.0) - (v < 0.0); }

JointFriction adapted(int n, bool sign_of_qr = true) {
  JointFriction f;
  f.adapted = true;
  f.sign_of_qr = sign_of_qr;
  f.fv = f.fc = VecX::Zero(n);
  return f;
}

// Y1_adapted (phi, fv, fc) = Y1_known phi + fv qd + fc sgn(qr_dot) (the known model's
// compensation with the same coefficients), and Y2 has no friction part.
TEST(JointFriction, AdaptedColumnsReproduceTheKnownCompensation) {
  std::mt19937 gen(17);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const double fv = 0.5 * (1 + U(gen)), fc = 3.0 * (1 + U(gen));
    for (bool qr : {true, false}) {
      const SingleLinkRegressor known(fv, fc, qr), free(adapted(1, qr));
      ASSERT_EQ(free.num_params(), 3);
      EXPECT_EQ(free.param_names(), (std::vector<std::string>{"Ihat", "fvhat", "fchat"}));
      EXPECT_EQ(free.constant_params(), (std::vector<bool>{false, true, true}));
      const VecX q = VecX::Constant(1, U(gen)), qd = VecX::Constant(1, 3 * U(gen)), qr_dot = VecX::Constant(1, U(gen)),
                 qrr = VecX::Constant(1, 5 * U(gen)), v = VecX::Constant(1, U(gen));
      const double I = 3 + U(gen);
      const VecX phi = (VecX(3) << I, fv, fc).finished();
      const VecX lhs = free.Y1(q, qd, qr_dot, qrr) * phi + free.known_torque(q, qd, qr_dot);
      const VecX rhs = known.Y1(q, qd, qr_dot, qrr) * VecX::Constant(1, I) + known.known_torque(q, qd, qr_dot);
      EXPECT_NEAR(lhs[0], rhs[0], 1e-12 * (1 + std::fabs(rhs[0])));
      EXPECT_NEAR(lhs[0] - I * qrr[0], fv * qd[0] + fc * sgn(qr ? qr_dot[0] : qd[0]), 1e-12 * (1 + std::fabs(lhs[0])));
      EXPECT_NEAR((free.Y2(q, v) * phi)[0], I * v[0], 1e-14);
    }
    // two links: (p1, p2, p3, fv1, fv2, fc1, fc2)
    const VecX fv2 = (VecX(2) << fv, 0.3).finished(), fc2 = (VecX(2) << fc, 1.0).finished();
    const TwoLinkPayloadRegressor known(fv2, fc2), free(adapted(2));
    ASSERT_EQ(free.num_params(), 7);
    EXPECT_EQ(free.param_names(),
              (std::vector<std::string>{"p1hat", "p2hat", "p3hat", "fv1hat", "fv2hat", "fc1hat", "fc2hat"}));
    VecX q(2), qd(2), qr_dot(2), qrr(2), v(2);
    q << 3 * U(gen), 3 * U(gen);
    qd << 5 * U(gen), 20 * U(gen);
    qr_dot << 5 * U(gen), 5 * U(gen);
    qrr << 10 * U(gen), 10 * U(gen);
    v << U(gen), U(gen);
    const VecX p = (VecX(3) << 3.4, 0.4, 0.3).finished();
    VecX phi(7);
    phi << p, fv2, fc2;
    const VecX lhs = free.Y1(q, qd, qr_dot, qrr) * phi + free.known_torque(q, qd, qr_dot);
    const VecX rhs = known.Y1(q, qd, qr_dot, qrr) * p + known.known_torque(q, qd, qr_dot);
    EXPECT_LT((lhs - rhs).cwiseAbs().maxCoeff(), 1e-12 * (1 + rhs.cwiseAbs().maxCoeff()));
    EXPECT_LT((free.Y2(q, v) * phi - known.Y2(q, v) * p).cwiseAbs().maxCoeff(), 1e-13);
    EXPECT_EQ(free.known_torque(q, qd, qr_dot).cwiseAbs().maxCoeff(), 0.0);
  }
}

std::string init_error(std::initializer_list<std::pair<const char*, std::string>> kv) {
  try {
    testing::Loop loop(testing::make_model("single_link", {}, "link"), "taylor_adaptive",
                       testing::make_params("controller", kv), 1e-3, 1e-3, 0.01);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(JointFriction, BadSettingsNameTheirLine) {
  const std::string a = init_error({{"model", "single_link"}, {"friction", "adapted"}, {"fc", "3"}, {"Kv", "1"},
                                    {"Lambda", "1"}});
  EXPECT_NE(a.find("test.xml:4"), std::string::npos) << a;
  EXPECT_NE(a.find("give their initial estimates in khat0"), std::string::npos) << a;
  const std::string b = init_error({{"model", "single_link"}, {"friction", "estimated"}, {"Kv", "1"}, {"Lambda", "1"}});
  EXPECT_NE(b.find("test.xml:3"), std::string::npos) << b;
  // The run loop checks the type's declared parameters before the controller's own init.
  EXPECT_NE(b.find("expected one of known, adapted"), std::string::npos) << b;
  // a friction entry of a rate block is constant: its gain must be 0
  const std::string c = init_error({{"model", "single_link"}, {"friction", "adapted"}, {"Kv", "1"}, {"Lambda", "1"},
                                    {"p", "2"}, {"khat1_gamma", "100 1 1"}});
  EXPECT_NE(c.find("test.xml:7"), std::string::npos) << c;
  EXPECT_NE(c.find("'fvhat') is a constant parameter"), std::string::npos) << c;
  EXPECT_EQ(init_error({{"model", "single_link"}, {"friction", "adapted"}, {"Kv", "1"}, {"Lambda", "1"}, {"p", "2"},
                        {"khat1_gamma", "100 0 0"}, {"khat0", "3 0 0"}}),
            "");
}

}  // namespace
}  // namespace tvsim
