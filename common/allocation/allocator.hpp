#pragma once
// Fault-tolerant thrust allocation (paper section 3, eq. 33-38, Fig. 5).
//
// Notation. B_bar (m x n) is the normalised configuration matrix (thruster_geometry.hpp),
// tau_bar (m) the normalised demand, T (n) the normalised thrusts with the saturation limits
// -1 <= T_i <= 1, and w (n) the thruster efficiencies the allocator is told (eq. 34:
// w_i = 1 healthy, 0 < w_i < 1 partly failed, w_i = 0 failed).
//
//  * Effective matrix (eq. 33-34): B_e = B_bar W, W = diag(w); a thrust T produces
//    B_e T. Thrusters with w_i <= kFailedEfficiency, or whose column of B_bar is zero, are
//    "inactive": they always get T_i = 0 (paper 3.2: a failed thruster's column is deleted).
//  * Weighted pseudo-inverse (paper 3.3.1): T_p = B_e^+ tau_bar (Moore-Penrose, from a
//    rank-revealing SVD with threshold rank_tolerance * sigma_max, so that the paper's rank-5
//    B_bar works). T_p is the minimum-2-norm thrust that produces P tau_bar, where
//    P tau_bar = B_e B_e^+ tau_bar is the projection of the demand onto the reachable subspace
//    range(B_e) (P tau_bar = tau_bar when B_e has full row rank).
//  * Classical fallbacks (paper 4.3; the paper's labels "S" and "T" are swapped, the names here
//    say what they do): truncation clips each T_p,i to [-1, 1] (changes the wrench direction);
//    scaling returns T_p / max(1, ||T_p||_inf) (keeps the direction, shrinks the magnitude).
//  * Re-allocation (eq. 35-38): minimise ||T||_inf subject to B_e T = P tau_bar. With N an
//    orthonormal basis of the null space of B_e restricted to the active thrusters (computed in
//    set_efficiency), every T = T_p + N z meets the wrench exactly, so eq. 38 becomes the
//    unconstrained l-infinity problem  t* = min_z ||T_p + N z||_inf.
//      - kExact: the LP  min_{t,z} t  s.t.  -t <= T_p,i + N_i z <= t, solved through its dual
//        (a standard-form LP in 2 n_active non-negative variables and k + 1 equality rows)
//        by DenseSimplex; (t, z) are the dual's simplex multipliers.
//      - kQpso: QPSO (qpso_linf.hpp) over z in the box |z_j| <= R with
//        R = sqrt(n_a ||T_p||_inf^2 - ||T_p||_2^2). The box holds the optimum: z = 0 is
//        feasible so ||T*||_inf <= ||T_p||_inf, and T_p is orthogonal to N z (T_p lies in the row
//        space of B_e), so ||T_p||_2^2 + ||z*||_2^2 = ||T*||_2^2 <= n_a ||T*||_inf^2
//        <= n_a ||T_p||_inf^2, hence |z*_j| <= ||z*||_2 <= R. The generator is reseeded with
//        `seed` at every allocate(), so the result is a pure function of (tau_bar, w, params).
//      - no redundancy (N empty): T = T_p.
//      - tie-break (min_norm_tie_break, on by default): the l-infinity optimum is rarely unique,
//        and the LP's vertex or QPSO's random point of the optimal face puts arbitrary thrust on
//        thrusters that do not set the maximum (on the default geometry: opposite thrusts on
//        the two verticals, a pitch couple the 4-DOF model does not see). So the answer z is
//        then replaced by the least-2-norm point with ||T||_inf <= ||T_p + N z||_inf
//        (min_norm_slabs.hpp): the inf-norm is unchanged (still t* for the LP), the wrench is
//        still met, and the allocation no longer depends on the solver's pivoting.
//  * Unreachable demand (beyond capacity): if t* > 1, with beyond_capacity = kScale (the
//    default) the allocator returns T_s = T* / t*, which produces
//    alpha P tau_bar with alpha = 1 / t* (delivered_fraction). This is the LARGEST fraction of the
//    projected demand that can be delivered in its own direction within -1 <= T_i <= 1:
//    suppose some T' with ||T'||_inf <= 1 produced alpha' P tau_bar with alpha' > 1/t*. Then
//    T'/alpha' produces P tau_bar, so by optimality of t*, ||T'/alpha'||_inf >= t*, i.e.
//    ||T'||_inf >= alpha' t* > 1: a contradiction. (The direction of the demand is kept, which
//    is what a cascaded controller with integral action expects; unallocated reports the rest.)
//  * Least-error allocation beyond capacity (beyond_capacity = kLeastError). Keeping the direction
//    costs wrench: the best wrench the thrusters can deliver usually lies elsewhere. With
//    Q = diag(q) (demand_weight, q_d > 0), eps = thrust_regularisation >= 0 and the weighted error
//    E(T) = (B_e T - tau_bar)' Q (B_e T - tau_bar), the thrust is instead
//        T_le = argmin_T  J(T) = E(T) + eps ||T||^2   s.t.  -1 <= T_i <= 1,  T_i = 0 inactive,
//    taken only when the demand is beyond capacity: for the hybrids after ||T_p||_inf > 1 AND
//    t* > 1, for kExact / kQpso when t* > 1 (t as the LP or QPSO found it: QPSO's t is an upper
//    bound of t*). Within capacity nothing changes: the same instructions run as with kScale, so
//    the thrust is bit-identical.
//      - Existence: J is continuous on the compact box.
//      - Uniqueness. eps > 0: the Hessian 2 (A'QA + eps I) (A = the active columns of B_e) is
//        positive definite, J strictly convex on a convex set: one minimiser. eps = 0: J is
//        convex and its minimisers form a convex set S, all with the same wrench w* = B_e T:
//        E(T) = f(B_e T) with f(w) = (w - tau_bar)'Q(w - tau_bar) strictly convex (Q > 0), so
//        two minimisers with wrenches w1 != w2 would have a feasible midpoint with
//        f((w1 + w2)/2) < (f(w1) + f(w2))/2 = min E: a contradiction. With min_norm_tie_break
//        the thrust is then the unique least-2-norm point of S = {|T_i| <= 1, B_e T = w*}
//        (min_norm_in_slabs with t0 = T - N N'T, cap 1, as for re-allocation). For eps > 0 that
//        step changes nothing in exact arithmetic (a thrust of the same wrench and a smaller norm
//        would have a smaller J), it only removes rounding from the null space.
//      - No worse than scaling: T_s is feasible (||T_s||_inf = 1, T_s,i = 0 inactive), so
//        J(T_le) <= J(T_s), i.e. E(T_le) <= E(T_s) + eps (||T_s||^2 - ||T_le||^2)
//        <= E(T_s) + eps n_active; for eps = 0, E(T_le) <= E(T_s): no thrust within the bounds
//        leaves less weighted error. The solver starts at T_s and never increases J, so this holds
//        for what is returned even if it stops at its iteration limit (then counted in
//        solver_fallbacks()).
//      - KKT (necessary and sufficient: J convex, constraints linear). With
//        g = A'Q(A T - tau_bar) + eps T on the active thrusters: T_i = 1 => g_i <= 0,
//        T_i = -1 => g_i >= 0, |T_i| < 1 => g_i = 0. Solved exactly, from T_s, by the primal
//        active-set method of box_least_squares.hpp (finite; each step an exact regularised
//        least-squares solve on the free thrusters, whose singular values of Q^(1/2) A_F
//        <= rank_tolerance * sigma_max count as zero, as for T_p); it stops at a KKT point.
//      - delivered_fraction: the direction is bent, so, as for truncation, the least-squares
//        coefficient delta = <achieved, P tau_bar> / ||P tau_bar||^2. For Q = I, eps = 0:
//        1/t* <= delta <= 1. (The attainable set C = B_e [-1, 1]^n is convex with 0 in it, and
//        w* is the projection of p = P tau_bar onto C, because tau_bar - p is orthogonal to
//        range(B_e), which holds C. Projection onto C is non-expansive and fixes 0, so
//        ||w*|| <= ||p||, hence delta <= ||w*|| / ||p|| <= 1. p / t* is in C, so
//        ||w* - p|| <= (1 - 1/t*) ||p|| and ||w*|| >= ||p|| / t*; then
//        2 <w*, p> = ||w*||^2 + ||p||^2 - ||w* - p||^2 >= ||p||^2 (1/t*^2 + 1 - (1 - 1/t*)^2)
//        = 2 ||p||^2 / t*.) So least_error delivers at least scaling's fraction of the demand's
//        direction, delta >= 1/t* > 0, and never more than all of it.
//      - unallocated = tau_bar - B_e T_le is then the remaining error, and
//        unallocated' Q unallocated = E(T_le) is the least weighted error achievable (eps = 0).
//        demand_weight matters only beyond capacity: a demand within capacity is still met as
//        P tau_bar (orthogonal projection), which is least-error for Q = I.
//  * Attainable capacity per axis (axis_capacity(), computed by set_efficiency): for each row d,
//    c_d = max { c >= 0 : B_e T = c e_d, |T_i| <= 1 } = 1 / t*(e_d), t*(e_d) = min ||T||_inf
//    s.t. B_e T = e_d (the LP of kExact for T_p = B_e^+ e_d). Homogeneity: T/c produces e_d with
//    ||T/c||_inf <= 1/c, so t*(e_d) <= 1/c_d; and T*/t* produces e_d / t* within the bounds, so
//    c_d >= 1/t*. Symmetry: T produces c e_d within the bounds iff -T produces -c e_d, so the
//    negative capacity is the same. c_d = 0 when e_d is not in range(B_e) (a row of P e_d - e_d
//    above kSaturationTolerance; this includes a row no active thruster acts on).
//    c_d <= sum_i |B_bar(d, i)| (|w_i T_i| <= 1), which is 1 for a normalised B_bar.
//  * Hybrid (the paper's policy, Fig. 5): T_p if ||T_p||_inf <= 1, else re-allocation.
//  * Every method except the raw kPseudoInverse baseline returns |T_i| <= 1; all return finite
//    thrusts. achieved = B_e T, unallocated = tau_bar - achieved.
//  * A non-finite demand, or one of the wrong size, gives zero thrust, achieved = 0 and the whole
//    demand as unallocated (NaN entries for the wrong size), delivered_fraction = 0.
#include <cmath>

