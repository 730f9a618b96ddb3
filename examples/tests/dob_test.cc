// The DOB controller under tvsim's test kit. The scene is tvsim's own single link of seed
// 001 (installed with tvsim): I(t) = 3 + 1.5 sin(4 pi t) kg m^2, d(t) = 120 sin(3 pi t) N m,
// Coulomb and viscous friction, q_d = 0.5 sin(pi t) rad, RK4 at 0.1 ms, control every 1 ms.
// Its two twins are the paper's equation (plant=analytic) and a Bullet multibody whose
// inertia comes from a mass sliding along the link (plant=bullet).
#include <tvsim/testing.h>

#include <gtest/gtest.h>

#include <cstdio>

#include "dob_controller.h"

namespace tt = tvsim::testing;

namespace {

// The same feedback for both: Kp e + Kd e_dot with the nominal inertia's feed-forward;
// the DOB adds its estimate of everything the nominal model misses.
const std::map<std::string, std::string> kFeedback = {{"Kp", "2000"}, {"Kd", "100"}};

tt::Scenario scene(const std::string& plant) {
  // The twins model Coulomb friction differently at a reversal (eq. 21's fc sgn(qd); the
  // Bullet joint sticks with qd = 0 while the other torques stay within fc), so they are
  // compared without it.
  tt::Scenario s = tt::Scenario::installed("single_link_taylor.xml");
  s.set("fc", "0").plant(plant).duration(2.0).record({"link*", "ctl.*"});
  return s;
}

tt::RunResult run_dob(const std::string& plant) {
  std::map<std::string, std::string> p = kFeedback;
  p["I0"] = "3";
  p["L"] = "200";
  return scene(plant).controller("ctl", example::make_dob_controller, p, example::dob_params()).run();
}

tt::RunResult run_pd(const std::string& plant) {
  std::map<std::string, std::string> p = kFeedback;
  p.insert({{"inertia", "3"}, {"amplitude", "0.5"}, {"frequency", "0.5"}, {"transient", "0.5"}});
  return scene(plant).controller("ctl", "pd", p).run();  // tvsim's built-in joint PD
}

TEST(Dob, TracksOnTheAnalyticAndTheBulletSingleLink) {
  for (const char* plant : {"analytic", "bullet"}) {
    const tt::RunResult r = run_dob(plant);
    ASSERT_TRUE(r.ok()) << plant << ": " << r.reason;
    const double rms = r.metric("ctl.e1_rms");
    std::printf("[ measured ] %s: RMS error after 0.5 s %.3g rad, peak %.3g rad\n", plant, rms,
                r.metric("ctl.e1_peak"));
    EXPECT_LT(rms, 5e-3) << plant;
    // The metric the controller publishes equals the RMS of its logged error channel.
    const tt::ChannelDiff e = tt::against(r.history, "ctl.e1", [](double) { return 0.0; }, 0.5);
    EXPECT_NEAR(e.rms, rms, 0.05 * rms) << plant;
  }
}

TEST(Dob, AnalyticAndBulletTwinsAgree) {
  const tt::RunResult a = run_dob("analytic"), b = run_dob("bullet");
  ASSERT_TRUE(a.ok() && b.ok());
  // The analytic plant logs link.q1; the Bullet twin, a body link_bt, its joint joint1.
  const tt::History bh = b.history.renamed({{"link_bt.joint1.q", "link.q1"}, {"link_bt.joint1.qd", "link.qd1"}});
  const tt::Comparison c = tt::compare(a.history, bh, {"link.q1", "link.qd1", "ctl.*"});
  std::printf("[ measured ] analytic vs Bullet:\n%s", c.report().c_str());
  EXPECT_LT(c["link.q1"].max_abs, 1e-7) << c.report();
  EXPECT_LT(c["ctl.tau1"].max_abs, 1e-3 * c["ctl.tau1"].scale) << c.report();
}

// The claim of this example: the observer cuts PD's RMS tracking error at least tenfold.
TEST(Dob, BeatsThePdBaselineTenfold) {
  for (const char* plant : {"analytic", "bullet"}) {
    const double dob = run_dob(plant).metric("ctl.e1_rms"), pd = run_pd(plant).metric("ctl.e1_rms");
    std::printf("[ measured ] %s: RMS error PD %.3g rad, DOB %.3g rad: %.1f times smaller\n", plant, pd, dob, pd / dob);
    EXPECT_GT(pd / dob, 10.0) << plant;
  }
}

// Bad parameters are refused with the scene's line, as tvsim run would refuse them.
TEST(Dob, RefusesAnUnknownParameter) {
  std::map<std::string, std::string> p = kFeedback;
  p["I0"] = "3";
  p["l"] = "200";
  EXPECT_THROW(scene("analytic").controller("ctl", example::make_dob_controller, p, example::dob_params()).run(),
               tvsim::InputError);
}

}  // namespace
