#include "study/statistics.hpp"

#include <boost/math/distributions/students_t.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/latency_stats.hpp"

namespace hov::study {

double student_t_quantile(double p, int dof) {
  if (!(p > 0.0 && p < 1.0) || dof < 1) {
    throw std::invalid_argument("student_t_quantile: need 0 < p < 1 and dof >= 1, got p = " + std::to_string(p) +
                                ", dof = " + std::to_string(dof));
  }
  return boost::math::quantile(boost::math::students_t_distribution<double>(dof), p);
}

Summary summarise(std::span<const double> values) {
  Summary s;
  s.n = static_cast<int>(values.size());
  if (values.empty()) return s;
  double sum = 0.0;
  s.min = values[0];
  s.max = values[0];
  for (double v : values) {
    sum += v;
    s.min = std::min(s.min, v);
    s.max = std::max(s.max, v);
  }
  s.mean = sum / s.n;
  std::vector<double> sorted(values.begin(), values.end());
  std::sort(sorted.begin(), sorted.end());
  s.median = nearest_rank(sorted, 50.0);
  s.p95 = nearest_rank(sorted, 95.0);
  s.ci95_low = s.ci95_high = s.mean;
  if (s.n < 2) return s;
  double squares = 0.0;
  for (double v : values) squares += (v - s.mean) * (v - s.mean);
  s.stddev = std::sqrt(squares / (s.n - 1));
  const double half_width = student_t_quantile(0.975, s.n - 1) * s.stddev / std::sqrt(static_cast<double>(s.n));
  s.ci95_low = s.mean - half_width;
  s.ci95_high = s.mean + half_width;
  s.interval_defined = true;
  return s;
}

bool PairedComparison::significant() const {
  if (n == 0) return false;
  if (!interval_defined) return wins_a + wins_b > 0;
  return ci95_low > 0.0 || ci95_high < 0.0;
}

bool PairedComparison::a_better(bool lower_is_better) const {
  if (!significant()) return false;
  // d = b - a: a is better when b is larger (lower is better) or smaller (higher is better).
  return lower_is_better ? mean_difference > 0.0 : mean_difference < 0.0;
}

PairedComparison compare_paired(std::span<const double> a, std::span<const double> b, bool lower_is_better,
                                double tie_tolerance) {
  if (a.size() != b.size()) {
    throw std::invalid_argument("compare_paired: " + std::to_string(a.size()) + " values against " +
                                std::to_string(b.size()) + ": a paired comparison needs the same seeds");
  }
  std::vector<double> differences(a.size());
  PairedComparison c;
  for (std::size_t i = 0; i < a.size(); ++i) {
    differences[i] = b[i] - a[i];
    if (std::abs(differences[i]) <= tie_tolerance) {
      ++c.ties;
    } else if ((differences[i] > 0.0) == lower_is_better) {
      ++c.wins_a;
    } else {
      ++c.wins_b;
    }
  }
  const Summary s = summarise(differences);
  c.n = s.n;
  c.mean_difference = s.mean;
  c.ci95_low = s.ci95_low;
  c.ci95_high = s.ci95_high;
  c.interval_defined = s.interval_defined;
  return c;
}

}  // namespace hov::study
