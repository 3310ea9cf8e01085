// Tests of the Goldfarb-Idnani dense QP solver: KKT conditions on random problems, closed-form
// and hand-solved cases, infeasibility detection, zero heap allocation, determinism.
#include "qp/dense_qp.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <stdexcept>

#include "alloc_counter.hpp"

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using hov::qp::DenseQpSolver;
using hov::qp::QpResult;
using hov::qp::QpStatus;

struct Problem {
  MatrixXd H;
  VectorXd g;
  MatrixXd A_eq;
  VectorXd b_eq;
  MatrixXd A_in;
  VectorXd b_in;
};

double normal(std::mt19937_64& rng) { return std::normal_distribution<double>(0.0, 1.0)(rng); }
double uniform(std::mt19937_64& rng, double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }
int uniform_int(std::mt19937_64& rng, int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); }

MatrixXd random_matrix(std::mt19937_64& rng, int rows, int cols) {
  MatrixXd m(rows, cols);
  for (int j = 0; j < cols; ++j)
    for (int i = 0; i < rows; ++i) m(i, j) = normal(rng);
  return m;
}

VectorXd random_vector(std::mt19937_64& rng, int size) { return random_matrix(rng, size, 1); }

/// SPD with eigenvalues log-uniform in [1/sqrt(cond), sqrt(cond)].
MatrixXd random_spd(std::mt19937_64& rng, int n, double cond) {
  const Eigen::HouseholderQR<MatrixXd> qr(random_matrix(rng, n, n));
  const MatrixXd Q = qr.householderQ();
  VectorXd lambda(n);
  for (int i = 0; i < n; ++i) lambda(i) = std::pow(cond, uniform(rng, -0.5, 0.5));
  MatrixXd H = Q * lambda.asDiagonal() * Q.transpose();
  return 0.5 * (H + H.transpose());
}

/// Feasible by construction: every constraint holds at a known point x0 (some with equality,
/// which makes degenerate vertices likely). The unconstrained minimum lies far from x0.
Problem random_feasible_problem(std::mt19937_64& rng, int n) {
  Problem p;
  p.H = random_spd(rng, n, std::pow(10.0, uniform(rng, 0.0, 4.0)));
  const VectorXd x0 = random_vector(rng, n);
  const VectorXd target = x0 + 3.0 * random_vector(rng, n);
  p.g = -p.H * target;

  const int meq = uniform_int(rng, 0, std::min(3, n - 1));
  p.A_eq = random_matrix(rng, meq, n);
  p.b_eq = p.A_eq * x0;

  const int m_general = uniform_int(rng, 0, 3 * n);
  const int mi = 2 * n + m_general;
  p.A_in.setZero(mi, n);
  p.b_in.setZero(mi);
  for (int i = 0; i < n; ++i) {  // box  lo <= x_i <= hi around x0
    p.A_in(2 * i, i) = 1.0;
    p.b_in(2 * i) = x0(i) - uniform(rng, 0.0, 1.0);
    p.A_in(2 * i + 1, i) = -1.0;
    p.b_in(2 * i + 1) = -(x0(i) + uniform(rng, 0.0, 1.0));
  }
  for (int k = 0; k < m_general; ++k) {
    const int row = 2 * n + k;
    p.A_in.row(row) = random_vector(rng, n).transpose() * std::pow(10.0, uniform(rng, -1.0, 1.0));
    const double slack = uniform(rng, 0.0, 1.0) < 0.2 ? 0.0 : uniform(rng, 0.0, 2.0);
    p.b_in(row) = p.A_in.row(row).dot(x0) - slack;
  }
  return p;
}

struct Kkt {
  double stationarity = 0.0;
  double primal_eq = 0.0;
  double primal_in = 0.0;  // max violation of A_in x >= b_in
  double dual = 0.0;       // most negative inequality multiplier (as a positive number)
  double complementarity = 0.0;
};

Kkt kkt(const Problem& p, const VectorXd& x, const VectorXd& l_eq, const VectorXd& l_in) {
  Kkt k;
  VectorXd grad = p.H * x + p.g;
  if (p.A_eq.rows() > 0) grad -= p.A_eq.transpose() * l_eq.head(p.A_eq.rows());
  if (p.A_in.rows() > 0) grad -= p.A_in.transpose() * l_in.head(p.A_in.rows());
  k.stationarity = grad.lpNorm<Eigen::Infinity>();
  if (p.A_eq.rows() > 0) k.primal_eq = (p.A_eq * x - p.b_eq).lpNorm<Eigen::Infinity>();
  for (Eigen::Index i = 0; i < p.A_in.rows(); ++i) {
    const double s = p.A_in.row(i).dot(x) - p.b_in(i);
    k.primal_in = std::max(k.primal_in, -s);
    k.dual = std::max(k.dual, -l_in(i));
    k.complementarity = std::max(k.complementarity, std::abs(l_in(i) * s));
  }
  return k;
}