#include <Eigen/Core>
#include <Eigen/SVD>

#include <array>
#include <cstdint>
#include <string>

#include "allocation/box_least_squares.hpp"
#include "allocation/dense_simplex.hpp"
#include "allocation/min_norm_slabs.hpp"
#include "allocation/qpso_linf.hpp"
#include "allocation/thruster_geometry.hpp"
#include "core/config.hpp"
#include "core/random.hpp"
#include "core/types.hpp"

namespace hov::alloc {

enum class Method {
  kPseudoInverse,          ///< raw T_p, unbounded (baseline "traditional")
  kPseudoInverseTruncate,  ///< clip T_p to [-1, 1]
  kPseudoInverseScale,     ///< T_p / max(1, ||T_p||_inf)
  kQpso,                   ///< always re-allocate with QPSO
  kExact,                  ///< always re-allocate with the exact LP
  kHybridQpso,             ///< T_p if within bounds, else QPSO (the paper)
  kHybridExact,            ///< T_p if within bounds, else the exact LP
};

/// Names: pseudo_inverse, pseudo_inverse_truncate, pseudo_inverse_scale, qpso, exact,
/// hybrid_qpso, hybrid_exact. method_from_string throws std::invalid_argument on another name.
Method method_from_string(const std::string& name);
const char* to_string(Method method);

/// Thrusters with an efficiency at or below this are treated as failed (T_i = 0).
constexpr double kFailedEfficiency = 1e-6;

/// What re-allocation returns for a demand beyond capacity (t* > 1); see the header comment.
enum class BeyondCapacity {
  kScale,       ///< T*/t*: keep the direction, shrink the magnitude (the default)
  kLeastError,  ///< argmin (B_e T - tau)' Q (B_e T - tau) + eps ||T||^2 within the bounds
};
/// Names: scale, least_error. beyond_capacity_from_string throws std::invalid_argument on another.
BeyondCapacity beyond_capacity_from_string(const std::string& name);
const char* to_string(BeyondCapacity policy);

struct AllocatorParams {
  Method method = Method::kHybridQpso;
  int qpso_population = 50;     ///< paper 4.1
  int qpso_iterations = 50;     ///< paper 4.1 (MAXITER)
  double qpso_beta_start = 1.0; ///< contraction-expansion coefficient, first iteration
  double qpso_beta_end = 0.5;   ///< ... last iteration (linear in between)
  std::uint64_t seed = 1;       ///< QPSO generator seed (reseeded at every allocate())
  double rank_tolerance = 1e-9; ///< singular values <= rank_tolerance * sigma_max count as zero
  /// After re-allocation, take the least-2-norm thrust among those of the same inf-norm.
  bool min_norm_tie_break = true;
  /// Policy for a demand beyond capacity (re-allocating methods: kExact, kQpso, the hybrids).
  BeyondCapacity beyond_capacity = BeyondCapacity::kScale;
  /// q_d: weight of row d of the normalised wrench error for kLeastError, each in [1e-6, 1e6].
  /// Empty: all ones; otherwise one entry per row of B_bar (configure() checks the count).
  WrenchVector demand_weight;
  /// eps of kLeastError, in [0, 1e-3]. 0 (the default): exactly the least weighted error, then
  /// (with min_norm_tie_break) the least 2-norm thrust among those (without it the wrench is still
  /// unique, the thrust the active set's deterministic choice); eps > 0 trades wrench error for
  /// thrust (E grows by at most eps n_active over its minimum).
  double thrust_regularisation = 0.0;

