#pragma once
// Exact dense strictly convex QP solver: the dual active-set method of Goldfarb and Idnani.
//
//   D. Goldfarb, A. Idnani, "A numerically stable dual method for solving strictly convex
//   quadratic programs", Mathematical Programming 27 (1983) 1-33.
//
// The same algorithm underlies quadprog (Turlach & Weingessel) and QuadProg++ (Di Gaspero);
// this is an independent implementation on Eigen that never touches the heap after configure().
//
// Problem
// -------
//     minimise    f(x) = 1/2 x'Hx + g'x
//     subject to  A_eq x  = b_eq              (rows e_i',  i = 1..meq)
//                 A_in x >= b_in              (rows a_i',  i = 1..mi)
// with H symmetric positive definite. Lagrangian convention (the one the KKT checks use):
//     Hx + g - A_eq' l_eq - A_in' l_in = 0,   l_in >= 0,   l_in,i (a_i'x - b_in,i) = 0.
//
// Method
// ------
// The solver walks through a sequence of "S-pairs" (x, A): x minimises f subject to the
// constraints of the active set A held as equalities, and the multipliers u_A of the active
// inequalities are >= 0, i.e. x is dual feasible. It starts from the unconstrained minimum
// x = -H^-1 g (A empty), adds the equalities, then repeatedly adds the most violated inequality
// (largest violation a_p'x - b_p < 0 normalised by ||a_p||), dropping active inequalities whose
// multipliers would become negative. The dual objective increases strictly at every
// non-degenerate step, so the method terminates; the first primal feasible x is the optimum.
//
// Factorisation. With H = L L' (Cholesky) and N the n x q matrix of active normals, keep
//     J = L^-T Q   (n x n, Q orthogonal)   and   R (q x q, upper triangular)
// such that  J'N = [R; 0],  i.e.  L^-1 N = Q [R; 0],  and so  H^-1 = J J'.
// Split J = [J1 J2] with J1 = the first q columns. Then N'J2 = 0, the reduced inverse Hessian
// is J2 J2' and the pseudo-inverse of N in the H^-1 metric is
// N* = (N'H^-1 N)^-1 N'H^-1 = R^-1 J1'   (because N'H^-1 N = R'R).
//
// Step directions for a violated constraint p with normal n+ = a_p:
//     d  = J' n+ = [d1; d2]                (d1: q entries, d2: n - q entries)
//     z  = J2 d2   (primal direction: z = J2 J2' n+ = (H^-1 - H^-1 N (N'H^-1 N)^-1 N'H^-1) n+,
//                   so N'z = 0 and the active constraints stay tight)
//     r  = R^-1 d1 (dual direction, r = N* n+; n+ = N r + H z, so moving x by t z keeps
//                   Hx + g = N u_A + u+ n+ when u_A moves by -t r and u+ by +t)
// where u+ is the multiplier of the constraint p being added (0 when p is first chosen).
// Step length:
//     full (primal) step   t2 = -(a_p'x - b_p) / (z'n+),   z'n+ = ||d2||^2  (t2 = inf if z = 0)
//     partial (dual) step  t1 = min { u_k / r_k : k active inequality, r_k > 0 } (= inf if none),
//                          l  = the minimising k
//     t = min(t1, t2).   If t1 = t2 = inf the problem is infeasible: then n+ = N r with r_k <= 0
//     on every active inequality, so every feasible y has a_p'y <= a_p'x < b_p (a Farkas
//     certificate; the active constraints are tight at x).
// Update:
//     x <- x + t z,   u_A <- u_A - t r,   u+ <- u+ + t
//     t = t2: add p to A;     t = t1: drop l from A and retry p from the new (x, A).
// (If z = 0 only the dual step is taken: x does not move.) Equalities are added first with a
// full step of either sign and are never dropped.
//
// Adding n+ to A. The Givens rotations G_j that zero d(j) against d(j-1) for j = n-1 ... q+1
// (bottom up) give G'd = [d1; ||d2||; 0]; then J <- J G and R <- [R d1; 0 ||d2||].
// Rotations only mix columns q..n-1 of J, so J1 and R are untouched; no inverse is updated.
// Dropping the k-th active constraint. Delete column k of R; the result is upper Hessenberg in
// columns k..q-2. Givens rotations on row pairs (j, j+1), j = k .. q-2, zero the sub-diagonal;
// the same rotations are applied to columns (j, j+1) of J, so J'N = [R; 0] is preserved.
// All updates are orthogonal, which is the point of the method: no explicit inverse of N'H^-1N
// is formed and errors do not grow with the number of updates.
//
// Numerical safeguards
// --------------------
//  * "Satisfied" test is relative: a_i'x - b_i >= -feasibility_tolerance (|b_i| + ||a_i|| x_scale),
//    x_scale = max(||x||, ||H^-1 g||) (see the verification below for why not ||x|| alone).
//  * A new normal is treated as linearly dependent on the active normals (z = 0) when
//    ||d2|| <= dependence_tolerance * ||d||, a scale-free test (||d||^2 = n+' H^-1 n+).
//  * In the ratio test r_k counts as positive only if r_k ||a_k|| > dual_tolerance ||n+||.
//  * Zero rows are handled exactly (0 >= b is feasible iff b <= 0, 0 = b iff b == 0).
//  * Linearly dependent equalities are skipped if consistent, else the problem is infeasible.
//  * H is rejected (kInvalidInput) if not finite, not positive definite, or if the Cholesky
//    diagonal shows cond(H) > ~1/(n eps).
//  * Before kOptimal is returned every constraint is re-checked against the data with the
//    looser verification_tolerance, relative to |b_i| + ||a_i|| max(||x||, ||H^-1 g||) (the
//    iterates start at -H^-1 g, so their rounding error scales with it: an optimum at x ~ 0 with
//    constraints through the origin, reached from a far unconstrained minimum, failed a test
//    relative to ||x|| alone on rounding of 1e-16); failure gives kNumericalFailure, never a
//    wrong optimum.
//  * Finite data can overflow on the way (entries near the limits of double: -H^-1 g of
//    g = 1e308, H = 1e-10 is infinite). The unconstrained minimum, every slack of a constraint
//    being added and every step length are checked: a non-finite one ends the solve with
//    kNumericalFailure, so a NaN never reaches the ratio test (where it would make the partial
//    step run without a blocking constraint). The final verification fails when a residual or its
//    tolerance (|b| + ||a|| ||x||) is not finite: H = 1e-300, g = 0.1 puts x at -1e299, where
//    1e20 x >= 0 is violated by -inf and the tolerance is inf too (it was returned as optimal).
//
// Real-time use: configure() allocates everything; solve() never allocates and never throws.
// Pass plain column-major Eigen::MatrixXd / VectorXd (or blocks of them): a Ref<const> bound to
// an expression or a row-major matrix would make Eigen build a temporary copy at the call site.
// Cost per iteration: one (mi x n) product A_in x per added constraint, O(n^2) for the step
// directions and O(n (n - q)) per Givens sweep. The Cholesky factor of H and J0 = L^-T
// (O(n^3)) are cached: if the lower triangle of H is bitwise identical to that of the previous
// successful call (the usual case in linear time-invariant MPC), they are reused; the result is
// bit-identical to a fresh factorisation.
//
// Limitations: cold start only (no warm start from a previous active set); dense data; H must
// be positive definite (not semidefinite - regularise LPs / singular H yourself); decisions on
// degeneracy, dependence and feasibility use the tolerances of QpSettings, so problems that are
// infeasible or dependent only at the level of those tolerances may be classified either way;
// degenerate cycling is not excluded in theory and is caught by the iteration limit.
#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace hov::qp {

