// StepSchedule (tvsim/schedule.h), the one rule of everything periodic, against its closed
// form in integer arithmetic: event m of a period of r = p / q steps (p, q whole) is at step
// floor(m p / q + 1/2) = floor((2 m p + q) / (2 q)), exactly; a whole period n is every n-th
// step. And the users of the rule (the step bus, the log, sensors, the frame recorder's
// cameras, the Taylor interval clock) schedule by it.
#include <gtest/gtest.h>

#include <cstdint>
#include <stdexcept>

#include "controllers/manipulator/interval_clock.h"
#include "engine/io/log_schedule.h"
#include "engine/sim/step_bus.h"
#include "engine/spec/steps.h"
#include "tvsim/schedule.h"

namespace tvsim {
namespace {

// Step of event m for r = p / q steps per event, in integers.
long closed_form_step(std::int64_t m, std::int64_t p, std::int64_t q) { return long((2 * m * p + q) / (2 * q)); }

TEST(StepSchedule, AWholePeriodIsEveryNthStepWhateverItsDecimalRoundOff) {
  // 0.002 / 1e-4 = 19.999999999999996 in binary: 20 steps.
  const StepSchedule s = StepSchedule::period(0.002, 1e-4);
  EXPECT_EQ(s.every_steps(), 20);
  for (long k = 0; k < 2000000; ++k) {
    ASSERT_EQ(s.due(k), k % 20 == 0) << k;
    if (k % 997 == 0) {
      ASSERT_EQ(s.last_event(k), k / 20) << k;
    }
  }
  EXPECT_EQ(s.step_of(123456789), 20L * 123456789);
  EXPECT_EQ(whole_multiple(0.002, 1e-4), 20);
  EXPECT_EQ(whole_multiple(0.1, 0.01), 10);  // 0.1 / 0.01 = 9.999999999999998
  EXPECT_EQ(whole_multiple(0.0025, 0.001), 0);
  EXPECT_EQ(whole_multiple(0.001, 0.002), 0);  // below one step
  EXPECT_EQ(whole_multiple(1.0 + 2e-9, 1.0), 0);   // beyond the tolerance
  EXPECT_EQ(whole_multiple(1.0 + 0.5e-9, 1.0), 1); // within it
}

TEST(StepSchedule, AFractionalPeriodTakesTheNearestStepToEachMultiple) {
  struct Case { double period, dt; std::int64_t p, q; };
  for (const Case& c : {Case{0.0025, 0.001, 5, 2},          // r = 2.5: ties go to the later step
                        Case{1.0 / 300.0, 0.001, 10, 3},     // r = 10/3, not exact in binary
                        Case{0.0007, 0.0001, 7, 1}}) {       // whole: 6.999999999999999 steps
    SCOPED_TRACE(c.period);
    const StepSchedule s = StepSchedule::period(c.period, c.dt);
    if (c.q == 1) {
      EXPECT_EQ(s.every_steps(), c.p);
      continue;
    }
    EXPECT_EQ(s.every_steps(), 0);
    long next_m = 0;
    for (long k = 0; k < 3000000; ++k) {
      const bool due = closed_form_step(next_m, c.p, c.q) == k;
      ASSERT_EQ(s.due(k), due) << "step " << k;
      if (due) ++next_m;
      if (k % 1009 == 0) {
        ASSERT_EQ(s.last_event(k), next_m - 1) << k;
      }
    }
    // Long runs: event m at m ~ 1e11 (10^11 r steps) is still exactly where the closed form
    // puts it; a time grown by adding the period (t += period) is off by many steps there.
    for (std::int64_t m : {std::int64_t(1), std::int64_t(1000003), std::int64_t(99999999977), std::int64_t(100000000000)})
      EXPECT_EQ(s.step_of(long(m)), closed_form_step(m, c.p, c.q)) << m;
  }
}

TEST(StepSchedule, RatesAndRefusals) {
  EXPECT_EQ(StepSchedule::rate(100.0, 0.001).every_steps(), 10);
  EXPECT_EQ(StepSchedule::rate(300.0, 0.001).every_steps(), 0);
  EXPECT_THROW(StepSchedule::period(0.0005, 0.001), std::invalid_argument);  // below a step
  EXPECT_THROW(StepSchedule::period(-1.0, 0.001), std::invalid_argument);
  EXPECT_THROW(StepSchedule::rate(2000.0, 0.001), std::invalid_argument);
  EXPECT_THROW(StepSchedule::every(0), std::invalid_argument);
  EXPECT_EQ(StepSchedule().every_steps(), 1);
}

// The users of the rule agree with it.
TEST(StepSchedule, TheBusTheLogAndControllerPeriodsScheduleByIt) {
  const double dt = 1e-4;
  StepBus bus(dt);
  long calls = 0, mismatches = 0;
  const StepSchedule s = StepSchedule::period(0.002, dt);
  bus.subscribe("ctl", Phase::PreStep, 0.002, [&](const StepInfo& i) {
    ++calls;
    if (!s.due(i.step)) ++mismatches;
  });
  for (long k = 0; k < 100000; ++k) bus.run(Phase::PreStep, k, double(k) * dt);
  EXPECT_EQ(calls, 5000);
  EXPECT_EQ(mismatches, 0);
  EXPECT_EQ(period_steps(0.002, dt), s.every_steps());
  EXPECT_EQ(kStepMultipleTolerance, kStepTolerance);
  const LogSchedule log = LogSchedule::at_rate(300.0, 0.001);
  const StepSchedule r = StepSchedule::rate(300.0, 0.001);
  for (long k = 0; k < 100000; ++k) ASSERT_EQ(log.due(k), r.due(k)) << k;
}

TEST(StepSchedule, TheTaylorIntervalClockFindsItsRatioByTheSameRule) {
  // T = 0.003 s over a period of 0.002 s: b T = a h with b = 2, a = 3 (whole_multiple(0.006, 0.002)).
  IntervalClock c(0.002, 0.003);
  EXPECT_EQ(c.ticks_per_interval(), whole_multiple(2 * 0.003, 0.002));
  EXPECT_EQ(c.ticks_per_update(), 2);
  EXPECT_THROW(IntervalClock(0.002, 0.002 * (1.0 + 1e-7)), std::invalid_argument);  // no ratio within the tolerance
}

}  // namespace
}  // namespace tvsim
