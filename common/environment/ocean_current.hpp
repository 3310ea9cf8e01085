#pragma once
// Ocean current models (paper section 2.6, NOTES item 9): none, constant, and a seeded
// time-varying random process whose long-run speed distribution matches the paper's statistics
// (about 60 % of the time below 0.2 m/s, 35 % in [0.2, 0.5) m/s, 5 % at 0.5 m/s and above).
//
// Time-varying model. Three independent latent stationary Gaussian processes with unit
// variance, one each for speed (time constant tau_s), horizontal direction (tau_d) and vertical
// ratio (tau_v), each discretised EXACTLY for any step dt (no Euler error, stationary for every dt)
// and started in its stationary distribution:
//  order 1 (default): Ornstein-Uhlenbeck / first-order Gauss-Markov,
//     dx = -x/tau dt + sqrt(2/tau) dW,   x' = a x + sqrt(1 - a^2) n,  a = exp(-dt/tau),
//     n ~ N(0, 1), x0 ~ N(0, 1); covariance k(t) = exp(-|t|/tau). Its increments are white
//     (paths not differentiable: the current's acceleration is unbounded).
//  order 2: critically damped second-order Gauss-Markov (Matern-3/2 covariance
//     k(t) = (1 + |t|/tau) exp(-|t|/tau)), state z = [x, y] with y = tau x',
//     dx = y/tau dt,   dy = -(x + 2 y)/tau dt + sqrt(4/tau) dW,   stationary covariance I,
//     z' = Phi z + L n,  Phi = e^{-h} [1+h, h; -h, 1-h],  h = dt/tau,  L L^T = I - Phi Phi^T
//     (closed form; Taylor series for h < 0.01), z0 ~ N(0, I). Differentiable paths.
// Either way x(t) ~ N(0, 1) at every instant. The latent values are mapped to physical
// quantities by
//     speed       s    = F^-1(Phi(x_s))         (|c|, the 3-D magnitude, m/s)
//     direction   beta = beta_mean + sigma_beta x_d        (azimuth from north, rad, wrapped)
//     vert. ratio rho  = rho_mean + sigma_rho x_v          (w / horizontal speed, z down)
//     c = s / sqrt(1 + rho^2) [cos(beta), sin(beta), rho]          (inertial NED, m/s)
// with Phi the standard normal CDF (Phi(x) = erfc(-x/sqrt 2)/2) and F the piecewise-linear CDF
// of the speed: uniform inside each bin [e_i, e_{i+1}) with probability share p_i. Because Phi(x_s)
// is U(0, 1) at every instant of a stationary x_s, s has exactly the distribution F at every
// instant (by construction, not by tuning), and |c| = s exactly whatever beta and rho are.
// Default bins: [0, 0.2) 60 %, [0.2, 0.5) 35 %, [0.5, 0.8) 5 %.
// The speed's correlation time is of the order of tau_s (the map is monotonic).
//
// Design rules: configure() may allocate and throws std::invalid_argument on bad parameters;
// reset()/step()/velocity()/speed() never allocate and never throw; the sequence is a pure
// function of (parameters, seed, sequence of dt).
#include <array>
#include <cstdint>
#include <vector>

#include "core/config.hpp"
#include "core/random.hpp"
#include "core/types.hpp"

namespace hov::env {

/// Bounds on what a current file may say (OceanCurrentParams::from_yaml, file/key/line errors).
inline constexpr double kMaxCurrentSpeed = 3.0;     ///< m/s per component (the strongest ocean currents make ~2.5)
inline constexpr double kMaxTimeConstant = 3.0e6;   ///< s (about a month)

struct OceanCurrentParams {
  enum class Model { kNone, kConstant, kTimeVarying };
  Model model = Model::kNone;

  /// kConstant: the current, inertial NED (m/s). The paper's value is [0.2 0.2 0.2].
  Vec3 velocity = Vec3::Zero();

