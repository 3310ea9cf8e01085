// The run's random processes get independent streams from one seed (before, every process was
// seeded with the same value and drew the same sequence).
#include <gtest/gtest.h>

#include <set>

#include "core/random.hpp"

namespace hov {
namespace {

TEST(Random, SameSeedSameSequence) {
  Random a(42), b(42);
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(a.next_u64(), b.next_u64());
}

TEST(Random, DerivedStreamsOfOneSeedAreDistinct) {
  std::set<std::uint64_t> seeds, first_draws;
  for (std::uint64_t stream = 1; stream <= 4; ++stream) {
    const std::uint64_t s = derive_seed(7, stream);
    EXPECT_NE(s, 7u);
    seeds.insert(s);
    Random r(s);
    first_draws.insert(r.next_u64());
  }
  EXPECT_EQ(seeds.size(), 4u);
  EXPECT_EQ(first_draws.size(), 4u);
  EXPECT_EQ(derive_seed(7, 2), derive_seed(7, 2));
  EXPECT_NE(derive_seed(7, 2), derive_seed(8, 2));
}

TEST(Random, UniformAndNormalMoments) {
  Random r(1);
  double sum_u = 0, sum_n = 0, sum_n2 = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double u = r.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum_u += u;
    const double x = r.normal();
    sum_n += x;
    sum_n2 += x * x;
  }
  EXPECT_NEAR(sum_u / n, 0.5, 0.005);
  EXPECT_NEAR(sum_n / n, 0.0, 0.01);
  EXPECT_NEAR(sum_n2 / n, 1.0, 0.01);
}

}  // namespace
}  // namespace hov