enum class QpStatus {
  kOptimal,          ///< KKT point found (x, multipliers valid).
  kInfeasible,       ///< The constraints admit no solution (a dual ray was found).
  kMaxIterations,    ///< Iteration limit hit; x is the last (dual feasible, primal infeasible) iterate.
  kInvalidInput,     ///< Wrong sizes, non-finite data, H not (numerically) positive definite, or not configured.
  kNumericalFailure  ///< The final verification against the data failed (severe ill-conditioning).
};

const char* to_string(QpStatus status);

struct QpResult {
  QpStatus status = QpStatus::kInvalidInput;
  int iterations = 0;          ///< Number of add and drop steps (equality additions included).
  double objective = 0.0;      ///< 1/2 x'Hx + g'x at the returned x (0 for kInvalidInput).
  int active_constraints = 0;  ///< Size of the final active set (equalities included).
};

/// Tolerances (all relative / scale-free). The defaults suit well-scaled double-precision data.
struct QpSettings {
  double feasibility_tolerance = 1e-12;   ///< a'x - b >= -tol (|b| + ||a|| ||x||) counts as satisfied.
  double dependence_tolerance = 1e-10;    ///< ||J2'a|| <= tol ||J'a||: a is dependent on the active set.
  double dual_tolerance = 1e-12;          ///< r_k ||a_k|| > tol ||a_p|| for r_k to block the dual step.
  double verification_tolerance = 1e-9;   ///< Final re-check of all constraints before kOptimal.
};

/// Solves  min 0.5 x'Hx + g'x   s.t.  A_eq x = b_eq,  A_in x >= b_in   (H symmetric positive definite).
/// Goldfarb-Idnani dual active-set method; see the comment at the top of this header.
class DenseQpSolver {
 public:
  DenseQpSolver() = default;

