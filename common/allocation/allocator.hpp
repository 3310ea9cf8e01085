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
//  * Unreachable demand: if t* > 1 the allocator returns T = T* / t*, which produces
//    alpha P tau_bar with alpha = 1 / t* (delivered_fraction). This is the LARGEST fraction of the
//    projected demand that can be delivered in its own direction within -1 <= T_i <= 1:
//    suppose some T' with ||T'||_inf <= 1 produced alpha' P tau_bar with alpha' > 1/t*. Then
//    T'/alpha' produces P tau_bar, so by optimality of t*, ||T'/alpha'||_inf >= t*, i.e.
//    ||T'||_inf >= alpha' t* > 1: a contradiction. (The direction of the demand is kept, which
//    is what a cascaded controller with integral action expects; unallocated reports the rest.)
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

  /// Keys (all optional): method, qpso_population [1, 10000], qpso_iterations [1, 100000],
  /// qpso_beta_start (0, 2], qpso_beta_end (0, 2], seed, rank_tolerance (0, 1e-2],
  /// min_norm_tie_break (bool). Calls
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
  /// truncation, which bends the direction, the least-squares coefficient
  /// <achieved, P tau_bar> / ||P tau_bar||^2. 1 when P tau_bar = 0; 0 for an invalid demand.
  double delivered_fraction = 1;
  bool reallocated = false;       ///< the re-allocation (QPSO or LP) ran
  Method method_used = Method::kPseudoInverse;  ///< which method produced `thrust`
  int iterations = 0;             ///< QPSO iterations or simplex pivots (tie-break not counted)
};

class Allocator {
 public:
  /// Takes B_bar (m x n, 1 <= m <= 6, 1 <= n <= kMaxThrusters, finite) and the parameters,
  /// sizes all storage and sets w = ones. May allocate; throws std::invalid_argument.
  void configure(const EffectivenessMatrix& b_bar, const AllocatorParams& params);

  /// The fault state the allocator is told (w_i in [0, 1], 0 = failed). Recomputes B_e, T_p's
  /// pseudo-inverse and the null-space basis. Never allocates, never throws: entries outside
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
  const AllocatorParams& params() const { return params_; }
  /// Invalid efficiencies clamped and invalid demands rejected so far.
  long invalid_inputs() const { return invalid_inputs_; }
  /// Times the exact LP did not reach an optimum and z = 0 (T_p) was used instead.
  long solver_fallbacks() const { return solver_fallbacks_; }

 private:
  using PinvMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxThrusters, kMaxWrenchRows>;
  using Svd = Eigen::JacobiSVD<EffectivenessMatrix>;

  /// min_z ||T_p + N z||_inf on the active thrusters; writes z (k_) and returns the pivots or
  /// iterations used.
  int solve_exact(const double* tp, double* z);
  int solve_qpso(const double* tp, double* z);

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
  Svd svd_;
  DenseSimplex lp_;
  QpsoLinf qpso_;
  Random rng_;
  long invalid_inputs_ = 0;
  long solver_fallbacks_ = 0;
};

}  // namespace hov::alloc
