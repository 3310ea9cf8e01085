#include "qp/dense_qp.hpp"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace hov::qp {

namespace {

using Eigen::Index;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kEps = std::numeric_limits<double>::epsilon();

/// Givens rotation [c s; -s c] with [c s; -s c] [a; b] = [h; 0], h = sqrt(a^2 + b^2) >= 0.
/// Fast path sqrt(a^2 + b^2); if the squares under- or overflow, the scaled form is used.
/// Requires (a, b) != (0, 0).
inline void make_givens(double a, double b, double& c, double& s, double& h) {
  constexpr double kTiny = 1e-150, kHuge = 1e150;
  h = std::sqrt(a * a + b * b);
  if (!(h > kTiny && h < kHuge)) {
    const double abs_a = std::abs(a), abs_b = std::abs(b);
    const double big = std::max(abs_a, abs_b), small = std::min(abs_a, abs_b);
    const double t = small / big;
    h = big * std::sqrt(1.0 + t * t);
  }
  const double inv_h = 1.0 / h;
  c = a * inv_h;
  s = b * inv_h;
}

/// Columns (x, y) <- (c x + s y, c y - s x): the right-multiplication J <- J G of the rotation
/// whose transpose G' = [c s; -s c] acts on J'N.
inline void rotate_pair(double* __restrict x, double* __restrict y, Index len, double c, double s) {
  for (Index k = 0; k < len; ++k) {
    const double a = x[k], b = y[k];
    x[k] = c * a + s * b;
    y[k] = c * b - s * a;
  }
}

/// True if no entry is NaN or +-inf: x * 0 is +-0 for finite x and NaN otherwise, and the sum
/// propagates the NaN (a vectorised reduction, unlike Eigen's allFinite()). Needs IEEE semantics
/// (no -ffast-math).
template <typename Derived>
bool all_finite(const Eigen::DenseBase<Derived>& m) {
  return (m.derived().array() * 0.0).sum() == 0.0;
}

/// True if the lower triangle of H (n x n) equals, bit for bit, that of cache(0:n, 0:n) and the
/// cache holds a factorisation of that size.
bool same_lower_triangle(const Eigen::Ref<const Eigen::MatrixXd>& H, const Eigen::MatrixXd& cache, Index cached_n) {
  const Index n = H.rows();
  if (cached_n != n) return false;
  for (Index j = 0; j < n; ++j) {
    const std::size_t bytes = sizeof(double) * static_cast<std::size_t>(n - j);
    if (std::memcmp(H.col(j).data() + j, cache.col(j).data() + j, bytes) != 0) return false;
  }
  return true;
}

}  // namespace

const char* to_string(QpStatus status) {
  switch (status) {
    case QpStatus::kOptimal: return "optimal";
    case QpStatus::kInfeasible: return "infeasible";
    case QpStatus::kMaxIterations: return "max_iterations";
    case QpStatus::kInvalidInput: return "invalid_input";
    case QpStatus::kNumericalFailure: return "numerical_failure";
  }
  return "unknown";
}

void DenseQpSolver::configure(int num_variables, int max_equalities, int max_inequalities, int max_iterations) {
  if (num_variables < 1) throw std::invalid_argument("DenseQpSolver::configure: num_variables must be >= 1");
  if (max_equalities < 0) throw std::invalid_argument("DenseQpSolver::configure: max_equalities must be >= 0");
  if (max_inequalities < 0) throw std::invalid_argument("DenseQpSolver::configure: max_inequalities must be >= 0");
  if (max_iterations < 0) throw std::invalid_argument("DenseQpSolver::configure: max_iterations must be >= 0");
  const Index n = num_variables;
  configured_ = false;
  n_max_ = num_variables;
  meq_max_ = max_equalities;
  mi_max_ = max_inequalities;
  max_iterations_ = max_iterations;
  L_.setZero(n, n);
  J_.setZero(n, n);
  H_cached_.setZero(n, n);
  J0_.setZero(n, n);
  cached_n_ = 0;
  R_.setZero(n, n);
  x_.setZero(n);
  d_.setZero(n);
  z_.setZero(n);
  r_.setZero(n);
  u_.setZero(n + 1);
  np_.setZero(n);
  work_.setZero(n);
  s_.setZero(max_inequalities);
  a_norm_.setZero(max_inequalities);
  inv_norm_.setZero(max_inequalities);
  b_tol_.setZero(max_inequalities);
  blocked_.setZero(max_inequalities);
  score_.setZero(max_inequalities);
  e_norm_.setZero(max_equalities);
  e_res_.setZero(max_equalities);
  lambda_eq_.setZero(max_equalities);
  lambda_in_.setZero(max_inequalities);
  active_.setZero(n + 1);
  is_active_.assign(static_cast<std::size_t>(max_inequalities), 0);
  last_meq_ = 0;
  last_mi_ = 0;
  configured_ = true;
}

