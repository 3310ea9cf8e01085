#include "allocation/allocator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace hov::alloc {

namespace {

struct MethodName {
  Method method;
  const char* name;
};
constexpr MethodName kMethodNames[] = {
    {Method::kPseudoInverse, "pseudo_inverse"}, {Method::kPseudoInverseTruncate, "pseudo_inverse_truncate"},
    {Method::kPseudoInverseScale, "pseudo_inverse_scale"}, {Method::kQpso, "qpso"},
    {Method::kExact, "exact"}, {Method::kHybridQpso, "hybrid_qpso"}, {Method::kHybridExact, "hybrid_exact"},
};

struct PolicyName {
  BeyondCapacity policy;
  const char* name;
};
constexpr PolicyName kPolicyNames[] = {{BeyondCapacity::kScale, "scale"}, {BeyondCapacity::kLeastError, "least_error"}};

constexpr double kMinDemandWeight = 1e-6;
constexpr double kMaxDemandWeight = 1e6;
constexpr double kMaxThrustRegularisation = 1e-3;

double inf_norm(const ThrusterVector& v) { return v.size() == 0 ? 0.0 : v.cwiseAbs().maxCoeff(); }

/// out = t0 + N z for the row-major rows x k matrix N (out may be t0).
void add_null_space(const double* n_rowmajor, int rows, int k, const double* t0, const double* z, double* out) {
  for (int a = 0; a < rows; ++a) {
    double v = t0[a];
    for (int j = 0; j < k; ++j) v += n_rowmajor[a * k + j] * z[j];
    out[a] = v;
  }
}

/// The least-squares coefficient <achieved, projected> / ||projected||^2 (1 when projected = 0).
double ls_coefficient(const WrenchVector& achieved, const WrenchVector& projected) {
  const double pp = projected.squaredNorm();
  return pp > 0.0 ? achieved.dot(projected) / pp : 1.0;
}

}  // namespace

Method method_from_string(const std::string& name) {
  for (const auto& m : kMethodNames) {
    if (name == m.name) return m.method;
  }
  std::string known;
  for (const auto& m : kMethodNames) known += (known.empty() ? "" : ", ") + std::string(m.name);
  throw std::invalid_argument("unknown allocation method '" + name + "'; expected one of: " + known);
}

const char* to_string(Method method) {
  for (const auto& m : kMethodNames) {
    if (m.method == method) return m.name;
  }
  return "unknown";
}

BeyondCapacity beyond_capacity_from_string(const std::string& name) {
  for (const auto& p : kPolicyNames) {
    if (name == p.name) return p.policy;
  }
  throw std::invalid_argument("unknown beyond-capacity policy '" + name + "'; expected one of: scale, least_error");
}

const char* to_string(BeyondCapacity policy) {
  for (const auto& p : kPolicyNames) {
    if (p.policy == policy) return p.name;
  }
  return "unknown";
}

