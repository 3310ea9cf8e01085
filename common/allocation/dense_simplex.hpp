#pragma once
// A small dense linear-program solver with fixed-capacity storage (no heap allocation, ever):
//
//     minimise c^T y   subject to   A y = b,   y >= 0
//
// Two-phase tableau simplex (phase 1 minimises the sum of one artificial variable per row),
// Bland's smallest-index rule for the entering and the leaving variable so that it cannot cycle
// on the highly degenerate problems of thrust allocation. Rows <= kMaxRows, columns <= kMaxCols.
// It also returns the simplex multipliers pi (the solution of the dual max b^T pi s.t.
// A^T pi <= c), which is how the l-infinity allocator reads its answer.
#include <array>

#include "core/types.hpp"

namespace hov::alloc {

class DenseSimplex {
 public:
  static constexpr int kMaxRows = kMaxThrusters + 1;
  static constexpr int kMaxCols = 2 * kMaxThrusters;

  enum class Status { kOptimal, kInfeasible, kUnbounded, kIterationLimit, kInvalid };

  /// Starts a rows x cols problem with every coefficient zero. Returns false (and solve() then
  /// reports kInvalid) if the size exceeds the capacity.
  bool reset(int rows, int cols);
  void set_a(int i, int j, double v) { a_[static_cast<std::size_t>(i * kMaxCols + j)] = v; }
  void set_b(int i, double v) { b_[static_cast<std::size_t>(i)] = v; }
  void set_c(int j, double v) { c_[static_cast<std::size_t>(j)] = v; }

  /// Solves the problem set up since reset(). At most max_pivots pivots over both phases.
  Status solve(int max_pivots = 2000);

  /// c^T y at the last optimum.
  double objective() const { return objective_; }
  /// y_j at the last optimum.
  double primal(int j) const;
  /// Multiplier pi_i of row i at the last optimum (c - A^T pi >= 0, b^T pi = c^T y).
  double dual(int i) const { return dual_[static_cast<std::size_t>(i)]; }
  /// Pivots made by the last solve (both phases).
  int pivots() const { return pivots_; }

 private:
  static constexpr int kStride = kMaxCols + kMaxRows + 1;  // structural | artificial | rhs
  double& tab(int i, int j) { return tab_[static_cast<std::size_t>(i * kStride + j)]; }
  double tab(int i, int j) const { return tab_[static_cast<std::size_t>(i * kStride + j)]; }
  void pivot(int row, int col);
  /// Runs simplex iterations on the current objective row; false on unbounded/limit.
  Status iterate(int max_pivots);

  int rows_ = 0;
  int cols_ = 0;
  bool valid_ = false;
  int pivots_ = 0;
  double objective_ = 0.0;
  std::array<double, kMaxRows * kMaxCols> a_{};
  std::array<double, kMaxRows> b_{};
  std::array<double, kMaxCols> c_{};
  std::array<double, (kMaxRows + 1) * kStride> tab_{};
  std::array<int, kMaxRows> basis_{};
  std::array<double, kMaxRows> sign_{};
  std::array<double, kMaxRows> dual_{};
};

}  // namespace hov::alloc
