#include "dynamics/adaptive_controller.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hov::dyn {

AdaptiveParams AdaptiveParams::from_yaml(const ConfigNode& node) {
  AdaptiveParams p;
  p.lambda = node.get_double("lambda", p.lambda, 0.0, 100.0);
  p.gamma = node.get_double("gamma", p.gamma, 0.0, 1e6);
  p.kd = node.get_double("kd", p.kd, 0.0, 1e9);
  p.parameter_bound = node.get_double("parameter_bound", p.parameter_bound, 0.0, 100.0);
  p.adapt = node.get_bool("adapt", p.adapt);
  p.anti_windup = node.get_bool("anti_windup", p.anti_windup);
  node.finish();
  return p;
}

void AdaptiveDynamicsController::configure(const AdaptiveParams& params, const vehicle::HydrodynamicModel& nominal,
                                           double dt) {
  if (!(dt > 0)) throw std::invalid_argument("dynamics: control period must be > 0");
  if (params.lambda < 0 || params.gamma < 0 || params.kd < 0) {
    throw std::invalid_argument("dynamics: lambda, gamma and kd must be >= 0");
  }
  params_ = params;
  model_ = &nominal;
  dt_ = dt;
  theta_ = nominal.parameters();
  theta_min_ = theta_ - params.parameter_bound * theta_.cwiseAbs();
  theta_max_ = theta_ + params.parameter_bound * theta_.cwiseAbs();
  // Inertias stay positive whatever the bound.
  for (int i = 0; i < 4; ++i) theta_min_(i) = std::max(theta_min_(i), 0.1 * theta_(i));
  regressor_.setZero(4, theta_.size());
  reset();
}

void AdaptiveDynamicsController::resume() {
  integral_.setZero();
  previous_command_.setZero();
  has_previous_ = false;
}

void AdaptiveDynamicsController::reset() {
  if (model_ != nullptr) theta_ = model_->parameters();
  integral_.setZero();
  previous_command_.setZero();
  has_previous_ = false;
  output_ = DynamicsOutput{};
}

const DynamicsOutput& AdaptiveDynamicsController::step(const BodySpeed& command, const BodySpeed& nu_r,
                                                       bool actuator_saturated) {
  const BodySpeed command_rate = has_previous_ ? BodySpeed((command - previous_command_) / dt_) : BodySpeed::Zero();
  previous_command_ = command;
  has_previous_ = true;

  const BodySpeed error = nu_r - command;
  const bool frozen = params_.anti_windup && actuator_saturated;
  if (!frozen) integral_ += error * dt_;
  const BodySpeed sliding = error + params_.lambda * integral_;
  const BodySpeed reference_acceleration = command_rate - params_.lambda * error;

  model_->regressor(reference_acceleration, nu_r, regressor_);
  Wrench tau = regressor_ * theta_ - params_.kd * sliding;
  if (params_.adapt && !frozen) {
    theta_.noalias() -= (params_.gamma * dt_) * (regressor_.transpose() * sliding);
    theta_ = theta_.cwiseMax(theta_min_).cwiseMin(theta_max_);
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
