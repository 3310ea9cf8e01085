// Latency summaries (common/core/latency_stats.hpp): nearest-rank percentiles on known data, the
// capacity and non-finite samples counted as dropped, and no allocation while adding samples.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "alloc_counter.hpp"
#include "core/latency_stats.hpp"

namespace hov {
namespace {

TEST(LatencyStats, NearestRankPercentilesOfOneToOneThousand) {
  LatencyRecorder r;
  r.configure(1000);
  for (int v = 1000; v >= 1; --v) r.add(v);  // order does not matter
  const LatencySummary s = r.summary();
  EXPECT_EQ(s.count, 1000u);
  EXPECT_EQ(s.dropped, 0u);
  EXPECT_DOUBLE_EQ(s.mean, 500.5);
  EXPECT_EQ(s.p50, 500.0);
  EXPECT_EQ(s.p90, 900.0);
  EXPECT_EQ(s.p99, 990.0);
  EXPECT_EQ(s.p999, 999.0);
  EXPECT_EQ(s.max, 1000.0);
}

TEST(LatencyStats, SmallSamplesUseTheRankRoundedUp) {
  // 3 samples: p50 -> rank ceil(1.5) = 2, p90/p99/p99.9 -> rank 3.
  LatencyRecorder r;
  r.configure(8);
  for (double v : {30.0, 10.0, 20.0}) r.add(v);
  const LatencySummary s = r.summary();
  EXPECT_EQ(s.p50, 20.0);
  EXPECT_EQ(s.p90, 30.0);
  EXPECT_EQ(s.p999, 30.0);
  // One sample is every percentile.
  r.clear();
  r.add(7.0);
  EXPECT_EQ(r.summary().p50, 7.0);
  EXPECT_EQ(r.summary().p999, 7.0);
}

TEST(LatencyStats, EmptyFullAndNonFinite) {
  LatencyRecorder r;
  r.configure(2);
  EXPECT_EQ(r.summary().count, 0u);
  EXPECT_EQ(r.summary().max, 0.0);
  r.add(std::numeric_limits<double>::quiet_NaN());
  r.add(std::numeric_limits<double>::infinity());
  r.add(1.0);
  r.add(2.0);
  r.add(3.0);  // beyond the capacity
  const LatencySummary s = r.summary();
  EXPECT_EQ(s.count, 2u);
  EXPECT_EQ(s.dropped, 3u);
  EXPECT_EQ(s.max, 2.0);
  EXPECT_THROW(r.configure(0), std::invalid_argument);
}

TEST(LatencyStats, AddingSamplesNeverAllocates) {
  LatencyRecorder r;
  r.configure(10000);
  std::mt19937 rng(7);
  std::exponential_distribution<double> latency(1.0 / 250.0);
  test::AllocationScope scope;
  for (int i = 0; i < 12000; ++i) r.add(latency(rng));
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_EQ(r.size(), 10000u);
  EXPECT_EQ(r.dropped(), 2000u);
  const LatencySummary s = r.summary();
  EXPECT_LE(s.p50, s.p90);
  EXPECT_LE(s.p90, s.p99);
  EXPECT_LE(s.p99, s.p999);
  EXPECT_LE(s.p999, s.max);
}

}  // namespace
}  // namespace hov