QpResult solve(DenseQpSolver& solver, const Problem& p, VectorXd& x) {
  x.setZero(p.H.rows());
  return solver.solve(p.H, p.g, p.A_eq, p.b_eq, p.A_in, p.b_in, x);
}

constexpr double kKktTol = 1e-8;

TEST(DenseQp, RandomFeasibleProblemsSatisfyKkt) {
  std::mt19937_64 rng(20240611);
  int optimal = 0;
  int total_active = 0;
  Kkt worst;
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 2 + trial % 39;  // 2..40
    const Problem p = random_feasible_problem(rng, n);
    DenseQpSolver solver;
    solver.configure(n, static_cast<int>(p.A_eq.rows()), static_cast<int>(p.A_in.rows()));
    VectorXd x;
    const QpResult r = solve(solver, p, x);
    ASSERT_EQ(r.status, QpStatus::kOptimal) << "trial " << trial << " n " << n;
    ++optimal;
    total_active += r.active_constraints;
    const Kkt k = kkt(p, x, solver.multipliers_eq(), solver.multipliers_in());
    EXPECT_LE(k.stationarity, kKktTol) << "trial " << trial;
    EXPECT_LE(k.primal_eq, kKktTol) << "trial " << trial;
    EXPECT_LE(k.primal_in, kKktTol) << "trial " << trial;
    EXPECT_LE(k.dual, 1e-10) << "trial " << trial;
    EXPECT_LE(k.complementarity, kKktTol) << "trial " << trial;
    worst.stationarity = std::max(worst.stationarity, k.stationarity);
    worst.primal_eq = std::max(worst.primal_eq, k.primal_eq);
    worst.primal_in = std::max(worst.primal_in, k.primal_in);
    worst.dual = std::max(worst.dual, k.dual);
    worst.complementarity = std::max(worst.complementarity, k.complementarity);
    EXPECT_NEAR(r.objective, 0.5 * x.dot(p.H * x) + p.g.dot(x), 1e-9 * (1.0 + std::abs(r.objective)));
    int positive = 0;
    for (Eigen::Index i = 0; i < p.A_in.rows(); ++i) {
      if (!solver.is_inequality_active(static_cast<int>(i))) {
        EXPECT_EQ(solver.multipliers_in()(i), 0.0);
      }
      if (solver.multipliers_in()(i) > 0.0) ++positive;
    }
    EXPECT_LE(positive + p.A_eq.rows(), r.active_constraints);
  }
  EXPECT_EQ(optimal, 200);
  EXPECT_GT(total_active, 200);  // the problems are genuinely constrained
  std::printf("worst KKT residuals over 200 problems: stationarity %.2e, equality %.2e, inequality %.2e, "
              "dual %.2e, complementarity %.2e; mean active set %.1f\n",
              worst.stationarity, worst.primal_eq, worst.primal_in, worst.dual, worst.complementarity,
              total_active / 200.0);
}

TEST(DenseQp, ObjectiveNotWorseThanFeasiblePerturbations) {
  // Independent optimality check: no feasible point near x* has a lower objective.
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 2 + trial;
    const Problem p = random_feasible_problem(rng, n);
    DenseQpSolver solver;
    solver.configure(n, static_cast<int>(p.A_eq.rows()), static_cast<int>(p.A_in.rows()));
    VectorXd x;
    const QpResult r = solve(solver, p, x);
    ASSERT_EQ(r.status, QpStatus::kOptimal);
    // Project random perturbations onto the null space of A_eq and keep the feasible ones.
    MatrixXd Z = MatrixXd::Identity(n, n);
    if (p.A_eq.rows() > 0) {
      const Eigen::FullPivLU<MatrixXd> lu(p.A_eq);
      Z = lu.kernel();
    }
    for (int k = 0; k < 200; ++k) {
      const VectorXd y = x + 1e-3 * Z * random_vector(rng, static_cast<int>(Z.cols()));
      if ((p.A_in * y - p.b_in).minCoeff() < 0.0) continue;
      const double fy = 0.5 * y.dot(p.H * y) + p.g.dot(y);
      EXPECT_GE(fy, r.objective - 1e-9 * (1.0 + std::abs(r.objective)));
    }
  }
}

