// The allocation counter behind every zero-allocation test must see each way of allocating,
// including the std::malloc that Eigen's aligned_malloc uses (a counter that missed it let an MPC
// step allocate nine times per call unnoticed).
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <vector>

#include "alloc_counter.hpp"

namespace {

TEST(AllocationCounter, CountsOperatorNew) {
  hov::test::AllocationScope scope;
  auto p = std::make_unique<int>(3);
  std::vector<double> v(100);
  EXPECT_EQ(scope.count(), 2u);
  EXPECT_EQ(*p + static_cast<int>(v.size()), 103);
}

TEST(AllocationCounter, CountsMallocAndEigenTemporaries) {
  if (!hov::test::counts_malloc()) GTEST_SKIP() << "under AddressSanitizer only operator new is counted";
  Eigen::MatrixXd a = Eigen::MatrixXd::Random(4, 40);
  Eigen::MatrixXd b = Eigen::MatrixXd::Random(40, 4);
  hov::test::AllocationScope scope;
  void* (*volatile allocate)(std::size_t) = std::malloc;  // not elided by the optimiser
  void* raw = allocate(64);
  std::free(raw);
  EXPECT_EQ(scope.count(), 1u);
  const double quadratic = b.col(0).dot(a.transpose() * a.col(0));  // the product is a heap temporary
  EXPECT_GE(scope.count(), 2u);
  const std::size_t before = scope.count();
  Eigen::Matrix4d product;
  product.noalias() = a * b;  // fixed-size destination: no heap
  EXPECT_EQ(scope.count(), before);
  EXPECT_TRUE(std::isfinite(quadratic + product.sum()));
}

TEST(AllocationCounter, ScopesOnlyCountWhileActive) {
  std::size_t inside = 0;
  {
    hov::test::AllocationScope scope;
    inside = scope.count();
  }
  auto p = std::make_unique<double>(1.0);
  EXPECT_EQ(inside, 0u);
  EXPECT_EQ(*p, 1.0);
}

}  // namespace
