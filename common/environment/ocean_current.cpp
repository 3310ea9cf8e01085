#include "environment/ocean_current.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "core/angles.hpp"

namespace hov::env {

namespace {

constexpr double kShareTolerance = 1e-6;

/// Returns an empty string when the bins are valid, else what is wrong.
std::string check_bins(const std::vector<double>& edges, const std::vector<double>& shares) {
  if (edges.size() < 2) return "speed_edges needs at least 2 entries";
  if (edges.size() - 1 > static_cast<std::size_t>(OceanCurrentParams::kMaxSpeedBins)) {
    return "speed_edges has more than " + std::to_string(OceanCurrentParams::kMaxSpeedBins) + " bins";
  }
  if (shares.size() != edges.size() - 1) {
    return "speed_shares needs one entry per bin (" + std::to_string(edges.size() - 1) + "), got " +
           std::to_string(shares.size());
  }
  for (double e : edges) {
    if (!std::isfinite(e)) return "speed_edges must be finite";
  }
  if (edges.front() < 0.0) return "speed_edges must start at >= 0";
  for (std::size_t i = 1; i < edges.size(); ++i) {
    if (!(edges[i] > edges[i - 1])) return "speed_edges must be strictly increasing";
  }
  double sum = 0.0;
  for (double p : shares) {
    if (!std::isfinite(p) || p < 0.0) return "speed_shares must be >= 0";
    sum += p;
  }
  if (std::abs(sum - 1.0) > kShareTolerance) return "speed_shares must sum to 1, got " + std::to_string(sum);
  return {};
}

void require_positive(double value, const char* name) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(std::string("OceanCurrentParams: ") + name + " must be finite and > 0");
  }
}
void require_non_negative(double value, const char* name) {
  if (!(value >= 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(std::string("OceanCurrentParams: ") + name + " must be finite and >= 0");
  }
}
void require_finite(double value, const char* name) {
  if (!std::isfinite(value))
    throw std::invalid_argument(std::string("OceanCurrentParams: ") + name + " must be finite");
}

/// Time constants (s): positive, at most about a month (a slower process is a constant current).
double positive(const ConfigNode& node, const std::string& key, double fallback) {
  const double v = node.get_double(key, fallback, 0.0, kMaxTimeConstant);
  if (!(v > 0.0)) node.fail(key, "must be > 0, got " + std::to_string(v));
  return v;
}
/// Standard deviations of an angle (rad) or of the vertical ratio: within [0, pi].
double non_negative(const ConfigNode& node, const std::string& key, double fallback) {
  return node.get_double(key, fallback, 0.0, std::numbers::pi);
}

}  // namespace

OceanCurrentParams OceanCurrentParams::from_yaml(const ConfigNode& node) {
  if (!node.is_map()) node.fail("", "expected a mapping with at least 'model'");
  OceanCurrentParams p;
  const std::string model = node.get_choice("model", "none", {"none", "constant", "time_varying"});
  if (model == "none") {
    p.model = Model::kNone;
  } else if (model == "constant") {
    p.model = Model::kConstant;
    const std::vector<double> v = node.get_doubles_in("velocity", 3, -kMaxCurrentSpeed, kMaxCurrentSpeed);
    p.velocity = Vec3(v[0], v[1], v[2]);
  } else {
    p.model = Model::kTimeVarying;
    p.speed_time_constant = positive(node, "speed_time_constant", p.speed_time_constant);
    p.mean_direction = node.get_double("mean_direction", p.mean_direction, -2.0 * std::numbers::pi, 2.0 * std::numbers::pi);
    p.direction_std = non_negative(node, "direction_std", p.direction_std);
    p.direction_time_constant = positive(node, "direction_time_constant", p.direction_time_constant);
    p.vertical_ratio_mean = node.get_double("vertical_ratio_mean", p.vertical_ratio_mean, -1.0, 1.0);
    p.vertical_ratio_std = non_negative(node, "vertical_ratio_std", p.vertical_ratio_std);
    p.vertical_time_constant = positive(node, "vertical_time_constant", p.vertical_time_constant);
    p.order = node.get_int("order", p.order, 1, 2);
    p.speed_edges = node.get_doubles("speed_edges", p.speed_edges, 0, 0.0, kMaxCurrentSpeed);
    p.speed_shares = node.get_doubles("speed_shares", p.speed_shares, 0, 0.0, 1.0);
    const std::string problem = check_bins(p.speed_edges, p.speed_shares);
    if (!problem.empty()) {
      node.fail(problem.rfind("speed_shares", 0) == 0 ? "speed_shares" : "speed_edges", problem);
    }
  }
  node.finish_validated([&] { validate(p); });
  return p;
}

