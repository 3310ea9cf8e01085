#include "allocation/box_least_squares.hpp"

#include <algorithm>
#include <cmath>

namespace hov::alloc {

BoxLsResult BoxLeastSquares::solve(const EffectivenessMatrix& g, const WrenchVector& h, double eps,
                                   double rank_tolerance, double* x, int max_iterations) {
  BoxLsResult result;
  const int m = static_cast<int>(g.rows());
  const int n = static_cast<int>(g.cols());
  if (n == 0) {
    result.converged = true;
    return result;
  }
  if (m < 1 || m > kMaxWrenchRows || n > kMaxThrusters || h.size() != m || !(eps >= 0.0)) return result;
  // state: +1 / -1 held at that bound (the working set), 0 free.
  int state[kMaxThrusters];
  for (int i = 0; i < n; ++i) {
    x[i] = std::clamp(x[i], -1.0, 1.0);
    state[i] = x[i] == 1.0 ? 1 : (x[i] == -1.0 ? -1 : 0);
  }
  int released = -1;  // the variable the last multiplier test let go
  int free_index[kMaxThrusters];
  for (int it = 0; it < max_iterations; ++it) {
    result.iterations = it + 1;
    int nf = 0;
    for (int i = 0; i < n; ++i) {
      if (state[i] == 0) free_index[nf++] = i;
    }
    if (nf > 0) {
      WrenchVector b = h;
      for (int i = 0; i < n; ++i) {
        if (state[i] != 0) b -= g.col(i) * x[i];
      }
      free_.resize(m, nf);
      for (int f = 0; f < nf; ++f) free_.col(f) = g.col(free_index[f]);
      svd_.compute(free_, Eigen::ComputeThinU | Eigen::ComputeThinV);
      const auto& s = svd_.singularValues();
      const auto& u = svd_.matrixU();
      const auto& v = svd_.matrixV();
      double x_hat[kMaxThrusters];
      for (int f = 0; f < nf; ++f) x_hat[f] = 0.0;
      if (s.size() > 0 && s(0) > 0.0) {
        for (Eigen::Index j = 0; j < s.size(); ++j) {
          if (!(s(j) > rank_tolerance * s(0))) break;  // sorted decreasingly
          const double c = u.col(j).dot(b) * s(j) / (s(j) * s(j) + eps);
          for (int f = 0; f < nf; ++f) x_hat[f] += v(f, j) * c;
        }
      }
      // Ratio test along p = x_hat - x_F.
      double alpha = 1.0;
      int blocking = -1;
      bool moves = false;
      for (int f = 0; f < nf; ++f) {
        const int i = free_index[f];
        const double p = x_hat[f] - x[i];
        if (p == 0.0) continue;
        moves = true;
        const double room = p > 0.0 ? 1.0 - x[i] : -1.0 - x[i];
        const double ratio = std::max(0.0, room / p);
        if (ratio < alpha) {
          alpha = ratio;
          blocking = f;
        }
      }
      if (moves && blocking >= 0) {
        const int bi = free_index[blocking];
        if (alpha == 0.0 && bi == released) {
          // Released and blocked at once: its multiplier was rounding noise; x is optimal.
          result.converged = true;
          return result;
        }
        const double pb = x_hat[blocking] - x[bi];
        for (int f = 0; f < nf; ++f) {
          const int i = free_index[f];
          x[i] = std::clamp(x[i] + alpha * (x_hat[f] - x[i]), -1.0, 1.0);
        }
        x[bi] = pb > 0.0 ? 1.0 : -1.0;
        state[bi] = pb > 0.0 ? 1 : -1;
        released = -1;
        continue;
      }
      for (int f = 0; f < nf; ++f) x[free_index[f]] = std::clamp(x_hat[f], -1.0, 1.0);
    }
    // At the subproblem's minimum: the multipliers of the bounds held.
    WrenchVector residual = -h;
    for (int i = 0; i < n; ++i) residual += g.col(i) * x[i];
    // Scale of the terms of each gradient entry, for a relative test.
    double scale = eps;
    for (int i = 0; i < n; ++i) {
      double t = 0.0;
      for (int d = 0; d < m; ++d) t += std::abs(g(d, i)) * (std::abs(residual(d)) + std::abs(h(d)));
      scale = std::max(scale, t);
    }
    int worst = -1;
    double most_negative = -1e-12 * scale;
    for (int i = 0; i < n; ++i) {
      if (state[i] == 0) continue;
      const double grad = g.col(i).dot(residual) + eps * x[i];
      const double lambda = state[i] > 0 ? -grad : grad;
      if (lambda < most_negative) {
        most_negative = lambda;
        worst = i;
      }
    }
    if (worst < 0) {
      result.converged = true;
      return result;
    }
    state[worst] = 0;
    released = worst;
  }
  return result;
}

}  // namespace hov::alloc
