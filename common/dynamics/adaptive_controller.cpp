#include "dynamics/adaptive_controller.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hov::dyn {

namespace {
/// Smallest characteristic speed, acceleration or sliding: below, the normalised gains would exceed
/// the rates' own bound by orders of magnitude.
constexpr double kMinCharacteristic = 1e-3;
Vec4 get_positive_vec4(const ConfigNode& node, const std::string& key, const Vec4& fallback, double hi) {
  const std::vector<double> value =
      node.get_doubles(key, {fallback(0), fallback(1), fallback(2), fallback(3)}, 4, kMinCharacteristic, hi);
  return Vec4(value[0], value[1], value[2], value[3]);
}
}  // namespace

AdaptiveParams AdaptiveParams::from_yaml(const ConfigNode& node) {
  AdaptiveParams p;
  if (node.has("gamma")) {
    node.fail("gamma", "replaced by adaptation_rate (1/s, per parameter in relative units; Table 1's Gamma = 1 "
                       "acted on SI regressors and drove the estimates onto their bounds: docs/MODEL.md)");
  }
  if (node.has("bandwidth")) {
    for (const char* key : {"kd", "lambda"}) {
      if (node.has(key)) node.fail(key, "kd and lambda follow from bandwidth and damping: give one or the other");
    }
    // rad/s: above ~5 the 0.1 s loop no longer resolves the pole (omega T > 0.5).
    const std::vector<double> w = node.get_doubles("bandwidth", 4);
    for (std::size_t d = 0; d < 4; ++d) {
      if (!(w[d] >= kMinBandwidth && w[d] <= kMaxBandwidth)) {
        node.fail("bandwidth", "each entry must be in [" + std::to_string(kMinBandwidth) + ", " + std::to_string(kMaxBandwidth) + "] rad/s");
      }
    }
    p.bandwidth = Vec4(w[0], w[1], w[2], w[3]);
    p.damping = node.get_double("damping", p.damping, 1.0, 10.0);
  } else if (node.has("damping")) {
    node.fail("damping", "damping goes with bandwidth");
  }
  p.lambda = node.get_double("lambda", p.lambda, 0.0, 100.0);
  p.kd = node.get_double("kd", p.kd, 0.0, 1e9);
  p.parameter_bound = node.get_double("parameter_bound", p.parameter_bound, 0.0, 100.0);
  p.adaptation_rate = node.get_double("adaptation_rate", p.adaptation_rate, 0.0, kMaxAdaptationRate);
  if (auto rates = node.optional_child("adaptation_rates")) {
    if (!rates->is_map()) rates->fail("", "expected a mapping of parameter name to adaptation rate (1/s)");
    const std::vector<std::string>& names = vehicle::parameter_names();
    for (const std::string& name : rates->keys()) {
      if (std::find(names.begin(), names.end(), name) == names.end()) {
        std::string known;
        for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
        rates->fail(name, "unknown parameter; expected one of: " + known);
      }
      p.adaptation_rates[name] = rates->get_double(name, 0.0, 0.0, kMaxAdaptationRate);
    }
    rates->finish();
  }
  p.characteristic_speed = get_positive_vec4(node, "characteristic_speed", p.characteristic_speed, 10.0);
  p.characteristic_acceleration = get_positive_vec4(node, "characteristic_acceleration", p.characteristic_acceleration, 100.0);
  p.characteristic_sliding = get_positive_vec4(node, "characteristic_sliding", p.characteristic_sliding, 10.0);
  p.leakage = node.get_double("leakage", p.leakage, 0.0, kMaxAdaptationRate);
  p.adapt = node.get_bool("adapt", p.adapt);
  p.anti_windup = node.get_bool("anti_windup", p.anti_windup);
  p.anti_windup_per_axis = node.get_bool("anti_windup_per_axis", p.anti_windup_per_axis);
  node.finish();
  return p;
}

double AdaptiveParams::rate_of(const std::string& name) const {
  const auto it = adaptation_rates.find(name);
  return it == adaptation_rates.end() ? adaptation_rate : it->second;
}