AllocatorParams AllocatorParams::from_yaml(const ConfigNode& node) {
  AllocatorParams p;
  std::vector<std::string> names;
  for (const auto& m : kMethodNames) names.emplace_back(m.name);
  p.method = method_from_string(node.get_choice("method", to_string(p.method), names));
  p.qpso_population = node.get_int("qpso_population", p.qpso_population, 1, 10000);
  p.qpso_iterations = node.get_int("qpso_iterations", p.qpso_iterations, 1, 100000);
  p.qpso_beta_start = node.get_double("qpso_beta_start", p.qpso_beta_start, 0.0, 2.0);
  p.qpso_beta_end = node.get_double("qpso_beta_end", p.qpso_beta_end, 0.0, 2.0);
  if (!(p.qpso_beta_start > 0.0)) node.fail("qpso_beta_start", "must be positive");
  if (!(p.qpso_beta_end > 0.0)) node.fail("qpso_beta_end", "must be positive");
  p.seed = node.get_uint64("seed", p.seed);
  p.rank_tolerance = node.get_double("rank_tolerance", p.rank_tolerance, 0.0, 1e-2);
  if (!(p.rank_tolerance > 0.0)) node.fail("rank_tolerance", "must be positive");
  p.min_norm_tie_break = node.get_bool("min_norm_tie_break", p.min_norm_tie_break);
  std::vector<std::string> policies;
  for (const auto& q : kPolicyNames) policies.emplace_back(q.name);
  p.beyond_capacity =
      beyond_capacity_from_string(node.get_choice("beyond_capacity", to_string(p.beyond_capacity), policies));
  const std::vector<double> weight = node.get_doubles("demand_weight", {}, 0, kMinDemandWeight, kMaxDemandWeight);
  if (node.has("demand_weight") && (weight.empty() || weight.size() > static_cast<std::size_t>(kMaxWrenchRows))) {
    node.fail("demand_weight", "expected 1.." + std::to_string(kMaxWrenchRows) + " numbers (one per wrench row), got " +
                                   std::to_string(weight.size()));
  }
  p.demand_weight = Eigen::Map<const Eigen::VectorXd>(weight.data(), static_cast<Eigen::Index>(weight.size()));
  p.thrust_regularisation =
      node.get_double("thrust_regularisation", p.thrust_regularisation, 0.0, kMaxThrustRegularisation);
  node.finish();
  return p;
}

void Allocator::configure(const EffectivenessMatrix& b_bar, const AllocatorParams& params) {
  if (b_bar.rows() < 1 || b_bar.rows() > kMaxWrenchRows || b_bar.cols() < 1 || b_bar.cols() > kMaxThrusters) {
    throw std::invalid_argument("Allocator::configure: B_bar must be m x n with 1 <= m <= 6, 1 <= n <= 16");
  }
  if (!b_bar.allFinite()) throw std::invalid_argument("Allocator::configure: B_bar has a non-finite entry");
  if (params.qpso_population < 1 || params.qpso_iterations < 1) {
    throw std::invalid_argument("Allocator::configure: QPSO population and iterations must be >= 1");
  }
  if (!(params.qpso_beta_start > 0.0) || !(params.qpso_beta_end > 0.0) || !std::isfinite(params.qpso_beta_start) ||
      !std::isfinite(params.qpso_beta_end)) {
    throw std::invalid_argument("Allocator::configure: QPSO beta must be finite and positive");
  }
  if (!(params.rank_tolerance > 0.0) || !(params.rank_tolerance < 1.0)) {
    throw std::invalid_argument("Allocator::configure: rank_tolerance must be in (0, 1)");
  }
  if (params.demand_weight.size() != 0 && params.demand_weight.size() != b_bar.rows()) {
    throw std::invalid_argument("Allocator::configure: demand_weight has " + std::to_string(params.demand_weight.size()) +
                                " entries for " + std::to_string(b_bar.rows()) + " wrench rows");
  }
  for (double q : params.demand_weight) {
    if (!(q >= kMinDemandWeight && q <= kMaxDemandWeight)) {
      throw std::invalid_argument("Allocator::configure: demand_weight entries must be in [1e-6, 1e6]");
    }
  }
  if (!(params.thrust_regularisation >= 0.0 && params.thrust_regularisation <= kMaxThrustRegularisation)) {
    throw std::invalid_argument("Allocator::configure: thrust_regularisation must be in [0, 1e-3]");
  }
  configured_ = false;
  params_ = params;
  m_ = static_cast<int>(b_bar.rows());
  n_ = static_cast<int>(b_bar.cols());
  b_bar_ = b_bar;
  b_e_ = b_bar;
  pinv_.setZero(n_, m_);
  compact_.setZero(m_, n_);
  weighted_.setZero(m_, n_);
  sqrt_weight_ = params.demand_weight.size() == 0 ? WrenchVector::Ones(m_) : WrenchVector(params.demand_weight.cwiseSqrt());
  axis_capacity_.setZero(m_);
  qpso_.configure({params.qpso_population, params.qpso_iterations, params.qpso_beta_start, params.qpso_beta_end});
  rng_.reseed(params.seed);
  lp_.reset(1, 1);
  invalid_inputs_ = 0;
  solver_fallbacks_ = 0;
  configured_ = true;
  set_efficiency(ThrusterVector::Ones(n_));
}

