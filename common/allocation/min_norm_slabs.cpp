#include "allocation/min_norm_slabs.hpp"

#include <algorithm>
#include <cmath>

namespace hov::alloc {

namespace {

constexpr int kMaxK = kMaxThrusters;
constexpr int kMaxConstraints = 2 * kMaxThrusters;

struct Problem {
  const double* t0;
  const double* n;
  int rows;
  int k;
  double cap;
  /// Constraint j: s_j N_i z <= cap - s_j t0_i with i = j / 2, s_j = +1 (even j) or -1 (odd j).
  double a(int j, int c) const { return (j % 2 == 0 ? 1.0 : -1.0) * n[(j / 2) * k + c]; }
  double slack(int j, const double* z) const {
    const int i = j / 2;
    double v = t0[i];
    for (int c = 0; c < k; ++c) v += n[i * k + c] * z[c];
    return cap - (j % 2 == 0 ? v : -v);
  }
  double a_dot(int j, const double* x) const {
    double v = 0.0;
    for (int c = 0; c < k; ++c) v += a(j, c) * x[c];
    return v;
  }
};

/// Gram-Schmidt (twice) of the working-set normals: columns q_0..q_{w-1} (k entries each) and R
/// (w x w, upper triangular) with [a_W0 ... a_W(w-1)] = Q R. Returns false if a normal is
/// (numerically) dependent on the previous ones.
bool factorise(const Problem& p, const int* work, int w, double* q, double* r) {
  const int k = p.k;
  for (int col = 0; col < w; ++col) {
    double* qc = q + col * k;
    for (int c = 0; c < k; ++c) qc[c] = p.a(work[col], c);
    double norm0 = 0.0;
    for (int c = 0; c < k; ++c) norm0 += qc[c] * qc[c];
    norm0 = std::sqrt(norm0);
    for (int prev = 0; prev < w; ++prev) r[prev * kMaxK + col] = 0.0;
    for (int pass = 0; pass < 2; ++pass) {
      for (int prev = 0; prev < col; ++prev) {
        const double* qp = q + prev * k;
        double d = 0.0;
        for (int c = 0; c < k; ++c) d += qp[c] * qc[c];
        for (int c = 0; c < k; ++c) qc[c] -= d * qp[c];
        r[prev * kMaxK + col] += d;
      }
    }
    double norm = 0.0;
    for (int c = 0; c < k; ++c) norm += qc[c] * qc[c];
    norm = std::sqrt(norm);
    // The normals are rows of N (orthonormal columns), so |a_j| <= 1: an absolute threshold.
    // A row of N that is ~0 belongs to a thruster the null space cannot move (its thrust is
    // fixed by the wrench); its constraint does not depend on z and is never taken.
    if (!(norm > 1e-9) || !(norm > 1e-8 * norm0)) return false;
    for (int c = 0; c < k; ++c) qc[c] /= norm;
    r[col * kMaxK + col] = norm;
  }
  return true;
}

}  // namespace

int min_norm_in_slabs(const double* t0, const double* n_rowmajor, int rows, int k, double cap, double* z,
                      int max_iterations) {
  if (k <= 0 || rows <= 0 || k > kMaxK || rows > kMaxThrusters || !(cap >= 0.0)) return 0;
  const Problem p{t0, n_rowmajor, rows, k, cap};
  const int m = 2 * rows;
  const double act_tol = 1e-12 * (1.0 + cap);

  int work[kMaxK];
  bool in_work[kMaxConstraints] = {};
  int w = 0;
  double q[kMaxK * kMaxK];
  double r[kMaxK * kMaxK];
  // Initial working set: the active constraints, kept if independent of those already taken.
  for (int j = 0; j < m && w < k; ++j) {
    if (p.slack(j, z) > act_tol) continue;
    work[w] = j;
    if (factorise(p, work, w + 1, q, r)) {
      in_work[j] = true;
      ++w;
    }
  }
  int it = 0;
  for (; it < max_iterations; ++it) {
    if (w > 0 && !factorise(p, work, w, q, r)) break;  // cannot happen in exact arithmetic
    // Step to the minimiser on the working set: p = -(I - Q Q^T) z.
    double step[kMaxK];
    double qtz[kMaxK];
    for (int c = 0; c < k; ++c) step[c] = -z[c];
    for (int col = 0; col < w; ++col) {
      const double* qc = q + col * k;
      double d = 0.0;
      for (int c = 0; c < k; ++c) d += qc[c] * z[c];
      qtz[col] = d;
      for (int c = 0; c < k; ++c) step[c] += d * qc[c];
    }
    double step_norm = 0.0, z_norm = 0.0;
    for (int c = 0; c < k; ++c) {
      step_norm = std::max(step_norm, std::abs(step[c]));
      z_norm = std::max(z_norm, std::abs(z[c]));
    }
    if (step_norm <= 1e-14 * (1.0 + z_norm)) {
      // Multipliers: A_W^T lambda = -z, i.e. R lambda = -Q^T z.
      double lambda[kMaxK];
      for (int row = w - 1; row >= 0; --row) {
        double v = -qtz[row];
        for (int col = row + 1; col < w; ++col) v -= r[row * kMaxK + col] * lambda[col];
        lambda[row] = v / r[row * kMaxK + row];
      }
      int worst = -1;
      double most_negative = -1e-12 * (1.0 + z_norm);
      for (int col = 0; col < w; ++col) {
        if (lambda[col] < most_negative) {
          most_negative = lambda[col];
          worst = col;
        }
      }
      if (worst < 0) break;  // KKT point: optimal
      in_work[work[worst]] = false;
      for (int col = worst; col + 1 < w; ++col) work[col] = work[col + 1];
      --w;
      continue;
    }
    // Longest feasible step along p, up to the working-set minimiser.
    double alpha = 1.0;
    int blocking = -1;
    for (int j = 0; j < m; ++j) {
      if (in_work[j]) continue;
      const double ap = p.a_dot(j, step);
      if (ap <= 1e-15) continue;
      const double ratio = std::max(0.0, p.slack(j, z)) / ap;
      if (ratio < alpha) {
        alpha = ratio;
        blocking = j;
      }
    }
    for (int c = 0; c < k; ++c) z[c] += alpha * step[c];
    if (blocking >= 0 && w < k) {
      work[w++] = blocking;
      in_work[blocking] = true;
    }
  }
  return it;
}

}  // namespace hov::alloc
