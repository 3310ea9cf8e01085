#include "nmpc/nmpc_controller.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/angles.hpp"

namespace hov::nmpc {

NmpcParams NmpcParams::from_yaml(const ConfigNode& node) {
  NmpcParams p;
  p.prediction_horizon = node.get_int("prediction_horizon", p.prediction_horizon, 1, kMaxHorizon);
  p.substeps = node.get_int("substeps", p.substeps, 1, kMaxSubsteps);
  if (node.has("pose_weight")) {
    const std::vector<double> q = node.get_doubles_in("pose_weight", 4, 0.0, kMaxWeight);
    p.pose_weight = Vec4(q[0], q[1], q[2], q[3]);
  }
  p.terminal_weight = node.get_double("terminal_weight", p.terminal_weight, 0.0, kMaxWeight);
  p.thrust_weight = node.get_double("thrust_weight", p.thrust_weight, kMinThrustWeight, kMaxWeight);
  p.sqp_iterations = node.get_int("sqp_iterations", p.sqp_iterations, 1, kMaxSqpIterations);
  p.step_tolerance = node.get_double("step_tolerance", p.step_tolerance, 0.0, 1.0);
  node.finish();
  return p;
}

void validate(const NmpcParams& p) {
  auto fail = [](const std::string& what) { throw std::invalid_argument("nmpc: " + what); };
  if (p.prediction_horizon < 1 || p.prediction_horizon > kMaxHorizon) fail("prediction_horizon outside [1, 40]");
  if (p.substeps < 1 || p.substeps > kMaxSubsteps) fail("substeps outside [1, 20]");
  for (int i = 0; i < 4; ++i) {
    if (!(p.pose_weight(i) >= 0.0 && p.pose_weight(i) <= kMaxWeight)) fail("pose_weight outside [0, 1e6]");
  }
  if (!(p.terminal_weight >= 0.0 && p.terminal_weight <= kMaxWeight)) fail("terminal_weight outside [0, 1e6]");
  if (!(p.thrust_weight >= kMinThrustWeight && p.thrust_weight <= kMaxWeight)) fail("thrust_weight outside [1e-8, 1e6]");
  if (p.sqp_iterations < 1 || p.sqp_iterations > kMaxSqpIterations) fail("sqp_iterations outside [1, 20]");
  if (!(p.step_tolerance >= 0.0 && p.step_tolerance <= 1.0)) fail("step_tolerance outside [0, 1]");
}

// --- prediction model ---

void PredictionModel::configure(const vehicle::VehicleParams& nominal, const alloc::EffectivenessMatrix& effectiveness_si,
                                double dt, int substeps) {
  if (effectiveness_si.rows() != kDof || effectiveness_si.cols() < 1) {
    throw std::invalid_argument("nmpc: the effectiveness matrix must be 4 x n with n >= 1");
  }
  if (!(dt > 0.0) || substeps < 1) throw std::invalid_argument("nmpc: control period and substeps must be positive");
  model_.configure(nominal);
  effectiveness_ = effectiveness_si;
  dt_ = dt;
  substeps_ = substeps;
  set_conditions(ThrusterVector::Ones(effectiveness_.cols()), Vec3::Zero());
}

void PredictionModel::set_conditions(const ThrusterVector& efficiency, const Vec3& current_inertial) {
  const int n = num_thrusters();
  effective_ = effectiveness_;
  for (int i = 0; i < n; ++i) {
    const double w = i < efficiency.size() && std::isfinite(efficiency(i)) ? std::clamp(efficiency(i), 0.0, 1.0) : 1.0;
    effective_.col(i) *= w;
  }
  input_rate_.setZero(8, n);
  input_rate_.bottomRows<4>() = model_.mass_matrix_inverse() * effective_;
  current_ = current_inertial;
}

PredictionModel::State PredictionModel::derivative(const State& x, const Wrench& tau) const {
  State rate;
  const BodySpeed nu = x.tail<4>();
  rate.head<4>() = kinematic_jacobian(x(3)) * nu;
  rate.head<3>() += current_;
  rate.tail<4>() = model_.acceleration(tau, nu);
  return rate;
}

PredictionModel::StateJacobian PredictionModel::state_jacobian(const State& x) const {
  StateJacobian a = StateJacobian::Zero();
  const double psi = x(3), u = x(4), v = x(5);
  const double c = std::cos(psi), s = std::sin(psi);
  // d(J(psi) nu)/dpsi: x' = u cos - v sin, y' = u sin + v cos.
  a(0, 3) = -u * s - v * c;
  a(1, 3) = u * c - v * s;
  a.block<4, 4>(0, 4) = kinematic_jacobian(psi);
  a.block<4, 4>(4, 4) = -model_.mass_matrix_inverse() * model_.velocity_wrench_jacobian(model_.parameters(), x.tail<4>());
  return a;
}

PredictionModel::State PredictionModel::step(const State& x0, const ThrusterVector& thrust, StateJacobian* a,
                                             InputJacobian* b) const {
  const int n = num_thrusters();
  const Wrench tau = effective_ * thrust.head(n);
  const double h = dt_ / substeps_;
  State x = x0;
  if (a != nullptr) a->setIdentity();
  if (b != nullptr) b->setZero(8, n);
  for (int s = 0; s < substeps_; ++s) {
    const State k1 = derivative(x, tau);
    const State x2 = x + 0.5 * h * k1;
    const State k2 = derivative(x2, tau);
    const State x3 = x + 0.5 * h * k2;
    const State k3 = derivative(x3, tau);
    const State x4 = x + h * k3;
    const State k4 = derivative(x4, tau);
    if (a != nullptr || b != nullptr) {
      // Forward sensitivities of this substep, applied to the sensitivities so far (dx/dx0 = *a,
      // dx/dT = *b): dk_i = A(x_i) (dx + c_i h dk_{i-1}) + B_c dT.
      const StateJacobian a1 = state_jacobian(x), a2 = state_jacobian(x2), a3 = state_jacobian(x3), a4 = state_jacobian(x4);
      if (a != nullptr) {
        const StateJacobian d1 = a1 * (*a);
        const StateJacobian d2 = a2 * ((*a) + 0.5 * h * d1);
        const StateJacobian d3 = a3 * ((*a) + 0.5 * h * d2);
        const StateJacobian d4 = a4 * ((*a) + h * d3);
        *a += (h / 6.0) * (d1 + 2.0 * d2 + 2.0 * d3 + d4);
      }
      if (b != nullptr) {
        const InputJacobian e1 = a1 * (*b) + input_rate_;
        const InputJacobian e2 = a2 * ((*b) + 0.5 * h * e1) + input_rate_;
        const InputJacobian e3 = a3 * ((*b) + 0.5 * h * e2) + input_rate_;
        const InputJacobian e4 = a4 * ((*b) + h * e3) + input_rate_;
        *b += (h / 6.0) * (e1 + 2.0 * e2 + 2.0 * e3 + e4);
      }
    }
    x += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  return x;
}

// --- controller ---

void NmpcController::configure(const NmpcParams& params, const vehicle::VehicleParams& nominal,
                               const alloc::EffectivenessMatrix& effectiveness_si, double dt) {
  validate(params);
  params_ = params;
  model_.configure(nominal, effectiveness_si, dt, params.substeps);
  num_thrusters_ = model_.num_thrusters();
  const int np = params.prediction_horizon;
  num_vars_ = num_thrusters_ * np;
  guess_.setZero(num_vars_);
  solution_.setZero(num_vars_);
  prediction_gain_.setZero(4 * np, num_vars_);
  residual_.setZero(4 * np);
  weights_.setZero(4 * np);
  for (int k = 0; k < np; ++k) {
    weights_.segment<4>(4 * k) = params.pose_weight * (k == np - 1 ? 1.0 + params.terminal_weight : 1.0);
  }
  weighted_gain_.setZero(4 * np, num_vars_);
  hessian_.setZero(num_vars_, num_vars_);
  gradient_.setZero(num_vars_);
  constraint_matrix_.setZero(2 * num_vars_, num_vars_);
  constraint_matrix_.topRows(num_vars_).setIdentity();
  constraint_matrix_.bottomRows(num_vars_) = -Eigen::MatrixXd::Identity(num_vars_, num_vars_);
  constraint_bound_ = Eigen::VectorXd::Constant(2 * num_vars_, -1.0);
  no_equalities_.setZero(0, num_vars_);
  no_equalities_rhs_.setZero(0);
  for (auto& b : b_) b.setZero(8, num_thrusters_);
  thrust_.setZero(num_thrusters_);
  qp_.configure(num_vars_, 0, 2 * num_vars_);
  output_ = NmpcOutput{};
  output_.thrust = ThrusterVector::Zero(num_thrusters_);
  failures_ = 0;
}

void NmpcController::reset() {
  guess_.setZero();
  solution_.setZero();
}

bool NmpcController::build_problem(const NmpcInput& input) {
  const int np = params_.prediction_horizon;
  const int n = num_thrusters_;
  PredictionModel::State x;
  x.head<4>() = input.pose;
  x.tail<4>() = input.speed_through_water;
  // Simulate the guess, keeping the sensitivities of every period.
  for (int k = 0; k < np; ++k) {
    thrust_ = guess_.segment(k * n, n);
    x = model_.step(x, thrust_, &a_[static_cast<std::size_t>(k)], &b_[static_cast<std::size_t>(k)]);
    const ref::ReferencePoint& point = input.preview->points[static_cast<std::size_t>(k + 1)];
    residual_.segment<3>(4 * k) = x.head<3>() - point.pose.head<3>();
    residual_(4 * k + 3) = wrap_angle(x(3) - point.pose(3));
  }
  if (!residual_.allFinite()) return false;
  // G_kj = C A_{k-1} ... A_{j+1} B_j (row block k: pose after period k + 1, column block j).
  prediction_gain_.setZero();
  for (int j = 0; j < np; ++j) {
    transition_.setIdentity();
    for (int k = j; k < np; ++k) {
      if (k > j) transition_ = a_[static_cast<std::size_t>(k)] * transition_;
      prediction_gain_.block(4 * k, n * j, 4, n).noalias() =
          (transition_ * b_[static_cast<std::size_t>(j)]).topRows<4>();
    }
  }
  // H = 2 (G' Qbar G + rho_T I), g = 2 G' Qbar (e^0 - G U^0).
  weighted_gain_.noalias() = weights_.asDiagonal() * prediction_gain_;
  hessian_.noalias() = 2.0 * prediction_gain_.transpose() * weighted_gain_;
  hessian_.diagonal().array() += 2.0 * params_.thrust_weight;
  residual_.noalias() -= prediction_gain_ * guess_;
  gradient_.noalias() = 2.0 * weighted_gain_.transpose() * residual_;
  return hessian_.allFinite() && gradient_.allFinite();
}

const NmpcOutput& NmpcController::step(const NmpcInput& input) {
  const int n = num_thrusters_;
  const int np = params_.prediction_horizon;
  output_.sqp_iterations = 0;
  output_.qp_iterations = 0;
  output_.solver_ok = true;
  // The guess: the previous solution shifted by one period, its last block repeated.
  for (int k = 0; k + 1 < np; ++k) guess_.segment(k * n, n) = solution_.segment((k + 1) * n, n);
  guess_.segment((np - 1) * n, n) = solution_.segment((np - 1) * n, n);
  const bool usable = input.preview != nullptr && input.preview->count >= np + 1 && input.pose.allFinite() &&
                      input.speed_through_water.allFinite() && input.current_estimate.allFinite();
  if (usable) {
    if (input.efficiency.size() == n) {
      model_.set_conditions(input.efficiency, input.current_estimate);
    } else {
      thrust_.setOnes(n);  // no report: every thruster healthy
      model_.set_conditions(thrust_, input.current_estimate);
    }
    for (int iteration = 0; iteration < params_.sqp_iterations; ++iteration) {
      if (!build_problem(input)) {
        output_.solver_ok = false;
        break;
      }
      const qp::QpResult result =
          qp_.solve(hessian_, gradient_, no_equalities_, no_equalities_rhs_, constraint_matrix_, constraint_bound_, solution_);
      last_status_ = result.status;
      ++output_.sqp_iterations;
      output_.qp_iterations += result.iterations;
      if (result.status != qp::QpStatus::kOptimal || !solution_.allFinite()) {
        output_.solver_ok = false;
        break;
      }
      output_.cost = result.objective;
      const double change = (solution_ - guess_).cwiseAbs().maxCoeff();
      guess_ = solution_;
      if (change < params_.step_tolerance) break;
    }
  } else {
    output_.solver_ok = false;
  }
  if (!output_.solver_ok) {
    // Safe output: the shifted previous plan (within the bounds by construction).
    ++failures_;
    solution_ = guess_;
  }
  output_.thrust = solution_.head(n).cwiseMax(-1.0).cwiseMin(1.0);
  thrust_ = output_.thrust;
  output_.wrench = model_.delivered(thrust_);
  return output_;
}

}  // namespace hov::nmpc
