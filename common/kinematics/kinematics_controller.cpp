#include "kinematics/kinematics_controller.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/angles.hpp"

namespace hov::kin {

const char* to_string(KinematicsType type) {
  switch (type) {
    case KinematicsType::kQpsoMpc: return "qpso_mpc";
    case KinematicsType::kQpMpc: return "qp_mpc";
    case KinematicsType::kTraditional: return "traditional";
  }
  return "?";
}

namespace {
Vec4 vec4(const std::vector<double>& v) { return Vec4(v[0], v[1], v[2], v[3]); }
std::vector<double> list(const Vec4& v) { return {v(0), v(1), v(2), v(3)}; }
}  // namespace

KinematicsParams KinematicsParams::from_yaml(const ConfigNode& node) {
  KinematicsParams p;
  const std::string type = node.get_choice("type", "qpso_mpc", {"qpso_mpc", "qp_mpc", "traditional"});
  p.type = type == "qpso_mpc" ? KinematicsType::kQpsoMpc
           : type == "qp_mpc" ? KinematicsType::kQpMpc
                              : KinematicsType::kTraditional;
  p.prediction_horizon = node.get_int("prediction_horizon", p.prediction_horizon, 1, ref::kMaxPreview - 1);
  p.control_horizon = node.get_int("control_horizon", p.control_horizon, 1, 40);
  if (p.control_horizon > p.prediction_horizon) node.fail("control_horizon", "must not exceed prediction_horizon");
  // Weights: relative, so bounded to six decades (beyond that the QP's Hessian is numerically
  // singular or overflows); speeds and increments: what an HOV can do (m/s, rad/s; per period).
  p.pose_weight = vec4(node.get_doubles("pose_weight", list(p.pose_weight), 4, 0.0, kMaxWeight));
  p.speed_error_weight = vec4(node.get_doubles("speed_error_weight", list(p.speed_error_weight), 4, 0.0, kMaxWeight));
  p.increment_weight = vec4(node.get_doubles("increment_weight", list(p.increment_weight), 4, kMinIncrementWeight, kMaxWeight));
  p.terminal_weight = node.get_double("terminal_weight", p.terminal_weight, 0.0, kMaxWeight);
  p.speed_min = vec4(node.get_doubles("speed_min", list(p.speed_min), 4, -kMaxSpeedLimit, kMaxSpeedLimit));
  p.speed_max = vec4(node.get_doubles("speed_max", list(p.speed_max), 4, -kMaxSpeedLimit, kMaxSpeedLimit));
  p.increment_max = vec4(node.get_doubles("increment_max", list(p.increment_max), 4, 0.0, kMaxSpeedLimit));
  for (int d = 0; d < 4; ++d) {
    if (!(p.speed_min(d) < 0)) node.fail("speed_min", "lower speed limits must be < 0");
    if (!(p.speed_max(d) > 0)) node.fail("speed_max", "upper speed limits must be > 0");
    if (!(p.increment_max(d) > 0)) node.fail("increment_max", "increment bounds must be > 0");
  }
  if (auto qpso = node.optional_child("qpso")) {
    p.qpso.population = qpso->get_int("population", p.qpso.population, 2, 10000);
    p.qpso.iterations = qpso->get_int("iterations", p.qpso.iterations, 1, 100000);
    // QPSO converges only for beta below about 1.78 (Sun et al.).
    p.qpso.beta_start = qpso->get_double("beta_start", p.qpso.beta_start, 1e-3, 1.7);
    p.qpso.beta_end = qpso->get_double("beta_end", p.qpso.beta_end, 1e-3, 1.7);
    qpso->finish();
  }
  p.seed = node.get_uint64("seed", p.seed);
  p.traditional_gain = node.get_double("traditional_gain", p.traditional_gain, 0.0, 100.0);
  p.traditional_rate_time_constant =
      node.get_double("traditional_rate_time_constant", p.traditional_rate_time_constant, 0.0, kMaxRateTimeConstant);
  p.linearise_at_vehicle_heading = node.get_bool("linearise_at_vehicle_heading", p.linearise_at_vehicle_heading);
  p.linearise_along_prediction = node.get_bool("linearise_along_prediction", p.linearise_along_prediction);
  // s; that it is a multiple of the control period is checked by the scenario, which knows T.
  p.prediction_step = node.get_double("prediction_step", p.prediction_step, 0.0, kMaxPredictionStep);
  if (auto disturbance = node.optional_child("disturbance")) {
    p.disturbance.enabled = disturbance->get_bool("enabled", true);
    p.disturbance.time_constant =
        disturbance->get_double("time_constant", p.disturbance.time_constant, 0.1, kMaxDisturbanceTimeConstant);
    p.disturbance.max = disturbance->get_double("max", p.disturbance.max, 0.0, kMaxSpeedLimit);
    disturbance->finish();
  }
  if (auto fault_aware = node.optional_child("fault_aware")) p.fault_aware = FaultAwareParams::from_yaml(*fault_aware);
  node.finish();
  return p;
}

void KinematicsController::configure(const KinematicsParams& params, double dt) {
  if (!(dt > 0)) throw std::invalid_argument("kinematics: control period must be > 0");
  if (params.prediction_horizon < 1 || params.prediction_horizon >= ref::kMaxPreview) {
    throw std::invalid_argument("kinematics: prediction_horizon out of range");
  }
  if (params.control_horizon < 1 || params.control_horizon > params.prediction_horizon) {
    throw std::invalid_argument("kinematics: control_horizon must be in [1, prediction_horizon]");
  }
  if (!(params.traditional_rate_time_constant >= 0.0) || !(params.traditional_rate_time_constant <= kMaxRateTimeConstant)) {
    throw std::invalid_argument("kinematics: traditional_rate_time_constant must be in [0, 100] s");
  }
  const double step = preview_spacing(params, dt);
  const double ratio = step / dt;
  if (!(step <= kMaxPredictionStep + 1e-12) || !(ratio >= 1.0 - 1e-9) || std::abs(ratio - std::round(ratio)) > 1e-6) {
    throw std::invalid_argument("kinematics: prediction_step must be a multiple of the control period, at most 2 s");
  }
  if (params.disturbance.enabled && (!(params.disturbance.time_constant >= 0.1) || !(params.disturbance.max >= 0.0))) {
    throw std::invalid_argument("kinematics: disturbance time_constant must be >= 0.1 s and max >= 0");
  }
  params_ = params;
  dt_ = dt;
  step_ = step;
  step_ratio_ = std::round(ratio);
  ramp_ = step_ratio_ > 1.0 ? 0.5 : 1.0;
  speed_min_ = params.speed_min;
  speed_max_ = params.speed_max;
  increment_max_ = params.increment_max;
  const int np = params.prediction_horizon, nc = params.control_horizon;
  num_vars_ = 4 * nc;
  const int n = num_vars_;
  prediction_gain_.setZero(8 * np, n);
  prediction_free_.setZero(8 * np);
  weights_.setZero(8 * np);
  for (int i = 0; i < np; ++i) {
    const double factor = (i == np - 1) ? 1.0 + params.terminal_weight : 1.0;
    weights_.segment<4>(8 * i) = factor * params.pose_weight;
    weights_.segment<4>(8 * i + 4) = params.speed_error_weight;
  }
  weighted_gain_.setZero(8 * np, n);
  hessian_.setZero(n, n);
  gradient_.setZero(n);
  // A_in x >= b_in: [I; -I; S; -S], S the cumulative-sum map from increments to speeds.
  constraint_matrix_.setZero(4 * n, n);
  constraint_bound_.setZero(4 * n);
  for (int j = 0; j < nc; ++j) {
    for (int d = 0; d < 4; ++d) {
      const int row = 4 * j + d;
      constraint_matrix_(row, row) = 1.0;
      constraint_matrix_(n + row, row) = -1.0;
      for (int jj = 0; jj <= j; ++jj) {
        constraint_matrix_(2 * n + row, 4 * jj + d) = 1.0;
        constraint_matrix_(3 * n + row, 4 * jj + d) = -1.0;
      }
    }
  }
  no_equalities_.setZero(0, n);
  no_equalities_rhs_.setZero(0);
  increments_.setZero(n);
  candidate_.setZero(n);
  scratch_.setZero(8 * np);
  lower_.setZero(n);
  upper_.setZero(n);
  set_limits(params.speed_max.cwiseMax(-params.speed_min), params.increment_max);
  initial_particles_.setZero(n, 2);
  qp_.configure(n, 0, 4 * n);
  qpso_.configure(n, params.qpso);
  random_.reseed(params.seed);
  reset();
}

void KinematicsController::set_limits(const Vec4& speed_limit, const Vec4& increment_limit) {
  for (int d = 0; d < 4; ++d) {
    // Narrowed into the configured limits, never widened; NaN keeps the configured one.
    const double speed = std::isnan(speed_limit(d)) ? params_.speed_max(d) : std::max(0.0, speed_limit(d));
    speed_min_(d) = std::max(params_.speed_min(d), -speed);
    speed_max_(d) = std::min(params_.speed_max(d), speed);
    const double increment = std::isnan(increment_limit(d)) ? params_.increment_max(d) : std::max(0.0, increment_limit(d));
    increment_max_(d) = std::min(params_.increment_max(d), increment);
  }
  const int nc = params_.control_horizon;
  for (int j = 0; j < nc; ++j) {
    lower_.segment<4>(4 * j) = -step_ratio_ * increment_max_;
    upper_.segment<4>(4 * j) = step_ratio_ * increment_max_;
  }
}

void KinematicsController::reset(const BodySpeed& previous_command) {
  for (int d = 0; d < 4; ++d) {
    const double v = std::isfinite(previous_command(d)) ? previous_command(d) : 0.0;
    previous_command_(d) = std::clamp(v, params_.speed_min(d), params_.speed_max(d));
  }
  disturbance_.setZero();
  have_last_ = false;
  increments_.setZero();
  output_ = KinematicsOutput{};
  output_.speed_command = previous_command_;
}

void KinematicsController::hold_command() {
  output_.speed_command = previous_command_;
  output_.command_rate.setZero();
  output_.solver_ok = false;
}

void KinematicsController::repair(Eigen::Ref<Eigen::VectorXd> x) const {
  const int nc = params_.control_horizon;
  for (int d = 0; d < 4; ++d) {
    double speed = previous_command_(d);
    for (int j = 0; j < nc; ++j) {
      const int i = 4 * j + d;
      const double increment = step_ratio_ * increment_max_(d);
      const double lo = std::max(-increment, std::min(speed_min_(d) - speed, increment));
      const double hi = std::min(increment, std::max(speed_max_(d) - speed, -increment));
      double value = std::isfinite(x(i)) ? x(i) : 0.0;
      value = std::clamp(value, lo, hi);
      x(i) = value;
      speed += value;
    }
  }
}

void KinematicsController::build_problem(const KinematicsInput& input) {
  const int np = params_.prediction_horizon, nc = params_.control_horizon;
  const ref::ReferencePreview& preview = *input.preview;
  Vec4 current;
  current << input.current_estimate, 0.0;
  if (params_.disturbance.enabled) current += disturbance_;  // c_hat + d_hat (header, part 3)
  const double dt = step_;  // the model's step T_p

  Vec4 error = input.pose - preview.points[0].pose;
  error(3) = wrap_angle(error(3));
  prediction_gain_.setZero();
  // Recursion over the horizon on one 4-row block at a time: block i holds eta~(i+1).
  Vec4 free = error;
  // Linearisation heading: the reference heading shifted by the present heading error (held over
  // the 1 s horizon). With heading_offset = 0 this is the paper's linearisation about the reference
  // point; the offset keeps the position feedback in the vehicle's own body frame, which matters
  // when the heading error is large (a heading step, or a start far off the track).
  double heading_offset = params_.linearise_at_vehicle_heading ? error(3) : 0.0;
  // Along the prediction (header, part 3): the heading the last plan predicts for node i.
  double predicted_heading = input.pose(3);
  double predicted_rate = previous_command_(3);
  for (int i = 0; i < np; ++i) {
    const ref::ReferencePoint& point = preview.points[static_cast<std::size_t>(i)];
    const ref::ReferencePoint& next = preview.points[static_cast<std::size_t>(i + 1)];
    if (params_.linearise_along_prediction) {
      heading_offset = wrap_angle(predicted_heading - point.pose(3));
      if (i < nc) predicted_rate += increments_(4 * i + 3);
      predicted_heading += dt * (predicted_rate + current(3));
    }
    const double psi = point.pose(3) + heading_offset;
    const double c = std::cos(psi), s = std::sin(psi);
    const Mat4 jacobian = kinematic_jacobian(psi);
    const Vec4 reference_speed = jacobian.transpose() * (point.pose_rate - current);  // J^-1 = J^T (eq. 5-6)
    if (i == 0) output_.reference_speed = reference_speed;
    // Column psi of A_i - I (eq. 8), times T.
    Vec4 a_column;
    a_column << dt * (-reference_speed(0) * s - reference_speed(1) * c),
        dt * (reference_speed(0) * c - reference_speed(1) * s), 0.0, 0.0;
    Vec4 offset = point.pose + dt * point.pose_rate - next.pose;
    offset(3) = wrap_angle(offset(3));
    const Mat4 b = dt * jacobian;
    // Free response: f(i+1) = f(i) + a_i (f_psi(i) - offset_psi) + B_i (v(k-1) - v_d,i) + d_i
    const double free_psi = free(3);
    free = free + a_column * (free_psi - heading_offset) + b * (previous_command_ - reference_speed) + offset;
    prediction_free_.segment<4>(8 * i) = free;
    // Speed error v~(i) = v(k-1) - v_d,i + S_i Delta V.
    prediction_free_.segment<4>(8 * i + 4) = previous_command_ - reference_speed;
    const int last = std::min(i, nc - 1);
    for (int j = 0; j <= last; ++j) prediction_gain_.block<4, 4>(8 * i + 4, 4 * j).setIdentity();
    // Forced response: G(i+1) = A_i G(i) + B_i S_i
    auto block = prediction_gain_.middleRows<4>(8 * i);
    if (i > 0) {
      block = prediction_gain_.middleRows<4>(8 * (i - 1));
      block.noalias() += a_column * prediction_gain_.row(8 * (i - 1) + 3);  // rows differ: no aliasing
    }
    for (int j = 0; j <= last; ++j) block.middleCols<4>(4 * j) += j == i ? ramp_ * b : b;  // ramp: dv_i counts half
  }
  weighted_gain_.noalias() = weights_.asDiagonal() * prediction_gain_;
  hessian_.noalias() = prediction_gain_.transpose() * weighted_gain_;
  for (int j = 0; j < num_vars_; ++j) hessian_(j, j) += params_.increment_weight(j % 4);
  hessian_ *= 2.0;
  scratch_ = weights_.cwiseProduct(prediction_free_);
  gradient_.noalias() = prediction_gain_.transpose() * scratch_;
  gradient_ *= 2.0;
  constant_cost_ = prediction_free_.dot(scratch_);
  // Speed limits relative to v(k-1); a node the increments cannot bring inside yet gets the bound
  // they can reach (header, part 3: fault-aware limits), which leaves the limits in effect unchanged
  // whenever v(k-1) lies within them.
  const int n = num_vars_;
  for (int j = 0; j < nc; ++j) {
    for (int d = 0; d < 4; ++d) {
      const int row = 4 * j + d;
      const double increment = step_ratio_ * increment_max_(d);
      const double reach = (j + 1) * increment;
      constraint_bound_(row) = -increment;
      constraint_bound_(n + row) = -increment;
      constraint_bound_(2 * n + row) = std::min(speed_min_(d), previous_command_(d) + reach) - previous_command_(d);
      constraint_bound_(3 * n + row) = previous_command_(d) - std::max(speed_max_(d), previous_command_(d) - reach);
    }
  }
}

double KinematicsController::objective(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  double quadratic = 0.0;  // x'Hx without a heap temporary
  for (int i = 0; i < num_vars_; ++i) quadratic += x(i) * hessian_.col(i).dot(x);  // H symmetric
  return 0.5 * quadratic + gradient_.dot(x) + constant_cost_;
}

double KinematicsController::solve_exact_last(Eigen::Ref<Eigen::VectorXd> x) {
  const qp::QpResult result =
      qp_.solve(hessian_, gradient_, no_equalities_, no_equalities_rhs_, constraint_matrix_, constraint_bound_, x);
  output_.iterations = result.iterations;
  if (result.status != qp::QpStatus::kOptimal) {
    x.setZero();
    output_.solver_ok = false;
  } else {
    output_.solver_ok = true;
  }
  return objective(x);
}

double KinematicsController::solve_qpso_last(Eigen::Ref<Eigen::VectorXd> x) {
  const int n = num_vars_;
  // Warm start: the previous solution shifted by one period, and the zero increment.
  initial_particles_.col(0).head(n - 4) = increments_.tail(n - 4);
  initial_particles_.col(0).tail<4>().setZero();
  initial_particles_.col(1).setZero();
  auto cost = [this](const Eigen::Ref<const Eigen::VectorXd>& v) {
    scratch_.head(num_vars_).noalias() = hessian_ * v;
    return 0.5 * v.dot(scratch_.head(num_vars_)) + gradient_.dot(v);
  };
  auto fix = [this](Eigen::Ref<Eigen::VectorXd> v) { repair(v); };
  qpso_.minimise(cost, fix, lower_, upper_, initial_particles_, random_, x);
  output_.iterations = params_.qpso.iterations;
  output_.solver_ok = true;
  return objective(x);
}

const KinematicsOutput& KinematicsController::step_traditional(const KinematicsInput& input) {
  const ref::ReferencePoint& point = input.preview->points[0];
  Vec4 error = input.pose - point.pose;
  error(3) = wrap_angle(error(3));
  const Mat4 jacobian = kinematic_jacobian(input.pose(3));
  const Vec4 inertial = point.pose_rate - params_.traditional_gain * error;
  BodySpeed command = jacobian.transpose() * inertial - current_in_body(input.current_estimate, input.pose(3));
  output_.reference_speed = kinematic_jacobian(point.pose(3)).transpose() * point.pose_rate -
                            current_in_body(input.current_estimate, point.pose(3));
  for (int d = 0; d < 4; ++d) {
    if (!std::isfinite(command(d))) command(d) = previous_command_(d);
  }
  // v_c' through the stated first-order filter of the command's difference (header).
  const BodySpeed difference_rate = (command - previous_command_) / dt_;
  const double blend = dt_ / (params_.traditional_rate_time_constant + dt_);
  output_.command_rate += blend * (difference_rate - output_.command_rate);
  if (!output_.command_rate.allFinite()) output_.command_rate.setZero();
  output_.speed_command = command;
  output_.cost = error.squaredNorm();
  output_.iterations = 0;
  output_.solver_ok = true;
  previous_command_ = command;
  return output_;
}

const KinematicsOutput& KinematicsController::step(const KinematicsInput& input) {
  if (input.preview == nullptr || input.preview->count < preview_points_needed()) {
    // Not enough preview: hold the last command (documented safe behaviour).
    hold_command();
    return output_;
  }
  if (params_.type == KinematicsType::kTraditional) return step_traditional(input);
  if (params_.disturbance.enabled) update_disturbance(input);
  for (int d = 0; d < 4; ++d) {
    // A lost axis follows the vehicle (header, part 3).
    if (axis_lost(d) && std::isfinite(input.speed_through_water(d))) {
      previous_command_(d) = std::clamp(input.speed_through_water(d), params_.speed_min(d), params_.speed_max(d));
    }
  }
  build_problem(input);
  candidate_.setZero();
  if (!hessian_.allFinite() || !gradient_.allFinite()) {
    // Non-finite problem data (a pose, preview or estimate out of range): no solver sees it, the
    // command is held, as when the problem is infeasible.
    hold_command();
    output_.iterations = 0;
    return output_;
  }
  if (params_.type == KinematicsType::kQpMpc) {
    output_.cost = solve_exact_last(candidate_);
  } else {
    output_.cost = solve_qpso_last(candidate_);
  }
  increments_ = candidate_;
  // Receding horizon (eq. 20-21): v_c(k) = v_c(k-1) + dv_0, so v_c' = dv_0 / T exactly; with a
  // prediction step T_p > T the ramp's first period, dv_0 T / T_p, and v_c' = dv_0 / T_p (header, part 3).
  if (step_ratio_ > 1.0) {
    output_.command_rate = increments_.head<4>() / step_;
    for (int d = 0; d < 4; ++d) {
      // Outside narrowed limits the ramp towards node 1 would approach them without end: the
      // period's command is also kept within what one increment can reach of the limits.
      const double before = previous_command_(d);
      const double ramped = before + increments_(d) / step_ratio_;
      const double lo = std::min(speed_min_(d), before + increment_max_(d));
      const double hi = std::max(speed_max_(d), before - increment_max_(d));
      previous_command_(d) = std::clamp(ramped, lo, hi);
      if (previous_command_(d) != ramped) output_.command_rate(d) = (previous_command_(d) - before) / dt_;
    }
  } else {
    previous_command_ += increments_.head<4>();
    output_.command_rate = increments_.head<4>() / dt_;
  }
  output_.speed_command = previous_command_;
  return output_;
}

void KinematicsController::update_disturbance(const KinematicsInput& input) {
  // d_hat(k) = sat(d_hat(k-1) + (eta(k) - eta_pred(k)) / tau_d) (header, part 3); previous_command_
  // is still v_c(k-1), what acted over [t_k-1, t_k]. Non-finite
  // inputs skip the update (the estimate is kept).
  if (have_last_ && input.pose.allFinite() && input.current_estimate.allFinite()) {
    Vec4 drift;
    drift << last_current_, 0.0;
    const Pose predicted = last_pose_ + dt_ * (kinematic_jacobian(last_pose_(3)) * previous_command_ + drift + disturbance_);
    Vec4 innovation = input.pose - predicted;
    innovation(3) = wrap_angle(innovation(3));
    const Vec4 next = disturbance_ + innovation / params_.disturbance.time_constant;
    if (next.allFinite()) {
      disturbance_ = next.cwiseMax(-params_.disturbance.max).cwiseMin(params_.disturbance.max);
    }
  }
  have_last_ = input.pose.allFinite() && input.current_estimate.allFinite();
  last_pose_ = input.pose;
  last_current_ = input.current_estimate;
}

}  // namespace hov::kin
