// Time per solve of the Goldfarb-Idnani dense QP solver on the MPC-shaped problem the controller
// solves every 0.1 s: n = 40 increments dv (4 channels x 10 steps, step-major), no equalities,
// 80 box rows (-dv_max <= dv <= dv_max) and 80 rows bounding the cumulative sums
// v_i = v0 + sum_{j<=i} dv_j on both sides (block lower-triangular matrix of 4x4 identities),
// dense SPD Hessian. A pool of 32 problems with different g and v0 is cycled so that the active
// sets differ from call to call.
//
// BM_DenseQpMpc/<pull>/<same_h>: pull = 10 x the spread of the unconstrained optimum (larger:
// more rows active); same_h = 0 gives every problem its own H (full Cholesky + L^-T on every
// call), same_h = 1 shares one H (linear time-invariant MPC: the factorisation is reused).
#include <benchmark/benchmark.h>

#include <Eigen/Dense>

#include <random>
#include <vector>

#include "qp/dense_qp.hpp"

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr int kChannels = 4;
constexpr int kSteps = 10;
constexpr int kN = kChannels * kSteps;
constexpr int kRows = 4 * kN;  // 80 box + 80 cumulative-sum rows

struct MpcQp {
  MatrixXd H;
  VectorXd g;
  MatrixXd A_eq;
  VectorXd b_eq;
  MatrixXd A_in;
  VectorXd b_in;
};

/// H = M'M / 60 + 0.1 I with a random 60 x 40 "prediction" matrix M.
MatrixXd make_hessian(std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  MatrixXd M(60, kN);
  for (int j = 0; j < kN; ++j)
    for (int i = 0; i < 60; ++i) M(i, j) = normal(rng);
  return M.transpose() * M / 60.0 + 0.1 * MatrixXd::Identity(kN, kN);
}

/// `pull` scales the unconstrained optimum: larger values push more constraints active.
MpcQp make_problem(std::mt19937_64& rng, double pull, const MatrixXd& H) {
  std::normal_distribution<double> normal(0.0, 1.0);
  MpcQp p;
  p.H = H;
  VectorXd target(kN);
  for (int i = 0; i < kN; ++i) target(i) = pull * normal(rng);
  p.g = -p.H * target;
  p.A_eq.resize(0, kN);
  p.b_eq.resize(0);
  p.A_in.setZero(kRows, kN);
  p.b_in.setZero(kRows);
  const double dv_max = 0.5, v_max = 1.0;
  VectorXd v0(kChannels);
  std::uniform_real_distribution<double> uniform(-0.9, 0.9);  // |v0| < v_max: dv = 0 is feasible
  for (int c = 0; c < kChannels; ++c) v0(c) = uniform(rng);
  for (int i = 0; i < kN; ++i) {
    p.A_in(2 * i, i) = 1.0;
    p.b_in(2 * i) = -dv_max;
    p.A_in(2 * i + 1, i) = -1.0;
    p.b_in(2 * i + 1) = -dv_max;
  }
  for (int step = 0; step < kSteps; ++step) {
    for (int c = 0; c < kChannels; ++c) {
      const int row = 2 * kN + 2 * (step * kChannels + c);
      for (int j = 0; j <= step; ++j) {
        p.A_in(row, j * kChannels + c) = 1.0;
        p.A_in(row + 1, j * kChannels + c) = -1.0;
      }
      p.b_in(row) = -v_max - v0(c);
      p.b_in(row + 1) = -v_max + v0(c);
    }
  }
  return p;
}

std::vector<MpcQp> make_pool(double pull, bool same_h) {
  std::mt19937_64 rng(42);
  const MatrixXd shared = make_hessian(rng);
  std::vector<MpcQp> pool;
  for (int i = 0; i < 32; ++i) pool.push_back(make_problem(rng, pull, same_h ? shared : make_hessian(rng)));
  return pool;
}

void BM_DenseQpMpc(benchmark::State& state) {
  const double pull = static_cast<double>(state.range(0)) / 10.0;
  const std::vector<MpcQp> pool = make_pool(pull, state.range(1) != 0);
  hov::qp::DenseQpSolver solver;
  solver.configure(kN, 0, kRows);
  VectorXd x = VectorXd::Zero(kN);

  double iterations = 0.0, active = 0.0, solves = 0.0;
  bool all_optimal = true;
  std::size_t k = 0;
  for (auto _ : state) {
    const MpcQp& p = pool[k++ % pool.size()];
    const hov::qp::QpResult r = solver.solve(p.H, p.g, p.A_eq, p.b_eq, p.A_in, p.b_in, x);
    benchmark::DoNotOptimize(x.data());
    benchmark::ClobberMemory();
    iterations += r.iterations;
    active += r.active_constraints;
    solves += 1.0;
    all_optimal = all_optimal && r.status == hov::qp::QpStatus::kOptimal;
  }
  if (!all_optimal) state.SkipWithError("a solve was not optimal");
  state.counters["iterations"] = iterations / solves;
  state.counters["active"] = active / solves;
}
// pull = 1 (~27 active), 3 (typical, ~36 active), 10 (saturated, ~39 active); H new / shared.
BENCHMARK(BM_DenseQpMpc)
    ->ArgsProduct({{10, 30, 100}, {0, 1}})
    ->ArgNames({"pull", "same_h"})
    ->Unit(benchmark::kMicrosecond);

/// Fixed cost of a call (validation, Cholesky of H, J = L^-T, unconstrained minimum), with the
/// constraint rows removed; same_h = 0 alternates two Hessians so that nothing is cached.
void BM_DenseQpUnconstrained(benchmark::State& state) {
  std::mt19937_64 rng(42);
  const MpcQp a = make_problem(rng, 3.0, make_hessian(rng));
  const MpcQp b = make_problem(rng, 3.0, state.range(0) != 0 ? a.H : make_hessian(rng));
  const MatrixXd none(0, kN);
  const VectorXd none_b(0);
  hov::qp::DenseQpSolver solver;
  solver.configure(kN, 0, kRows);
  VectorXd x = VectorXd::Zero(kN);
  bool flip = false;
  for (auto _ : state) {
    const MpcQp& p = (flip = !flip) ? a : b;
    const hov::qp::QpResult r = solver.solve(p.H, p.g, none, none_b, none, none_b, x);
    benchmark::DoNotOptimize(r);
    benchmark::DoNotOptimize(x.data());
  }
}
BENCHMARK(BM_DenseQpUnconstrained)->Arg(0)->Arg(1)->ArgName("same_h")->Unit(benchmark::kMicrosecond);

}  // namespace
