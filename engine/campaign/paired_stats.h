// Statistics of paired comparisons (a study's table, engine/campaign/study.h): the metric of a
// candidate controller and of a baseline measured on the same replicates (the same seeded
// initial conditions and disturbances), compared through the per-replicate differences
// d_i = candidate_i - baseline_i.
//
// Student t interval on the paired differences (the default): with n pairs, mean dbar and
// sample standard deviation s_d,
//   dbar +- t_{(1 + c)/2, n - 1} s_d / sqrt(n)
// (c the confidence level). It is exact when the differences are normal and close to exact for
// moderate n otherwise (the mean's distribution is close to normal); the t quantile is Boost.Math's.
//
// Percentile bootstrap (method = bootstrap): `resamples` resamples of the n differences with
// replacement, drawn from tvsim::Rng seeded with `seed` (so the interval is reproducible); the
// interval is the ((1 - c)/2, (1 + c)/2) quantiles of the resampled means (type 7, linear
// interpolation between order statistics). It assumes nothing about the differences' shape
// and is known to be somewhat narrow for small n (coverage below c for n < ~20).
//
// Verdict at the level c: the candidate is better when the whole interval lies on the good side
// of 0 (below 0 for a metric where lower is better), worse when it lies on the other side, and
// "no difference" when it contains 0. With fewer than two pairs nothing is concluded. Several
// comparisons in one table are each at the level c (no correction for multiplicity).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace tvsim {

enum class IntervalMethod { StudentT, Bootstrap };
enum class Verdict { Better, Worse, NoDifference, Undetermined };

struct PairedComparison {
  long n = 0;                       // pairs used (both values finite)
  double mean_candidate = 0.0, mean_baseline = 0.0;
  double mean_diff = 0.0;           // dbar = mean of candidate - baseline
  double sd_diff = 0.0;             // sample standard deviation of the differences (n - 1)
  double lo = 0.0, hi = 0.0;        // the confidence interval of the mean difference
  double relative = 0.0;            // dbar / mean_baseline (0 when the baseline's mean is 0)
  double t_stat = 0.0;              // dbar / (s_d / sqrt(n)) (Student t only; 0 when s_d = 0)
  double p_value = 1.0;             // two-sided, Student t only
  Verdict verdict = Verdict::Undetermined;
};

struct PairedOptions {
  double confidence = 0.95;
  IntervalMethod method = IntervalMethod::StudentT;
  long resamples = 10000;           // bootstrap
  std::uint64_t seed = 1;           // bootstrap
  bool lower_is_better = true;      // the metric's direction, for the verdict
};

// Quantile of Student's t distribution with `dof` > 0 degrees of freedom, 0 < p < 1.
double student_t_quantile(double p, double dof);
// Two-sided p-value of a t statistic with `dof` degrees of freedom.
double student_t_two_sided_p(double t, double dof);

// Compares paired samples (same length; a pair with a non-finite value is left out).
// std::invalid_argument on different lengths or a confidence outside (0, 1).
PairedComparison compare_paired(const std::vector<double>& candidate, const std::vector<double>& baseline,
                                const PairedOptions& opt = {});

// The verdict of an interval [lo, hi] for the candidate - baseline difference.
Verdict verdict_of(double lo, double hi, bool lower_is_better);
const char* verdict_name(Verdict v);  // "better", "worse", "no difference", "undetermined"

}  // namespace tvsim