  /// Allocates workspace for problems up to these sizes. Throws std::invalid_argument on bad sizes
  /// (num_variables < 1, negative counts, negative max_iterations).
  /// max_iterations = 0 means automatic: 10 (n + meq + mi) for the sizes of each solve() call.
  void configure(int num_variables, int max_equalities, int max_inequalities, int max_iterations = 0);

  /// Never allocates, never throws. H: n x n (only the lower triangle is read; H must be
  /// symmetric), g: n, A_eq: meq x n, b_eq: meq, A_in: mi x n, b_in: mi, x: n (output,
  /// preallocated size n). Any n <= num_variables, meq <= max_equalities, mi <= max_inequalities
  /// is accepted; a 0-row matrix (0 x n or 0 x 0) means "no constraints of this kind".
  /// On kInvalidInput x is left untouched; otherwise x holds the final iterate.
  QpResult solve(const Eigen::Ref<const Eigen::MatrixXd>& H, const Eigen::Ref<const Eigen::VectorXd>& g,
                 const Eigen::Ref<const Eigen::MatrixXd>& A_eq, const Eigen::Ref<const Eigen::VectorXd>& b_eq,
                 const Eigen::Ref<const Eigen::MatrixXd>& A_in, const Eigen::Ref<const Eigen::VectorXd>& b_in,
                 Eigen::Ref<Eigen::VectorXd> x);

  /// Lagrange multipliers of the last solve (>= 0 for inequalities), for KKT checks; all zero
  /// after kInvalidInput. For kInfeasible / kMaxIterations they are those of the last
  /// iterate's active set. To stay
  /// allocation-free these vectors keep the configured sizes (max_equalities, max_inequalities);
  /// entries past the last problem's row counts are zero. Use
  /// multipliers_in().head(last_num_inequalities()) when solving smaller problems.
  const Eigen::VectorXd& multipliers_eq() const { return lambda_eq_; }
  const Eigen::VectorXd& multipliers_in() const { return lambda_in_; }
  int last_num_equalities() const { return last_meq_; }
  int last_num_inequalities() const { return last_mi_; }

  /// True if inequality i was in the active set at the end of the last solve.
  bool is_inequality_active(int i) const {
    return i >= 0 && i < last_mi_ && is_active_[static_cast<std::size_t>(i)] != 0;
  }

  void set_settings(const QpSettings& settings) { settings_ = settings; }
  const QpSettings& settings() const { return settings_; }

  bool configured() const { return configured_; }
  int max_variables() const { return n_max_; }
  int max_equalities() const { return meq_max_; }
  int max_inequalities() const { return mi_max_; }

 private:
  // d = J'np, z = J2 d2, r = R^-1 d1 for the current active-set size q. Returns ||d2||^2 and
  // stores ||d||^2 in d_norm2.
  double compute_directions(Eigen::Index n, Eigen::Index q, double& d_norm2);
  // Appends np (whose d = J'np is in d_) as the (q+1)-th active normal: Givens sweep on J and d.
  void add_constraint(Eigen::Index n, Eigen::Index q);
  // Removes the active constraint at position k (0-based) of q; shifts active_ and u_ (u_(q),
  // the multiplier of the constraint being added, moves to position q-1).
  void drop_constraint(Eigen::Index n, Eigen::Index q, Eigen::Index k, Eigen::Index meq);
  void export_multipliers(Eigen::Index q, Eigen::Index meq);

  bool configured_ = false;
  int n_max_ = 0;
  int meq_max_ = 0;
  int mi_max_ = 0;
  int max_iterations_ = 0;
  int last_meq_ = 0;
  int last_mi_ = 0;
  QpSettings settings_{};

  Eigen::MatrixXd L_;  // Cholesky factor of H (lower triangle), n_max x n_max
  Eigen::MatrixXd J_;  // L^-T Q, n_max x n_max
  Eigen::MatrixXd H_cached_;  // lower triangle of the last successfully factorised H
  Eigen::MatrixXd J0_;        // its L^-T
  Eigen::Index cached_n_ = 0;  // size of the cached factorisation, 0 = none
  Eigen::MatrixXd R_;  // upper triangular, n_max x n_max (top-left q x q used)
  Eigen::VectorXd x_, d_, z_, r_, u_, np_, work_;  // n_max (+1 for u_)
  Eigen::VectorXd s_, a_norm_;                     // mi_max: slacks, row norms
  Eigen::VectorXd inv_norm_, b_tol_, blocked_;     // mi_max: 1/||a_i||, tol |b_i|/||a_i||, +inf if not selectable
  Eigen::VectorXd score_;                          // mi_max: masked normalised slacks
  Eigen::VectorXd e_norm_, e_res_;                 // meq_max
  Eigen::VectorXd lambda_eq_, lambda_in_;
  Eigen::VectorXi active_;            // active constraint ids: i < meq equality i, else inequality i - meq
  std::vector<std::uint8_t> is_active_;  // per inequality
};

}  // namespace hov::qp