double DenseQpSolver::compute_directions(Index n, Index q, double& d_norm2) {
  const auto J = J_.topLeftCorner(n, n);
  d_.head(n).noalias() = J.transpose() * np_.head(n);
  d_norm2 = d_.head(n).squaredNorm();
  const Index nz = n - q;
  double d2_norm2 = 0.0;
  if (nz > 0) {
    z_.head(n).noalias() = J.rightCols(nz) * d_.segment(q, nz);
    d2_norm2 = d_.segment(q, nz).squaredNorm();
  } else {
    z_.head(n).setZero();
  }
  if (q > 0) {
    r_.head(q) = d_.head(q);
    R_.topLeftCorner(q, q).triangularView<Eigen::Upper>().solveInPlace(r_.head(q));
  }
  return d2_norm2;
}

void DenseQpSolver::add_constraint(Index n, Index q) {
  // Zero d(q+1..n-1) bottom-up; each rotation mixes columns j-1, j of J (both in J2).
  double* const J = J_.data();
  const Index ld = J_.outerStride();
  for (Index j = n - 1; j > q; --j) {
    if (d_(j) == 0.0) continue;
    double c, s, h;
    make_givens(d_(j - 1), d_(j), c, s, h);
    d_(j - 1) = h;
    d_(j) = 0.0;
    rotate_pair(J + (j - 1) * ld, J + j * ld, n, c, s);
  }
  R_.col(q).head(q + 1) = d_.head(q + 1);
}

void DenseQpSolver::drop_constraint(Index n, Index q, Index k, Index meq) {
  const int id = active_(k);
  if (id >= meq) {
    is_active_[static_cast<std::size_t>(id - meq)] = 0;
    blocked_(id - meq) = 0.0;
  }
  // Delete column k of R and entry k of the active set and of u (u_(q), the multiplier of the
  // constraint being added, moves down with the rest).
  for (Index j = k; j < q - 1; ++j) {
    R_.col(j).head(j + 2) = R_.col(j + 1).head(j + 2);
    active_(j) = active_(j + 1);
  }
  for (Index j = k; j < q; ++j) u_(j) = u_(j + 1);
  // Restore the triangle: rotate row pairs (j, j+1) of R and column pairs of J.
  double* const J = J_.data();
  const Index ld = J_.outerStride();
  for (Index j = k; j < q - 1; ++j) {
    const double b = R_(j + 1, j);
    if (b == 0.0) continue;
    double c, s, h;
    make_givens(R_(j, j), b, c, s, h);
    R_(j, j) = h;
    R_(j + 1, j) = 0.0;
    for (Index col = j + 1; col < q - 1; ++col) {
      const double x = R_(j, col), y = R_(j + 1, col);
      R_(j, col) = c * x + s * y;
      R_(j + 1, col) = c * y - s * x;
    }
    rotate_pair(J + j * ld, J + (j + 1) * ld, n, c, s);
  }
}

void DenseQpSolver::export_multipliers(Index q, Index meq) {
  for (Index k = 0; k < q; ++k) {
    const int id = active_(k);
    if (id < meq) {
      lambda_eq_(id) = u_(k);
    } else {
      lambda_in_(id - meq) = u_(k);
    }
  }
}

