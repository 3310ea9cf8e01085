#pragma once
// Quantum-behaved particle swarm optimisation (Sun, Xu and Feng 2004; paper section 3.3.2,
// Fig. 6) of the l-infinity thrust allocation in the null space (paper eq. 35, 38):
//
//     minimise f(z) = || t0 + N z ||_inf   over z in the box [-R, R]^k
//
// with the swarm of optim/qpso.hpp (its doc comment has the iteration), positions clamped to
// [-R, R]. Particle 0 starts at z = 0 (the pseudo-inverse solution), the others uniformly in the
// box, so the result is never worse than z = 0. Storage is sized in configure(); solve() does not
// allocate.
#include <Eigen/Core>

#include "core/random.hpp"
#include "optim/qpso.hpp"
#include "core/types.hpp"

namespace hov::alloc {

class QpsoLinf {
 public:
  struct Params {
    int population = 50;
    int iterations = 50;
    double beta_start = 1.0;
    double beta_end = 0.5;
  };

  /// Allocates storage for `params.population` particles of up to kMaxThrusters dimensions.
  void configure(const Params& params);

  /// Minimises f over the box. t0: `rows` entries; n_rowmajor: rows x k, row-major (row stride
  /// k). Writes the best z (k entries) and returns f(z). k == 0 or radius == 0 returns f(0).
  double solve(const double* t0, const double* n_rowmajor, int rows, int k, double radius, Random& rng,
               double* z_best);

  const Params& params() const { return params_; }

 private:
  Params params_;
  Qpso swarm_;
  Eigen::VectorXd lower_, upper_, best_;
  Eigen::MatrixXd initial_;  // one particle at z = 0
};

/// f(z) = max_i |t0_i + sum_j n(i, j) z_j| for a row-major rows x k matrix n.
double linf_residual(const double* t0, const double* n_rowmajor, int rows, int k, const double* z);

}  // namespace hov::alloc
