#pragma once
// Quantum-behaved particle swarm optimisation (Sun, Xu & Feng 2004), as used by the paper for the
// MPC's rolling optimisation (section 2.2.3) and the thrust re-allocation (section 3.3.2, Fig. 6).
//
// For each iteration k of K, with beta decreasing linearly from beta_start to beta_end:
//   mbest = (1/P) sum_p pbest_p
//   for every particle p and dimension d, with phi, u ~ U(0,1):
//     attractor  a = phi pbest_{p,d} + (1 - phi) gbest_d
//     x_{p,d}    = a +/- beta |mbest_d - x_{p,d}| ln(1/u)      (sign + or - with probability 1/2)
//   x_p = repair(x_p)  (maps into the feasible set), f_p = cost(x_p), update pbest_p and gbest.
//
// configure() allocates the swarm; minimise() never allocates and is deterministic for the state
// of the Random it is given.
#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/random.hpp"

namespace hov {

struct QpsoParams {
  int population = 50;
  int iterations = 50;
  double beta_start = 1.0;
  double beta_end = 0.5;
};

class Qpso {
 public:
  /// Allocates the swarm for problems of up to `max_dimension` variables.
  void configure(int max_dimension, const QpsoParams& params) {
    const int dimension = max_dimension;
    if (dimension < 1) throw std::invalid_argument("QPSO: dimension must be >= 1");
    if (params.population < 2) throw std::invalid_argument("QPSO: population must be >= 2");
    if (params.iterations < 1) throw std::invalid_argument("QPSO: iterations must be >= 1");
    if (!(params.beta_start > 0) || !(params.beta_end > 0)) throw std::invalid_argument("QPSO: beta must be positive");
    params_ = params;
    dimension_ = dimension;
    position_.setZero(dimension, params.population);
    pbest_.setZero(dimension, params.population);
    pbest_cost_.setZero(params.population);
    gbest_.setZero(dimension);
    mbest_.setZero(dimension);
  }

  int max_dimension() const { return dimension_; }
  const QpsoParams& params() const { return params_; }

  /// Minimises cost(x) over repair(x)'s range, x of dimension lower.size() <= max_dimension().
  /// `initial` holds particles (columns) placed before the random ones; the others are drawn
  /// uniformly in [lower, upper] and repaired.
  /// cost: double(const Eigen::Ref<const Eigen::VectorXd>&); repair: void(Eigen::Ref<Eigen::VectorXd>).
  /// Writes the best point to `best` and returns its cost.
  template <class Cost, class Repair>
  double minimise(Cost&& cost, Repair&& repair, const Eigen::Ref<const Eigen::VectorXd>& lower,
                  const Eigen::Ref<const Eigen::VectorXd>& upper, const Eigen::Ref<const Eigen::MatrixXd>& initial,
                  Random& random, Eigen::Ref<Eigen::VectorXd> best) {
    const int n = static_cast<int>(lower.size());
    const int population = params_.population;
    auto position = position_.topRows(n);
    auto pbest = pbest_.topRows(n);
    auto gbest = gbest_.head(n);
    auto mbest = mbest_.head(n);
    const int num_initial = static_cast<int>(std::min<Eigen::Index>(initial.cols(), population));
    double gbest_cost = std::numeric_limits<double>::infinity();
    int gbest_index = 0;
    for (int p = 0; p < population; ++p) {
      auto x = position.col(p);
      if (p < num_initial) {
        x = initial.col(p);
      } else {
        for (int d = 0; d < n; ++d) x(d) = lower(d) + (upper(d) - lower(d)) * random.uniform();
      }
      repair(x);
      pbest.col(p) = x;
      pbest_cost_(p) = cost(x);
      if (pbest_cost_(p) < gbest_cost) {
        gbest_cost = pbest_cost_(p);
        gbest_index = p;
      }
    }
    gbest = pbest.col(gbest_index);
    const int iterations = params_.iterations;
    for (int k = 0; k < iterations; ++k) {
      const double beta = iterations > 1
                              ? params_.beta_start + (params_.beta_end - params_.beta_start) * k / (iterations - 1)
                              : params_.beta_start;
      mbest = pbest.rowwise().mean();
      for (int p = 0; p < population; ++p) {
        auto x = position.col(p);
        for (int d = 0; d < n; ++d) {
          const double phi = random.uniform();
          const double attractor = phi * pbest(d, p) + (1.0 - phi) * gbest(d);
          const double spread = beta * std::abs(mbest(d) - x(d)) * -std::log(random.uniform_open0());
          x(d) = random.coin() ? attractor + spread : attractor - spread;
        }
        repair(x);
        const double f = cost(x);
        if (f < pbest_cost_(p)) {
          pbest_cost_(p) = f;
          pbest.col(p) = x;
          if (f < gbest_cost) {
            gbest_cost = f;
            gbest = x;
          }
        }
      }
    }
    best = gbest;
    return gbest_cost;
  }

 private:
  QpsoParams params_;
  int dimension_ = 0;
  Eigen::MatrixXd position_;
  Eigen::MatrixXd pbest_;
  Eigen::VectorXd pbest_cost_;
  Eigen::VectorXd gbest_;
  Eigen::VectorXd mbest_;
};

}  // namespace hov
