#include "vehicle/vehicle_simulator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hov::vehicle {

SimulatorParams SimulatorParams::from_yaml(const ConfigNode& node) {
  SimulatorParams p;
  p.substeps = node.get_int("substeps", p.substeps, 1, 1000);
  p.thrust_limit = node.get_double("thrust_limit", p.thrust_limit, 0.0, 1e3);
  p.thrust_disturbance = node.get_double("thrust_disturbance", p.thrust_disturbance, 0.0, 1.0);
  p.seed = node.get_uint64("seed", p.seed);
  node.finish();
  return p;
}

void VehicleSimulator::configure(const VehicleParams& vehicle, const alloc::EffectivenessMatrix& effectiveness_si,
                                 const SimulatorParams& params) {
  if (effectiveness_si.rows() != kDof) throw std::invalid_argument("vehicle: effectiveness must have 4 rows (X Y Z N)");
  if (effectiveness_si.cols() < 1) throw std::invalid_argument("vehicle: no thrusters");
  if (params.substeps < 1) throw std::invalid_argument("vehicle: substeps must be >= 1");
  model_.configure(vehicle);
  effectiveness_ = effectiveness_si;
  params_ = params;
  efficiency_ = ThrusterVector::Ones(effectiveness_.cols());
  applied_thrust_ = ThrusterVector::Zero(effectiveness_.cols());
  random_.reseed(params.seed);
  reset(Pose::Zero(), BodySpeed::Zero(), Vec3::Zero());
}

void VehicleSimulator::reset(const Pose& pose, const BodySpeed& speed_through_water, const Vec3& current, double time) {
  state_.time = time;
  start_time_ = time;
  steps_ = 0;
  random_.reseed(params_.seed);
  state_.pose = pose;
  state_.speed_through_water = speed_through_water;
  state_.speed_over_ground = speed_through_water + current_in_body(current, pose(3));
  applied_wrench_.setZero();
  applied_thrust_.setZero();
}

void VehicleSimulator::set_efficiency(const ThrusterVector& efficiency) {
  const int n = static_cast<int>(efficiency_.size());
  for (int i = 0; i < n && i < efficiency.size(); ++i) {
    const double w = efficiency(i);
    efficiency_(i) = std::isfinite(w) ? std::clamp(w, 0.0, 1.0) : 0.0;
  }
}

const VehicleState& VehicleSimulator::step(const ThrusterVector& thrust_command, const Vec3& current, double dt) {
  const int n = static_cast<int>(efficiency_.size());
  for (int i = 0; i < n; ++i) {
    double t = i < thrust_command.size() ? thrust_command(i) : 0.0;
    if (!std::isfinite(t)) t = 0.0;
    if (params_.thrust_disturbance > 0) t *= 1.0 + params_.thrust_disturbance * random_.uniform(-1.0, 1.0);
    if (params_.thrust_limit > 0) t = std::clamp(t, -params_.thrust_limit, params_.thrust_limit);
    applied_thrust_(i) = t * efficiency_(i);
  }
  applied_wrench_ = effectiveness_ * applied_thrust_;

  const int substeps = params_.substeps;
  const double h = dt / substeps;
  Pose eta = state_.pose;
  BodySpeed nu = state_.speed_through_water;
  const Wrench& tau = applied_wrench_;
  auto pose_rate = [&](const Pose& e, const BodySpeed& v) -> Pose {
    Pose rate = kinematic_jacobian(e(3)) * v;
    rate(0) += current.x();
    rate(1) += current.y();
    rate(2) += current.z();
    return rate;
  };
  for (int s = 0; s < substeps; ++s) {
    const Pose k1e = pose_rate(eta, nu);
    const BodySpeed k1v = model_.acceleration(tau, nu);
    const Pose e2 = eta + 0.5 * h * k1e;
    const BodySpeed v2 = nu + 0.5 * h * k1v;
    const Pose k2e = pose_rate(e2, v2);
    const BodySpeed k2v = model_.acceleration(tau, v2);
    const Pose e3 = eta + 0.5 * h * k2e;
    const BodySpeed v3 = nu + 0.5 * h * k2v;
    const Pose k3e = pose_rate(e3, v3);
    const BodySpeed k3v = model_.acceleration(tau, v3);
    const Pose e4 = eta + h * k3e;
    const BodySpeed v4 = nu + h * k3v;
    const Pose k4e = pose_rate(e4, v4);
    const BodySpeed k4v = model_.acceleration(tau, v4);
    eta += (h / 6.0) * (k1e + 2.0 * k2e + 2.0 * k3e + k4e);
    nu += (h / 6.0) * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
  }
  ++steps_;
  state_.time = start_time_ + static_cast<double>(steps_) * dt;
  state_.pose = eta;
  state_.speed_through_water = nu;
  state_.speed_over_ground = nu + current_in_body(current, eta(3));
  return state_;
}

}  // namespace hov::vehicle