void validate(const OceanCurrentParams& p) {
  using Model = OceanCurrentParams::Model;
  if (p.model == Model::kConstant) {
    if (!p.velocity.allFinite()) throw std::invalid_argument("OceanCurrentParams: velocity must be finite");
  }
  if (p.model == Model::kTimeVarying) {
    require_positive(p.speed_time_constant, "speed_time_constant");
    require_finite(p.mean_direction, "mean_direction");
    require_non_negative(p.direction_std, "direction_std");
    require_positive(p.direction_time_constant, "direction_time_constant");
    require_finite(p.vertical_ratio_mean, "vertical_ratio_mean");
    require_non_negative(p.vertical_ratio_std, "vertical_ratio_std");
    require_positive(p.vertical_time_constant, "vertical_time_constant");
    if (p.order != 1 && p.order != 2) throw std::invalid_argument("OceanCurrentParams: order must be 1 or 2");
    const std::string problem = check_bins(p.speed_edges, p.speed_shares);
    if (!problem.empty()) throw std::invalid_argument("OceanCurrentParams: " + problem);
  }
}

void OceanCurrent::configure(const OceanCurrentParams& params, std::uint64_t seed) {
  validate(params);
  model_ = params.model;
  constant_ = params.model == OceanCurrentParams::Model::kConstant ? params.velocity : Vec3::Zero();
  tau_s_ = params.speed_time_constant;
  tau_d_ = params.direction_time_constant;
  tau_v_ = params.vertical_time_constant;
  beta_mean_ = params.mean_direction;
  beta_std_ = params.direction_std;
  rho_mean_ = params.vertical_ratio_mean;
  rho_std_ = params.vertical_ratio_std;
  order_ = params.order;
  bins_ = 0;
  edges_.fill(0.0);
  cdf_.fill(0.0);
  if (model_ == OceanCurrentParams::Model::kTimeVarying) {
    bins_ = static_cast<int>(params.speed_shares.size());
    double sum = 0.0;
    for (double s : params.speed_shares) sum += s;
    edges_[0] = params.speed_edges[0];
    cdf_[0] = 0.0;
    for (int i = 0; i < bins_; ++i) {
      edges_[i + 1] = params.speed_edges[i + 1];
      cdf_[i + 1] = cdf_[i] + params.speed_shares[i] / sum;  // normalised: F(e_K) = 1
    }
    cdf_[bins_] = 1.0;
  }
  seed_ = seed;
  reset();
}

void OceanCurrent::reset() {
  rng_.reseed(seed_);
  xs_ = xd_ = xv_ = Latent{};
  if (model_ == OceanCurrentParams::Model::kTimeVarying) {
    for (Latent* z : {&xs_, &xd_, &xv_}) {
      z->x = rng_.normal();
      if (order_ == 2) z->y = rng_.normal();  // stationary covariance I
    }
  }
  update_velocity();
}

double OceanCurrent::normal_cdf(double x) { return 0.5 * std::erfc(-x * (1.0 / std::numbers::sqrt2)); }

double OceanCurrent::speed_quantile(double u) const {
  if (bins_ == 0) return 0.0;
  if (!(u > 0.0)) return edges_[0];  // also NaN
  if (u >= 1.0) return edges_[bins_];
  // First bin whose upper CDF value exceeds u; skipped bins have zero share.
  int i = 0;
  while (i < bins_ - 1 && cdf_[i + 1] <= u) ++i;
  const double width = cdf_[i + 1] - cdf_[i];
  const double frac = width > 0.0 ? (u - cdf_[i]) / width : 0.0;
  return edges_[i] + std::clamp(frac, 0.0, 1.0) * (edges_[i + 1] - edges_[i]);
}

