#pragma once
// Statistics of a batch of runs over seeds (docs/RESULTS.md, tools/run_paper_study.sh). No DDS.
//
// For n samples x_1..x_n of one metric (one run per seed):
//  * mean  m = (1/n) sum x_i, sample standard deviation s = sqrt( sum (x_i - m)^2 / (n - 1) );
//  * the 95 % confidence interval of the mean, m -/+ t_{0.975, n-1} s / sqrt(n), with t the
//    Student-t quantile (Boost.Math): the seeds are independent draws of the method's random
//    streams, so the t interval is the textbook one for an unknown variance. n = 1 gives s = 0 and
//    the interval [m, m] with `interval_defined` false (a deterministic run: one seed says all).
//  * min and max, the median and the 95th percentile, both nearest-rank (core/latency_stats.hpp:
//    the smallest value with at least p % of the values at or below it, always one of the values;
//    the median of an even count is the lower middle value, not the mean of the two).
// A paired comparison of methods A and B over the same seeds uses the differences
// d_i = x_{B,i} - x_{A,i} (same seed, so the common part of the randomness cancels): the mean
// difference with its t interval as above, and how many seeds each method wins (strictly better by
// more than `tie_tolerance`, in the metric's better direction). The difference is "significant"
// when its interval excludes 0.
// Summation is in the order given; callers sort by seed so a resumed batch aggregates bit-equal.
#include <cstddef>
#include <span>

namespace hov::study {

struct Summary {
  int n = 0;
  double mean = 0.0, stddev = 0.0;
  double ci95_low = 0.0, ci95_high = 0.0;
  double min = 0.0, max = 0.0;
  double median = 0.0, p95 = 0.0;  ///< nearest rank
  bool interval_defined = false;  ///< n >= 2
};

/// Summary of `values` (empty: n = 0, everything 0).
Summary summarise(std::span<const double> values);

/// The Student-t quantile t_{p, dof} (0 < p < 1, dof >= 1).
double student_t_quantile(double p, int dof);

struct PairedComparison {
  int n = 0;
  double mean_difference = 0.0;         ///< mean of b_i - a_i
  double ci95_low = 0.0, ci95_high = 0.0;
  bool interval_defined = false;
  int wins_a = 0, wins_b = 0, ties = 0;  ///< seeds on which each is strictly better
  /// The interval excludes 0 (for n = 1: the single difference is not a tie).
  bool significant() const;
  /// A is better: its mean is better in the metric's direction and the difference is significant.
  bool a_better(bool lower_is_better) const;
};

/// Paired comparison of a[i] against b[i] (same seed at the same index). Throws
/// std::invalid_argument if the sizes differ.
PairedComparison compare_paired(std::span<const double> a, std::span<const double> b, bool lower_is_better,
                                double tie_tolerance = 1e-12);

}  // namespace hov::study
