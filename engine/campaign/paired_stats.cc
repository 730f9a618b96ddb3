#include "engine/campaign/paired_stats.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <boost/math/distributions/students_t.hpp>

#include "engine/core/rng.h"

namespace tvsim {

double student_t_quantile(double p, double dof) {
  if (!(p > 0.0 && p < 1.0) || !(dof > 0.0)) throw std::invalid_argument("student_t_quantile: need 0 < p < 1, dof > 0");
  return boost::math::quantile(boost::math::students_t_distribution<double>(dof), p);
}

double student_t_two_sided_p(double t, double dof) {
  if (!(dof > 0.0)) throw std::invalid_argument("student_t_two_sided_p: need dof > 0");
  if (std::isnan(t)) return 1.0;
  if (std::isinf(t)) return 0.0;
  return 2.0 * boost::math::cdf(boost::math::complement(boost::math::students_t_distribution<double>(dof), std::fabs(t)));
}

Verdict verdict_of(double lo, double hi, bool lower_is_better) {
  if (!(lo <= hi)) return Verdict::Undetermined;
  if (hi < 0.0) return lower_is_better ? Verdict::Better : Verdict::Worse;
  if (lo > 0.0) return lower_is_better ? Verdict::Worse : Verdict::Better;
  return Verdict::NoDifference;
}

const char* verdict_name(Verdict v) {
  switch (v) {
    case Verdict::Better: return "better";
    case Verdict::Worse: return "worse";
    case Verdict::NoDifference: return "no difference";
    case Verdict::Undetermined: break;
  }
  return "undetermined";
}

namespace {

// Type-7 sample quantile of sorted values (linear interpolation between order statistics).
double quantile_sorted(const std::vector<double>& v, double p) {
  const double h = (double(v.size()) - 1.0) * p;
  const auto lo = std::size_t(std::floor(h));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (h - double(lo)) * (v[hi] - v[lo]);
}

}  // namespace

PairedComparison compare_paired(const std::vector<double>& candidate, const std::vector<double>& baseline,
                                const PairedOptions& opt) {
  if (candidate.size() != baseline.size()) throw std::invalid_argument("compare_paired: samples of different lengths");
  if (!(opt.confidence > 0.0 && opt.confidence < 1.0))
    throw std::invalid_argument("compare_paired: the confidence level must be in (0, 1)");
  std::vector<double> d;
  PairedComparison r;
  double sa = 0.0, sb = 0.0;
  for (std::size_t i = 0; i < candidate.size(); ++i) {
    if (!std::isfinite(candidate[i]) || !std::isfinite(baseline[i])) continue;
    d.push_back(candidate[i] - baseline[i]);
    sa += candidate[i];
    sb += baseline[i];
  }
  r.n = long(d.size());
  if (r.n == 0) return r;
  const double n = double(r.n);
  r.mean_candidate = sa / n;
  r.mean_baseline = sb / n;
  double mean = 0.0;
  for (double x : d) mean += x;
  mean /= n;
  r.mean_diff = mean;
  r.relative = r.mean_baseline != 0.0 ? mean / r.mean_baseline : 0.0;
  if (r.n < 2) {
    r.lo = r.hi = mean;
    return r;  // undetermined: no spread to judge by
  }
  double ss = 0.0;
  for (double x : d) ss += (x - mean) * (x - mean);
  r.sd_diff = std::sqrt(ss / (n - 1.0));
  const double se = r.sd_diff / std::sqrt(n);
  if (opt.method == IntervalMethod::StudentT) {
    const double tq = student_t_quantile(0.5 * (1.0 + opt.confidence), n - 1.0);
    r.lo = mean - tq * se;
    r.hi = mean + tq * se;
  } else {
    if (opt.resamples < 100) throw std::invalid_argument("compare_paired: at least 100 bootstrap resamples");
    Rng rng(opt.seed);
    std::vector<double> means(std::size_t(opt.resamples));
    for (auto& m : means) {
      double s = 0.0;
      for (std::size_t k = 0; k < d.size(); ++k) {
        auto j = std::size_t(rng.uniform() * n);
        if (j >= d.size()) j = d.size() - 1;
        s += d[j];
      }
      m = s / n;
    }
    std::sort(means.begin(), means.end());
    r.lo = quantile_sorted(means, 0.5 * (1.0 - opt.confidence));
    r.hi = quantile_sorted(means, 0.5 * (1.0 + opt.confidence));
  }
  if (se > 0.0) {
    r.t_stat = mean / se;
    r.p_value = student_t_two_sided_p(r.t_stat, n - 1.0);
  } else {
    r.t_stat = 0.0;
    r.p_value = mean == 0.0 ? 1.0 : 0.0;
  }
  r.verdict = verdict_of(r.lo, r.hi, opt.lower_is_better);
  return r;
}

}  // namespace tvsim
