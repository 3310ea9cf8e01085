#include "sim/closed_loop.hpp"

#include "core/angles.hpp"

namespace hov::sim {

namespace {
double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}
}  // namespace

void ClosedLoop::configure(const Scenario& scenario) {
  diverged_ = false;
  diverged_step_ = -1;
  scenario_ = scenario.with_derived_seeds();
  const double dt = scenario_.control_period;
  vehicle_.configure(scenario_.vehicle, scenario_.thrusters.effectiveness, scenario_.simulator);
  current_.configure(scenario_.current, scenario_.seed_for(Scenario::SeedStream::current));
  reference_.configure(scenario_.reference);
  observer_.configure(scenario_.observer, dt);
  kinematics_.configure(scenario_.kinematics, dt);
  nominal_model_.configure(scenario_.nominal_vehicle());
  if (scenario_.kinematics.fault_aware.enabled) {
    fault_aware_.configure(scenario_.kinematics.fault_aware, nominal_model_, scenario_.thrusters, scenario_.allocator,
                           scenario_.kinematics.speed_max.cwiseMax(-scenario_.kinematics.speed_min),
                           scenario_.kinematics.increment_max, dt);
    kinematics_.set_limits(fault_aware_.speed_limit(), fault_aware_.increment_limit());
  }
  if (scenario_.governor.enabled) governor_.configure(scenario_.governor, reference_, dt);
  last_estimate_.setZero();
  dynamics_.configure(scenario_.dynamics, nominal_model_, dt);
  allocator_.configure(scenario_.thrusters.normalised, scenario_.allocator);
  if (scenario_.controller == ControllerType::kNmpc) {
    nmpc_.configure(scenario_.nmpc, scenario_.nominal_vehicle(), scenario_.thrusters.effectiveness, dt);
  }
  const int n = scenario_.thrusters.size();
  faults_.configure(scenario_.faults, n);
  if (scenario_.diagnosis_enabled) {
    diagnoser_.configure(scenario_.diagnosis, scenario_.detector_vehicle(), scenario_.thrusters.effectiveness, dt);
  }
  diagnosed_ = ThrusterVector::Ones(n);
  handled_ = faults_.allocation_weights();
  handled_changed_ = false;
  allocator_.set_efficiency(handled_);
  vehicle_.set_efficiency(faults_.efficiency());
  vehicle_.reset(scenario_.initial_pose, scenario_.initial_speed_through_water, current_.velocity());
  observer_.reset(scenario_.initial_pose);
  kinematics_.reset(scenario_.initial_speed_through_water);
  last_saturated_ = false;
  last_saturated_axes_ = {false, false, false, false};
  limits_efficiency_ = handled_;
  total_steps_ = scenario_.total_steps();
  steps_done_ = 0;
  record_ = StepRecord{};
  record_.thrust = ThrusterVector::Zero(n);
  record_.efficiency = faults_.efficiency();
  if (scenario_.diagnosis_enabled) record_.diagnosed = diagnosed_;
}