  /// Keys (all optional): method, qpso_population [1, 10000], qpso_iterations [1, 100000],
  /// qpso_beta_start (0, 2], qpso_beta_end (0, 2], seed, rank_tolerance (0, 1e-2],
  /// min_norm_tie_break (bool), beyond_capacity (scale | least_error), demand_weight (a list of
  /// 1..6 numbers, each in [1e-6, 1e6]; its length must be the configuration's row count, which
  /// configure() checks), thrust_regularisation [0, 1e-3]. Calls
  /// finish() (unknown keys are errors); errors name the file and the key.
  static AllocatorParams from_yaml(const ConfigNode& node);
};

/// Largest |unallocated normalised wrench| component that still counts as delivered; above it the
/// actuators are saturated and the dynamics controller freezes its integral and adaptation.
constexpr double kSaturationTolerance = 1e-6;
/// Some |unallocated| component is above kSaturationTolerance: the demand was not delivered (the
/// dynamics controller's anti-windup flag: its integral and adaptation freeze). Any range of
/// doubles (a WrenchVector, a sample's array).
template <class Values>
bool is_saturated(const Values& unallocated) {
  for (double u : unallocated) {
    if (std::abs(u) > kSaturationTolerance) return true;
  }
  return false;
}

struct AllocationResult {
  ThrusterVector thrust;          ///< normalised thrust per thruster (what is sent)
  WrenchVector achieved;          ///< B_bar * diag(w) * thrust
  WrenchVector unallocated;       ///< tau_bar - achieved
  double thrust_inf_norm = 0;     ///< ||thrust||_inf
  double pinv_inf_norm = 0;       ///< ||T_p||_inf before any fallback (the paper's saturation test)
  /// alpha with achieved = alpha P tau_bar for the direction-keeping methods (1 for the raw
  /// pseudo-inverse; 1/max(1, ||T_p||_inf) for scaling; 1/max(1, t*) for re-allocation). For
  /// truncation and the least-error allocation, which bend the direction, the least-squares
  /// coefficient <achieved, P tau_bar> / ||P tau_bar||^2. 1 when P tau_bar = 0; 0 for an invalid
  /// demand.
  double delivered_fraction = 1;
  bool reallocated = false;       ///< the re-allocation (QPSO or LP) ran
  /// The projected demand P tau_bar could not be delivered within |T_i| <= 1: re-allocation (also
  /// a hybrid's) found t > 1 (exact for the LP; QPSO's t is an upper bound of t*); the raw
  /// pseudo-inverse, truncation and scaling: ||T_p||_inf > 1 (what they know; re-allocation might
  /// still fit it). A demand outside range(B_e) leaves tau_bar - P tau_bar in unallocated either way.
  bool beyond_capacity = false;
  Method method_used = Method::kPseudoInverse;  ///< which method produced `thrust`
  int iterations = 0;             ///< QPSO iterations or simplex pivots (tie-break not counted)
};

class Allocator {
 public:
  /// Takes B_bar (m x n, 1 <= m <= 6, 1 <= n <= kMaxThrusters, finite) and the parameters,
  /// sizes all storage and sets w = ones. May allocate; throws std::invalid_argument (also for a
  /// demand_weight that is neither empty nor of m entries in [1e-6, 1e6], or a
  /// thrust_regularisation outside [0, 1e-3]).
  void configure(const EffectivenessMatrix& b_bar, const AllocatorParams& params);

