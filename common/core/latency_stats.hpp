#pragma once
// Latency samples and their summary (issue 6: every figure of the latency tool is reported as
// p50, p90, p99, p99.9 and max). A recorder is sized once (configure: allocates) and then takes
// samples without allocating; a full recorder counts what it drops instead of growing. The summary
// sorts a copy, so it belongs at the end of a run, not in a control step.
//
// Percentiles are nearest-rank: the p-th percentile of N samples is the smallest sample x such
// that at least p % of the samples are <= x, i.e. the sample of rank ceil(p / 100 * N) (1-based)
// in sorted order. It is always one of the measured values, never an interpolation.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <vector>

namespace hov {

struct LatencySummary {
  std::size_t count = 0;    ///< samples summarised
  std::size_t dropped = 0;  ///< samples that did not fit the recorder
  double mean = 0.0, p50 = 0.0, p90 = 0.0, p99 = 0.0, p999 = 0.0, max = 0.0;
};

/// Nearest-rank percentile of samples sorted ascending; `percent` in (0, 100]. 0 for no samples.
inline double nearest_rank(const std::vector<double>& sorted, double percent) {
  if (sorted.empty()) return 0.0;
  // 99.9 has no exact binary form: 99.9 / 100 * 1000 is 999.0000000000001, whose ceiling would be
  // rank 1000. A relative tolerance far below one rank keeps exact products exact.
  const double exact_rank = percent / 100.0 * static_cast<double>(sorted.size());
  const double rank = std::ceil(exact_rank * (1.0 - 1e-12));
  const auto index = static_cast<std::size_t>(std::clamp(rank, 1.0, static_cast<double>(sorted.size()))) - 1;
  return sorted[index];
}

class LatencyRecorder {
 public:
  /// Room for `capacity` samples (> 0). Throws std::invalid_argument otherwise.
  void configure(std::size_t capacity) {
    if (capacity == 0) throw std::invalid_argument("LatencyRecorder: capacity must be > 0");
    samples_.clear();
    samples_.reserve(capacity);
    capacity_ = capacity;
    dropped_ = 0;
  }
  /// Adds one sample; never allocates. Non-finite values and samples beyond the capacity are
  /// counted as dropped.
  void add(double value) noexcept {
    if (samples_.size() >= capacity_ || !std::isfinite(value)) {
      ++dropped_;
      return;
    }
    samples_.push_back(value);
  }
  void clear() noexcept {
    samples_.clear();
    dropped_ = 0;
  }
  std::size_t size() const noexcept { return samples_.size(); }
  std::size_t dropped() const noexcept { return dropped_; }
  const std::vector<double>& samples() const noexcept { return samples_; }

  /// The summary of the samples so far (sorts a copy: allocates).
  LatencySummary summary() const {
    LatencySummary s;
    s.count = samples_.size();
    s.dropped = dropped_;
    if (samples_.empty()) return s;
    std::vector<double> sorted = samples_;
    std::sort(sorted.begin(), sorted.end());
    double sum = 0.0;
    for (const double v : sorted) sum += v;
    s.mean = sum / static_cast<double>(sorted.size());
    s.p50 = nearest_rank(sorted, 50.0);
    s.p90 = nearest_rank(sorted, 90.0);
    s.p99 = nearest_rank(sorted, 99.0);
    s.p999 = nearest_rank(sorted, 99.9);
    s.max = sorted.back();
    return s;
  }

 private:
  std::vector<double> samples_;
  std::size_t capacity_ = 0, dropped_ = 0;
};

}  // namespace hov