void OceanCurrent::update_velocity() {
  switch (model_) {
    case OceanCurrentParams::Model::kNone:
      velocity_.setZero();
      break;
    case OceanCurrentParams::Model::kConstant:
      velocity_ = constant_;
      break;
    case OceanCurrentParams::Model::kTimeVarying: {
      const double s = speed_quantile(normal_cdf(xs_.x));
      const double beta = wrap_angle(beta_mean_ + beta_std_ * xd_.x);
      const double rho = rho_mean_ + rho_std_ * xv_.x;
      const double horizontal = s / std::sqrt(1.0 + rho * rho);
      velocity_ = Vec3(horizontal * std::cos(beta), horizontal * std::sin(beta), horizontal * rho);
      break;
    }
  }
  speed_ = velocity_.norm();
}

const Vec3& OceanCurrent::step(double dt) {
  if (model_ != OceanCurrentParams::Model::kTimeVarying || !(dt > 0.0) || !std::isfinite(dt)) return velocity_;
  advance(xs_, tau_s_, dt);
  advance(xd_, tau_d_, dt);
  advance(xv_, tau_v_, dt);
  update_velocity();
  return velocity_;
}

void OceanCurrent::advance(Latent& z, double tau, double dt) {
  const double h = dt / tau;
  if (order_ == 1) {
    // Exact OU transition: x' = a x + sqrt(1 - a^2) n, a = exp(-h); -expm1 keeps 1 - a^2
    // accurate for h << 1.
    z.x = std::exp(-h) * z.x + std::sqrt(-std::expm1(-2.0 * h)) * rng_.normal();
    return;
  }
  // Order 2: z' = Phi z + L n with Phi = e^{-h} [1+h, h; -h, 1-h] and L L^T = Q = I - Phi Phi^T:
  //   Q11 = 1 - e^{-2h} (1 + 2h + 2h^2),  Q12 = 2 h^2 e^{-2h},  Q22 = 1 - e^{-2h} (1 - 2h + 2h^2).
  const double e = std::exp(-h);
  double q11 = 0.0, q12 = 0.0, q22 = 0.0, det = 0.0;
  if (h < 1e-2) {
    // Taylor series (exact rational coefficients), the closed form cancels for small h.
    const double h2 = h * h, h3 = h2 * h, h4 = h3 * h;
    q11 = h3 * (4.0 / 3.0 + h * (-2.0 + h * (8.0 / 5.0 + h * (-8.0 / 9.0 + h * (8.0 / 21.0 - h * 2.0 / 15.0)))));
    q12 = h2 * (2.0 + h * (-4.0 + h * (4.0 + h * (-8.0 / 3.0 + h * (4.0 / 3.0 + h * (-8.0 / 15.0 + h * 8.0 / 45.0))))));
    q22 = h * (4.0 + h * (-8.0 + h * (28.0 / 3.0 +
                                      h * (-22.0 / 3.0 + h * (64.0 / 15.0 + h * (-88.0 / 45.0 + h * 232.0 / 315.0))))));
    det = h4 * (4.0 / 3.0 + h * (-8.0 / 3.0 + h * (128.0 / 45.0 + h * (-32.0 / 15.0 + h * 44.0 / 35.0))));
  } else {
    const double one_minus_e2 = -std::expm1(-2.0 * h);
    const double e2 = e * e;
    q11 = one_minus_e2 - e2 * (2.0 * h + 2.0 * h * h);
    q12 = 2.0 * h * h * e2;
    q22 = one_minus_e2 - e2 * (2.0 * h * h - 2.0 * h);
    det = q11 * q22 - q12 * q12;
  }
  const double l11 = std::sqrt(std::max(q11, 0.0));
  const double l21 = l11 > 0.0 ? q12 / l11 : 0.0;
  const double l22 = l11 > 0.0 ? std::sqrt(std::max(det, 0.0) / q11) : std::sqrt(std::max(q22, 0.0));
  const double n1 = rng_.normal(), n2 = rng_.normal();
  const double x = e * ((1.0 + h) * z.x + h * z.y) + l11 * n1;
  const double y = e * (-h * z.x + (1.0 - h) * z.y) + l21 * n1 + l22 * n2;
  z.x = x;
  z.y = y;
}

}  // namespace hov::env
