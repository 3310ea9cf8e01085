// Fault-tolerant thrust allocation (paper section 3, eq. 33-38; NOTES items 6 and 7).
// GLPK is the independent oracle for the l-infinity LP and for the largest deliverable fraction.
#include "allocation/allocator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "alloc_counter.hpp"
#include "allocation/dense_simplex.hpp"
#include "allocation/thruster_geometry.hpp"
#include "core/config.hpp"
#include "core/random.hpp"

#if HOV_HAVE_GLPK
#include <glpk.h>
#endif

namespace hov::alloc {
namespace {

const std::filesystem::path kSource = HOV_SOURCE_DIR;

const ThrusterConfiguration& default_config() {
  static const ThrusterConfiguration cfg =
      ThrusterConfiguration::load(kSource / "deploy/vehicles/thrusters_default.yaml");
  return cfg;
}
/// The default layout with fixed max thrusts (the original placeholders 2500 / 2000 / 1500 N), so
/// that the hand-computed numbers below do not move when the file's thrusts are retuned.
const ThrusterConfiguration& reference_config() {
  static const ThrusterConfiguration cfg = ThrusterConfiguration::from_geometry(
      "reference", {{"main_port", Vec3(-4.0, -1.2, 0.0), Vec3::UnitX(), 2500.0},
                    {"main_stbd", Vec3(-4.0, 1.2, 0.0), Vec3::UnitX(), 2500.0},
                    {"vertical_fore", Vec3(2.5, 0.0, 0.0), Vec3::UnitZ(), 2000.0},
                    {"vertical_aft", Vec3(-2.5, 0.0, 0.0), Vec3::UnitZ(), 2000.0},
                    {"tunnel_bow", Vec3(3.5, 0.0, 0.0), Vec3::UnitY(), 1500.0},
                    {"tunnel_stern", Vec3(-3.5, 0.0, 0.0), Vec3::UnitY(), 1500.0}});
  return cfg;
}
const ThrusterConfiguration& paper_config() {
  static const ThrusterConfiguration cfg =
      ThrusterConfiguration::load(kSource / "deploy/vehicles/thrusters_paper_bbar.yaml");
  return cfg;
}

ThrusterVector paper_fault() {
  ThrusterVector w(6);
  w << 0.6, 0.6, 1, 1, 1, 1;
  return w;
}

AllocatorParams params_for(Method m, std::uint64_t seed = 1) {
  AllocatorParams p;
  p.method = m;
  p.seed = seed;
  return p;
}

/// The least-error policy beyond capacity (issue 31) with weights q and regularisation eps.
AllocatorParams least_error_params(Method m, const WrenchVector& q, double eps) {
  AllocatorParams p = params_for(m);
  p.beyond_capacity = BeyondCapacity::kLeastError;
  p.demand_weight = q;
  p.thrust_regularisation = eps;
  return p;
}

constexpr Method kAllMethods[] = {Method::kPseudoInverse, Method::kPseudoInverseTruncate,
                                  Method::kPseudoInverseScale, Method::kQpso,
                                  Method::kExact, Method::kHybridQpso,
                                  Method::kHybridExact};

#if HOV_HAVE_GLPK
/// GLPK: min t s.t. B_e T = tau, -t <= T_i <= t (T free). Returns t* (NaN unless optimal).
double glpk_min_linf(const EffectivenessMatrix& be, const WrenchVector& tau) {
  glp_term_out(GLP_OFF);
  const int m = static_cast<int>(be.rows());
  const int n = static_cast<int>(be.cols());
  glp_prob* lp = glp_create_prob();
  glp_set_obj_dir(lp, GLP_MIN);
  glp_add_rows(lp, m + 2 * n);
  glp_add_cols(lp, n + 1);  // T_1..T_n, t
  for (int j = 1; j <= n; ++j) glp_set_col_bnds(lp, j, GLP_FR, 0.0, 0.0);
  glp_set_col_bnds(lp, n + 1, GLP_LO, 0.0, 0.0);
  glp_set_obj_coef(lp, n + 1, 1.0);
  std::vector<int> ia(1), ja(1);
  std::vector<double> ar(1);
  auto put = [&](int i, int j, double v) {
    ia.push_back(i);
    ja.push_back(j);
    ar.push_back(v);
  };
  for (int i = 0; i < m; ++i) {
    glp_set_row_bnds(lp, i + 1, GLP_FX, tau(i), tau(i));
    for (int j = 0; j < n; ++j) {
      if (be(i, j) != 0.0) put(i + 1, j + 1, be(i, j));
    }
  }
  for (int j = 0; j < n; ++j) {
    glp_set_row_bnds(lp, m + 1 + 2 * j, GLP_UP, 0.0, 0.0);  // T_j - t <= 0
    put(m + 1 + 2 * j, j + 1, 1.0);
    put(m + 1 + 2 * j, n + 1, -1.0);
    glp_set_row_bnds(lp, m + 2 + 2 * j, GLP_LO, 0.0, 0.0);  // T_j + t >= 0
    put(m + 2 + 2 * j, j + 1, 1.0);
    put(m + 2 + 2 * j, n + 1, 1.0);
  }
  glp_load_matrix(lp, static_cast<int>(ia.size()) - 1, ia.data(), ja.data(), ar.data());
  glp_smcp parm;
  glp_init_smcp(&parm);
  parm.msg_lev = GLP_MSG_OFF;
  const int rc = glp_simplex(lp, &parm);
  const double t = (rc == 0 && glp_get_status(lp) == GLP_OPT) ? glp_get_obj_val(lp)
                                                              : std::numeric_limits<double>::quiet_NaN();
  glp_delete_prob(lp);
  return t;
}

/// GLPK: max alpha s.t. B_e T = alpha tau, -1 <= T_i <= 1, alpha >= 0.
double glpk_max_alpha(const EffectivenessMatrix& be, const WrenchVector& tau) {
  glp_term_out(GLP_OFF);
  const int m = static_cast<int>(be.rows());
  const int n = static_cast<int>(be.cols());
  glp_prob* lp = glp_create_prob();
  glp_set_obj_dir(lp, GLP_MAX);
  glp_add_rows(lp, m);
  glp_add_cols(lp, n + 1);
  for (int j = 1; j <= n; ++j) glp_set_col_bnds(lp, j, GLP_DB, -1.0, 1.0);
  glp_set_col_bnds(lp, n + 1, GLP_LO, 0.0, 0.0);
  glp_set_obj_coef(lp, n + 1, 1.0);
  std::vector<int> ia(1), ja(1);
  std::vector<double> ar(1);
  for (int i = 0; i < m; ++i) {
    glp_set_row_bnds(lp, i + 1, GLP_FX, 0.0, 0.0);
    for (int j = 0; j < n; ++j) {
      if (be(i, j) == 0.0) continue;
      ia.push_back(i + 1);
      ja.push_back(j + 1);
      ar.push_back(be(i, j));
    }
    if (tau(i) != 0.0) {
      ia.push_back(i + 1);
      ja.push_back(n + 1);
      ar.push_back(-tau(i));
    }
  }
  glp_load_matrix(lp, static_cast<int>(ia.size()) - 1, ia.data(), ja.data(), ar.data());
  glp_smcp parm;
  glp_init_smcp(&parm);
  parm.msg_lev = GLP_MSG_OFF;
  const int rc = glp_simplex(lp, &parm);
  const double a = (rc == 0 && glp_get_status(lp) == GLP_OPT) ? glp_get_obj_val(lp)
                                                              : std::numeric_limits<double>::quiet_NaN();
  glp_delete_prob(lp);
  return a;
}
#endif

// ---------------------------------------------------------------- names and parameters

TEST(AllocationMethod, NamesRoundTrip) {
  for (Method m : kAllMethods) EXPECT_EQ(method_from_string(to_string(m)), m);
  EXPECT_STREQ(to_string(Method::kPseudoInverseScale), "pseudo_inverse_scale");
  EXPECT_STREQ(to_string(Method::kHybridQpso), "hybrid_qpso");
  EXPECT_THROW(method_from_string("s_approximation"), std::invalid_argument);
}

/// AllocatorParams::from_yaml of `text` throws a ConfigError naming the file and `key`.
void expect_params_error(const std::string& text, const std::string& key) {
  try {
    AllocatorParams::from_yaml(ConfigNode::load_string(text, "alloc.yaml"));
    ADD_FAILURE() << "no error for " << text;
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("alloc.yaml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
  }
}

TEST(AllocatorParams, FromYaml) {
  const auto p = AllocatorParams::from_yaml(ConfigNode::load_string(
      "method: exact\nqpso_population: 30\nqpso_iterations: 40\nseed: 7\nrank_tolerance: 1.0e-8\n", "alloc.yaml"));
  EXPECT_EQ(p.method, Method::kExact);
  EXPECT_EQ(p.qpso_population, 30);
  EXPECT_EQ(p.qpso_iterations, 40);
  EXPECT_EQ(p.seed, 7u);
  EXPECT_DOUBLE_EQ(p.rank_tolerance, 1e-8);
  EXPECT_DOUBLE_EQ(p.qpso_beta_start, 1.0);
  const auto defaults = AllocatorParams::from_yaml(ConfigNode::load_string("{}", "alloc.yaml"));
  EXPECT_EQ(defaults.method, Method::kHybridQpso);
  EXPECT_EQ(defaults.qpso_population, 50);
  expect_params_error("method: s_approx\n", "method");
  expect_params_error("qpso_population: 0\n", "qpso_population");
  expect_params_error("qpso_beta_end: 0\n", "qpso_beta_end");
  expect_params_error("sed: 3\n", "sed");
  expect_params_error("seed: -1\n", "seed");
}

// ---------------------------------------------------------------- dense simplex

TEST(DenseSimplex, SolvesASmallLp) {
  // min -x1 - 2 x2  s.t. x1 + x2 + s1 = 4, x1 + 3 x2 + s2 = 6, x >= 0. Optimum x = (3, 1), -5.
  DenseSimplex lp;
  ASSERT_TRUE(lp.reset(2, 4));
  const double a[2][4] = {{1, 1, 1, 0}, {1, 3, 0, 1}};
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 4; ++j) lp.set_a(i, j, a[i][j]);
  lp.set_b(0, 4);
  lp.set_b(1, 6);
  lp.set_c(0, -1);
  lp.set_c(1, -2);
  ASSERT_EQ(lp.solve(), DenseSimplex::Status::kOptimal);
  EXPECT_NEAR(lp.objective(), -5.0, 1e-12);
  EXPECT_NEAR(lp.primal(0), 3.0, 1e-12);
  EXPECT_NEAR(lp.primal(1), 1.0, 1e-12);
  // Duals: b^T pi = objective and c - A^T pi >= 0.
  EXPECT_NEAR(4 * lp.dual(0) + 6 * lp.dual(1), -5.0, 1e-12);
  EXPECT_NEAR(lp.dual(0), -0.5, 1e-12);
  EXPECT_NEAR(lp.dual(1), -0.5, 1e-12);
}

TEST(DenseSimplex, DetectsInfeasibleAndUnbounded) {
  DenseSimplex lp;
  lp.reset(2, 1);  // x = 1 and x = 2
  lp.set_a(0, 0, 1);
  lp.set_a(1, 0, 1);
  lp.set_b(0, 1);
  lp.set_b(1, 2);
  EXPECT_EQ(lp.solve(), DenseSimplex::Status::kInfeasible);
  lp.reset(1, 2);  // min -x1 s.t. x1 - x2 = 1
  lp.set_a(0, 0, 1);
  lp.set_a(0, 1, -1);
  lp.set_b(0, 1);
  lp.set_c(0, -1);
  EXPECT_EQ(lp.solve(), DenseSimplex::Status::kUnbounded);
  EXPECT_FALSE(lp.reset(DenseSimplex::kMaxRows + 1, 2));
  EXPECT_EQ(lp.solve(), DenseSimplex::Status::kInvalid);
}

TEST(DenseSimplex, RedundantRowsAndNegativeRhs) {
  // x1 + x2 = 2 written twice (once negated), min x1 + 2 x2 -> x = (2, 0), 2.
  DenseSimplex lp;
  lp.reset(2, 2);
  lp.set_a(0, 0, 1);
  lp.set_a(0, 1, 1);
  lp.set_a(1, 0, -1);
  lp.set_a(1, 1, -1);
  lp.set_b(0, 2);
  lp.set_b(1, -2);
  lp.set_c(0, 1);
  lp.set_c(1, 2);
  ASSERT_EQ(lp.solve(), DenseSimplex::Status::kOptimal);
  EXPECT_NEAR(lp.objective(), 2.0, 1e-12);
  EXPECT_NEAR(lp.primal(0), 2.0, 1e-12);
}

// ---------------------------------------------------------------- the paper's example (NOTES 6)

TEST(PaperExample, WeightedPseudoInverseReproducesTheNotes) {
  const auto& cfg = paper_config();
  Allocator alloc;
  alloc.configure(cfg.normalised, params_for(Method::kPseudoInverse));
  alloc.set_efficiency(paper_fault());
  EXPECT_EQ(alloc.rank(), 5);
  EXPECT_EQ(alloc.null_space_dim(), 1);
  ThrusterVector t0(6);
  t0 << 0.6863, 0.1660, -0.4, -0.4, -0.1528, 0.9926;
  const WrenchVector tau = cfg.normalised * t0;
  const AllocationResult r = alloc.allocate(tau);
  ThrusterVector expected(6);
  expected << 1.1438, 0.2767, -0.4, -0.4, -0.1528, 0.9926;
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(r.thrust(i), expected(i), 1e-4) << "thruster " << i + 1;
  EXPECT_NEAR(r.pinv_inf_norm, 1.1438, 1e-4);
  EXPECT_EQ(r.method_used, Method::kPseudoInverse);
  // tau is in the range of B_bar W: the pseudo-inverse meets it exactly.
  EXPECT_LT(r.unallocated.cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_TRUE(r.achieved.isApprox(tau, 1e-12));
}

TEST(PaperExample, HybridReallocatesWithinBounds) {
  const auto& cfg = paper_config();
  ThrusterVector t0(6);
  t0 << 0.6863, 0.1660, -0.4, -0.4, -0.1528, 0.9926;
  const WrenchVector tau = cfg.normalised * t0;
  for (Method m : {Method::kHybridExact, Method::kHybridQpso}) {
    Allocator alloc;
    alloc.configure(cfg.normalised, params_for(m));
    alloc.set_efficiency(paper_fault());
    const AllocationResult r = alloc.allocate(tau);
    EXPECT_TRUE(r.reallocated) << to_string(m);
    EXPECT_LE(r.thrust_inf_norm, 1.0 + 1e-12);
    EXPECT_NEAR(r.pinv_inf_norm, 1.1438, 1e-4);
#if HOV_HAVE_GLPK
    const EffectivenessMatrix be = cfg.normalised * paper_fault().asDiagonal();
    const double t_star = glpk_min_linf(be, tau);
    ASSERT_TRUE(std::isfinite(t_star));
    if (t_star <= 1.0) {
      EXPECT_LT(r.unallocated.cwiseAbs().maxCoeff(), 1e-9) << to_string(m);
      EXPECT_NEAR(r.thrust_inf_norm, t_star, m == Method::kHybridExact ? 1e-7 : 1e-3) << to_string(m);
    } else {
      EXPECT_NEAR(r.delivered_fraction, 1.0 / t_star, m == Method::kHybridExact ? 1e-6 : 1e-3);
    }
#endif
  }
}

TEST(PaperExample, RankDeficientDemandIsProjected) {
  // A demand outside range(B_bar) (pure yaw, which B_bar cannot produce alone): the allocator
  // meets the projection P tau and reports the rest as unallocated.
  const auto& cfg = paper_config();
  Allocator alloc;
  alloc.configure(cfg.normalised, params_for(Method::kExact));
  WrenchVector tau = WrenchVector::Zero(6);
  tau(5) = 0.2;
  const AllocationResult r = alloc.allocate(tau);
  const WrenchVector projected = cfg.normalised * (alloc.pseudo_inverse() * tau);
  EXPECT_GT((tau - projected).norm(), 1e-3);  // really outside the range
  EXPECT_TRUE(r.unallocated.isApprox(tau - r.achieved, 1e-14));
  EXPECT_LE(r.thrust_inf_norm, 1.0);
  EXPECT_LT((r.achieved - r.delivered_fraction * projected).cwiseAbs().maxCoeff(), 1e-12);
  // The unallocated part is at least the component orthogonal to the range.
  EXPECT_GE(r.unallocated.norm(), (tau - projected).norm() - 1e-12);
}

// ---------------------------------------------------------------- random reachable demands

struct Case {
  ThrusterVector w;
  WrenchVector tau;
};

Case random_case(Random& rng, double thrust_bound) {
  const auto& cfg = default_config();
  Case c;
  c.w.resize(6);
  for (int i = 0; i < 6; ++i) c.w(i) = rng.uniform(0.3, 1.0);
  ThrusterVector t(6);
  for (int i = 0; i < 6; ++i) t(i) = rng.uniform(-thrust_bound, thrust_bound);
  c.tau = cfg.normalised * c.w.asDiagonal() * t;
  return c;
}

TEST(RandomDemands, ExactMatchesGlpkAndQpsoMatchesExact) {
  const auto& cfg = default_config();
  Allocator exact, qpso;
  exact.configure(cfg.normalised, params_for(Method::kExact));
  qpso.configure(cfg.normalised, params_for(Method::kQpso));
  Random rng(20240601);
  double worst_glpk = 0.0, worst_qpso = 0.0, worst_wrench = 0.0;
  int cases = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    const Case c = random_case(rng, 0.999);
    exact.set_efficiency(c.w);
    qpso.set_efficiency(c.w);
    const AllocationResult re = exact.allocate(c.tau);
    const AllocationResult rq = qpso.allocate(c.tau);
    ASSERT_TRUE(re.reallocated);
    ASSERT_EQ(re.method_used, Method::kExact);
    ASSERT_EQ(rq.method_used, Method::kQpso);
    // Reachable by construction: no scaling, wrench met.
    EXPECT_LT(re.thrust_inf_norm, 1.0);
    EXPECT_DOUBLE_EQ(re.delivered_fraction, 1.0);
    const double we = (re.achieved - c.tau).cwiseAbs().maxCoeff();
    const double wq = (rq.achieved - c.tau).cwiseAbs().maxCoeff();
    EXPECT_LT(we, 1e-6) << "trial " << trial;
    EXPECT_LT(wq, 1e-6) << "trial " << trial;
    worst_wrench = std::max({worst_wrench, we, wq});
    // QPSO can only be worse than the LP optimum, and by little.
    EXPECT_GE(rq.thrust_inf_norm, re.thrust_inf_norm - 1e-9) << "trial " << trial;
    EXPECT_LT(rq.thrust_inf_norm - re.thrust_inf_norm, 1e-3) << "trial " << trial;
    worst_qpso = std::max(worst_qpso, rq.thrust_inf_norm - re.thrust_inf_norm);
    EXPECT_LE(re.thrust_inf_norm, re.pinv_inf_norm + 1e-12);
#if HOV_HAVE_GLPK
    const EffectivenessMatrix be = cfg.normalised * c.w.asDiagonal();
    const double t_glpk = glpk_min_linf(be, c.tau);
    ASSERT_TRUE(std::isfinite(t_glpk)) << "trial " << trial;
    EXPECT_NEAR(re.thrust_inf_norm, t_glpk, 1e-7) << "trial " << trial;
    worst_glpk = std::max(worst_glpk, std::abs(re.thrust_inf_norm - t_glpk));
#endif
    ++cases;
  }
  EXPECT_EQ(cases, 1000);
  EXPECT_EQ(exact.solver_fallbacks(), 0);
  std::printf("[ info     ] worst |exact - glpk| = %.3g, worst qpso - exact = %.3g, worst wrench error = %.3g\n",
              worst_glpk, worst_qpso, worst_wrench);
}

// ---------------------------------------------------------------- unreachable demands

TEST(UnreachableDemands, AllBoundedMethodsStayWithinLimits) {
  const auto& cfg = default_config();
  Random rng(77);
  Allocator alloc[std::size(kAllMethods)];
  for (std::size_t k = 0; k < std::size(kAllMethods); ++k) alloc[k].configure(cfg.normalised, params_for(kAllMethods[k]));
  Allocator probe;
  probe.configure(cfg.normalised, params_for(Method::kExact));
  double worst_alpha = 0.0;
  for (int trial = 0; trial < 300; ++trial) {
    Case c = random_case(rng, 1.0);
    // Scale the demand beyond what any allocation can deliver: to an optimum t* in [1.2, 20].
    probe.set_efficiency(c.w);
    const double t_star = probe.allocate(c.tau).thrust_inf_norm;  // <= 1: reachable as built
    ASSERT_GT(t_star, 0.0);
    c.tau *= rng.uniform(1.2, 20.0) / t_star;
    for (std::size_t k = 0; k < std::size(kAllMethods); ++k) {
      const Method m = kAllMethods[k];
      alloc[k].set_efficiency(c.w);
      const AllocationResult r = alloc[k].allocate(c.tau);
      ASSERT_TRUE(r.thrust.allFinite());
      if (m != Method::kPseudoInverse) {
        EXPECT_LE(r.thrust_inf_norm, 1.0) << to_string(m) << " trial " << trial;
        EXPECT_GT(r.unallocated.norm(), 1e-6) << to_string(m);
      }
      EXPECT_TRUE(r.unallocated.isApprox(c.tau - r.achieved, 1e-14)) << to_string(m);
      EXPECT_TRUE(r.achieved.isApprox(cfg.normalised * c.w.asDiagonal() * r.thrust, 1e-14));
      if (m == Method::kExact || m == Method::kHybridExact || m == Method::kPseudoInverseScale ||
          m == Method::kQpso || m == Method::kHybridQpso) {
        // Direction kept: achieved = alpha tau.
        EXPECT_LT((r.achieved - r.delivered_fraction * c.tau).cwiseAbs().maxCoeff(), 1e-12) << to_string(m);
      }
#if HOV_HAVE_GLPK
      if (m == Method::kExact) {
        const EffectivenessMatrix be = cfg.normalised * c.w.asDiagonal();
        const double alpha = glpk_max_alpha(be, c.tau);
        ASSERT_TRUE(std::isfinite(alpha));
        EXPECT_NEAR(r.delivered_fraction, alpha, 1e-6) << "trial " << trial;
        worst_alpha = std::max(worst_alpha, std::abs(r.delivered_fraction - alpha));
      }
#endif
    }
  }
  std::printf("[ info     ] worst |alpha_exact - alpha_glpk| = %.3g\n", worst_alpha);
}

TEST(UnreachableDemands, ReallocationDeliversMoreThanScaling) {
  // The direction-keeping alternatives ordered: scaling <= QPSO <= exact LP (the LP is optimal).
  const auto& cfg = default_config();
  Allocator scale, qpso, exact;
  scale.configure(cfg.normalised, params_for(Method::kPseudoInverseScale));
  qpso.configure(cfg.normalised, params_for(Method::kQpso));
  exact.configure(cfg.normalised, params_for(Method::kExact));
  Random rng(5);
  for (int trial = 0; trial < 200; ++trial) {
    Case c = random_case(rng, 1.0);
    c.tau *= 3.0;
    for (Allocator* a : {&scale, &qpso, &exact}) a->set_efficiency(c.w);
    const double as = scale.allocate(c.tau).delivered_fraction;
    const double aq = qpso.allocate(c.tau).delivered_fraction;
    const double ae = exact.allocate(c.tau).delivered_fraction;
    EXPECT_LE(as, aq + 1e-12);
    EXPECT_LE(aq, ae + 1e-9);
    EXPECT_GT(aq, ae * (1.0 - 1e-3));
  }
}

// ---------------------------------------------------------------- the classical fallbacks and hybrid

// A saturating demand for the reference geometry under the paper's fault: surge 0.55 plus yaw
// 0.3 puts the pseudo-inverse's main thrusters over 1, while moving the yaw to the tunnels fits.
WrenchVector saturating_demand() {
  WrenchVector tau(4);
  tau << 0.55, 0.1, 0.2, 0.3;
  return tau;
}

TEST(Fallbacks, TruncationAndScaling) {
  const auto& cfg = reference_config();
  Allocator raw, trunc, scale;
  raw.configure(cfg.normalised, params_for(Method::kPseudoInverse));
  trunc.configure(cfg.normalised, params_for(Method::kPseudoInverseTruncate));
  scale.configure(cfg.normalised, params_for(Method::kPseudoInverseScale));
  for (Allocator* a : {&raw, &trunc, &scale}) a->set_efficiency(paper_fault());
  const WrenchVector tau = saturating_demand();
  const AllocationResult rr = raw.allocate(tau);
  const AllocationResult rt = trunc.allocate(tau);
  const AllocationResult rs = scale.allocate(tau);
  ASSERT_GT(rr.thrust_inf_norm, 1.0);
  EXPECT_LT(rr.unallocated.cwiseAbs().maxCoeff(), 1e-12);  // raw: meets the wrench, ignores limits
  for (int i = 0; i < 6; ++i) {
    EXPECT_DOUBLE_EQ(rt.thrust(i), std::clamp(rr.thrust(i), -1.0, 1.0));
    EXPECT_DOUBLE_EQ(rs.thrust(i), rr.thrust(i) / rr.thrust_inf_norm);
  }
  EXPECT_DOUBLE_EQ(rs.delivered_fraction, 1.0 / rr.pinv_inf_norm);
  EXPECT_DOUBLE_EQ(rs.thrust_inf_norm, 1.0);
  EXPECT_GT(rt.unallocated.norm(), 1e-6);
  EXPECT_LT(rt.delivered_fraction, 1.0);
}

TEST(Hybrid, UsesPseudoInverseWithinBoundsAndReallocatesOtherwise) {
  const auto& cfg = reference_config();
  for (Method m : {Method::kHybridQpso, Method::kHybridExact}) {
    Allocator hybrid, raw;
    hybrid.configure(cfg.normalised, params_for(m));
    raw.configure(cfg.normalised, params_for(Method::kPseudoInverse));
    hybrid.set_efficiency(paper_fault());
    raw.set_efficiency(paper_fault());
    // Small demand: the pseudo-inverse is within bounds and used as is.
    WrenchVector small(4);
    small << 0.2, -0.1, 0.1, 0.05;
    const AllocationResult a = hybrid.allocate(small);
    EXPECT_FALSE(a.reallocated);
    EXPECT_EQ(a.method_used, Method::kPseudoInverse);
    EXPECT_LE(a.pinv_inf_norm, 1.0);
    EXPECT_EQ(a.thrust, raw.allocate(small).thrust);
    // Saturating demand: re-allocated within bounds, wrench still met exactly.
    const AllocationResult b = hybrid.allocate(saturating_demand());
    EXPECT_TRUE(b.reallocated);
    EXPECT_EQ(b.method_used, m == Method::kHybridQpso ? Method::kQpso : Method::kExact);
    EXPECT_GT(b.pinv_inf_norm, 1.0);
    EXPECT_LE(b.thrust_inf_norm, 1.0);
    EXPECT_DOUBLE_EQ(b.delivered_fraction, 1.0);
    EXPECT_LT(b.unallocated.cwiseAbs().maxCoeff(), 1e-9);
    // The surge split can only come from the two mains: T1 + T2 = 0.55 / (0.5 * 0.6).
    EXPECT_NEAR(b.thrust(0) + b.thrust(1), 0.55 / 0.3, 1e-9);
    // By hand (B_bar rows: X = [.5 .5 0 0 0 0], Y = [0 0 0 0 .5 .5], Z = [0 0 .5 .5 0 0],
    // N = [3000 -3000 0 0 5250 -5250] / 16500): t* = 0.55 / 0.6 forces T1 = T2 = t*, so the yaw comes from the tunnels alone:
    // T5 + T6 = 0.1 / 0.5, T5 - T6 = 0.3 / (5250 / 16500); the tie-break splits heave evenly.
    ThrusterVector hand(6);
    hand << 0.55 / 0.6, 0.55 / 0.6, 0.2, 0.2, 0.5 * (0.2 + 0.3 * 16500.0 / 5250.0),
        0.5 * (0.2 - 0.3 * 16500.0 / 5250.0);
    const double tol = m == Method::kHybridExact ? 1e-9 : 1e-3;
    for (int i = 0; i < 6; ++i) EXPECT_NEAR(b.thrust(i), hand(i), tol) << to_string(m) << " thruster " << i + 1;
  }
}

TEST(DefaultFile, PaperFaultSaturatesThePseudoInverseButRedistributionFits) {
  // NOTES item 6: after the paper's fault the weighted pseudo-inverse must saturate somewhere
  // while a redistribution among the healthy thrusters stays within [-1, 1]. Search reachable
  // demands B_e T (|T_i| < 0.95) for one with ||T_p||_inf > 1.02: its re-allocation then fits
  // with margin. Independent of the tuned max thrusts.
  const auto& cfg = default_config();
  Allocator raw, exact;
  raw.configure(cfg.normalised, params_for(Method::kPseudoInverse));
  exact.configure(cfg.normalised, params_for(Method::kHybridExact));
  raw.set_efficiency(paper_fault());
  exact.set_efficiency(paper_fault());
  Random rng(2);
  int found = 0;
  for (int trial = 0; trial < 20000 && found < 20; ++trial) {
    ThrusterVector t(6);
    for (int i = 0; i < 6; ++i) t(i) = rng.uniform(-0.95, 0.95);
    const WrenchVector tau = cfg.normalised * paper_fault().asDiagonal() * t;
    const AllocationResult rp = raw.allocate(tau);
    if (rp.thrust_inf_norm <= 1.02) continue;
    ++found;
    const AllocationResult re = exact.allocate(tau);
    EXPECT_TRUE(re.reallocated);
    EXPECT_LE(re.thrust_inf_norm, 0.95);
    EXPECT_LT(re.unallocated.cwiseAbs().maxCoeff(), 1e-9);
  }
  EXPECT_GT(found, 0) << "no demand saturates the pseudo-inverse under the paper's fault";
}

// ---------------------------------------------------------------- tie-break (least 2-norm)

TEST(TieBreak, VerticalsStayBalanced) {
  // Heave has a redundant direction in the 4-DOF model (the fore/aft pitch couple). Without the
  // tie-break the LP returns a vertex that loads the two verticals unevenly whenever another
  // thruster sets the maximum. With it, min ||T||_2 subject to w3 T3 + w4 T4 = const gives
  // T3 / T4 = w3 / w4 while neither vertical is at the cap, and T3 = T4 always when w3 = w4
  // (the paper's fault), i.e. no pitch couple.
  const auto& cfg = default_config();
  AllocatorParams vertex_params = params_for(Method::kExact);
  vertex_params.min_norm_tie_break = false;
  Allocator vertex, exact, qpso;
  vertex.configure(cfg.normalised, vertex_params);
  exact.configure(cfg.normalised, params_for(Method::kExact));
  qpso.configure(cfg.normalised, params_for(Method::kQpso));
  Random rng(11);
  double worst_vertex = 0.0;
  for (int trial = 0; trial < 300; ++trial) {
    Case c = random_case(rng, 0.999);
    const bool paper_w = trial % 2 == 0;
    if (paper_w) {
      ThrusterVector t(6);
      for (int i = 0; i < 6; ++i) t(i) = rng.uniform(-0.999, 0.999);
      c.w = paper_fault();
      c.tau = cfg.normalised * c.w.asDiagonal() * t;
      if (trial % 4 == 0) c.tau *= 2.0;  // some unreachable
    }
    for (Allocator* a : {&vertex, &exact, &qpso}) a->set_efficiency(c.w);
    const AllocationResult rv = vertex.allocate(c.tau);
    const AllocationResult re = exact.allocate(c.tau);
    const AllocationResult rq = qpso.allocate(c.tau);
    for (const AllocationResult* r : {&re, &rq}) {
      const double cap = r->thrust_inf_norm;
      if (paper_w) {
        EXPECT_NEAR(r->thrust(2), r->thrust(3), 1e-9) << "trial " << trial;
      } else if (std::abs(r->thrust(2)) < cap - 1e-9 && std::abs(r->thrust(3)) < cap - 1e-9) {
        EXPECT_NEAR(r->thrust(2) * c.w(3), r->thrust(3) * c.w(2), 1e-9) << "trial " << trial;
      }
    }
    EXPECT_NEAR(re.thrust_inf_norm, rv.thrust_inf_norm, 1e-12);  // the same optimum ...
    EXPECT_LE(re.thrust.squaredNorm(), rv.thrust.squaredNorm() + 1e-12);  // ... of least norm
    EXPECT_LT((re.achieved - rv.achieved).cwiseAbs().maxCoeff(), 1e-12);
    if (paper_w) worst_vertex = std::max(worst_vertex, std::abs(rv.thrust(2) - rv.thrust(3)));
  }
  EXPECT_GT(worst_vertex, 0.1);  // the problem the tie-break exists for
}

/// Eight-thruster vectored layout (four 45-degree horizontals, four verticals): null space of
/// dimension 4 in the rows X Y Z N, a harder test for the LP and the tie-break.
const ThrusterConfiguration& vectored8() {
  static const ThrusterConfiguration cfg = [] {
    const double s = std::sqrt(0.5);
    std::vector<Thruster> t = {
        {"hfp", Vec3(3, -1, 0), Vec3(s, s, 0), 1000},  {"hfs", Vec3(3, 1, 0), Vec3(s, -s, 0), 1000},
        {"hap", Vec3(-3, -1, 0), Vec3(s, -s, 0), 1000}, {"has", Vec3(-3, 1, 0), Vec3(s, s, 0), 1000},
        {"vfp", Vec3(2, -1, 0), Vec3(0, 0, 1), 800},   {"vfs", Vec3(2, 1, 0), Vec3(0, 0, 1), 800},
        {"vap", Vec3(-2, -1, 0), Vec3(0, 0, 1), 800},  {"vas", Vec3(-2, 1, 0), Vec3(0, 0, 1), 800},
    };
    return ThrusterConfiguration::from_geometry("vectored8", t);
  }();
  return cfg;
}

/// Independent oracle for the tie-break: min ||T||_2 s.t. B_e T = tau, |T_i| <= cap, T_i = 0 for
/// failed thrusters, by enumerating every pattern (free, +cap, -cap) per thruster: at the optimum
/// the free thrusters are the least-norm solution of the remaining equality (KKT).
ThrusterVector brute_force_min_norm(const EffectivenessMatrix& be, const ThrusterVector& w, const WrenchVector& tau,
                                    double cap) {
  const int n = static_cast<int>(be.cols());
  std::vector<int> active;
  for (int i = 0; i < n; ++i) {
    if (w(i) > kFailedEfficiency) active.push_back(i);
  }
  const int na = static_cast<int>(active.size());
  int patterns = 1;
  for (int i = 0; i < na; ++i) patterns *= 3;
  ThrusterVector best = ThrusterVector::Constant(n, std::numeric_limits<double>::quiet_NaN());
  double best_norm = std::numeric_limits<double>::infinity();
  for (int code = 0; code < patterns; ++code) {
    ThrusterVector t = ThrusterVector::Zero(n);
    std::vector<int> free_cols;
    int c = code;
    for (int a = 0; a < na; ++a, c /= 3) {
      const int state = c % 3;
      if (state == 0) free_cols.push_back(active[static_cast<std::size_t>(a)]);
      else t(active[static_cast<std::size_t>(a)]) = state == 1 ? cap : -cap;
    }
    const Eigen::VectorXd rhs = Eigen::VectorXd(tau) - Eigen::MatrixXd(be) * Eigen::VectorXd(t);
    if (!free_cols.empty()) {
      Eigen::MatrixXd bf(be.rows(), static_cast<Eigen::Index>(free_cols.size()));
      for (std::size_t j = 0; j < free_cols.size(); ++j) bf.col(static_cast<Eigen::Index>(j)) = be.col(free_cols[j]);
      const Eigen::VectorXd tf = bf.completeOrthogonalDecomposition().solve(rhs);  // least-norm
      for (std::size_t j = 0; j < free_cols.size(); ++j) t(free_cols[j]) = tf(static_cast<Eigen::Index>(j));
    }
    if ((Eigen::MatrixXd(be) * Eigen::VectorXd(t) - Eigen::VectorXd(tau)).cwiseAbs().maxCoeff() > 1e-9) continue;
    if (t.cwiseAbs().maxCoeff() > cap + 1e-9) continue;
    if (t.squaredNorm() < best_norm) {
      best_norm = t.squaredNorm();
      best = t;
    }
  }
  return best;
}

TEST(TieBreak, MatchesBruteForceLeastNorm) {
  for (const ThrusterConfiguration* cfg : {&default_config(), &vectored8()}) {
    const int n = cfg->size();
    Allocator exact;
    exact.configure(cfg->normalised, params_for(Method::kExact));
    Random rng(123);
    double worst = 0.0;
    for (int trial = 0; trial < 60; ++trial) {
      ThrusterVector w(n), t(n);
      for (int i = 0; i < n; ++i) {
        w(i) = rng.uniform(0.3, 1.0);
        t(i) = rng.uniform(-0.999, 0.999);
      }
      if (trial % 3 == 0) w(trial % n) = 0.0;
      const WrenchVector tau = cfg->normalised * w.asDiagonal() * t;
      exact.set_efficiency(w);
      const AllocationResult r = exact.allocate(tau);
      const EffectivenessMatrix be = cfg->normalised * w.asDiagonal();
      const ThrusterVector oracle = brute_force_min_norm(be, w, tau, r.thrust_inf_norm);
      ASSERT_TRUE(oracle.allFinite()) << cfg->name << " trial " << trial;
      EXPECT_LT((r.thrust - oracle).cwiseAbs().maxCoeff(), 1e-7) << cfg->name << " trial " << trial;
      worst = std::max(worst, (r.thrust - oracle).cwiseAbs().maxCoeff());
    }
    std::printf("[ info     ] %s: worst |T - brute-force least norm| = %.3g\n", cfg->name.c_str(), worst);
  }
}

TEST(RandomDemands, VectoredEightThrustersExactMatchesGlpk) {
  const auto& cfg = vectored8();
  Allocator exact, qpso;
  exact.configure(cfg.normalised, params_for(Method::kExact));
  qpso.configure(cfg.normalised, params_for(Method::kQpso));
  EXPECT_EQ(exact.null_space_dim(), 4);
  Random rng(8);
  double worst_qpso = 0.0;
  for (int trial = 0; trial < 500; ++trial) {
    ThrusterVector w(8), t(8);
    for (int i = 0; i < 8; ++i) {
      w(i) = rng.uniform(0.3, 1.0);
      t(i) = rng.uniform(-1.0, 1.0);
    }
    if (trial % 4 == 0) w(trial % 8) = 0.0;
    WrenchVector tau = cfg.normalised * w.asDiagonal() * t;
    if (trial % 2) tau *= 2.5;  // half of them unreachable
    exact.set_efficiency(w);
    qpso.set_efficiency(w);
    const AllocationResult re = exact.allocate(tau);
    const AllocationResult rq = qpso.allocate(tau);
    EXPECT_LE(re.thrust_inf_norm, 1.0);
    EXPECT_LE(rq.thrust_inf_norm, 1.0);
    worst_qpso = std::max(worst_qpso, re.delivered_fraction - rq.delivered_fraction);
#if HOV_HAVE_GLPK
    const EffectivenessMatrix be = cfg.normalised * w.asDiagonal();
    const double t_glpk = glpk_min_linf(be, tau);
    ASSERT_TRUE(std::isfinite(t_glpk));
    if (t_glpk <= 1.0) {
      EXPECT_NEAR(re.thrust_inf_norm, t_glpk, 1e-7) << "trial " << trial;
      EXPECT_LT((re.achieved - tau).cwiseAbs().maxCoeff(), 1e-9);
    } else {
      EXPECT_NEAR(re.delivered_fraction, glpk_max_alpha(be, tau), 1e-6) << "trial " << trial;
    }
#endif
  }
  EXPECT_EQ(exact.solver_fallbacks(), 0);
  std::printf("[ info     ] vectored8: worst alpha_exact - alpha_qpso = %.3g\n", worst_qpso);
}

// ---------------------------------------------------------------- complete loss (paper 3.2)

TEST(ThrusterLoss, FailedThrusterGetsZeroAndTheRestCompensates) {
  const auto& cfg = default_config();
  for (int lost = 0; lost < 6; ++lost) {
    ThrusterVector w = ThrusterVector::Ones(6);
    w(lost) = 0.0;
    for (Method m : kAllMethods) {
      Allocator alloc;
      alloc.configure(cfg.normalised, params_for(m));
      alloc.set_efficiency(w);
      EXPECT_EQ(alloc.rank(), 4);
      EXPECT_EQ(alloc.null_space_dim(), 1);
      WrenchVector tau(4);
      tau << 0.2, 0.1, -0.15, 0.05;
      const AllocationResult r = alloc.allocate(tau);
      EXPECT_EQ(r.thrust(lost), 0.0) << to_string(m) << " lost " << lost + 1;
      EXPECT_LE(r.thrust_inf_norm, 1.0) << to_string(m) << " lost " << lost + 1;
      EXPECT_LT(r.unallocated.cwiseAbs().maxCoeff(), 1e-9) << to_string(m) << " lost " << lost + 1;
#if HOV_HAVE_GLPK
      if (m == Method::kExact) {
        const double t = glpk_min_linf(cfg.normalised * w.asDiagonal(), tau);
        EXPECT_NEAR(r.thrust_inf_norm, t, 1e-7);
      }
#endif
    }
  }
}

TEST(ThrusterLoss, PaperMatrixWithAColumnDeleted) {
  // Paper 3.2: a completely failed thruster's column is deleted (B_bar becomes 6 x 5). Here:
  // w_1 = 0 keeps the 6 x 6 shape and gives T_1 = 0; the remaining columns have rank 4.
  const auto& cfg = paper_config();
  ThrusterVector w = ThrusterVector::Ones(6);
  w(0) = 0.0;
  const EffectivenessMatrix be = cfg.normalised * w.asDiagonal();
  Random rng(31);
  for (Method m : {Method::kExact, Method::kQpso, Method::kHybridExact}) {
    Allocator alloc;
    alloc.configure(cfg.normalised, params_for(m));
    alloc.set_efficiency(w);
    EXPECT_EQ(alloc.rank(), 4);
    EXPECT_EQ(alloc.null_space_dim(), 1);  // columns 3 and 4 are equal
    for (int trial = 0; trial < 50; ++trial) {
      ThrusterVector t(6);
      for (int i = 0; i < 6; ++i) t(i) = rng.uniform(-0.9, 0.9);
      const WrenchVector tau = be * t;
      const AllocationResult r = alloc.allocate(tau);
      EXPECT_EQ(r.thrust(0), 0.0);
      EXPECT_LE(r.thrust_inf_norm, 1.0);
      EXPECT_LT(r.unallocated.cwiseAbs().maxCoeff(), 1e-9);
#if HOV_HAVE_GLPK
      if (m == Method::kExact) {
        EXPECT_NEAR(r.thrust_inf_norm, glpk_min_linf(be, tau), 1e-7);
      }
#endif
    }
  }
}

TEST(ThrusterLoss, AllFailedGivesZeroThrust) {
  Allocator alloc;
  alloc.configure(default_config().normalised, params_for(Method::kHybridExact));
  alloc.set_efficiency(ThrusterVector::Zero(6));
  const AllocationResult r = alloc.allocate(saturating_demand());
  EXPECT_TRUE(r.thrust.isZero(0.0));
  EXPECT_EQ(r.unallocated, saturating_demand());
}

// ---------------------------------------------------------------- robustness

TEST(Robustness, NonFiniteAndWrongSizeDemands) {
  Allocator alloc;
  alloc.configure(default_config().normalised, params_for(Method::kHybridQpso));
  WrenchVector tau = saturating_demand();
  tau(2) = std::numeric_limits<double>::quiet_NaN();
  AllocationResult r = alloc.allocate(tau);
  EXPECT_TRUE(r.thrust.isZero(0.0));
  EXPECT_EQ(r.thrust.size(), 6);
  EXPECT_DOUBLE_EQ(r.unallocated(0), tau(0));
  EXPECT_TRUE(std::isnan(r.unallocated(2)));
  EXPECT_DOUBLE_EQ(r.delivered_fraction, 0.0);
  tau(2) = std::numeric_limits<double>::infinity();
  r = alloc.allocate(tau);
  EXPECT_TRUE(r.thrust.isZero(0.0));
  EXPECT_TRUE(std::isinf(r.unallocated(2)));
  r = alloc.allocate(WrenchVector::Ones(6));
  EXPECT_TRUE(r.thrust.isZero(0.0));
  EXPECT_EQ(r.unallocated.size(), 4);
  EXPECT_EQ(alloc.invalid_inputs(), 3);
}

TEST(Robustness, InvalidEfficienciesAreClampedAndCounted) {
  Allocator alloc;
  alloc.configure(default_config().normalised, params_for(Method::kExact));
  ThrusterVector w(6);
  w << std::numeric_limits<double>::quiet_NaN(), 1.5, -0.2, 1, 1, 1;
  alloc.set_efficiency(w);
  EXPECT_EQ(alloc.efficiency()(0), 0.0);
  EXPECT_EQ(alloc.efficiency()(1), 1.0);
  EXPECT_EQ(alloc.efficiency()(2), 0.0);
  EXPECT_EQ(alloc.invalid_inputs(), 3);
  alloc.set_efficiency(ThrusterVector::Ones(5));  // wrong size: ignored
  EXPECT_EQ(alloc.invalid_inputs(), 4);
  EXPECT_EQ(alloc.efficiency()(0), 0.0);
  const AllocationResult r = alloc.allocate(saturating_demand());
  EXPECT_EQ(r.thrust(0), 0.0);
  EXPECT_EQ(r.thrust(2), 0.0);
  EXPECT_LE(r.thrust_inf_norm, 1.0);
}

TEST(Robustness, ConfigureRejectsBadInput) {
  Allocator alloc;
  EXPECT_THROW(alloc.configure(EffectivenessMatrix(0, 3), {}), std::invalid_argument);
  EffectivenessMatrix b = default_config().normalised;
  b(0, 0) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(alloc.configure(b, {}), std::invalid_argument);
  AllocatorParams p;
  p.qpso_population = 0;
  EXPECT_THROW(alloc.configure(default_config().normalised, p), std::invalid_argument);
  // Not configured: allocate() still returns (empty) and does not throw.
  Allocator fresh;
  const AllocationResult r = fresh.allocate(WrenchVector::Ones(4));
  EXPECT_EQ(r.thrust.size(), 0);
}

TEST(RealTime, NoHeapAllocationAfterConfigure) {
  const auto& cfg = default_config();
  Allocator alloc[std::size(kAllMethods)];
  for (std::size_t k = 0; k < std::size(kAllMethods); ++k) alloc[k].configure(cfg.normalised, params_for(kAllMethods[k]));
  // The least-error policy (issue 31) with weights, with and without regularisation.
  WrenchVector weights(4);
  weights << 4.0, 1.0, 0.25, 2.0;
  const Method reallocating[] = {Method::kHybridExact, Method::kHybridQpso, Method::kExact, Method::kQpso};
  Allocator least[std::size(reallocating)];
  for (std::size_t k = 0; k < std::size(reallocating); ++k) {
    least[k].configure(cfg.normalised, least_error_params(reallocating[k], weights, k % 2 ? 1e-6 : 0.0));
  }
  Allocator paper;
  paper.configure(paper_config().normalised, params_for(Method::kHybridExact));
  Random rng(3);
  std::vector<Case> cases;
  for (int i = 0; i < 50; ++i) {
    Case c = random_case(rng, 1.0);
    if (i % 2) c.tau *= 3.0;
    if (i % 7 == 0) c.w(i % 6) = 0.0;
    if (i % 9 == 0) c.w(0) = c.w(1) = 0.0;
    cases.push_back(c);
  }
  const WrenchVector paper_tau = WrenchVector::Constant(6, 0.3);
  double sink = 0.0;
  int beyond = 0;
  std::size_t count = 0;
  {
    test::AllocationScope scope;
    for (const Case& c : cases) {
      for (auto& a : alloc) {
        a.set_efficiency(c.w);
        const AllocationResult r = a.allocate(c.tau);
        sink += r.thrust_inf_norm;
      }
      for (auto& a : least) {
        a.set_efficiency(c.w);
        const AllocationResult r = a.allocate(c.tau);
        sink += r.thrust_inf_norm + a.axis_capacity().sum();
        beyond += r.beyond_capacity ? 1 : 0;
      }
      paper.set_efficiency(paper_fault());
      sink += paper.allocate(paper_tau).thrust_inf_norm;
    }
    count = scope.count();
  }
  EXPECT_EQ(count, 0u);
  EXPECT_GT(beyond, 60);  // the least-error solve ran
  EXPECT_TRUE(std::isfinite(sink));
}

TEST(Determinism, SameSeedGivesBitIdenticalResults) {
  const auto& cfg = default_config();
  Allocator a, b, c;
  a.configure(cfg.normalised, params_for(Method::kQpso, 42));
  b.configure(cfg.normalised, params_for(Method::kQpso, 42));
  c.configure(cfg.normalised, params_for(Method::kQpso, 43));
  Random rng(9);
  bool any_difference = false;
  for (int trial = 0; trial < 100; ++trial) {
    Case k = random_case(rng, 1.0);
    k.tau *= 1.5;
    a.set_efficiency(k.w);
    b.set_efficiency(k.w);
    c.set_efficiency(k.w);
    const AllocationResult ra = a.allocate(k.tau);
    const AllocationResult ra2 = a.allocate(k.tau);  // repeat: the same (reseeded per call)
    const AllocationResult rb = b.allocate(k.tau);
    const AllocationResult rc = c.allocate(k.tau);
    ASSERT_EQ(std::memcmp(ra.thrust.data(), rb.thrust.data(), sizeof(double) * 6), 0) << "trial " << trial;
    ASSERT_EQ(std::memcmp(ra.thrust.data(), ra2.thrust.data(), sizeof(double) * 6), 0) << "trial " << trial;
    if (std::memcmp(ra.thrust.data(), rc.thrust.data(), sizeof(double) * 6) != 0) any_difference = true;
  }
  EXPECT_TRUE(any_difference);  // the seed matters
}

// ---------------------------------------------------------------- beyond capacity: least error

/// E(T) = (B_e T - tau)' Q (B_e T - tau), Q = diag(q).
double weighted_error(const EffectivenessMatrix& be, const WrenchVector& q, const WrenchVector& tau,
                      const ThrusterVector& t) {
  const WrenchVector e = be * t - tau;
  return e.cwiseProduct(q).dot(e);
}

/// Independent oracle for the least-error allocation: every pattern (free, +1, -1) of the active
/// thrusters; the free ones solve the regularised least squares of the rest in long double by a
/// complete orthogonal decomposition of [Q^(1/2) B_F; sqrt(eps) I] (least-norm for eps = 0). Each
/// feasible candidate is a feasible point and the optimum is its own pattern's candidate, so the
/// feasible candidate of least J = E + eps ||T||^2 is optimal.
ThrusterVector least_error_oracle(const EffectivenessMatrix& be, const ThrusterVector& w, const WrenchVector& q,
                                  const WrenchVector& tau, double eps) {
  using Mat = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
  using Vec = Eigen::Matrix<long double, Eigen::Dynamic, 1>;
  const int m = static_cast<int>(be.rows());
  const int n = static_cast<int>(be.cols());
  std::vector<int> active;
  for (int i = 0; i < n; ++i) {
    if (w(i) > kFailedEfficiency) active.push_back(i);
  }
  Mat g(m, n);
  Vec h(m);
  for (int d = 0; d < m; ++d) {
    const long double sq = std::sqrt(static_cast<long double>(q(d)));
    h(d) = sq * tau(d);
    for (int i = 0; i < n; ++i) g(d, i) = sq * be(d, i);
  }
  const int na = static_cast<int>(active.size());
  int patterns = 1;
  for (int a = 0; a < na; ++a) patterns *= 3;
  ThrusterVector best = ThrusterVector::Constant(n, std::numeric_limits<double>::quiet_NaN());
  long double best_j = std::numeric_limits<long double>::infinity();
  const int extra_rows = eps > 0.0 ? 1 : 0;
  for (int code = 0; code < patterns; ++code) {
    Vec x = Vec::Zero(n);
    std::vector<int> free_cols;
    int c = code;
    for (int a = 0; a < na; ++a, c /= 3) {
      const int i = active[static_cast<std::size_t>(a)];
      if (c % 3 == 0) free_cols.push_back(i);
      else x(i) = c % 3 == 1 ? 1.0L : -1.0L;
    }
    const int nf = static_cast<int>(free_cols.size());
    if (nf > 0) {
      Mat a(m + extra_rows * nf, nf);
      a.setZero();
      Vec rhs = Vec::Zero(m + extra_rows * nf);
      rhs.head(m) = h - g * x;
      for (int f = 0; f < nf; ++f) {
        a.col(f).head(m) = g.col(free_cols[static_cast<std::size_t>(f)]);
        if (extra_rows) a(m + f, f) = std::sqrt(static_cast<long double>(eps));
      }
      const Vec xf = a.completeOrthogonalDecomposition().solve(rhs);
      for (int f = 0; f < nf; ++f) x(free_cols[static_cast<std::size_t>(f)]) = xf(f);
    }
    if (x.cwiseAbs().maxCoeff() > 1.0L + 1e-12L) continue;
    const long double j = (g * x - h).squaredNorm() + static_cast<long double>(eps) * x.squaredNorm();
    if (j < best_j) {
      best_j = j;
      for (int i = 0; i < n; ++i) best(i) = static_cast<double>(std::clamp(x(i), -1.0L, 1.0L));
    }
  }
  return best;
}

/// The fault cases of issue 31: healthy, the paper's fault, each single thruster lost, both mains
/// (thrusters 1 and 2) lost.
std::vector<std::pair<std::string, ThrusterVector>> fault_cases() {
  std::vector<std::pair<std::string, ThrusterVector>> cases;
  cases.emplace_back("healthy", ThrusterVector::Ones(6));
  cases.emplace_back("paper fault", paper_fault());
  for (int lost = 0; lost < 6; ++lost) {
    ThrusterVector w = ThrusterVector::Ones(6);
    w(lost) = 0.0;
    cases.emplace_back("thruster " + std::to_string(lost + 1) + " lost", w);
  }
  ThrusterVector mains = ThrusterVector::Ones(6);
  mains(0) = mains(1) = 0.0;
  cases.emplace_back("both mains lost", mains);
  return cases;
}

/// A random demand beyond capacity: a random direction in all four rows (for both mains lost it
/// has a surge part no thruster makes) scaled so that t* of P tau is in [1.05, 4]. probe: kExact,
/// kScale, already told w. Returns false when P tau = 0.
bool beyond_capacity_demand(Random& rng, Allocator& probe, WrenchVector& tau) {
  tau.resize(4);
  for (int d = 0; d < 4; ++d) tau(d) = rng.uniform(-1.0, 1.0);
  const AllocationResult r = probe.allocate(tau);
  const double t_star = r.beyond_capacity ? 1.0 / r.delivered_fraction : r.thrust_inf_norm;
  if (!(t_star > 1e-9)) return false;
  tau *= rng.uniform(1.05, 4.0) / t_star;
  return true;
}

TEST(LeastError, MatchesTheEnumerationOracle) {
  // Default geometry, every fault case, 40 random beyond-capacity demands each, for: the default
  // (eps = 0, q = 1) with hybrid_exact and hybrid_qpso, non-uniform weights (eps = 0), no
  // tie-break, eps = 1e-9, and eps = 1e-4 with weights. eps = 0: the wrench and E against the oracle's, the thrust against
  // the brute-force least-norm thrust of that wrench (the tie-break); eps > 0: the thrust itself.
  const auto& cfg = default_config();
  WrenchVector ones = WrenchVector::Ones(4), weights(4);
  weights << 4.0, 1.0, 0.25, 2.0;
  struct Variant {
    Method method;
    WrenchVector q;
    double eps;
    bool tie_break;
  };
  const Variant variants[] = {{Method::kHybridExact, ones, 0.0, true},  {Method::kHybridQpso, ones, 0.0, true},
                              {Method::kExact, weights, 0.0, true},     {Method::kHybridExact, ones, 0.0, false},
                              {Method::kHybridExact, ones, 1e-9, true}, {Method::kQpso, weights, 1e-4, true}};
  Allocator probe;
  probe.configure(cfg.normalised, params_for(Method::kExact));
  double worst_thrust = 0.0, worst_wrench = 0.0, worst_error = 0.0, worst_kkt = 0.0;
  int cases = 0;
  for (const Variant& v : variants) {
    Allocator alloc;
    AllocatorParams params = least_error_params(v.method, v.q, v.eps);
    params.min_norm_tie_break = v.tie_break;
    alloc.configure(cfg.normalised, params);
    Random rng(3100);
    for (const auto& [name, w] : fault_cases()) {
      alloc.set_efficiency(w);
      probe.set_efficiency(w);
      const EffectivenessMatrix be = cfg.normalised * w.asDiagonal();
      for (int trial = 0; trial < 40; ++trial) {
        WrenchVector tau;
        if (!beyond_capacity_demand(rng, probe, tau)) continue;
        const std::string where = std::string(to_string(v.method)) + " eps " + std::to_string(v.eps) +
                                  (v.tie_break ? "" : " no tie-break") + ", " + name + ", trial " + std::to_string(trial);
        const AllocationResult r = alloc.allocate(tau);
        ASSERT_TRUE(r.beyond_capacity) << where;
        ASSERT_TRUE(r.reallocated) << where;
        ASSERT_LE(r.thrust_inf_norm, 1.0) << where;
        for (int i = 0; i < 6; ++i) {
          if (w(i) == 0.0) {
            ASSERT_EQ(r.thrust(i), 0.0) << where;
          }
        }
        const ThrusterVector oracle = least_error_oracle(be, w, v.q, tau, v.eps);
        ASSERT_TRUE(oracle.allFinite()) << where;
        const double wrench = (be * r.thrust - be * oracle).cwiseAbs().maxCoeff();
        const double error = std::abs(weighted_error(be, v.q, tau, r.thrust) - weighted_error(be, v.q, tau, oracle));
        EXPECT_LT(wrench, 1e-9) << where;
        EXPECT_LT(error, 1e-9) << where;
        // eps = 0 without the tie-break: only the wrench is unique.
        double thrust = 0.0;
        if (v.eps > 0.0 || v.tie_break) {
          const ThrusterVector expected = v.eps > 0.0 ? oracle : brute_force_min_norm(be, w, be * oracle, 1.0);
          ASSERT_TRUE(expected.allFinite()) << where;
          thrust = (r.thrust - expected).cwiseAbs().maxCoeff();
          EXPECT_LT(thrust, 1e-9) << where;
        }
        // KKT of the regularised problem: g = B_e'Q(B_e T - tau) + eps T, sign conditions (a thrust
        // within 1e-12 of a bound counts as on it: the tie-break's T = t0 + N z rounds).
        const ThrusterVector grad =
            be.transpose() * v.q.cwiseProduct(be * r.thrust - tau) + v.eps * r.thrust;
        for (int i = 0; i < 6; ++i) {
          if (w(i) == 0.0) continue;
          double violation = 0.0;
          if (r.thrust(i) >= 1.0 - 1e-12) violation = std::max(0.0, grad(i));
          else if (r.thrust(i) <= -1.0 + 1e-12) violation = std::max(0.0, -grad(i));
          else violation = std::abs(grad(i));
          EXPECT_LT(violation, 1e-9) << where << " thruster " << i + 1;
          worst_kkt = std::max(worst_kkt, violation);
        }
        // unallocated is the remaining error, and delivered_fraction its least-squares coefficient.
        EXPECT_TRUE(r.unallocated.isApprox(tau - r.achieved, 1e-14)) << where;
        const WrenchVector projected = be * alloc.pseudo_inverse() * tau;
        EXPECT_NEAR(r.delivered_fraction, r.achieved.dot(projected) / projected.squaredNorm(), 1e-12) << where;
        worst_thrust = std::max(worst_thrust, thrust);
        worst_wrench = std::max(worst_wrench, wrench);
        worst_error = std::max(worst_error, error);
        ++cases;
      }
    }
    EXPECT_EQ(alloc.solver_fallbacks(), 0) << to_string(v.method);
  }
  EXPECT_GT(cases, 1800);
  std::printf("[ info     ] %d cases: worst |T - oracle| = %.3g, |wrench - oracle| = %.3g, |E - oracle| = %.3g, "
              "KKT violation = %.3g\n",
              cases, worst_thrust, worst_wrench, worst_error, worst_kkt);
}

TEST(LeastError, NeverWorseThanScalingAndBetterWhereItMatters) {
  // Every fault case, 150 beyond-capacity demands each: E(least_error) <= E(scale) (eps = 0), and
  // for Q = I the delivered fraction is at least scaling's 1/t* and at most 1 (allocator.hpp).
  const auto& cfg = default_config();
  const WrenchVector ones = WrenchVector::Ones(4);
  Allocator scale, least, probe;
  scale.configure(cfg.normalised, params_for(Method::kHybridExact));
  least.configure(cfg.normalised, least_error_params(Method::kHybridExact, ones, 0.0));
  probe.configure(cfg.normalised, params_for(Method::kExact));
  Random rng(31);
  std::vector<double> gains;
  for (const auto& [name, w] : fault_cases()) {
    for (Allocator* a : {&scale, &least, &probe}) a->set_efficiency(w);
    const EffectivenessMatrix be = cfg.normalised * w.asDiagonal();
    for (int trial = 0; trial < 150; ++trial) {
      WrenchVector tau;
      if (!beyond_capacity_demand(rng, probe, tau)) continue;
      const AllocationResult rs = scale.allocate(tau);
      const AllocationResult rl = least.allocate(tau);
      ASSERT_TRUE(rs.beyond_capacity && rl.beyond_capacity) << name;
      const double es = weighted_error(be, ones, tau, rs.thrust);
      const double el = weighted_error(be, ones, tau, rl.thrust);
      EXPECT_LE(el, es + 1e-12) << name << " trial " << trial;
      EXPECT_GE(rl.delivered_fraction, rs.delivered_fraction - 1e-12) << name << " trial " << trial;
      EXPECT_LE(rl.delivered_fraction, 1.0 + 1e-12) << name << " trial " << trial;
      // Error norms relative to scaling's, over the part of the error the thrusters can act on
      // (tau - P tau is left by both).
      const WrenchVector projected = be * scale.pseudo_inverse() * tau;
      const double floor = (tau - projected).squaredNorm();
      if (es - floor > 1e-12) gains.push_back(std::sqrt((el - floor) / (es - floor)));
    }
  }
  ASSERT_GT(gains.size(), 1000u);
  std::sort(gains.begin(), gains.end());
  const double median = gains[gains.size() / 2];
  std::printf("[ info     ] %zu demands: ||error|| least_error / scale: median %.3f, min %.3f, max %.3f\n",
              gains.size(), median, gains.front(), gains.back());
  EXPECT_LT(median, 0.95);
  EXPECT_LE(gains.back(), 1.0 + 1e-9);

  // A named case: the paper's fault, surge 0.7 with heave 0.8. The mains give at most 0.6 of the
  // surge row (t* = 0.7 / 0.6), so scaling delivers 6/7 of both rows and cuts the heave to 0.686
  // although the verticals have room; least_error delivers surge 0.6 and all of the heave.
  WrenchVector tau(4);
  tau << 0.7, 0.0, 0.8, 0.0;
  scale.set_efficiency(paper_fault());
  least.set_efficiency(paper_fault());
  const EffectivenessMatrix be = cfg.normalised * paper_fault().asDiagonal();
  const AllocationResult rs = scale.allocate(tau);
  const AllocationResult rl = least.allocate(tau);
  ASSERT_TRUE(rs.beyond_capacity);
  ASSERT_TRUE(rl.beyond_capacity);
  const double es = std::sqrt(weighted_error(be, ones, tau, rs.thrust));
  const double el = std::sqrt(weighted_error(be, ones, tau, rl.thrust));
  std::printf("[ info     ] surge 0.7 + heave 0.8, paper fault: ||error|| scale %.4f, least_error %.4f\n", es, el);
  EXPECT_NEAR(es, std::hypot(0.1, 0.8 / 7.0), 1e-9);
  EXPECT_NEAR(el, 0.1, 1e-9);
  EXPECT_LT(el, 0.7 * es);  // 34 % less error
  ThrusterVector expected(6);
  expected << 1.0, 1.0, 0.8, 0.8, 0.0, 0.0;  // mains full, heave split evenly, tunnels idle
  EXPECT_LT((rl.thrust - expected).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(rs.delivered_fraction, 6.0 / 7.0, 1e-12);
  // The least-squares coefficient of (0.6, 0, 0.8, 0) on (0.7, 0, 0.8, 0).
  EXPECT_NEAR(rl.delivered_fraction, (0.42 + 0.64) / (0.49 + 0.64), 1e-12);
}

TEST(LeastError, WithinCapacityBitIdenticalToScale) {
  // Reachable demands (and the hybrids' pseudo-inverse branch): the least-error policy changes
  // nothing, bit for bit, for every method.
  const auto& cfg = default_config();
  WrenchVector weights(4);
  weights << 4.0, 1.0, 0.25, 2.0;
  Random rng(313);
  for (Method m : kAllMethods) {
    Allocator scale, least;
    scale.configure(cfg.normalised, params_for(m));
    least.configure(cfg.normalised, least_error_params(m, weights, 1e-6));
    int reallocated = 0;
    for (int trial = 0; trial < 200; ++trial) {
      const Case c = random_case(rng, trial % 2 ? 0.999 : 0.5);
      scale.set_efficiency(c.w);
      least.set_efficiency(c.w);
      const AllocationResult rs = scale.allocate(c.tau);
      const AllocationResult rl = least.allocate(c.tau);
      if (m != Method::kPseudoInverse && m != Method::kPseudoInverseTruncate && m != Method::kPseudoInverseScale) {
        // QPSO may not find a within-capacity optimum; where it does, nothing may change.
        if (rs.beyond_capacity) continue;
        EXPECT_FALSE(rl.beyond_capacity) << to_string(m);
      }
      reallocated += rs.reallocated ? 1 : 0;
      ASSERT_EQ(std::memcmp(rs.thrust.data(), rl.thrust.data(), sizeof(double) * 6), 0)
          << to_string(m) << " trial " << trial;
      ASSERT_EQ(std::memcmp(&rs.delivered_fraction, &rl.delivered_fraction, sizeof(double)), 0) << to_string(m);
      EXPECT_EQ(rs.beyond_capacity, rl.beyond_capacity);
    }
    if (m == Method::kExact || m == Method::kQpso) {
      EXPECT_GT(reallocated, 150) << to_string(m);
    }
  }
}

TEST(LeastError, BeyondCapacityFlag) {
  const auto& cfg = reference_config();
  // The hybrid re-allocates the saturating demand within bounds: not beyond capacity.
  Allocator hybrid, scale, trunc, raw;
  hybrid.configure(cfg.normalised, params_for(Method::kHybridExact));
  scale.configure(cfg.normalised, params_for(Method::kPseudoInverseScale));
  trunc.configure(cfg.normalised, params_for(Method::kPseudoInverseTruncate));
  raw.configure(cfg.normalised, params_for(Method::kPseudoInverse));
  for (Allocator* a : {&hybrid, &scale, &trunc, &raw}) a->set_efficiency(paper_fault());
  const AllocationResult h1 = hybrid.allocate(saturating_demand());
  EXPECT_TRUE(h1.reallocated);
  EXPECT_FALSE(h1.beyond_capacity);
  EXPECT_DOUBLE_EQ(h1.delivered_fraction, 1.0);
  // The classical fallbacks only know that T_p is over the bounds.
  for (Allocator* a : {&scale, &trunc, &raw}) {
    const AllocationResult r = a->allocate(saturating_demand());
    EXPECT_GT(r.pinv_inf_norm, 1.0);
    EXPECT_TRUE(r.beyond_capacity) << to_string(r.method_used);
  }
  // Twice the demand: the surge alone needs T1 + T2 = 1.1 / 0.3 > 2.
  const AllocationResult h2 = hybrid.allocate(2.0 * saturating_demand());
  EXPECT_TRUE(h2.beyond_capacity);
  EXPECT_LT(h2.delivered_fraction, 1.0);
  WrenchVector small(4);
  small << 0.1, 0.0, 0.05, 0.0;
  for (Allocator* a : {&hybrid, &scale, &trunc, &raw}) EXPECT_FALSE(a->allocate(small).beyond_capacity);
}

TEST(LeastError, Deterministic) {
  // Bit-identical for the same inputs; and, the optimum being unique, QPSO's seed (which moves the
  // starting point T_s) does not change the answer beyond rounding.
  const auto& cfg = default_config();
  const WrenchVector ones = WrenchVector::Ones(4);
  AllocatorParams p42 = least_error_params(Method::kQpso, ones, 0.0);
  p42.seed = 42;
  AllocatorParams p43 = p42;
  p43.seed = 43;
  Allocator a, b, c;
  a.configure(cfg.normalised, p42);
  b.configure(cfg.normalised, p42);
  c.configure(cfg.normalised, p43);
  Random rng(99);
  double worst_seed = 0.0;
  int compared = 0;
  for (int trial = 0; trial < 100; ++trial) {
    Case k = random_case(rng, 1.0);
    k.tau *= 3.0;
    for (Allocator* x : {&a, &b, &c}) x->set_efficiency(k.w);
    const AllocationResult ra = a.allocate(k.tau);
    const AllocationResult ra2 = a.allocate(k.tau);
    const AllocationResult rb = b.allocate(k.tau);
    const AllocationResult rc = c.allocate(k.tau);
    ASSERT_EQ(std::memcmp(ra.thrust.data(), rb.thrust.data(), sizeof(double) * 6), 0) << "trial " << trial;
    ASSERT_EQ(std::memcmp(ra.thrust.data(), ra2.thrust.data(), sizeof(double) * 6), 0) << "trial " << trial;
    ASSERT_EQ(std::memcmp(a.axis_capacity().data(), b.axis_capacity().data(), sizeof(double) * 4), 0);
    if (ra.beyond_capacity && rc.beyond_capacity) {
      worst_seed = std::max(worst_seed, (ra.thrust - rc.thrust).cwiseAbs().maxCoeff());
      ++compared;
    }
  }
  EXPECT_GT(compared, 50);
  EXPECT_LT(worst_seed, 1e-9);
}

TEST(LeastError, ParametersFromYamlAndConfigure) {
  const auto p = AllocatorParams::from_yaml(ConfigNode::load_string(
      "beyond_capacity: least_error\ndemand_weight: [1, 2, 0.5, 1e-6]\nthrust_regularisation: 1.0e-9\n", "alloc.yaml"));
  EXPECT_EQ(p.beyond_capacity, BeyondCapacity::kLeastError);
  ASSERT_EQ(p.demand_weight.size(), 4);
  EXPECT_DOUBLE_EQ(p.demand_weight(1), 2.0);
  EXPECT_DOUBLE_EQ(p.demand_weight(3), 1e-6);
  EXPECT_DOUBLE_EQ(p.thrust_regularisation, 1e-9);
  const auto defaults = AllocatorParams::from_yaml(ConfigNode::load_string("{}", "alloc.yaml"));
  EXPECT_EQ(defaults.beyond_capacity, BeyondCapacity::kScale);
  EXPECT_EQ(defaults.demand_weight.size(), 0);
  EXPECT_EQ(defaults.thrust_regularisation, 0.0);
  EXPECT_STREQ(to_string(BeyondCapacity::kLeastError), "least_error");
  EXPECT_EQ(beyond_capacity_from_string("scale"), BeyondCapacity::kScale);
  EXPECT_THROW(beyond_capacity_from_string("clip"), std::invalid_argument);
  expect_params_error("beyond_capacity: clip\n", "beyond_capacity");
  expect_params_error("demand_weight: []\n", "demand_weight");
  expect_params_error("demand_weight: [1, 1, 1, 1, 1, 1, 1]\n", "demand_weight");
  expect_params_error("demand_weight: [1, 0, 1, 1]\n", "demand_weight[1]");
  expect_params_error("demand_weight: [1, 1, 1, 2e6]\n", "demand_weight[3]");
  expect_params_error("demand_weight: 1\n", "demand_weight");
  expect_params_error("thrust_regularisation: 0.01\n", "thrust_regularisation");
  expect_params_error("thrust_regularisation: -1e-9\n", "thrust_regularisation");
  // The row count is the configuration's: configure() checks it, naming the key.
  Allocator alloc;
  AllocatorParams three = params_for(Method::kHybridExact);
  three.demand_weight = WrenchVector::Ones(3);
  try {
    alloc.configure(default_config().normalised, three);
    ADD_FAILURE() << "no error for 3 weights on 4 rows";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("demand_weight"), std::string::npos) << e.what();
  }
  AllocatorParams big = params_for(Method::kHybridExact);
  big.thrust_regularisation = 1.0;
  EXPECT_THROW(alloc.configure(default_config().normalised, big), std::invalid_argument);
}

// ---------------------------------------------------------------- attainable capacity per axis

TEST(AxisCapacity, MatchesGlpkForEveryFaultCase) {
  // c_d = max c s.t. B_e T = c e_d, |T_i| <= 1, against GLPK; and the values that follow from the
  // default geometry by hand: surge 1 healthy (both mains at +1 balance their yaw), 0.6 after the
  // paper's fault, 0 with both mains lost; 12 kN of surge healthy.
  const auto& cfg = default_config();
  Allocator alloc;
  alloc.configure(cfg.normalised, params_for(Method::kHybridQpso));
  double worst = 0.0;
  for (const auto& [name, w] : fault_cases()) {
    alloc.set_efficiency(w);
    const WrenchVector& cap = alloc.axis_capacity();
    ASSERT_EQ(cap.size(), 4);
#if HOV_HAVE_GLPK
    const EffectivenessMatrix be = cfg.normalised * w.asDiagonal();
    for (int d = 0; d < 4; ++d) {
      const double expected = glpk_max_alpha(be, WrenchVector::Unit(4, d));
      ASSERT_TRUE(std::isfinite(expected)) << name;
      EXPECT_NEAR(cap(d), expected, 1e-9) << name << " row " << d;
      worst = std::max(worst, std::abs(cap(d) - expected));
      // Symmetric: the negative axis has the same capacity.
      EXPECT_NEAR(glpk_max_alpha(be, -WrenchVector::Unit(4, d)), expected, 1e-9) << name << " row " << d;
    }
#endif
    // The capacity is delivered exactly: allocating c_d e_d leaves nothing, a little more saturates.
    Allocator exact;
    exact.configure(cfg.normalised, params_for(Method::kHybridExact));
    exact.set_efficiency(w);
    for (int d = 0; d < 4; ++d) {
      if (cap(d) == 0.0) continue;
      const AllocationResult at = exact.allocate(cap(d) * WrenchVector::Unit(4, d));
      EXPECT_LT(at.unallocated.cwiseAbs().maxCoeff(), 1e-9) << name << " row " << d;
      EXPECT_LE(at.thrust_inf_norm, 1.0) << name << " row " << d;
      EXPECT_TRUE(exact.allocate(-1.01 * cap(d) * WrenchVector::Unit(4, d)).beyond_capacity) << name;
    }
  }
  alloc.set_efficiency(ThrusterVector::Ones(6));
  EXPECT_NEAR(alloc.axis_capacity()(0), 1.0, 1e-12);
  EXPECT_NEAR(cfg.to_si(alloc.axis_capacity())(0), 12000.0, 1e-6);  // N: two 6 kN mains
  alloc.set_efficiency(paper_fault());
  EXPECT_NEAR(alloc.axis_capacity()(0), 0.6, 1e-12);
  ThrusterVector mains = ThrusterVector::Ones(6);
  mains(0) = mains(1) = 0.0;
  alloc.set_efficiency(mains);
  EXPECT_EQ(alloc.axis_capacity()(0), 0.0);
  EXPECT_GT(alloc.axis_capacity()(1), 0.0);
  alloc.set_efficiency(ThrusterVector::Zero(6));
  EXPECT_TRUE(alloc.axis_capacity().isZero(0.0));
  EXPECT_EQ(alloc.solver_fallbacks(), 0);
  std::printf("[ info     ] worst |axis capacity - glpk| = %.3g\n", worst);
}

TEST(AxisCapacity, PaperMatrixRankDeficient) {
  // The paper's 6 x 6 B_bar has rank 5: an axis outside its range has capacity 0; the others
  // against GLPK.
  const auto& cfg = paper_config();
  Allocator alloc;
  alloc.configure(cfg.normalised, params_for(Method::kExact));
  alloc.set_efficiency(paper_fault());
  const EffectivenessMatrix be = cfg.normalised * paper_fault().asDiagonal();
  int zero = 0;
  for (int d = 0; d < 6; ++d) {
    const WrenchVector e = WrenchVector::Unit(6, d);
    const WrenchVector projected = be * alloc.pseudo_inverse() * e;
    const bool in_range = (projected - e).cwiseAbs().maxCoeff() < 1e-9;
    if (!in_range) {
      EXPECT_EQ(alloc.axis_capacity()(d), 0.0) << "row " << d;
      ++zero;
    }
#if HOV_HAVE_GLPK
    EXPECT_NEAR(alloc.axis_capacity()(d), glpk_max_alpha(be, e), 1e-9) << "row " << d;
#endif
  }
  EXPECT_GT(zero, 0);
}

}  // namespace
}  // namespace hov::alloc