  // kTimeVarying (see the header comment for the equations):
  double speed_time_constant = 120.0;      ///< tau_s (s), > 0
  double mean_direction = 0.0;             ///< beta_mean (rad, azimuth from north)
  double direction_std = 0.5;              ///< sigma_beta (rad), >= 0
  double direction_time_constant = 300.0;  ///< tau_d (s), > 0
  double vertical_ratio_mean = 0.0;        ///< rho_mean: w / horizontal speed (z down)
  double vertical_ratio_std = 0.2;         ///< sigma_rho, >= 0
  double vertical_time_constant = 300.0;   ///< tau_v (s), > 0
  /// Order of the latent Gauss-Markov processes: 1 (Ornstein-Uhlenbeck) or 2 (smooth).
  int order = 1;
  /// Speed bin edges e_0 < e_1 < ... < e_K (m/s), e_0 >= 0; at most kMaxSpeedBins bins.
  std::vector<double> speed_edges{0.0, 0.2, 0.5, 0.8};
  /// Share p_i of time in bin [e_i, e_{i+1}); K entries, each >= 0, summing to 1 (+-1e-6).
  std::vector<double> speed_shares{0.60, 0.35, 0.05};

  static constexpr int kMaxSpeedBins = 8;

  /// Reads a mapping such as
  ///   {model: none}
  ///   {model: constant, velocity: [0.2, 0.2, 0.2]}
  ///   {model: time_varying, speed_time_constant: 120, mean_direction: 0.5, direction_std: 0.5,
  ///    direction_time_constant: 300, vertical_ratio_mean: 0, vertical_ratio_std: 0.2,
  ///    vertical_time_constant: 300, order: 1, speed_edges: [0, 0.2, 0.5, 0.8],
  ///    speed_shares: [0.6, 0.35, 0.05]}
  /// Only the keys of the chosen model are accepted (a key of another model is reported as
  /// unknown). Throws hov::ConfigError naming the file and key.
  static OceanCurrentParams from_yaml(const ConfigNode& node);
};

/// Throws std::invalid_argument describing the first bad parameter.
void validate(const OceanCurrentParams& params);

class OceanCurrent {
 public:
  /// Validates (std::invalid_argument), stores the parameters and the seed, then reset().
  void configure(const OceanCurrentParams& params, std::uint64_t seed);
  /// Restarts the process: reseeds the generator with the configured seed and draws the latent
  /// states from their stationary distribution, so reset() replays the same sequence.
  void reset();
  /// The current now (inertial NED, m/s).
  Vec3 velocity() const { return velocity_; }
  /// Advances dt seconds and returns the new inertial current. dt <= 0 or non-finite: no change.
  const Vec3& step(double dt);
  /// |velocity()| (m/s).
  double speed() const { return speed_; }

  /// F^-1(u) of the configured piecewise-linear speed CDF (u clamped to [0, 1]).
  double speed_quantile(double u) const;
  /// Standard normal CDF, Phi(x) = erfc(-x / sqrt(2)) / 2.
  static double normal_cdf(double x);

 private:
  void update_velocity();

  OceanCurrentParams::Model model_ = OceanCurrentParams::Model::kNone;
  Vec3 constant_ = Vec3::Zero();
  double tau_s_ = 120.0, tau_d_ = 300.0, tau_v_ = 300.0;
  double beta_mean_ = 0.0, beta_std_ = 0.5, rho_mean_ = 0.0, rho_std_ = 0.2;
  int bins_ = 0;
  std::array<double, OceanCurrentParams::kMaxSpeedBins + 1> edges_{};
  std::array<double, OceanCurrentParams::kMaxSpeedBins + 1> cdf_{};  ///< F(e_i)
  std::uint64_t seed_ = 1;
  Random rng_;
  struct Latent {
    double x = 0.0;  ///< unit-variance Gaussian value
    double y = 0.0;  ///< order 2: tau x' (unit variance)
  };
  void advance(Latent& z, double tau, double dt);
  int order_ = 1;
  Latent xs_, xd_, xv_;  ///< latent states of speed, direction, vertical ratio
  Vec3 velocity_ = Vec3::Zero();
  double speed_ = 0.0;
};

}  // namespace hov::env
