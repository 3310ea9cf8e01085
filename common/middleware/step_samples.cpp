#include "middleware/step_samples.hpp"

#include <cmath>
#include <limits>

#include "core/angles.hpp"
#include "middleware/convert.hpp"
#include "middleware/topics.hpp"

namespace hov::mw {

sim::StepRecord StepSamples::to_record() const {
  constexpr double kMissing = std::numeric_limits<double>::quiet_NaN();
  sim::StepRecord r;
  r.sequence = state->header().source_sequence();
  r.time = state->header().source_time();
  r.pose = to_eigen(state->pose());
  r.reference = to_eigen(reference->points()[0].pose());
  r.speed_over_ground = to_eigen(state->speed_over_ground());
  r.speed_through_water = to_eigen(state->speed_through_water());
  r.efficiency = to_thrusters(state->true_efficiency());
  r.current = to_eigen(state->true_current());
  r.position_error = (r.pose.head<3>() - r.reference.head<3>()).norm();
  r.heading_error = wrap_angle(r.pose(3) - r.reference(3));
  r.speed_command = speed ? BodySpeed(to_eigen(speed->speed())) : BodySpeed::Constant(kMissing);
  r.wrench = wrench ? Wrench(to_eigen(wrench->tau())) : Wrench::Constant(kMissing);
  r.thrust = command ? to_thrusters(command->thrust()) : ThrusterVector::Constant(r.efficiency.size(), kMissing);
  r.current_estimate = estimate ? Vec3(to_eigen(estimate->current())) : Vec3::Constant(kMissing);
  if (speed) {
    r.kinematics_seconds = speed->solve_time();
    r.mpc_cost = speed->cost();
    r.kinematics_solver_ok = speed->solver_ok();
  } else {
    r.kinematics_seconds = r.mpc_cost = kMissing;
  }
  if (allocation) {
    r.thrust_inf_norm = allocation->thrust_inf_norm();
    double unallocated = 0.0;
    for (double u : allocation->unallocated()) unallocated = std::max(unallocated, std::abs(u));
    r.unallocated_norm = unallocated;
    r.reallocated = allocation->reallocated();
    r.allocation_seconds = allocation->solve_time();
    r.allocator_fallbacks = allocation->solver_fallbacks();
  } else {
    r.thrust_inf_norm = r.unallocated_norm = r.allocation_seconds = kMissing;
  }
  return r;
}

}  // namespace hov::mw

namespace hov::mw {

std::string StepSamples::missing_topics() const {
  std::string out;
  auto add = [&out](bool present, const char* topic) {
    if (present) return;
    if (!out.empty()) out += ", ";
    out += topic;
  };
  add(state.has_value(), topic::state.name);
  add(reference.has_value(), topic::reference.name);
  add(estimate.has_value(), topic::current_estimate.name);
  add(speed.has_value(), topic::speed_command.name);
  add(wrench.has_value(), topic::wrench.name);
  add(command.has_value(), topic::thruster_command.name);
  add(allocation.has_value(), topic::allocation_status.name);
  return out;
}

}  // namespace hov::mw