  /// The fault state the allocator is told (w_i in [0, 1], 0 = failed). Recomputes B_e, T_p's
  /// pseudo-inverse, the null-space basis and axis_capacity() (one small LP per row). Never
  /// allocates, never throws: entries outside
  /// [0, 1] are clamped, NaN is taken as 0 (a thruster of unknown health is not used), each
  /// counted in invalid_inputs(); a vector of the wrong size is ignored (and counted).
  void set_efficiency(const ThrusterVector& w);
  const ThrusterVector& efficiency() const { return w_; }

  /// Allocates tau_bar (m entries) with the configured method. Never allocates, never throws,
  /// deterministic for a seed.
  AllocationResult allocate(const WrenchVector& tau_bar);

  bool configured() const { return configured_; }
  int rows() const { return m_; }
  int size() const { return n_; }
  /// rank of B_e and dimension of the null space used for re-allocation.
  int rank() const { return rank_; }
  int null_space_dim() const { return k_; }
  /// Moore-Penrose pseudo-inverse of B_e (n x m, zero rows for inactive thrusters).
  const auto& pseudo_inverse() const { return pinv_; }
  /// Attainable capacity per axis under the present efficiencies (m entries, each in [0, 1] for a normalised B_bar):
  /// c_d = the largest c such that +c e_d and -c e_d (row d alone, every other row 0) are
  /// delivered exactly within |T_i| <= 1 (header comment: c_d = 1 / t*(e_d); 0 when no active
  /// thruster combination produces row d alone). Normalised units, like tau_bar: the N / N m
  /// capacity of a ThrusterConfiguration `cfg` (the one B_bar came from) is
  /// cfg.to_si(axis_capacity()), i.e. c_d * cfg.wrench_scale(d) mapped to [X Y Z N]. For
  /// reconfiguring speed limits after a fault. Updated by set_efficiency() (all zeros before
  /// configure()); if an LP fails (counted in solver_fallbacks()) c_d is a lower bound,
  /// 1 / ||T_p||_inf.
  const WrenchVector& axis_capacity() const { return axis_capacity_; }
  const AllocatorParams& params() const { return params_; }
  /// Invalid efficiencies clamped and invalid demands rejected so far.
  long invalid_inputs() const { return invalid_inputs_; }
  /// Times the exact LP did not reach an optimum and z = 0 (T_p) was used instead, or the
  /// least-error active set hit its iteration limit (its last iterate, no worse than T_s, was used).
  long solver_fallbacks() const { return solver_fallbacks_; }

