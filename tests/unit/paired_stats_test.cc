// The statistics of a study's table (engine/campaign/paired_stats.h) against closed forms, a
// paired t interval worked by hand, and the coverage of the intervals on synthetic data whose
// mean difference is known.
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "engine/campaign/paired_stats.h"
#include "engine/core/rng.h"

namespace tvsim {
namespace {

TEST(PairedStats, StudentQuantilesMatchTheClosedForms) {
  // One degree of freedom: the Cauchy distribution, F^-1(p) = tan(pi (p - 1/2)).
  for (double p : {0.6, 0.9, 0.975, 0.995})
    EXPECT_NEAR(student_t_quantile(p, 1.0), std::tan(M_PI * (p - 0.5)), 1e-9 * std::fabs(std::tan(M_PI * (p - 0.5))));
  // Two: F^-1(p) = (2p - 1) / sqrt(2 p (1 - p)).
  for (double p : {0.6, 0.9, 0.975, 0.995})
    EXPECT_NEAR(student_t_quantile(p, 2.0), (2 * p - 1) / std::sqrt(2 * p * (1 - p)), 1e-10);
  // Many: the normal's 97.5 % quantile, 1.959963984540054.
  EXPECT_NEAR(student_t_quantile(0.975, 1e9), 1.959963984540054, 1e-7);
  // Symmetry.
  EXPECT_NEAR(student_t_quantile(0.025, 7.0), -student_t_quantile(0.975, 7.0), 1e-12);
  // The two-sided p-value of the 97.5 % quantile is 5 %, for any dof.
  for (double dof : {1.0, 4.0, 29.0}) EXPECT_NEAR(student_t_two_sided_p(student_t_quantile(0.975, dof), dof), 0.05, 1e-10);
}

TEST(PairedStats, TheIntervalOfASmallSampleComputedByHand) {
  // d = candidate - baseline = (-0.5, -0.1, -0.9, -0.2, -0.8): mean -0.5, deviations
  // (0, 0.4, -0.4, 0.3, -0.3), sum of squares 0.5, s_d = sqrt(0.5 / 4) = 0.3535534,
  // standard error s_d / sqrt(5) = 0.1581139, t_{0.975, 4} = 2.776445 (tables), so the 95 %
  // interval is -0.5 +- 0.4389946 = [-0.9389946, -0.0610054]: the candidate is lower.
  const std::vector<double> cand = {1.0, 2.0, 3.0, 4.0, 5.0}, base = {1.5, 2.1, 3.9, 4.2, 5.8};
  const PairedComparison c = compare_paired(cand, base);
  EXPECT_EQ(c.n, 5);
  EXPECT_NEAR(c.mean_diff, -0.5, 1e-12);
  EXPECT_NEAR(c.sd_diff, 0.35355339, 1e-8);
  EXPECT_NEAR(c.lo, -0.9389946, 2e-6);
  EXPECT_NEAR(c.hi, -0.0610054, 2e-6);
  EXPECT_NEAR(c.mean_candidate, 3.0, 1e-12);
  EXPECT_NEAR(c.mean_baseline, 3.5, 1e-12);
  EXPECT_NEAR(c.relative, -0.5 / 3.5, 1e-12);
  EXPECT_NEAR(c.t_stat, -0.5 / 0.15811388, 1e-6);
  EXPECT_LT(c.p_value, 0.05);
  EXPECT_EQ(c.verdict, Verdict::Better);
  // The same numbers where higher is better: worse.
  PairedOptions hi;
  hi.lower_is_better = false;
  EXPECT_EQ(compare_paired(cand, base, hi).verdict, Verdict::Worse);
  // Swapped: the difference changes sign, the interval mirrors.
  const PairedComparison s = compare_paired(base, cand);
  EXPECT_NEAR(s.lo, 0.0610054, 2e-6);
  EXPECT_EQ(s.verdict, Verdict::Worse);
}

TEST(PairedStats, PairsWithAMissingValueAreLeftOutAndTooFewPairsConcludeNothing) {
  const double nan = std::nan("");
  const PairedComparison c = compare_paired({1.0, nan, 3.0, 4.0}, {1.5, 2.0, nan, 4.5});
  EXPECT_EQ(c.n, 2);
  EXPECT_NEAR(c.mean_diff, -0.5, 1e-12);
  EXPECT_EQ(c.verdict, Verdict::Better) << "two equal differences: zero spread, the interval is the point";
  const PairedComparison one = compare_paired({1.0, nan}, {2.0, 3.0});
  EXPECT_EQ(one.n, 1);
  EXPECT_EQ(one.verdict, Verdict::Undetermined);
  EXPECT_EQ(compare_paired({}, {}).verdict, Verdict::Undetermined);
  EXPECT_EQ(compare_paired({1.0, 2.0, 3.0}, {1.5, 1.5, 3.2}).verdict, Verdict::NoDifference);  // d = -0.5, 0.5, -0.2
  EXPECT_THROW(compare_paired({1.0}, {1.0, 2.0}), std::invalid_argument);
  PairedOptions bad;
  bad.confidence = 1.0;
  EXPECT_THROW(compare_paired({1.0, 2.0}, {1.0, 2.0}, bad), std::invalid_argument);
}

// Coverage: of many intervals, each from n pairs whose differences have a known mean mu, the
// share that contains mu. For the t interval on normal differences it is exactly the level;
// the binomial spread of the share over `trials` intervals is sqrt(c (1 - c) / trials).
double coverage(IntervalMethod method, int n, int trials, double confidence, bool skewed, std::uint64_t seed) {
  Rng rng(seed);
  const double mu = 0.3;
  PairedOptions o;
  o.confidence = confidence;
  o.method = method;
  o.resamples = 1000;
  int hit = 0;
  for (int k = 0; k < trials; ++k) {
    std::vector<double> a(static_cast<size_t>(n)), b(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) {
      b[size_t(i)] = rng.normal(5.0, 2.0);  // the baseline's own spread cancels in the difference
      // Differences: normal(mu, 1), or exponential(1) shifted to mean mu (skewed).
      const double d = skewed ? -std::log(1.0 - rng.uniform()) - 1.0 + mu : rng.normal(mu, 1.0);
      a[size_t(i)] = b[size_t(i)] + d;
    }
    o.seed = seed + std::uint64_t(k);
    const PairedComparison c = compare_paired(a, b, o);
    if (c.lo <= mu && mu <= c.hi) ++hit;
  }
  return double(hit) / double(trials);
}

TEST(PairedStats, TheTIntervalCoversTheTrueMeanDifferenceAtItsLevel) {
  const int trials = 4000;
  for (double conf : {0.95, 0.8}) {
    for (int n : {5, 30}) {
      const double cov = coverage(IntervalMethod::StudentT, n, trials, conf, false, 17 + std::uint64_t(n));
      const double sigma = std::sqrt(conf * (1 - conf) / trials);
      EXPECT_NEAR(cov, conf, 4 * sigma) << "n = " << n << ", level " << conf;
    }
  }
  // Skewed differences (exponential, skewness 2): the t interval falls short of its level for
  // small n (about 0.92-0.93 at n = 30, the known effect of skewness on the mean's t
  // statistic) and approaches it as n grows (the mean becomes normal).
  const double skew30 = coverage(IntervalMethod::StudentT, 30, trials, 0.95, true, 5);
  EXPECT_GT(skew30, 0.90);
  EXPECT_LT(skew30, 0.945);
  EXPECT_NEAR(coverage(IntervalMethod::StudentT, 300, 1500, 0.95, true, 6), 0.95, 4 * std::sqrt(0.95 * 0.05 / 1500) + 0.005);
}

TEST(PairedStats, TheBootstrapIntervalCoversTheTrueMeanDifferenceForModerateSamples) {
  // The percentile bootstrap is a little narrow: at n = 30 its coverage is about 0.94.
  const double cov = coverage(IntervalMethod::Bootstrap, 30, 1500, 0.95, false, 99);
  EXPECT_GT(cov, 0.92);
  EXPECT_LT(cov, 0.965);
  // Reproducible: the same seed gives the same interval.
  PairedOptions o;
  o.method = IntervalMethod::Bootstrap;
  o.seed = 3;
  const std::vector<double> a = {1, 2, 3, 4, 5, 6}, b = {1.2, 2.5, 2.9, 4.6, 5.1, 6.8};
  const PairedComparison x = compare_paired(a, b, o), y = compare_paired(a, b, o);
  EXPECT_EQ(x.lo, y.lo);
  EXPECT_EQ(x.hi, y.hi);
  EXPECT_LT(x.lo, x.mean_diff);
  EXPECT_GT(x.hi, x.mean_diff);
}

TEST(PairedStats, VerdictsFromIntervals) {
  EXPECT_EQ(verdict_of(-2, -1, true), Verdict::Better);
  EXPECT_EQ(verdict_of(1, 2, true), Verdict::Worse);
  EXPECT_EQ(verdict_of(-1, 2, true), Verdict::NoDifference);
  EXPECT_EQ(verdict_of(1, 2, false), Verdict::Better);
  EXPECT_EQ(verdict_of(std::nan(""), 1, true), Verdict::Undetermined);
  EXPECT_STREQ(verdict_name(Verdict::NoDifference), "no difference");
}

}  // namespace
}  // namespace tvsim