const StepRecord& ClosedLoop::step() {
  const double dt = scenario_.control_period;
  const vehicle::VehicleState& state = vehicle_.state();
  const double t = state.time;  // start + k T (exact multiples: the heading steps land on their step)
  if (faults_.advance(t) > 0) vehicle_.set_efficiency(faults_.efficiency());
  // What the allocator handles: the reported faults and the detector's diagnoses of the last
  // period (the stack's order: the detector's health of state k reaches the allocator before
  // wrench k).
  if (faults_.reported_changed() || handled_changed_) {
    handled_ = faults_.allocation_weights().cwiseMin(diagnosed_);
    allocator_.set_efficiency(handled_);
    handled_changed_ = false;
  }
  if (scenario_.diagnosis_enabled) record_.diagnosed = diagnosed_;  // the diagnosis handled at this step

  // Observer (eq. 32): pose and speed through the water -> inertial current estimate.
  const Vec3 estimate = scenario_.use_true_current ? current_.velocity()
                                                   : observer_.step(state.pose, state.speed_through_water);

  // The controller: record_ gets its commands (state k with the commands computed from it).
  const ThrusterVector& thrust = scenario_.controller == ControllerType::kNmpc ? step_nmpc(state, estimate, t)
                                                                                : step_cascade(state, estimate, t);
  const ref::ReferencePoint& reference = preview_.points[0];
  record_.sequence = static_cast<std::uint64_t>(steps_done_);
  record_.time = t;
  record_.pose = state.pose;
  record_.reference = reference.pose;
  record_.speed_over_ground = state.speed_over_ground;
  record_.speed_through_water = state.speed_through_water;
  record_.efficiency = faults_.efficiency();
  record_.current = current_.velocity();
  record_.current_estimate = estimate;
  record_.position_error = (state.pose.head<3>() - reference.pose.head<3>()).norm();
  record_.path_distance = reference_.distance_to_path(state.pose.head<3>());
  record_.heading_error = wrap_angle(state.pose(3) - reference.pose(3));

  // Vehicle: integrate over the period with the current held, then advance the current.
  vehicle_.step(thrust, current_.velocity(), dt);
  current_.step(dt);
  const vehicle::VehicleState& next = vehicle_.state();
  // The detector: the period's speeds through the water and the thrust told (record_ holds state k).
  if (scenario_.diagnosis_enabled) {
    fdi::DiagnosisInput input;
    input.speed_before = record_.speed_through_water;
    input.speed_after = next.speed_through_water;
    input.thrust = thrust;
    if (diagnoser_.step(input)) {
      for (int i = 0; i < diagnoser_.num_thrusters(); ++i) {
        const fdi::ThrusterDiagnosis& d = diagnoser_.thruster(i);
        if (!d.changed) continue;
        diagnosed_(i) = d.verdict == fdi::ThrusterVerdict::faulty ? d.reported : 1.0;
        handled_changed_ = true;
      }
    }
  }
  if (!diverged_ && !(next.pose.allFinite() && next.speed_through_water.allFinite() && next.speed_over_ground.allFinite())) {
    diverged_ = true;
    diverged_step_ = steps_done_;
  }
  ++steps_done_;
  return record_;
}