TEST(DenseQp, UnconstrainedEqualsNewtonStep) {
  std::mt19937_64 rng(3);
  for (int n : {1, 2, 7, 40}) {
    Problem p;
    p.H = random_spd(rng, n, 100.0);
    p.g = random_vector(rng, n);
    p.A_eq.resize(0, n);
    p.b_eq.resize(0);
    p.A_in.resize(0, 0);  // 0 x 0 is accepted as "no inequalities"
    p.b_in.resize(0);
    DenseQpSolver solver;
    solver.configure(n, 0, 0);
    VectorXd x;
    const QpResult r = solve(solver, p, x);
    ASSERT_EQ(r.status, QpStatus::kOptimal);
    const VectorXd expected = -p.H.llt().solve(p.g);
    EXPECT_LE((x - expected).lpNorm<Eigen::Infinity>(), 1e-12 * (1.0 + expected.lpNorm<Eigen::Infinity>()));
    EXPECT_EQ(r.active_constraints, 0);
    EXPECT_EQ(r.iterations, 0);
    EXPECT_NEAR(r.objective, 0.5 * p.g.dot(expected), 1e-12 * (1.0 + std::abs(r.objective)));
  }
}

TEST(DenseQp, HandSolvedTwoVariableProblem) {
  // Nocedal & Wright, Numerical Optimization (2006), example 16.4:
  // min (x1 - 1)^2 + (x2 - 2.5)^2  s.t.  x1 - 2x2 + 2 >= 0, -x1 - 2x2 + 6 >= 0, -x1 + 2x2 + 2 >= 0,
  // x >= 0.  Solution x = (1.4, 1.7), only the first constraint active with multiplier 0.8.
  Problem p;
  p.H = 2.0 * MatrixXd::Identity(2, 2);
  p.g = VectorXd(2);
  p.g << -2.0, -5.0;
  p.A_eq.resize(0, 2);
  p.b_eq.resize(0);
  p.A_in.resize(5, 2);
  p.A_in << 1, -2, -1, -2, -1, 2, 1, 0, 0, 1;
  p.b_in.resize(5);
  p.b_in << -2, -6, -2, 0, 0;
  DenseQpSolver solver;
  solver.configure(2, 0, 5);
  VectorXd x;
  const QpResult r = solve(solver, p, x);
  ASSERT_EQ(r.status, QpStatus::kOptimal);
  EXPECT_NEAR(x(0), 1.4, 1e-14);
  EXPECT_NEAR(x(1), 1.7, 1e-14);
  EXPECT_EQ(r.active_constraints, 1);
  EXPECT_NEAR(solver.multipliers_in()(0), 0.8, 1e-14);
  for (int i = 1; i < 5; ++i) EXPECT_EQ(solver.multipliers_in()(i), 0.0);
  // f = (0.4)^2 + (0.8)^2 minus the constant 1 + 6.25 dropped by 0.5 x'Hx + g'x.
  EXPECT_NEAR(r.objective, 0.16 + 0.64 - 7.25, 1e-13);
}

TEST(DenseQp, HandSolvedEqualityProblem) {
  // min 1/2 ||x||^2  s.t.  x1 + x2 = 1  ->  x = (0.5, 0.5), l = 0.5.
  Problem p;
  p.H = MatrixXd::Identity(2, 2);
  p.g = VectorXd::Zero(2);
  p.A_eq = MatrixXd::Ones(1, 2);
  p.b_eq = VectorXd::Ones(1);
  p.A_in.resize(0, 2);
  p.b_in.resize(0);
  DenseQpSolver solver;
  solver.configure(2, 1, 0);
  VectorXd x;
  const QpResult r = solve(solver, p, x);
  ASSERT_EQ(r.status, QpStatus::kOptimal);
  EXPECT_NEAR(x(0), 0.5, 1e-15);
  EXPECT_NEAR(x(1), 0.5, 1e-15);
  EXPECT_NEAR(solver.multipliers_eq()(0), 0.5, 1e-15);
  EXPECT_NEAR(r.objective, 0.25, 1e-15);
}

TEST(DenseQp, DegenerateAndRedundantConstraints) {
  // Duplicated rows, a redundant (dependent, consistent) equality, and three constraints
  // through the same vertex in 2-D.
  Problem p;
  p.H = MatrixXd::Identity(2, 2);
  p.g = VectorXd(2);
  p.g << -5.0, -5.0;  // unconstrained minimum (5, 5)
  p.A_eq.resize(2, 2);
  p.A_eq << 1, -1, 2, -2;  // x1 = x2 twice
  p.b_eq = VectorXd::Zero(2);
  p.A_in.resize(5, 2);
  p.A_in << -1, 0, -1, 0, 0, -1, -1, -1, -2, -2;  // x1 <= 1 (twice), x2 <= 1, x1 + x2 <= 2 (twice)
  p.b_in.resize(5);
  p.b_in << -1, -1, -1, -2, -4;
  DenseQpSolver solver;
  solver.configure(2, 2, 5);
  VectorXd x;
  const QpResult r = solve(solver, p, x);
  ASSERT_EQ(r.status, QpStatus::kOptimal);
  EXPECT_NEAR(x(0), 1.0, 1e-14);
  EXPECT_NEAR(x(1), 1.0, 1e-14);
  const Kkt k = kkt(p, x, solver.multipliers_eq(), solver.multipliers_in());
  EXPECT_LE(k.stationarity, 1e-12);
  EXPECT_LE(k.dual, 1e-12);
  EXPECT_LE(k.complementarity, 1e-12);
}

