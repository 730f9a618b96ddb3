// The log's sampling rule (engine/io/log_schedule.h) against the rule computed another
// way: exact integer arithmetic on the rate and the step as fractions.
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "engine/io/log_schedule.h"

namespace tvsim {
namespace {

// Steps sampled in [0, n_steps) for rate = p/q Hz and dt = 1/s s, by exact arithmetic:
// sample n is at t_n = n q / p s = n q s / p steps; the nearest step, ties to the later,
// is floor((2 n q s + p) / (2 p)).
std::vector<long> exact_steps(long p, long q, long s, long n_steps) {
  std::vector<long> out;
  for (long n = 0;; ++n) {
    const long k = (2 * n * q * s + p) / (2 * p);
    if (k >= n_steps) break;
    out.push_back(k);
  }
  return out;
}

std::vector<long> scheduled(const LogSchedule& sch, long n_steps) {
  std::vector<long> out;
  for (long k = 0; k < n_steps; ++k) if (sch.due(k)) out.push_back(k);
  return out;
}

TEST(LogSchedule, FractionalRatesTakeTheNearestStepToEachSampleTime) {
  // 30 Hz at 1 kHz (33.33 steps), 7 Hz at 100 Hz, 300 Hz at 1 kHz, 0.3 Hz at 1 kHz, 999 Hz at 1 kHz.
  struct Case { long p, q, s; };
  for (const Case c : {Case{30, 1, 1000}, Case{7, 1, 100}, Case{300, 1, 1000}, Case{3, 10, 1000}, Case{999, 1, 1000}}) {
    const LogSchedule sch = LogSchedule::at_rate(double(c.p) / double(c.q), 1.0 / double(c.s));
    EXPECT_EQ(sch.every_steps(), 0) << c.p << "/" << c.q;
    const long n = 20000;
    EXPECT_EQ(scheduled(sch, n), exact_steps(c.p, c.q, c.s, n)) << c.p << "/" << c.q << " Hz at " << c.s << " Hz";
  }
}

TEST(LogSchedule, AWholeDivisorIsAPlainDecimation) {
  const LogSchedule a = LogSchedule::at_rate(10.0, 0.01);  // 10 steps per sample
  EXPECT_EQ(a.every_steps(), 10);
  EXPECT_EQ(scheduled(a, 1000), scheduled(LogSchedule::every(10), 1000));
  EXPECT_EQ(scheduled(a, 1000), exact_steps(10, 1, 100, 1000));
  // 1/dt itself: every step; a rate that is the step rate up to round-off too.
  EXPECT_EQ(LogSchedule::at_rate(1000.0, 0.001).every_steps(), 1);
  EXPECT_EQ(LogSchedule::at_rate(1.0 / 0.003, 0.001).every_steps(), 3);
  EXPECT_NEAR(a.rate(0.01), 10.0, 1e-12);
}

TEST(LogSchedule, FractionalRateKeepsItsMeanRateAndHalfAStepOfJitter) {
  const double dt = 1e-3, rate = 30.0;
  const LogSchedule sch = LogSchedule::at_rate(rate, dt);
  const auto steps = scheduled(sch, 60001);  // 60 s
  EXPECT_EQ(steps.size(), 1801u);            // samples 0 .. 1800 at n / 30 s
  for (std::size_t n = 0; n < steps.size(); ++n)
    EXPECT_LE(std::abs(double(steps[n]) * dt - double(n) / rate), 0.5 * dt + 1e-12) << n;
  EXPECT_NEAR(sch.rate(dt), rate, 1e-9);
}

TEST(LogSchedule, RatesAboveTheStepRateAreRefused) {
  EXPECT_THROW(LogSchedule::at_rate(2000.0, 0.001), std::invalid_argument);
  EXPECT_THROW(LogSchedule::at_rate(0.0, 0.001), std::invalid_argument);
  EXPECT_THROW(LogSchedule::at_rate(-1.0, 0.001), std::invalid_argument);
  EXPECT_THROW(LogSchedule::every(0), std::invalid_argument);
}

}  // namespace
}  // namespace tvsim
