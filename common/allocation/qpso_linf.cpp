#include "allocation/qpso_linf.hpp"

#include <algorithm>
#include <cmath>

namespace hov::alloc {

double linf_residual(const double* t0, const double* n_rowmajor, int rows, int k, const double* z) {
  double worst = 0.0;
  for (int i = 0; i < rows; ++i) {
    double v = t0[i];
    const double* row = n_rowmajor + static_cast<std::ptrdiff_t>(i) * k;
    for (int j = 0; j < k; ++j) v += row[j] * z[j];
    worst = std::max(worst, std::abs(v));
  }
  return worst;
}

void QpsoLinf::configure(const Params& params) {
  params_ = params;
  QpsoParams swarm;
  swarm.population = std::max(2, params.population);
  swarm.iterations = std::max(1, params.iterations);
  swarm.beta_start = params.beta_start;
  swarm.beta_end = params.beta_end;
  swarm_.configure(kMaxThrusters, swarm);
  lower_.setZero(kMaxThrusters);
  upper_.setZero(kMaxThrusters);
  best_.setZero(kMaxThrusters);
  initial_.setZero(kMaxThrusters, 1);
}

double QpsoLinf::solve(const double* t0, const double* n_rowmajor, int rows, int k, double radius, Random& rng,
                       double* z_best) {
  for (int j = 0; j < k; ++j) z_best[j] = 0.0;
  const double f0 = linf_residual(t0, n_rowmajor, rows, k, z_best);
  if (k <= 0 || k > kMaxThrusters || !(radius > 0.0) || !std::isfinite(radius) || swarm_.max_dimension() == 0) {
    return f0;
  }
  auto cost = [&](const Eigen::Ref<const Eigen::VectorXd>& z) { return linf_residual(t0, n_rowmajor, rows, k, z.data()); };
  auto clamp_to_box = [radius](Eigen::Ref<Eigen::VectorXd> z) { z = z.cwiseMax(-radius).cwiseMin(radius); };
  lower_.head(k).setConstant(-radius);
  upper_.head(k).setConstant(radius);
  const double f = swarm_.minimise(cost, clamp_to_box, lower_.head(k), upper_.head(k), initial_.topRows(k), rng,
                                   best_.head(k));
  for (int j = 0; j < k; ++j) z_best[j] = best_(j);
  return f;
}

}  // namespace hov::alloc