TEST(DenseQp, SimpleInfeasibleProblemsAreDetected) {
  DenseQpSolver solver;
  solver.configure(2, 2, 4);
  VectorXd x(1);
  MatrixXd H = MatrixXd::Identity(1, 1);
  VectorXd g = VectorXd::Zero(1);
  MatrixXd none(0, 1);
  VectorXd none_b(0);
  {  // x >= 1 and x <= 0
    MatrixXd A(2, 1);
    A << 1, -1;
    VectorXd b(2);
    b << 1, 0;
    EXPECT_EQ(solver.solve(H, g, none, none_b, A, b, x).status, QpStatus::kInfeasible);
  }
  {  // x = 0 and x >= 1
    MatrixXd Ae = MatrixXd::Ones(1, 1);
    VectorXd be = VectorXd::Zero(1);
    MatrixXd A = MatrixXd::Ones(1, 1);
    VectorXd b = VectorXd::Ones(1);
    EXPECT_EQ(solver.solve(H, g, Ae, be, A, b, x).status, QpStatus::kInfeasible);
  }
  {  // inconsistent equalities in 2-D: x1 + x2 = 1, 2 x1 + 2 x2 = 3
    MatrixXd H2 = MatrixXd::Identity(2, 2);
    VectorXd g2 = VectorXd::Zero(2), x2(2);
    MatrixXd Ae(2, 2);
    Ae << 1, 1, 2, 2;
    VectorXd be(2);
    be << 1, 3;
    MatrixXd A(0, 2);
    VectorXd b(0);
    EXPECT_EQ(solver.solve(H2, g2, Ae, be, A, b, x2).status, QpStatus::kInfeasible);
  }
  {  // zero row 0 >= 1
    MatrixXd A = MatrixXd::Zero(1, 1);
    VectorXd b = VectorXd::Ones(1);
    EXPECT_EQ(solver.solve(H, g, none, none_b, A, b, x).status, QpStatus::kInfeasible);
  }
  {  // box infeasible in 2-D only through a combination: x1 + x2 >= 3, x1 <= 1, x2 <= 1
    MatrixXd H2 = MatrixXd::Identity(2, 2);
    VectorXd g2 = VectorXd::Zero(2), x2(2);
    MatrixXd Ae(0, 2);
    VectorXd be(0);
    MatrixXd A(3, 2);
    A << 1, 1, -1, 0, 0, -1;
    VectorXd b(3);
    b << 3, -1, -1;
    EXPECT_EQ(solver.solve(H2, g2, Ae, be, A, b, x2).status, QpStatus::kInfeasible);
  }
}

/// Infeasible by a Farkas certificate: rows a_1..a_k random, a_{k+1} = -sum w_i a_i (w > 0),
/// and sum w_i b_i + b_{k+1} > 0, so no x satisfies all of them. Mixed with box rows, a feasible
/// random set and equalities so the contradiction is buried among other constraints.
Problem random_infeasible_problem(std::mt19937_64& rng, int n) {
  Problem p = random_feasible_problem(rng, n);
  const int k = uniform_int(rng, 1, std::min(n, 6));
  const MatrixXd A = random_matrix(rng, k, n);
  VectorXd w(k);
  for (int i = 0; i < k; ++i) w(i) = uniform(rng, 0.1, 2.0);
  VectorXd b = random_vector(rng, k);
  const Eigen::RowVectorXd last = -(w.transpose() * A);
  const double margin = uniform(rng, 1e-3, 1.0);
  const double b_last = -w.dot(b) + margin;  // w'b + b_last = margin > 0
  const auto old = p.A_in.rows();
  p.A_in.conservativeResize(old + k + 1, n);
  p.b_in.conservativeResize(old + k + 1);
  p.A_in.middleRows(old, k) = A;
  p.b_in.segment(old, k) = b;
  p.A_in.row(old + k) = last;
  p.b_in(old + k) = b_last;
  // Shuffle the rows so the certificate is not at the end.
  std::vector<int> perm(static_cast<std::size_t>(p.A_in.rows()));
  for (std::size_t i = 0; i < perm.size(); ++i) perm[i] = static_cast<int>(i);
  std::shuffle(perm.begin(), perm.end(), rng);
  MatrixXd As(p.A_in.rows(), n);
  VectorXd bs(p.A_in.rows());
  for (std::size_t i = 0; i < perm.size(); ++i) {
    As.row(static_cast<Eigen::Index>(i)) = p.A_in.row(perm[i]);
    bs(static_cast<Eigen::Index>(i)) = p.b_in(perm[i]);
  }
  p.A_in = As;
  p.b_in = bs;
  return p;
}

