#pragma once
// Counts heap allocations made by the calling thread while a scope is active. Used by the tests
// that assert step() never allocates after configure() (Drake-style zero-allocation tests).
#include <cstddef>

namespace hov::test {

/// RAII scope: counts every operator new made on this thread between construction and count().
class AllocationScope {
 public:
  AllocationScope();
  ~AllocationScope();
  AllocationScope(const AllocationScope&) = delete;
  AllocationScope& operator=(const AllocationScope&) = delete;
  /// Number of allocations seen since the scope began.
  std::size_t count() const;

 private:
  std::size_t start_;
};

/// true when malloc and friends are counted too (not under AddressSanitizer, which owns malloc).
bool counts_malloc();

/// Total allocations counted on this thread while any scope was active.
std::size_t allocations_while_counting();

}  // namespace hov::test
