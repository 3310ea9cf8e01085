#pragma once
// Box-constrained (Tikhonov-regularised) linear least squares, solved exactly by a primal
// active-set method (Nocedal and Wright, Algorithm 16.3, specialised to bounds):
//
//     minimise  phi(x) = 1/2 ||G x - h||^2 + 1/2 eps ||x||^2   subject to  -1 <= x_i <= 1
//
// with G m x n (m <= kMaxWrenchRows, n <= kMaxThrusters), eps >= 0. The least-error allocation of
// allocator.hpp uses it with G = Q^(1/2) B_e, h = Q^(1/2) tau_bar on the active thrusters.
//
// Optimality (phi convex, linear constraints: the KKT conditions are necessary and sufficient).
// With the gradient g(x) = G'(G x - h) + eps x, a feasible x is optimal iff for every i
//     x_i = 1  =>  g_i <= 0,      x_i = -1  =>  g_i >= 0,      |x_i| < 1  =>  g_i = 0,
// i.e. the multiplier of the active bound, lambda_i = -g_i at +1 and +g_i at -1, is >= 0.
// (Feasible directions at x are d with d_i <= 0 where x_i = 1 and d_i >= 0 where x_i = -1;
// g'd >= 0 for all of them is exactly these sign conditions, and for a convex phi
// g(x)'d >= 0 on every feasible direction is optimality.)
//
// Method. A working set W of variables held at a bound (+1 or -1); the others, F, are free.
//  1. Subproblem: x_hat_F = argmin phi over x_F with x_W fixed, i.e. the regularised least
//     squares  min 1/2 ||G_F x_F - b||^2 + 1/2 eps ||x_F||^2,  b = h - G_W x_W.  From the SVD
//     G_F = sum_j s_j u_j v_j':  x_hat_F = sum_j v_j s_j / (s_j^2 + eps) (u_j' b), summed over
//     s_j > rank_tolerance * s_max (the same rank decision as the pseudo-inverse; with eps = 0
//     this is the least-norm least-squares solution, which always exists: a least-squares
//     subproblem is never unbounded, even when G_F has dependent columns).
//  2. Step p = x_hat_F - x_F. The longest alpha in [0, 1] that keeps the free variables in the
//     box; if a bound blocks (alpha < 1) x moves by alpha p and the blocking variable joins W at
//     that bound; otherwise x_F = x_hat_F.
//  3. At the subproblem's minimum: the multipliers lambda_i of W. If all are >= -tol the KKT
//     conditions hold (the free gradients are 0 at x_hat_F): stop. Otherwise the most negative
//     one leaves W.
// Monotone: phi is convex along [x, x_hat], so phi(x + alpha p) <= phi(x); the start must be
// feasible (it is clamped to the box), so every iterate is feasible and no worse than the start:
// stopping at the iteration limit is safe. Releasing i with lambda_i < 0 moves x_i strictly
// inward: psi(t) = min phi over x_F with x_i = t is a convex quadratic whose slope at the bound is
// g_i, pointing inward, so its minimisers, which x_hat_i is one of, lie strictly inside. Hence
// phi decreases strictly after a release unless another free variable sits exactly on a bound
// (a zero-length step, which only adds it to W). A working set W (with its signs) has one
// subproblem minimum value, and phi strictly decreases between two visits of subproblem minima,
// so no W is at its minimum twice; between two such visits at most n bounds are added. So the
// method is finite (at most 3^n visits) when no step has length zero, the usual non-degeneracy
// assumption; max_iterations guards the degenerate rest. A release whose variable is blocked
// again at once (a multiplier of rounding size) ends the solve as converged.
//
// Real time: all storage is inline (fixed maximum sizes); solve() never allocates, never throws.
#include <Eigen/Core>
#include <Eigen/SVD>

#include "allocation/thruster_geometry.hpp"
#include "core/types.hpp"

namespace hov::alloc {

struct BoxLsResult {
  int iterations = 0;      ///< subproblems solved
  bool converged = false;  ///< the KKT conditions held (false: iteration limit, or invalid input)
};

class BoxLeastSquares {
 public:
  static constexpr int kDefaultMaxIterations = 100;

  /// g: m x n, h: m entries, eps >= 0 (finite), rank_tolerance in (0, 1). x: n entries; in, the
  /// start (clamped to [-1, 1]: start from a feasible point to get the monotone guarantee), out,
  /// the minimiser (or the best iterate when the limit is hit). n = 0 returns converged.
  BoxLsResult solve(const EffectivenessMatrix& g, const WrenchVector& h, double eps, double rank_tolerance, double* x,
                    int max_iterations = kDefaultMaxIterations);

 private:
  EffectivenessMatrix free_;
  Eigen::JacobiSVD<EffectivenessMatrix> svd_;
};

}  // namespace hov::alloc
