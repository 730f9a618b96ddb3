// When the Taylor intervals of taylor_adaptive restart (taylor_law.h, interval_clock.h):
// the interval an update falls in is counted in integers, so that round-off in the time
// never drops or adds a reset, however long the run and whatever the period's binary
// expansion. The reference is integer arithmetic: update k of a controller called every h
// lies in interval floor(k h / T) at the local time k h - floor(k h / T) T.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "controllers/manipulator/interval_clock.h"
#include "controllers/manipulator/taylor_adaptive.h"
#include "tests/unit/analytic_loop.h"

namespace tvsim {
namespace {

// The controller as the run loop drives it: the bus calls it at t = k dt for every
// `every`-th step k (engine/sim/simulation.cc). The plant is not stepped (the clock is what
// is checked here, and a frozen plant keeps the test fast); the estimates stay finite.
struct Driven {
  testing::Loop loop;
  TaylorAdaptiveController& ctl;
  Driven(double dt, double period, const std::string& T)
      : loop(testing::make_model("single_link", {}, "link"), "taylor_adaptive",
             testing::make_params("controller", {{"model", "single_link"}, {"Kv", "10"}, {"Lambda", "10"},
                                                 {"T", T}, {"amplitude", "0.5"}, {"frequency", "0.5"}}),
             dt, period, 1000.0 * dt),  // a whole number of steps (the loop is not run)
        ctl(dynamic_cast<TaylorAdaptiveController&>(*loop.controller)) {}
};

// 1e6 intervals of T = 2 ms called every 2 ms (the two-link experiment's setting: a reset
// at every update, so the local time must be 0 at every update). 2 ms = 20 steps of 0.1 ms,
// neither exact in binary; t reaches 2000 s, where one ulp of t is 2.3e-13 s.
TEST(TaylorClock, NoResetLostOverAMillionPeriods) {
  const double dt = 1e-4, period = 2e-3, T = 2e-3;
  Driven d(dt, period, "0.002");
  const long every = 20, updates = 1000000;
  long bad = 0;
  double worst_s = 0.0, first_bad_t = -1.0;
  for (long u = 0; u < updates; ++u) {
    const double t = double(u * every) * dt;
    d.ctl.update(t, *d.loop.plant);
    const double s = t - d.ctl.interval_start();
    worst_s = std::max(worst_s, std::fabs(s));
    if (std::fabs(s) > 1e-6 * T) {  // a lost reset leaves s = T
      if (bad == 0) first_bad_t = t;
      ++bad;
    }
  }
  std::printf("1e6 updates: resets %ld (expected %ld), largest |s| %.3e s, updates off the interval start %ld "
              "(first at t = %.6f s)\n", d.ctl.resets(), updates - 1, worst_s, bad, first_bad_t);
  EXPECT_EQ(d.ctl.resets(), updates - 1);
  EXPECT_EQ(bad, 0);
}

// T = 7 periods of 0.3 ms (2.1 ms), 3e4 intervals (2.1e5 updates): the local time at update k
// is (k mod 7) h, the reset count floor(k / 7).
TEST(TaylorClock, SeveralPeriodsPerIntervalNotExactInBinary) {
  const double dt = 3e-4, period = 3e-4, T = 2.1e-3;
  Driven d(dt, period, "0.0021");
  const long updates = 210000;
  long bad = 0;
  for (long u = 0; u < updates; ++u) {
    const double t = double(u) * dt;
    d.ctl.update(t, *d.loop.plant);
    const double s_expected = double(u % 7) * period;
    if (std::fabs((t - d.ctl.interval_start()) - s_expected) > 1e-6 * T) ++bad;
  }
  EXPECT_EQ(d.ctl.resets(), (updates - 1) / 7);
  EXPECT_EQ(bad, 0);
}

// The clock itself, for ratios T / h that are fractions (T shorter than a period, or not a
// whole number of periods) and over 1e6 intervals of periods that are not exact in binary.
TEST(IntervalClock, MatchesIntegerArithmeticForRationalRatios) {
  struct Case {
    double h, T;
    long a, b;  // T / h = a / b
  };
  for (const Case& c : {Case{1e-3, 1e-3, 1, 1}, Case{2e-3, 1e-3, 1, 2}, Case{1e-4, 2.5e-4, 5, 2},
                        Case{0.01, 0.03, 3, 1}, Case{1.0 / 3.0, 0.7, 21, 10}, Case{0.1, 0.1 * 7.0 / 3.0, 7, 3}}) {
    IntervalClock clock(c.h, c.T);
    EXPECT_EQ(clock.ticks_per_interval(), c.a) << c.h << " " << c.T;
    EXPECT_EQ(clock.ticks_per_update(), c.b) << c.h << " " << c.T;
    const double t_start = 12.345;
    const long updates = 2000000 / c.b;  // ~1e6 intervals or more
    long bad = 0;
    for (long k = 0; k < updates; ++k) {
      const double t = t_start + double(k) * c.h;
      const IntervalClock::Position p = clock.at(t);
      const long n = (k * c.b) / c.a;
      const double s = double(k * c.b - n * c.a) * c.h / double(c.b);
      if (p.interval != n || std::fabs(p.s - s) > 1e-12 * c.T) ++bad;
    }
    EXPECT_EQ(bad, 0) << c.h << " " << c.T;
  }
}

TEST(IntervalClock, RefusesAnIntervalThatIsNoRatioOfSmallIntegers) {
  EXPECT_THROW(IntervalClock(1e-3, 1e-3 * std::sqrt(2.0)), std::invalid_argument);
  EXPECT_THROW(IntervalClock(1e-3, 0.0), std::invalid_argument);
  EXPECT_THROW(IntervalClock(0.0, 1e-3), std::invalid_argument);
}

// The controller refuses an interval that is no ratio of small integers of its period, at
// the line of T.
TEST(TaylorClock, AnIntervalThatIsNoRatioOfThePeriodNamesItsLine) {
  try {
    testing::Loop loop(testing::make_model("single_link", {}, "link"), "taylor_adaptive",
                       testing::make_params("controller", {{"model", "single_link"}, {"Kv", "10"}, {"Lambda", "10"},
                                                           {"T", "0.0014142135623730951"}}),
                       1e-3, 1e-3, 0.01);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("test.xml:5"), std::string::npos) << what;
    EXPECT_NE(what.find("T / period must be a ratio of whole numbers"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace tvsim