void Allocator::set_efficiency(const ThrusterVector& w) {
  if (!configured_ || w.size() != n_) {
    ++invalid_inputs_;
    return;
  }
  w_.resize(n_);
  for (int i = 0; i < n_; ++i) {
    double v = w(i);
    if (std::isnan(v)) {
      v = 0.0;
      ++invalid_inputs_;
    } else if (v < 0.0 || v > 1.0) {
      v = std::clamp(v, 0.0, 1.0);
      ++invalid_inputs_;
    }
    w_(i) = v;
  }
  b_e_ = b_bar_ * w_.asDiagonal();
  n_active_ = 0;
  for (int i = 0; i < n_; ++i) {
    if (w_(i) > kFailedEfficiency && b_bar_.col(i).cwiseAbs().maxCoeff() > 0.0) {
      active_[static_cast<std::size_t>(n_active_++)] = i;
    } else {
      b_e_.col(i).setZero();
    }
  }
  pinv_.setZero(n_, m_);
  rank_ = 0;
  k_ = 0;
  axis_capacity_.setZero(m_);
  if (n_active_ == 0) return;
  compact_.resize(m_, n_active_);
  for (int a = 0; a < n_active_; ++a) compact_.col(a) = b_e_.col(active_[static_cast<std::size_t>(a)]);
  weighted_ = sqrt_weight_.asDiagonal() * compact_;
  svd_.compute(compact_, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const auto& s = svd_.singularValues();
  const auto& u = svd_.matrixU();
  const auto& v = svd_.matrixV();
  if (s.size() > 0 && s(0) > 0.0) {
    for (Eigen::Index i = 0; i < s.size(); ++i) {
      if (s(i) > params_.rank_tolerance * s(0)) ++rank_;
    }
  }
  // B_e^+ = V_r diag(1/s_r) U_r^T, scattered to the active rows.
  for (int a = 0; a < n_active_; ++a) {
    const int i = active_[static_cast<std::size_t>(a)];
    for (int j = 0; j < m_; ++j) {
      double acc = 0.0;
      for (int r = 0; r < rank_; ++r) acc += v(a, r) * u(j, r) / s(r);
      pinv_(i, j) = acc;
    }
  }
  // Null space of B_e on the active thrusters: the last n_active - rank columns of V.
  k_ = n_active_ - rank_;
  for (int a = 0; a < n_active_; ++a) {
    for (int c = 0; c < k_; ++c) null_[static_cast<std::size_t>(a * k_ + c)] = v(a, rank_ + c);
  }
  compute_axis_capacity();
}

void Allocator::compute_axis_capacity() {
  const int na = n_active_;
  for (int d = 0; d < m_; ++d) {
    double tp[kMaxThrusters];
    double z[kMaxThrusters];
    WrenchVector miss = WrenchVector::Zero(m_);
    miss(d) = -1.0;
    for (int a = 0; a < na; ++a) {
      tp[a] = pinv_(active_[static_cast<std::size_t>(a)], d);
      miss += compact_.col(a) * tp[a];
    }
    // P e_d - e_d: e_d must be reachable exactly (within what counts as delivered).
    if (!(miss.cwiseAbs().maxCoeff() <= kSaturationTolerance)) continue;
    if (k_ > 0) {
      solve_exact(tp, z);
    }
    const double t = linf_residual(tp, null_.data(), na, k_, z);
    axis_capacity_(d) = t > 0.0 ? 1.0 / t : 0.0;
  }
}

int Allocator::solve_exact(const double* tp, double* z) {
  // Dual of  min t  s.t.  t - N_i z >= T_p,i,  t + N_i z >= -T_p,i  (i active):
  //   min  sum_i -T_p,i y+_i + T_p,i y-_i
  //   s.t. sum_i (y+_i + y-_i) = 1,   sum_i N_i^T (y-_i - y+_i) = 0,   y >= 0.
  // Its multipliers pi satisfy t* = -pi_0, z* = -pi_{1..k}. T_p is scaled to ||T_p||_inf = 1
  // for conditioning (the problem is homogeneous in T_p).
  const int na = n_active_;
  const int k = k_;
  double scale = 0.0;
  for (int a = 0; a < na; ++a) scale = std::max(scale, std::abs(tp[a]));
  for (int j = 0; j < k; ++j) z[j] = 0.0;
  if (!(scale > 0.0)) return 0;
  lp_.reset(k + 1, 2 * na);
  for (int a = 0; a < na; ++a) {
    lp_.set_a(0, a, 1.0);
    lp_.set_a(0, na + a, 1.0);
    for (int j = 0; j < k; ++j) {
      const double nij = null_[static_cast<std::size_t>(a * k + j)];
      lp_.set_a(1 + j, a, -nij);
      lp_.set_a(1 + j, na + a, nij);
    }
    lp_.set_c(a, -tp[a] / scale);
    lp_.set_c(na + a, tp[a] / scale);
  }
  lp_.set_b(0, 1.0);
  const DenseSimplex::Status status = lp_.solve();
  const int pivots = lp_.pivots();
  if (status != DenseSimplex::Status::kOptimal) {
    ++solver_fallbacks_;
    return pivots;
  }
  for (int j = 0; j < k; ++j) z[j] = -lp_.dual(1 + j) * scale;
  // Never return worse than z = 0 (T_p itself is optimal when it is already balanced; rounding
  // may then make the LP's z a hair worse). Only a clearly worse z counts as a solver failure.
  const double f = linf_residual(tp, null_.data(), na, k, z);
  if (!(f <= scale)) {
    if (!(f <= scale * (1.0 + 1e-9))) ++solver_fallbacks_;
    for (int j = 0; j < k; ++j) z[j] = 0.0;
  }
  return pivots;
}

int Allocator::solve_qpso(const double* tp, double* z) {
  const int na = n_active_;
  double sq = 0.0;
  double mx = 0.0;
  for (int a = 0; a < na; ++a) {
    sq += tp[a] * tp[a];
    mx = std::max(mx, std::abs(tp[a]));
  }
  const double radius = std::sqrt(std::max(0.0, static_cast<double>(na) * mx * mx - sq));
  rng_.reseed(params_.seed);
  qpso_.solve(tp, null_.data(), na, k_, radius, rng_, z);
  return params_.qpso_iterations;
}

void Allocator::solve_least_error(const WrenchVector& tau_bar, ThrusterVector& thrust) {
  const int na = n_active_;
  const int k = k_;
  double x[kMaxThrusters];
  for (int a = 0; a < na; ++a) x[a] = thrust(active_[static_cast<std::size_t>(a)]);
  const WrenchVector h = sqrt_weight_.cwiseProduct(tau_bar);
  const BoxLsResult res = box_ls_.solve(weighted_, h, params_.thrust_regularisation, params_.rank_tolerance, x);
  if (!res.converged) ++solver_fallbacks_;
  if (params_.min_norm_tie_break && k > 0) {
    // Least 2-norm thrust of the same wrench: T = t0 + N z, t0 = T - N N'T (orthogonal to N).
    double z[kMaxThrusters];
    double minus_z[kMaxThrusters];
    double t0[kMaxThrusters];
    for (int j = 0; j < k; ++j) {
      double acc = 0.0;
      for (int a = 0; a < na; ++a) acc += null_[static_cast<std::size_t>(a * k + j)] * x[a];
      z[j] = acc;
      minus_z[j] = -acc;
    }
    add_null_space(null_.data(), na, k, x, minus_z, t0);
    min_norm_in_slabs(t0, null_.data(), na, k, 1.0, z);
    add_null_space(null_.data(), na, k, t0, z, x);
  }
  for (int a = 0; a < na; ++a) thrust(active_[static_cast<std::size_t>(a)]) = std::clamp(x[a], -1.0, 1.0);
}

AllocationResult Allocator::allocate(const WrenchVector& tau_bar) {
  AllocationResult r;
  r.method_used = params_.method;
  r.thrust.setZero(n_);
  r.achieved.setZero(m_);
  if (!configured_ || tau_bar.size() != m_ || !tau_bar.allFinite()) {
    if (configured_) ++invalid_inputs_;
    if (tau_bar.size() == m_) {
      r.unallocated = tau_bar;
    } else {
      r.unallocated.setConstant(m_, std::numeric_limits<double>::quiet_NaN());
    }
    r.delivered_fraction = 0.0;
    return r;
  }
  const ThrusterVector tp = pinv_ * tau_bar;
  const double tp_norm = inf_norm(tp);
  r.pinv_inf_norm = tp_norm;

  Method method = params_.method;
  if (method == Method::kHybridQpso || method == Method::kHybridExact) {
    if (tp_norm <= 1.0) {
      method = Method::kPseudoInverse;
    } else {
      method = method == Method::kHybridQpso ? Method::kQpso : Method::kExact;
    }
  }
  r.method_used = method;
  double alpha = 1.0;
  bool least_error = false;
  if (method == Method::kPseudoInverse || method == Method::kPseudoInverseTruncate ||
      method == Method::kPseudoInverseScale) {
    r.beyond_capacity = tp_norm > 1.0;
  }
  switch (method) {
    case Method::kPseudoInverse:
      r.thrust = tp;
      break;
    case Method::kPseudoInverseTruncate:
      r.thrust = tp.cwiseMax(-1.0).cwiseMin(1.0);
      break;
    case Method::kPseudoInverseScale:
      alpha = 1.0 / std::max(1.0, tp_norm);
      r.thrust = tp * alpha;
      break;
    case Method::kQpso:
    case Method::kExact:
    default: {
      r.reallocated = true;
      double tpa[kMaxThrusters];
      double z[kMaxThrusters];
      for (int a = 0; a < n_active_; ++a) tpa[a] = tp(active_[static_cast<std::size_t>(a)]);
      for (int j = 0; j < k_; ++j) z[j] = 0.0;
      if (k_ > 0) {
        r.iterations = method == Method::kExact ? solve_exact(tpa, z) : solve_qpso(tpa, z);
        if (params_.min_norm_tie_break) {
          const double cap = linf_residual(tpa, null_.data(), n_active_, k_, z);
          min_norm_in_slabs(tpa, null_.data(), n_active_, k_, cap, z);
        }
      }
      double t = 0.0;
      double ta[kMaxThrusters];
      add_null_space(null_.data(), n_active_, k_, tpa, z, ta);
      for (int a = 0; a < n_active_; ++a) {
        r.thrust(active_[static_cast<std::size_t>(a)]) = ta[a];
        t = std::max(t, std::abs(ta[a]));
      }
      if (t > 1.0) {
        r.beyond_capacity = true;
        alpha = 1.0 / t;
        r.thrust *= alpha;
        // Rounding: T/t may exceed 1 by an ulp.
        r.thrust = r.thrust.cwiseMax(-1.0).cwiseMin(1.0);
        if (params_.beyond_capacity == BeyondCapacity::kLeastError) {
          solve_least_error(tau_bar, r.thrust);
          least_error = true;
        }
      }
      break;
    }
  }
  if (!r.thrust.allFinite()) {  // defensive: never send a non-finite command
    r.thrust.setZero(n_);
    alpha = 0.0;
  }
  r.achieved = b_e_ * r.thrust;
  r.unallocated = tau_bar - r.achieved;
  r.thrust_inf_norm = inf_norm(r.thrust);
  if (method == Method::kPseudoInverseTruncate || least_error) {
    r.delivered_fraction = ls_coefficient(r.achieved, b_e_ * tp);
  } else {
    r.delivered_fraction = alpha;
  }
  return r;
}

}  // namespace hov::alloc