const ThrusterVector& ClosedLoop::step_cascade(const vehicle::VehicleState& state, const Vec3& estimate, double t) {
  // The fault-aware limits and the path governor read what the stack's stages read: the fault state
  // the allocator handled in the last step (hov/allocation_status k-1) and the current estimate of
  // the last step (the reference runs beside the observer).
  if (scenario_.kinematics.fault_aware.enabled && fault_aware_.update(limits_efficiency_)) {
    kinematics_.set_limits(fault_aware_.speed_limit(), fault_aware_.increment_limit());
  }
  // Kinematics (eq. 4-21).
  if (scenario_.governor.enabled) {
    ref::GovernorInput governor_input;
    governor_input.time = t;
    governor_input.heading = state.pose(3);
    governor_input.position = state.pose.head<3>();
    governor_input.current_estimate = last_estimate_;
    governor_input.speed_limit = fault_aware_.speed_limit();
    governor_.step(governor_input, scenario_.preview_spacing(), scenario_.preview_points_needed(), preview_);
  } else {
    reference_.preview(t, scenario_.preview_spacing(), scenario_.preview_points_needed(), preview_);
  }
  last_estimate_ = estimate;
  kin::KinematicsInput kin_input;
  kin_input.pose = state.pose;
  kin_input.current_estimate = estimate;
  kin_input.speed_through_water = state.speed_through_water;
  kin_input.preview = &preview_;
  const auto kin_start = std::chrono::steady_clock::now();
  const kin::KinematicsOutput& kin_output = kinematics_.step(kin_input);
  const double kin_seconds = seconds_since(kin_start);

  // Dynamics (eq. 28-31).
  const dyn::DynamicsOutput& dyn_output =
      scenario_.dynamics.anti_windup_per_axis
          ? dynamics_.step(kin_output.speed_command, kin_output.command_rate, state.speed_through_water, last_saturated_axes_)
          : dynamics_.step(kin_output.speed_command, kin_output.command_rate, state.speed_through_water, last_saturated_);

  // Allocation (eq. 33-38).
  const alloc::WrenchVector wrench_normalised = scenario_.thrusters.normalise(dyn_output.wrench);
  const auto alloc_start = std::chrono::steady_clock::now();
  const alloc::AllocationResult allocation = allocator_.allocate(wrench_normalised);
  const double alloc_seconds = seconds_since(alloc_start);
  const double unallocated = allocation.unallocated.size() ? allocation.unallocated.cwiseAbs().maxCoeff() : 0.0;
  last_saturated_ = alloc::is_saturated(allocation.unallocated);
  last_saturated_axes_ = dyn::saturated_axes(allocation.unallocated);
  limits_efficiency_ = handled_;

  record_.speed_command = kin_output.speed_command;
  record_.command_rate = kin_output.command_rate;
  record_.parameters = dynamics_.parameters();
  for (int i = 0; i < record_.parameters.size(); ++i) record_.parameters_at_bound[static_cast<std::size_t>(i)] = dynamics_.at_bound(i);
  record_.wrench = dyn_output.wrench;
  record_.thrust = allocation.thrust;
  record_.thrust_inf_norm = allocation.thrust_inf_norm;
  record_.unallocated_norm = unallocated;
  record_.reallocated = allocation.reallocated;
  record_.kinematics_seconds = kin_seconds;
  record_.allocation_seconds = alloc_seconds;
  record_.mpc_cost = kin_output.cost;
  record_.reference_speed = kin_output.reference_speed;
  record_.kinematics_iterations = kin_output.iterations;
  record_.sliding = dyn_output.sliding;
  for (int j = 0; j < 4; ++j) {
    record_.achieved(j) = j < allocation.achieved.size() ? allocation.achieved(j) : 0.0;
    record_.unallocated(j) = j < allocation.unallocated.size() ? allocation.unallocated(j) : 0.0;
  }
  record_.pinv_inf_norm = allocation.pinv_inf_norm;
  record_.delivered_fraction = allocation.delivered_fraction;
  record_.allocation_method = alloc::to_string(allocation.method_used);
  record_.kinematics_solver_ok = kin_output.solver_ok;
  record_.allocator_fallbacks = allocator_.solver_fallbacks();

  return record_.thrust;
}

const ThrusterVector& ClosedLoop::step_nmpc(const vehicle::VehicleState& state, const Vec3& estimate, double t) {
  // NMPC (section 4.2): pose, speed, current estimate, reported faults -> thrusts.
  reference_.preview(t, scenario_.control_period, scenario_.preview_points_needed(), preview_);
  nmpc::NmpcInput input;
  input.pose = state.pose;
  input.speed_through_water = state.speed_through_water;
  input.current_estimate = estimate;
  input.efficiency = handled_;
  input.preview = &preview_;
  const auto start = std::chrono::steady_clock::now();
  const nmpc::NmpcOutput& output = nmpc_.step(input);
  record_.kinematics_seconds = seconds_since(start);
  // No speed command: the record's is the speed the vehicle has (the NMPC drives it directly).
  record_.speed_command = state.speed_through_water;
  record_.wrench = output.wrench;
  record_.thrust = output.thrust;
  record_.thrust_inf_norm = output.thrust.size() ? output.thrust.cwiseAbs().maxCoeff() : 0.0;
  record_.unallocated_norm = 0.0;
  record_.reallocated = false;
  record_.allocation_seconds = 0.0;
  record_.mpc_cost = output.cost;
  record_.reference_speed = ref::body_speed(preview_.points[0]);
  record_.kinematics_iterations = output.sqp_iterations;
  record_.sliding.setZero();
  record_.achieved.setZero();
  record_.unallocated.setZero();
  record_.pinv_inf_norm = 0.0;
  record_.delivered_fraction = 1.0;
  record_.allocation_method = "nmpc";
  record_.kinematics_solver_ok = output.solver_ok;
  record_.allocator_fallbacks = 0;
  return record_.thrust;
}

}  // namespace hov::sim
