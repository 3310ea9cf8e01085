#include "middleware/step_samples.hpp"

#include <cmath>
#include <limits>

#include "allocation/allocator.hpp"
#include "core/angles.hpp"
#include "middleware/convert.hpp"
#include "middleware/topics.hpp"

namespace hov::mw {

namespace {
/// The record's allocation method from a sample's name: the allocator's own names and the NMPC's
/// ("nmpc", as sim::ClosedLoop records it); a name neither knows is "unknown".
const char* method_name(const std::string& name) {
  if (name == "nmpc") return "nmpc";
  try {
    return alloc::to_string(alloc::method_from_string(name));
  } catch (const std::invalid_argument&) {
    return "unknown";
  }
}
}  // namespace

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
    r.reference_speed = to_eigen(speed->reference_speed());
    r.kinematics_iterations = static_cast<int>(speed->iterations());
  } else {
    r.kinematics_seconds = r.mpc_cost = kMissing;
    r.reference_speed = BodySpeed::Constant(kMissing);
  }
  r.sliding = wrench ? BodySpeed(to_eigen(wrench->sliding())) : BodySpeed::Constant(kMissing);
  if (allocation) {
    r.thrust_inf_norm = allocation->thrust_inf_norm();
    double unallocated = 0.0;
    for (double u : allocation->unallocated()) unallocated = std::max(unallocated, std::abs(u));
    r.unallocated_norm = unallocated;
    r.reallocated = allocation->reallocated();
    r.allocation_seconds = allocation->solve_time();
    r.allocator_fallbacks = allocation->solver_fallbacks();
    r.achieved = to_eigen(allocation->achieved());
    r.unallocated = to_eigen(allocation->unallocated());
    r.pinv_inf_norm = allocation->pinv_inf_norm();
    r.delivered_fraction = allocation->delivered_fraction();
    r.allocation_method = method_name(allocation->method().to_string());
    r.diagnosed = to_thrusters(allocation->diagnosed_efficiency());  // what the allocator handles of the detector's
  } else {
    r.thrust_inf_norm = r.unallocated_norm = r.allocation_seconds = kMissing;
    r.pinv_inf_norm = r.delivered_fraction = kMissing;
    r.achieved = r.unallocated = Vec4::Constant(kMissing);
    r.allocation_method = "";
    r.diagnosed = ThrusterVector::Constant(r.efficiency.size(), kMissing);
  }
  return r;
}

StepSamples StepSamples::from_record(const sim::StepRecord& r, const RecordContext& context) {
  msg::MessageHeader h;
  h.source_sequence(r.sequence);
  h.source_time(r.time);
  h.publish_time_ns(static_cast<long long>(std::llround(r.time * 1e9)));
  StepSamples out;
  // Each sample: vehicle id and header, then its own fields.
  auto keyed = [&](auto& slot) -> auto& {
    auto& sample = slot.emplace();
    sample.vehicle_id(context.vehicle_id);
    sample.header(h);
    return sample;
  };

  msg::VehicleState& s = keyed(out.state);
  to_array(r.pose, s.pose());
  to_array(r.speed_over_ground, s.speed_over_ground());
  to_array(r.speed_through_water, s.speed_through_water());
  to_vector(context.thrust_applied.size() ? context.thrust_applied : ThrusterVector::Zero(r.thrust.size()),
            s.thrust_applied());
  to_array(r.current, s.true_current());
  to_vector(r.efficiency, s.true_efficiency());

  msg::Reference& ref = keyed(out.reference);
  ref.step_period(context.preview_spacing);
  if (context.preview != nullptr) to_message(*context.preview, ref);

  msg::CurrentEstimate& e = keyed(out.estimate);
  to_array(r.current_estimate, e.current());
  e.kp(context.kp);
  e.ki(context.ki);

  msg::SpeedCommand& c = keyed(out.speed);
  to_array(r.speed_command, c.speed());
  to_array(r.command_rate, c.acceleration());
  to_array(r.reference_speed, c.reference_speed());
  c.cost(r.mpc_cost);
  c.iterations(static_cast<std::int32_t>(r.kinematics_iterations));
  c.solver_ok(r.kinematics_solver_ok);
  c.solve_time(r.kinematics_seconds);

  msg::Wrench& w = keyed(out.wrench);
  to_array(r.wrench, w.tau());
  to_array(r.sliding, w.sliding());

  msg::AllocationStatus& a = keyed(out.allocation);
  to_array(r.achieved, a.achieved());
  to_array(r.unallocated, a.unallocated());
  a.thrust_inf_norm(r.thrust_inf_norm);
  a.pinv_inf_norm(r.pinv_inf_norm);
  a.delivered_fraction(r.delivered_fraction);
  a.reallocated(r.reallocated);
  a.method(r.allocation_method);
  to_vector(context.handled_efficiency, a.handled_efficiency());
  to_vector(context.reported_efficiency, a.reported_efficiency());
  // Without a detector the record has no diagnosis: the allocator's is then "none" (1).
  to_vector(r.diagnosed.size() == context.handled_efficiency.size() ? r.diagnosed
                                                                     : ThrusterVector::Ones(context.handled_efficiency.size()),
            a.diagnosed_efficiency());
  a.solve_time(r.allocation_seconds);
  a.solver_fallbacks(r.allocator_fallbacks);

  msg::ThrusterCommand& cmd = keyed(out.command);
  to_vector(r.thrust, cmd.thrust());
  return out;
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
