#include "allocation/dense_simplex.hpp"

#include <algorithm>
#include <cmath>

namespace hov::alloc {

namespace {
constexpr double kOptimalityTol = 1e-11;  // a reduced cost below -this may enter
constexpr double kPivotTol = 1e-11;       // smallest usable pivot element
constexpr double kFeasibilityTol = 1e-9;  // phase-1 residual accepted as feasible
}  // namespace

bool DenseSimplex::reset(int rows, int cols) {
  valid_ = rows >= 1 && cols >= 1 && rows <= kMaxRows && cols <= kMaxCols;
  rows_ = valid_ ? rows : 0;
  cols_ = valid_ ? cols : 0;
  a_.fill(0.0);
  b_.fill(0.0);
  c_.fill(0.0);
  dual_.fill(0.0);
  objective_ = 0.0;
  pivots_ = 0;
  return valid_;
}

double DenseSimplex::primal(int j) const {
  for (int i = 0; i < rows_; ++i) {
    if (basis_[static_cast<std::size_t>(i)] == j) return tab(i, cols_ + rows_);
  }
  return 0.0;
}

void DenseSimplex::pivot(int row, int col) {
  const int width = cols_ + rows_ + 1;
  const double p = tab(row, col);
  for (int j = 0; j < width; ++j) tab(row, j) /= p;
  tab(row, col) = 1.0;
  for (int i = 0; i <= rows_; ++i) {  // includes the objective row rows_
    if (i == row) continue;
    const double f = tab(i, col);
    if (f == 0.0) continue;
    for (int j = 0; j < width; ++j) tab(i, j) -= f * tab(row, j);
    tab(i, col) = 0.0;
  }
  basis_[static_cast<std::size_t>(row)] = col;
  ++pivots_;
}

DenseSimplex::Status DenseSimplex::iterate(int max_pivots) {
  const int rhs = cols_ + rows_;
  while (true) {
    // Bland: the lowest-index structural column with a negative reduced cost enters.
    // Artificial columns never (re-)enter.
    int enter = -1;
    for (int j = 0; j < cols_; ++j) {
      if (tab(rows_, j) < -kOptimalityTol) {
        enter = j;
        break;
      }
    }
    if (enter < 0) return Status::kOptimal;
    if (pivots_ >= max_pivots) return Status::kIterationLimit;
    // Ratio test; ties go to the lowest basic variable index (Bland).
    int leave = -1;
    double best = 0.0;
    for (int i = 0; i < rows_; ++i) {
      const double aij = tab(i, enter);
      if (aij <= kPivotTol) continue;
      const double ratio = std::max(0.0, tab(i, rhs)) / aij;
      const double tie = 1e-12 * (1.0 + best);
      if (leave < 0 || ratio < best - tie) {
        leave = i;
        best = ratio;
      } else if (ratio <= best + tie &&
                 basis_[static_cast<std::size_t>(i)] < basis_[static_cast<std::size_t>(leave)]) {
        leave = i;
        best = std::min(best, ratio);
      }
    }
    if (leave < 0) return Status::kUnbounded;
    pivot(leave, enter);
  }
}

DenseSimplex::Status DenseSimplex::solve(int max_pivots) {
  pivots_ = 0;
  if (!valid_) return Status::kInvalid;
  const int m = rows_;
  const int n = cols_;
  const int rhs = n + m;
  const int width = rhs + 1;
  for (int i = 0; i <= m; ++i) {
    for (int j = 0; j < width; ++j) tab(i, j) = 0.0;
  }
  for (int i = 0; i < m; ++i) {
    const double s = b_[static_cast<std::size_t>(i)] < 0.0 ? -1.0 : 1.0;
    sign_[static_cast<std::size_t>(i)] = s;
    for (int j = 0; j < n; ++j) tab(i, j) = s * a_[static_cast<std::size_t>(i * kMaxCols + j)];
    tab(i, n + i) = 1.0;
    tab(i, rhs) = s * b_[static_cast<std::size_t>(i)];
    basis_[static_cast<std::size_t>(i)] = n + i;
  }
  // Phase 1: minimise the sum of the artificials. Reduced costs: d_j = -sum_i tab(i, j).
  double b_scale = 1.0;
  for (int i = 0; i < m; ++i) {
    b_scale += std::abs(tab(i, rhs));
    for (int j = 0; j < n; ++j) tab(m, j) -= tab(i, j);
    tab(m, rhs) -= tab(i, rhs);
  }
  Status status = iterate(max_pivots);
  if (status == Status::kIterationLimit) return status;
  if (-tab(m, rhs) > kFeasibilityTol * b_scale) return Status::kInfeasible;
  // Drive artificials that are still basic (at zero) out of the basis; a row with no usable
  // structural entry is redundant and keeps its artificial at zero (it never blocks a pivot).
  for (int i = 0; i < m; ++i) {
    if (basis_[static_cast<std::size_t>(i)] < n) continue;
    int best = -1;
    double best_abs = 1e-9;
    for (int j = 0; j < n; ++j) {
      if (std::abs(tab(i, j)) > best_abs) {
        best_abs = std::abs(tab(i, j));
        best = j;
      }
    }
    if (best >= 0) {
      pivot(i, best);
    } else {
      for (int j = 0; j < n; ++j) tab(i, j) = 0.0;  // redundant row: exactly zero
    }
  }
  // Phase 2 objective row: d_j = c_j - sum_i c_B(i) tab(i, j) for every column, artificials
  // included (their cost is 0), rhs = -c_B^T x_B.
  for (int j = 0; j < width; ++j) tab(m, j) = (j < n) ? c_[static_cast<std::size_t>(j)] : 0.0;
  for (int i = 0; i < m; ++i) {
    const int bi = basis_[static_cast<std::size_t>(i)];
    const double cb = bi < n ? c_[static_cast<std::size_t>(bi)] : 0.0;
    if (cb == 0.0) continue;
    for (int j = 0; j < width; ++j) tab(m, j) -= cb * tab(i, j);
  }
  for (int i = 0; i < m; ++i) tab(m, basis_[static_cast<std::size_t>(i)]) = 0.0;
  status = iterate(max_pivots);
  if (status != Status::kOptimal) return status;
  objective_ = -tab(m, rhs);
  // The artificial column n+i holds B^-1 e_i of the sign-adjusted system, so its reduced cost is
  // -pi'_i; the multiplier of the original row i is sign_i * pi'_i.
  for (int i = 0; i < m; ++i) dual_[static_cast<std::size_t>(i)] = -sign_[static_cast<std::size_t>(i)] * tab(m, n + i);
  return Status::kOptimal;
}

}  // namespace hov::alloc