void AdaptiveDynamicsController::configure(const AdaptiveParams& params, const vehicle::HydrodynamicModel& nominal,
                                           double dt) {
  if (!(dt > 0)) throw std::invalid_argument("dynamics: control period must be > 0");
  if (!(params.lambda >= 0) || !(params.kd >= 0) || !(params.adaptation_rate >= 0) || !(params.parameter_bound >= 0)) {
    throw std::invalid_argument("dynamics: lambda, kd, adaptation_rate and parameter_bound must be >= 0");
  }
  if (!(params.characteristic_speed.minCoeff() > 0) || !(params.characteristic_acceleration.minCoeff() > 0) ||
      !(params.characteristic_sliding.minCoeff() > 0)) {
    throw std::invalid_argument("dynamics: characteristic speed, acceleration and sliding must be > 0");
  }
  const bool from_bandwidth = params.bandwidth.cwiseAbs().maxCoeff() > 0.0;
  if (from_bandwidth && (!(params.bandwidth.minCoeff() >= kMinBandwidth) || !(params.bandwidth.maxCoeff() <= kMaxBandwidth) ||
                         !(params.damping >= 1.0) || !(params.damping <= 10.0))) {
    throw std::invalid_argument("dynamics: bandwidth must be in [0.01, 5] rad/s per axis and damping in [1, 10]");
  }
  params_ = params;
  model_ = &nominal;
  dt_ = dt;
  if (from_bandwidth) {
    // Header, "Gains from bandwidth": Kd_d = M_dd w (z + sqrt(z^2 - 1)), Lambda_d = w (z - sqrt(z^2 - 1)).
    const double root = std::sqrt(params.damping * params.damping - 1.0);
    for (int d = 0; d < 4; ++d) {
      kd_(d) = nominal.mass_matrix()(d, d) * params.bandwidth(d) * (params.damping + root);
      lambda_(d) = params.bandwidth(d) * (params.damping - root);
    }
  } else {
    kd_.setConstant(params.kd);
    lambda_.setConstant(params.lambda);
  }
  theta_ = nominal.parameters();
  theta_min_ = theta_ - params.parameter_bound * theta_.cwiseAbs();
  theta_max_ = theta_ + params.parameter_bound * theta_.cwiseAbs();
  // Inertias and the rigid-body mass stay positive whatever the bound (m24 may take either sign).
  for (int i : {0, 1, 2, 3, 5}) theta_min_(i) = std::max(theta_min_(i), 0.1 * theta_(i));
  for (const auto& [name, rate] : params.adaptation_rates) {
    if (!(rate >= 0.0) || !(rate <= kMaxAdaptationRate)) {
      throw std::invalid_argument("dynamics: adaptation rate of " + name + " must be in [0, 10] 1/s");
    }
  }
  if (!(params.leakage >= 0.0) || !(params.leakage <= kMaxAdaptationRate)) {
    throw std::invalid_argument("dynamics: leakage must be in [0, 10] 1/s");
  }
  // Gamma_ii = gamma_i |theta_nom,i| / P_i, P_i = sum_d |Phi_{d,i}(a*, nu*)| s*_d (header).
  regressor_.setZero(4, theta_.size());
  nominal.regressor(params.characteristic_acceleration, params.characteristic_speed, regressor_);
  gain_.resize(theta_.size());
  update_.setZero(theta_.size());
  for (int i = 0; i < theta_.size(); ++i) {
    const double power = regressor_.col(i).cwiseAbs().dot(params.characteristic_sliding);
    gain_(i) = power > 0.0 ? params.rate_of(nominal.parameter_name(i)) * std::abs(theta_(i)) / power : 0.0;
  }
  reset();
}

void AdaptiveDynamicsController::resume() { integral_.setZero(); }

void AdaptiveDynamicsController::reset() {
  if (model_ != nullptr) theta_ = model_->parameters();
  integral_.setZero();
  output_ = DynamicsOutput{};
}

const DynamicsOutput& AdaptiveDynamicsController::step(const BodySpeed& command, const BodySpeed& command_rate,
                                                       const BodySpeed& nu_r, bool actuator_saturated) {
  return step(command, command_rate, nu_r, {actuator_saturated, actuator_saturated, actuator_saturated, actuator_saturated});
}

const DynamicsOutput& AdaptiveDynamicsController::step(const BodySpeed& command, const BodySpeed& command_rate,
                                                       const BodySpeed& nu_r, const std::array<bool, 4>& saturated_axes) {
  if (!command.allFinite() || !command_rate.allFinite() || !nu_r.allFinite()) {
    output_ = DynamicsOutput{};
    return output_;
  }
  const BodySpeed error = nu_r - command;
  const bool any_saturated = saturated_axes[0] || saturated_axes[1] || saturated_axes[2] || saturated_axes[3];
  // Which axes freeze (header, "Anti-windup"): all on any saturation, or each saturated one alone.
  std::array<bool, 4> frozen_axis{};
  for (std::size_t d = 0; d < 4; ++d) {
    frozen_axis[d] = params_.anti_windup && (params_.anti_windup_per_axis ? saturated_axes[d] : any_saturated);
  }
  const bool frozen = frozen_axis[0] && frozen_axis[1] && frozen_axis[2] && frozen_axis[3];
  for (int d = 0; d < 4; ++d) {
    if (!frozen_axis[static_cast<std::size_t>(d)]) integral_(d) += error(d) * dt_;
  }
  const BodySpeed sliding = error + lambda_.cwiseProduct(integral_);
  const BodySpeed reference_acceleration = command_rate - lambda_.cwiseProduct(error);

  model_->regressor(reference_acceleration, nu_r, regressor_);
  Wrench tau = regressor_ * theta_ - kd_.cwiseProduct(sliding);
  if (params_.adapt && !frozen) {
    // theta_hat' = -Gamma Phi^T s (eq. 31), Gamma = diag(gain_), then the projection; the sliding
    // of a frozen axis does not drive it.
    BodySpeed learning = sliding;
    for (int d = 0; d < 4; ++d) {
      if (frozen_axis[static_cast<std::size_t>(d)]) learning(d) = 0.0;
    }
    update_.noalias() = dt_ * gain_.cwiseProduct(regressor_.transpose() * learning);
    if (params_.leakage > 0.0) update_ += (dt_ * params_.leakage) * (theta_ - model_->parameters());
    if (update_.allFinite()) theta_ = (theta_ - update_).cwiseMax(theta_min_).cwiseMin(theta_max_);
  }
  for (int d = 0; d < 4; ++d) {
    if (!std::isfinite(tau(d))) tau(d) = 0.0;
  }
  output_.wrench = tau;
  output_.sliding = sliding;
  output_.speed_error = error;
  return output_;
}

}  // namespace hov::dyn
