#include "engine/sim/step_bus.h"

#include <gtest/gtest.h>

#include "tests/unit/analytic_loop.h"

#include <stdexcept>
#include <string>
#include <vector>

namespace tvsim {
namespace {

TEST(StepBus, CallsEachSubscriberAtItsPeriodInSubscriptionOrder) {
  StepBus bus(0.001);
  std::vector<std::string> calls;
  bus.subscribe("every", Phase::PreStep, 0.0, [&](const StepInfo& s) { calls.push_back("a" + std::to_string(s.step)); });
  bus.subscribe("third", Phase::PreStep, 0.003, [&](const StepInfo& s) { calls.push_back("b" + std::to_string(s.step)); });
  bus.subscribe("post", Phase::PostStep, 0.002, [&](const StepInfo& s) { calls.push_back("p" + std::to_string(s.step)); });
  for (long k = 0; k < 4; ++k) {
    bus.run(Phase::PreStep, k, k * 0.001);
    bus.run(Phase::PostStep, k + 1, (k + 1) * 0.001);
  }
  std::vector<std::string> want = {"a0", "b0", "a1", "p2", "a2", "a3", "b3", "p4"};
  EXPECT_EQ(calls, want);
}

TEST(StepBus, PeriodMustBeAWholeMultipleOfTheStep) {
  StepBus bus(0.001);
  EXPECT_THROW(bus.subscribe("ctl", Phase::PreStep, 0.0015, [](const StepInfo&) {}), std::invalid_argument);
  EXPECT_THROW(bus.subscribe("ctl", Phase::PreStep, -0.002, [](const StepInfo&) {}), std::invalid_argument);
  EXPECT_THROW(bus.subscribe("ctl", Phase::PreStep, 0.0004, [](const StepInfo&) {}), std::invalid_argument);
  EXPECT_NO_THROW(bus.subscribe("ctl", Phase::PreStep, 0.002, [](const StepInfo&) {}));
  // 0.1 / 0.001 is 100.00000000000001 in doubles: a whole multiple within round-off.
  EXPECT_EQ(StepBus::period_steps(0.1, 0.001), 100);
  EXPECT_EQ(StepBus::period_steps(0.0015, 0.001), -1);
}

TEST(StepBus, TheMessageNamesTheSubscriber) {
  StepBus bus(0.001);
  try {
    bus.subscribe("sac", Phase::PreStep, 0.0025, [](const StepInfo&) {});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'sac'"), std::string::npos);
  }
}

// A controller spec built in code meets the same check as a scene's, in the run loop: the
// one rule and message of engine/spec/steps.h, at the controller's line.
TEST(ControllerPeriod, ASpecBuiltInCodeIsCheckedByTheRunLoopAtTheControllersLine) {
  for (double period : {1.5e-4, -1e-3, 5e-5}) {
    try {
      testing::Loop loop(testing::make_model("single_link", {}, "link"), "pd",
                         testing::make_params("controller", {{"Kp", "1"}, {"Kd", "1"}}), 1e-4, period, 0.01);
      FAIL() << "period " << period << " s was accepted";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("test.xml:1: error: <controller>: attribute 'period'"), std::string::npos) << what;
      EXPECT_NE(what.find("not a positive integer multiple of the time step dt = 0.0001 s"), std::string::npos) << what;
    }
  }
  testing::Loop ok(testing::make_model("single_link", {}, "link"), "pd",
                   testing::make_params("controller", {{"Kp", "1"}, {"Kd", "1"}}), 1e-4, 3e-4, 0.01);
  long calls = 0;
  ok.run([&](double) { ++calls; });
  EXPECT_EQ(calls, 34);  // t = 0, 0.3 ms, ..., 9.9 ms: every third of the 100 steps, and not at 10 ms
}

}  // namespace
}  // namespace tvsim