TEST(DenseQp, RandomInfeasibleProblemsAreDetected) {
  std::mt19937_64 rng(99);
  int infeasible = 0;
  for (int trial = 0; trial < 100; ++trial) {
    const int n = 2 + trial % 30;
    const Problem p = random_infeasible_problem(rng, n);
    DenseQpSolver solver;
    solver.configure(n, static_cast<int>(p.A_eq.rows()), static_cast<int>(p.A_in.rows()));
    VectorXd x;
    const QpResult r = solve(solver, p, x);
    EXPECT_EQ(r.status, QpStatus::kInfeasible) << "trial " << trial << " n " << n << " " << to_string(r.status);
    if (r.status == QpStatus::kInfeasible) ++infeasible;
  }
  EXPECT_EQ(infeasible, 100);
}

TEST(DenseQp, InvalidInputIsReportedNotThrown) {
  DenseQpSolver unconfigured;
  MatrixXd H = MatrixXd::Identity(2, 2);
  VectorXd g = VectorXd::Zero(2), x = VectorXd::Zero(2);
  MatrixXd Ae(0, 2), Ai(0, 2);
  VectorXd be(0), bi(0);
  EXPECT_EQ(unconfigured.solve(H, g, Ae, be, Ai, bi, x).status, QpStatus::kInvalidInput);

  DenseQpSolver solver;
  solver.configure(2, 1, 1);
  EXPECT_EQ(solver.solve(H, g, Ae, be, Ai, bi, x).status, QpStatus::kOptimal);
  // Too many variables.
  MatrixXd H3 = MatrixXd::Identity(3, 3);
  VectorXd g3 = VectorXd::Zero(3), x3 = VectorXd::Zero(3);
  MatrixXd Ae3(0, 3), Ai3(0, 3);
  EXPECT_EQ(solver.solve(H3, g3, Ae3, be, Ai3, bi, x3).status, QpStatus::kInvalidInput);
  // Mismatched sizes.
  VectorXd g_bad = VectorXd::Zero(3);
  EXPECT_EQ(solver.solve(H, g_bad, Ae, be, Ai, bi, x).status, QpStatus::kInvalidInput);
  MatrixXd Ai_bad = MatrixXd::Ones(1, 3);
  VectorXd bi1 = VectorXd::Zero(1);
  EXPECT_EQ(solver.solve(H, g, Ae, be, Ai_bad, bi1, x).status, QpStatus::kInvalidInput);
  MatrixXd Ai2 = MatrixXd::Ones(2, 2);  // more rows than configured
  VectorXd bi2 = VectorXd::Zero(2);
  EXPECT_EQ(solver.solve(H, g, Ae, be, Ai2, bi2, x).status, QpStatus::kInvalidInput);
  MatrixXd Ai1 = MatrixXd::Ones(1, 2);
  EXPECT_EQ(solver.solve(H, g, Ae, be, Ai1, bi, x).status, QpStatus::kInvalidInput);  // b size 0
  // Non-finite data.
  VectorXd g_nan = g;
  g_nan(1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(solver.solve(H, g_nan, Ae, be, Ai, bi, x).status, QpStatus::kInvalidInput);
  MatrixXd H_inf = H;
  H_inf(1, 0) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(solver.solve(H_inf, g, Ae, be, Ai, bi, x).status, QpStatus::kInvalidInput);
  VectorXd bi_nan = VectorXd::Constant(1, std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(solver.solve(H, g, Ae, be, Ai1, bi_nan, x).status, QpStatus::kInvalidInput);
  // Not positive definite: indefinite, semidefinite, numerically singular.
  MatrixXd H_indef(2, 2);
  H_indef << 1, 2, 2, 1;
  EXPECT_EQ(solver.solve(H_indef, g, Ae, be, Ai, bi, x).status, QpStatus::kInvalidInput);
  MatrixXd H_psd(2, 2);
  H_psd << 1, 1, 1, 1;
  EXPECT_EQ(solver.solve(H_psd, g, Ae, be, Ai, bi, x).status, QpStatus::kInvalidInput);
  MatrixXd H_sing(2, 2);
  H_sing << 1, 0, 0, 1e-20;
  EXPECT_EQ(solver.solve(H_sing, g, Ae, be, Ai, bi, x).status, QpStatus::kInvalidInput);

  EXPECT_EQ(solver.last_num_inequalities(), 0);  // nothing left over from an earlier solve
  EXPECT_EQ(solver.multipliers_in().cwiseAbs().maxCoeff(), 0.0);

  EXPECT_THROW(solver.configure(0, 0, 0), std::invalid_argument);
  EXPECT_THROW(solver.configure(2, -1, 0), std::invalid_argument);
  EXPECT_THROW(solver.configure(2, 0, -1), std::invalid_argument);
  EXPECT_THROW(solver.configure(2, 0, 0, -5), std::invalid_argument);
}

TEST(DenseQp, SmallerThanConfiguredSizes) {
  std::mt19937_64 rng(11);
  DenseQpSolver big;
  big.configure(40, 5, 300);
  for (int trial = 0; trial < 30; ++trial) {
    const int n = 2 + trial;
    const Problem p = random_feasible_problem(rng, n);
    VectorXd x_big, x_exact;
    const QpResult r_big = solve(big, p, x_big);
    DenseQpSolver exact;
    exact.configure(n, static_cast<int>(p.A_eq.rows()), static_cast<int>(p.A_in.rows()));
    const QpResult r_exact = solve(exact, p, x_exact);
    ASSERT_EQ(r_big.status, QpStatus::kOptimal);
    ASSERT_EQ(r_exact.status, QpStatus::kOptimal);
    EXPECT_LE((x_big - x_exact).lpNorm<Eigen::Infinity>(), 1e-10);
    EXPECT_EQ(big.last_num_inequalities(), p.A_in.rows());
    EXPECT_EQ(big.multipliers_in().size(), 300);
    const Kkt k = kkt(p, x_big, big.multipliers_eq(), big.multipliers_in());
    EXPECT_LE(k.stationarity, kKktTol);
    EXPECT_LE(k.primal_in, kKktTol);
    EXPECT_LE(k.dual, 1e-10);
    EXPECT_LE(k.complementarity, kKktTol);
    // Entries beyond the problem size stay zero.
    EXPECT_EQ(big.multipliers_in().tail(300 - p.A_in.rows()).cwiseAbs().maxCoeff(), 0.0);
  }
}

TEST(DenseQp, MaxIterationsIsReported) {
  std::mt19937_64 rng(5);
  Problem p = random_feasible_problem(rng, 20);
  DenseQpSolver reference;
  reference.configure(20, static_cast<int>(p.A_eq.rows()), static_cast<int>(p.A_in.rows()));
  VectorXd x;
  const QpResult full = solve(reference, p, x);
  ASSERT_EQ(full.status, QpStatus::kOptimal);
  ASSERT_GT(full.iterations, static_cast<int>(p.A_eq.rows()) + 1);
  DenseQpSolver limited;
  limited.configure(20, static_cast<int>(p.A_eq.rows()), static_cast<int>(p.A_in.rows()),
                    static_cast<int>(p.A_eq.rows()) + 1);
  const QpResult r = solve(limited, p, x);
  EXPECT_EQ(r.status, QpStatus::kMaxIterations);
  EXPECT_EQ(r.iterations, static_cast<int>(p.A_eq.rows()) + 1);
}

/// MPC-shaped problem as in the benchmark: 4 channels x 10 steps of increments dv, box rows on
/// dv and two-sided rows on the cumulative sums v_i = v0 + sum_{j<=i} dv_j.
Problem mpc_problem(std::mt19937_64& rng) {
  constexpr int kChannels = 4, kSteps = 10, n = kChannels * kSteps;
  Problem p;
  const MatrixXd M = random_matrix(rng, 60, n);
  p.H = M.transpose() * M / 60.0 + 0.1 * MatrixXd::Identity(n, n);
  p.g = -p.H * (3.0 * random_vector(rng, n));
  p.A_eq.resize(0, n);
  p.b_eq.resize(0);
  p.A_in.setZero(4 * n, n);
  p.b_in.setZero(4 * n);
  VectorXd v0(kChannels);  // |v0| < 1 keeps dv = 0 feasible
  for (int c = 0; c < kChannels; ++c) v0(c) = uniform(rng, -0.9, 0.9);
  for (int i = 0; i < n; ++i) {
    p.A_in(2 * i, i) = 1.0;
    p.b_in(2 * i) = -0.5;  // dv >= -0.5
    p.A_in(2 * i + 1, i) = -1.0;
    p.b_in(2 * i + 1) = -0.5;  // dv <= 0.5
  }
  for (int step = 0; step < kSteps; ++step) {
    for (int c = 0; c < kChannels; ++c) {
      const int row = 2 * n + 2 * (step * kChannels + c);
      for (int j = 0; j <= step; ++j) {
        p.A_in(row, j * kChannels + c) = 1.0;
        p.A_in(row + 1, j * kChannels + c) = -1.0;
      }
      p.b_in(row) = -1.0 - v0(c);     // v >= -1
      p.b_in(row + 1) = -1.0 + v0(c);  // v <= 1
    }
  }
  return p;
}

TEST(DenseQp, MpcShapedProblemSatisfiesKkt) {
  std::mt19937_64 rng(2024);
  DenseQpSolver solver;
  solver.configure(40, 0, 160);
  for (int trial = 0; trial < 50; ++trial) {
    const Problem p = mpc_problem(rng);
    VectorXd x;
    const QpResult r = solve(solver, p, x);
    ASSERT_EQ(r.status, QpStatus::kOptimal) << "trial " << trial << " b " << p.b_in.tail(8).transpose();
    EXPECT_GT(r.active_constraints, 0);
    const Kkt k = kkt(p, x, solver.multipliers_eq(), solver.multipliers_in());
    EXPECT_LE(k.stationarity, kKktTol);
    EXPECT_LE(k.primal_in, kKktTol);
    EXPECT_LE(k.dual, 1e-10);
    EXPECT_LE(k.complementarity, kKktTol);
  }
}

TEST(DenseQp, SolveDoesNotAllocateAfterConfigure) {
  std::mt19937_64 rng(17);
  std::vector<Problem> problems;
  for (int i = 0; i < 10; ++i) problems.push_back(mpc_problem(rng));
  for (int i = 0; i < 10; ++i) problems.push_back(random_feasible_problem(rng, 2 + 4 * i));
  for (int i = 0; i < 5; ++i) problems.push_back(random_infeasible_problem(rng, 5 + 7 * i));
  std::vector<VectorXd> xs;
  for (const Problem& p : problems) xs.push_back(VectorXd::Zero(p.H.rows()));
  Problem bad = problems.front();
  bad.g(0) = std::numeric_limits<double>::quiet_NaN();
  VectorXd x_bad = VectorXd::Zero(40);

  DenseQpSolver solver;
  solver.configure(40, 5, 300);
  int optimal = 0, infeasible = 0, invalid = 0;
  std::size_t allocations = 0;
  {
    hov::test::AllocationScope scope;
    for (int pass = 0; pass < 2; ++pass) {  // pass 0: new H every call, pass 1: each H twice (cached)
      for (std::size_t i = 0; i < problems.size(); ++i) {
        const Problem& p = problems[i];
        for (int rep = 0; rep <= pass; ++rep) {
          const QpResult r = solver.solve(p.H, p.g, p.A_eq, p.b_eq, p.A_in, p.b_in, xs[i]);
          optimal += r.status == QpStatus::kOptimal;
          infeasible += r.status == QpStatus::kInfeasible;
        }
      }
    }
    invalid += solver.solve(bad.H, bad.g, bad.A_eq, bad.b_eq, bad.A_in, bad.b_in, x_bad).status ==
               QpStatus::kInvalidInput;
    allocations = scope.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(optimal, 3 * 20);
  EXPECT_EQ(infeasible, 3 * 5);
  EXPECT_EQ(invalid, 1);
}

TEST(DenseQp, DeterministicBitIdenticalResults) {
  std::mt19937_64 rng(23);
  for (int trial = 0; trial < 10; ++trial) {
    const Problem p = trial < 5 ? mpc_problem(rng) : random_feasible_problem(rng, 5 * trial);
    DenseQpSolver a, b;
    a.configure(static_cast<int>(p.H.rows()), static_cast<int>(p.A_eq.rows()), static_cast<int>(p.A_in.rows()));
    b.configure(static_cast<int>(p.H.rows()), static_cast<int>(p.A_eq.rows()), static_cast<int>(p.A_in.rows()));
    VectorXd x1, x2, x3;
    const QpResult r1 = solve(a, p, x1);
    const QpResult r2 = solve(a, p, x2);  // same solver again (workspace reused)
    const QpResult r3 = solve(b, p, x3);  // fresh solver
    ASSERT_EQ(r1.status, QpStatus::kOptimal);
    EXPECT_EQ(std::memcmp(x1.data(), x2.data(), sizeof(double) * static_cast<std::size_t>(x1.size())), 0);
    EXPECT_EQ(std::memcmp(x1.data(), x3.data(), sizeof(double) * static_cast<std::size_t>(x1.size())), 0);
    EXPECT_EQ(r1.iterations, r2.iterations);
    EXPECT_EQ(r1.iterations, r3.iterations);
    EXPECT_EQ(r1.objective, r3.objective);
  }
}

TEST(DenseQp, CachedFactorisationFollowsHessianChanges) {
  // The factorisation of H is reused when H is unchanged; any change (even one ulp in one
  // entry, or a failed factorisation in between) must give the same result as a fresh solver.
  std::mt19937_64 rng(31);
  const Problem base = mpc_problem(rng);
  Problem nudged = base;
  nudged.H(7, 3) = std::nextafter(nudged.H(7, 3), 10.0);
  nudged.H(3, 7) = nudged.H(7, 3);
  Problem other = base;
  other.H = random_spd(rng, 40, 100.0);
  Problem indefinite = base;
  indefinite.H(0, 0) = -1.0;

  DenseQpSolver reused;
  reused.configure(40, 0, 160);
  VectorXd x;
  const Problem* sequence[] = {&base, &base, &nudged, &base, &other, &indefinite, &other, &base};
  for (const Problem* p : sequence) {
    const QpResult r = solve(reused, *p, x);
    DenseQpSolver fresh;
    fresh.configure(40, 0, 160);
    VectorXd x_fresh;
    const QpResult r_fresh = solve(fresh, *p, x_fresh);
    ASSERT_EQ(r.status, r_fresh.status);
    if (p == &indefinite) {
      EXPECT_EQ(r.status, QpStatus::kInvalidInput);
      continue;
    }
    ASSERT_EQ(r.status, QpStatus::kOptimal);
    EXPECT_EQ(std::memcmp(x.data(), x_fresh.data(), sizeof(double) * 40), 0);
    EXPECT_EQ(r.iterations, r_fresh.iterations);
  }
}

TEST(DenseQp, StatusNames) {
  EXPECT_STREQ(to_string(QpStatus::kOptimal), "optimal");
  EXPECT_STREQ(to_string(QpStatus::kInfeasible), "infeasible");
  EXPECT_STREQ(to_string(QpStatus::kMaxIterations), "max_iterations");
  EXPECT_STREQ(to_string(QpStatus::kInvalidInput), "invalid_input");
  EXPECT_STREQ(to_string(QpStatus::kNumericalFailure), "numerical_failure");
}

// Issue 13: finite data whose iterates overflow. H = 1e-300, g = 0.1 puts the unconstrained
// minimum at -1e299, where the constraint 1e20 x >= 0 has slack -inf and the verification
// tolerance |a| |x| is inf too: the solver returned kOptimal for a point that violates it. Now
// every non-finite slack, step or tolerance is a kNumericalFailure (the MPC then holds its
// command), and nothing is written outside the solver's vectors (the NaN step length that made
// the partial step run with no blocking constraint, index -1, cannot arise).
TEST(DenseQp, OverflowingIteratesAreANumericalFailureNeverAnOptimum) {
  DenseQpSolver solver;
  solver.configure(2, 0, 2);
  MatrixXd H(1, 1), A(1, 1), no_eq(0, 1);
  VectorXd g(1), b(1), no_b(0), x(1);
  H << 1e-300;
  g << 0.1;
  A << 1e20;
  b << 0.0;
  const QpResult result = solver.solve(H, g, no_eq, no_b, A, b, x);
  EXPECT_EQ(result.status, QpStatus::kNumericalFailure) << hov::qp::to_string(result.status) << ", x = " << x(0);
}


// An optimum at x = 0 pinned by constraint pairs through the origin (x_i >= 0 and -x_i >= 0),
// reached from a far unconstrained minimum: the rounding of the steps (about 1e-13) was judged
// against ||x|| alone, so the pair's second constraint looked violated and dependent (a false
// "infeasible", 1972 of 2000 problems) or the final check failed (the MPC's held command with
// narrowed speed limits, issue 31). Tolerances now scale with max(||x||, ||H^-1 g||).
TEST(DenseQp, AnOptimumAtTheOriginFromFarAwayIsFound) {
  std::mt19937 gen(1);
  std::normal_distribution<double> normal(0.0, 1.0);
  const int n = 6;
  DenseQpSolver qp;
  qp.configure(n, 0, 2 * n);
  int optimal = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    Eigen::MatrixXd m(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) m(i, j) = normal(gen);
    const Eigen::MatrixXd h = m * m.transpose() + 0.1 * Eigen::MatrixXd::Identity(n, n);
    Eigen::VectorXd g(n);
    for (int i = 0; i < n; ++i) g(i) = 1e4 * normal(gen);
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(2 * n, n);
    for (int i = 0; i < n; ++i) {
      a(i, i) = 1.0;
      a(n + i, i) = -1.0;
    }
    const Eigen::VectorXd b = Eigen::VectorXd::Zero(2 * n);
    Eigen::MatrixXd no_eq(0, n);
    Eigen::VectorXd no_rhs(0), x(n);
    const QpResult r = qp.solve(h, g, no_eq, no_rhs, a, b, x);
    if (r.status == QpStatus::kOptimal) {
      ++optimal;
      ASSERT_LT(x.cwiseAbs().maxCoeff(), 1e-9) << trial;
    }
  }
  EXPECT_EQ(optimal, 2000);
}

}  // namespace