 private:
  using PinvMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxThrusters, kMaxWrenchRows>;
  using Svd = Eigen::JacobiSVD<EffectivenessMatrix>;

  /// min_z ||T_p + N z||_inf on the active thrusters; writes z (k_) and returns the pivots or
  /// iterations used.
  int solve_exact(const double* tp, double* z);
  int solve_qpso(const double* tp, double* z);
  /// thrust: in, T_s; out, T_le (kLeastError, header comment).
  void solve_least_error(const WrenchVector& tau_bar, ThrusterVector& thrust);
  /// c_d for every row (set_efficiency).
  void compute_axis_capacity();

  bool configured_ = false;
  int m_ = 0;
  int n_ = 0;
  AllocatorParams params_;
  EffectivenessMatrix b_bar_;
  EffectivenessMatrix b_e_;
  ThrusterVector w_;
  PinvMatrix pinv_;
  int n_active_ = 0;
  std::array<int, kMaxThrusters> active_{};
  int rank_ = 0;
  int k_ = 0;
  /// Null-space basis on the active thrusters, row-major n_active x k (row stride k_).
  std::array<double, kMaxThrusters * kMaxThrusters> null_{};
  EffectivenessMatrix compact_;
  /// diag(sqrt(q)) compact_ (kLeastError's G) and sqrt(q).
  EffectivenessMatrix weighted_;
  WrenchVector sqrt_weight_;
  WrenchVector axis_capacity_;
  Svd svd_;
  BoxLeastSquares box_ls_;
  DenseSimplex lp_;
  QpsoLinf qpso_;
  Random rng_;
  long invalid_inputs_ = 0;
  long solver_fallbacks_ = 0;
};

}  // namespace hov::alloc
