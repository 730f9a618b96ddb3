#include "engine/sim/step_bus.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace tvsim