QpResult DenseQpSolver::solve(const Eigen::Ref<const Eigen::MatrixXd>& H, const Eigen::Ref<const Eigen::VectorXd>& g,
                              const Eigen::Ref<const Eigen::MatrixXd>& A_eq,
                              const Eigen::Ref<const Eigen::VectorXd>& b_eq,
                              const Eigen::Ref<const Eigen::MatrixXd>& A_in,
                              const Eigen::Ref<const Eigen::VectorXd>& b_in, Eigen::Ref<Eigen::VectorXd> x) {
  QpResult result;  // kInvalidInput
  if (!configured_) return result;
  last_meq_ = 0;
  last_mi_ = 0;
  lambda_eq_.setZero();
  lambda_in_.setZero();
  std::fill(is_active_.begin(), is_active_.end(), std::uint8_t{0});

  // ---- Validate sizes and data. ----
  const Index n = H.rows();
  const Index meq = A_eq.rows();
  const Index mi = A_in.rows();
  if (n < 1 || n > n_max_ || H.cols() != n || g.size() != n || x.size() != n) return result;
  if (meq > meq_max_ || b_eq.size() != meq || (A_eq.cols() != n && !(meq == 0 && A_eq.cols() == 0))) return result;
  if (mi > mi_max_ || b_in.size() != mi || (A_in.cols() != n && !(mi == 0 && A_in.cols() == 0))) return result;
  if (!all_finite(H) || !all_finite(g) || !all_finite(b_eq) || !all_finite(b_in)) return result;
  if (meq > 0 && !all_finite(A_eq)) return result;
  if (mi > 0 && !all_finite(A_in)) return result;

  last_meq_ = static_cast<int>(meq);
  last_mi_ = static_cast<int>(mi);

  // ---- J = L^-T from the Cholesky factor H = L L' (cached across calls with the same H). ----
  auto J = J_.topLeftCorner(n, n);
  if (!same_lower_triangle(H, H_cached_, cached_n_)) {
    cached_n_ = 0;
    auto Lb = L_.topLeftCorner(n, n);
    Lb.triangularView<Eigen::Lower>() = H;
    {
      Eigen::Ref<Eigen::MatrixXd> L_ref(Lb);  // in-place decomposition: no allocation
      Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>, Eigen::Lower> llt(L_ref);
      if (llt.info() != Eigen::Success) return result;
    }
    const auto diag = Lb.diagonal();
    const double dmin = diag.minCoeff();
    const double dmax = diag.maxCoeff();
    // cond(H) >= (dmax / dmin)^2: reject numerically singular H.
    if (!(dmin > 0.0) || dmin * dmin <= static_cast<double>(n) * kEps * dmax * dmax) return result;
    auto J0 = J0_.topLeftCorner(n, n);
    J0.setIdentity();
    Lb.triangularView<Eigen::Lower>().transpose().solveInPlace(J0);
    H_cached_.topLeftCorner(n, n).triangularView<Eigen::Lower>() = H;
    cached_n_ = n;
  }
  J = J0_.topLeftCorner(n, n);

  const int max_iter = max_iterations_ > 0 ? max_iterations_ : static_cast<int>(10 * (n + meq + mi));
  const QpSettings& st = settings_;
  auto xs = x_.head(n);
  auto np = np_.head(n);

  // Unconstrained minimum x = -H^-1 g = -J J' g.
  d_.head(n).noalias() = J.transpose() * g;
  d_.head(n) = -d_.head(n);
  xs.noalias() = J * d_.head(n);
  // The scale of the iterates: x is built from -H^-1 g by steps, so its rounding error scales with
  // the larger of ||x|| and this, not with ||x|| alone (an optimum at x ~ 0 reached from far away).
  const double start_norm = xs.norm();

  Index q = 0;  // active-set size
  int iterations = 0;

  auto finish = [&](QpStatus status) {
    x = xs;
    export_multipliers(q, meq);
    result.status = status;
    result.iterations = iterations;
    result.active_constraints = static_cast<int>(q);
    work_.head(n).noalias() = H.selfadjointView<Eigen::Lower>() * xs;
    result.objective = 0.5 * xs.dot(work_.head(n)) + g.dot(xs);
    return result;
  };

  // Finite data can still overflow (entries near the limits of double, e.g. 1e300 / 1e-10): a
  // non-finite iterate or slack ends the solve here, before it reaches the active-set logic.
  if (!all_finite(xs)) return finish(QpStatus::kNumericalFailure);

  // ---- Equality constraints: full steps of either sign, never dropped. ----
  for (Index i = 0; i < meq; ++i) {
    const double bi = b_eq(i);
    np = A_eq.row(i).transpose();
    const double an = np.norm();
    e_norm_(i) = an;
    if (an == 0.0) {
      if (bi != 0.0) return finish(QpStatus::kInfeasible);
      continue;  // 0 = 0
    }
    const double si = np.dot(xs) - bi;
    if (!std::isfinite(si)) return finish(QpStatus::kNumericalFailure);
    double d_norm2 = 0.0;
    const double d2_norm2 = compute_directions(n, q, d_norm2);
    const bool dependent = q >= n || d2_norm2 <= st.dependence_tolerance * st.dependence_tolerance * d_norm2;
    if (dependent) {
      // Linear combination of the equalities already in A; consistent iff satisfied at x.
      const double scale = std::abs(bi) + an * xs.norm();
      if (std::abs(si) <= st.verification_tolerance * scale) continue;
      return finish(QpStatus::kInfeasible);
    }
    const double t = -si / d2_norm2;
    xs.noalias() += t * z_.head(n);
    if (q > 0) u_.head(q).noalias() -= t * r_.head(q);
    u_(q) = t;
    add_constraint(n, q);
    active_(q) = static_cast<int>(i);
    ++q;
    ++iterations;
  }
  const Index q_eq = q;

  // ---- Inequalities. ----
  if (mi > 0) a_norm_.head(mi) = A_in.rowwise().norm();
  for (Index i = 0; i < mi; ++i) {
    const double an = a_norm_(i);
    if (an == 0.0) {
      if (b_in(i) > 0.0) return finish(QpStatus::kInfeasible);  // 0 >= b > 0
      inv_norm_(i) = 0.0;
      b_tol_(i) = 0.0;
      blocked_(i) = kInf;  // 0 >= b <= 0: always satisfied
    } else {
      inv_norm_(i) = 1.0 / an;
      b_tol_(i) = st.feasibility_tolerance * std::abs(b_in(i)) / an;
      blocked_(i) = 0.0;
    }
  }

  for (;;) {
    // Step 1: choose the most violated inequality (violation normalised by ||a_i||).
    if (mi == 0) break;
    s_.head(mi).noalias() = A_in * xs;
    s_.head(mi) -= b_in;
    // Violated iff s_i / ||a_i|| < -tol (|b_i| / ||a_i|| + ||x||); blocked_ is +inf for active
    // and zero rows so that they are never selected. Pick the most negative normalised slack
    // (lowest index on ties): vectorised masked minimum, then a scan for its first position.
    const double tol_x = st.feasibility_tolerance * std::max(xs.norm(), start_norm);
    Index p = -1;
    {
      auto score = score_.head(mi).array();
      score = s_.head(mi).array() * inv_norm_.head(mi).array() + blocked_.head(mi).array();
      score = (score < -(b_tol_.head(mi).array() + tol_x)).select(score, 0.0);
      const double best = score.minCoeff();
      if (best < 0.0) {
        const double* const sc = score_.data();
        for (p = 0; p < mi && sc[p] != best; ++p) {
        }
        if (p == mi) return finish(QpStatus::kNumericalFailure);  // unreachable for finite data
      }
    }
    if (p < 0) break;  // primal feasible: optimal

    np = A_in.row(p).transpose();
    const double np_norm = a_norm_(p);
    double sp = s_(p);
    if (!std::isfinite(sp)) return finish(QpStatus::kNumericalFailure);
    u_(q) = 0.0;  // multiplier u+ of the constraint being added

    // Step 2: add p, dropping blocking constraints as needed.
    for (;;) {
      if (iterations >= max_iter) return finish(QpStatus::kMaxIterations);
      ++iterations;

      double d_norm2 = 0.0;
      const double d2_norm2 = compute_directions(n, q, d_norm2);
      const bool dependent = q >= n || d2_norm2 <= st.dependence_tolerance * st.dependence_tolerance * d_norm2;

      // Partial (dual) step length t1 over the active inequalities with r_k > 0.
      double t1 = kInf;
      Index l = -1;
      for (Index k = q_eq; k < q; ++k) {
        const double rk = r_(k);
        const Index id = active_(k) - meq;
        if (rk * a_norm_(id) > st.dual_tolerance * np_norm) {
          const double ratio = std::max(u_(k), 0.0) / rk;
          if (ratio < t1) {
            t1 = ratio;
            l = k;
          }
        }
      }

      if (dependent) {
        if (l < 0) return finish(QpStatus::kInfeasible);  // n+ = N r with r <= 0: Farkas ray
        // Dual step only: x does not move.
        if (q > 0) u_.head(q).noalias() -= t1 * r_.head(q);
        u_(q) += t1;
        u_(l) = 0.0;
        drop_constraint(n, q, l, meq);
        --q;
        continue;
      }

      const double t2 = std::max(-sp / d2_norm2, 0.0);  // full (primal) step length
      const double t = std::min(t1, t2);
      xs.noalias() += t * z_.head(n);
      if (q > 0) u_.head(q).noalias() -= t * r_.head(q);
      u_(q) += t;

      if (!std::isfinite(t) || !all_finite(xs)) return finish(QpStatus::kNumericalFailure);
      if (t2 <= t1) {
        // Full step: p becomes active.
        add_constraint(n, q);
        active_(q) = static_cast<int>(meq + p);
        is_active_[static_cast<std::size_t>(p)] = 1;
        blocked_(p) = kInf;
        ++q;
        break;
      }
      // Partial step: drop the blocking constraint l and retry p (t1 < t2 < inf: l exists).
      if (l < 0) return finish(QpStatus::kNumericalFailure);
      u_(l) = 0.0;
      drop_constraint(n, q, l, meq);
      --q;
      sp = np.dot(xs) - b_in(p);
      if (!std::isfinite(sp)) return finish(QpStatus::kNumericalFailure);
    }
  }

  // ---- Verify against the data before claiming optimality. ----
  {
    if (!all_finite(xs)) return finish(QpStatus::kNumericalFailure);
    const double x_norm = std::max(xs.norm(), start_norm);
    const double vt = st.verification_tolerance;
    if (mi > 0) {
      s_.head(mi).noalias() = A_in * xs;
      s_.head(mi) -= b_in;
      for (Index i = 0; i < mi; ++i) {
        // A slack or a tolerance that overflowed (|a_i| |x| = inf) verifies nothing: not optimal.
        const double tolerance = vt * (std::abs(b_in(i)) + a_norm_(i) * x_norm);
        if (!std::isfinite(s_(i)) || !std::isfinite(tolerance) || s_(i) < -tolerance) {
          return finish(QpStatus::kNumericalFailure);
        }
      }
    }
    if (meq > 0) {
      e_res_.head(meq).noalias() = A_eq * xs;
      e_res_.head(meq) -= b_eq;
      for (Index i = 0; i < meq; ++i) {
        const double tolerance = vt * (std::abs(b_eq(i)) + e_norm_(i) * x_norm);
        if (!std::isfinite(e_res_(i)) || !std::isfinite(tolerance) || std::abs(e_res_(i)) > tolerance) {
          return finish(QpStatus::kNumericalFailure);
        }
      }
    }
    for (Index k = q_eq; k < q; ++k) {
      if (u_(k) < 0.0) u_(k) = 0.0;  // round-off only: t1 keeps u >= 0 up to dual_tolerance
    }
  }
  return finish(QpStatus::kOptimal);
}

}  // namespace hov::qp
