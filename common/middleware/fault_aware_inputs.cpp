#include "middleware/fault_aware_inputs.hpp"

#include <stdexcept>

#include "middleware/convert.hpp"

namespace hov::mw {

namespace {

ThrusterVector handled_efficiency(const msg::AllocationStatus& status) { return to_thrusters(status.handled_efficiency()); }

/// The nominal model configured first: the limits keep a pointer to it.
const vehicle::HydrodynamicModel& configured(vehicle::HydrodynamicModel& model, const sim::Scenario& scenario) {
  model.configure(scenario.nominal_vehicle());
  return model;
}

}  // namespace

FaultAwareInputs::FaultAwareInputs(const NodeApp& app, Participant& participant, NodeStatus& status)
    : status_in_(app, participant, status, topic::allocation_status, &handled_efficiency,
                 ThrusterVector::Ones(app.scenario().thrusters.size())) {
  const sim::Scenario& s = app.scenario();
  if (!s.kinematics.fault_aware.enabled) throw std::invalid_argument("fault-aware inputs: kinematics.fault_aware is not enabled");
  // As sim::ClosedLoop::configure.
  limits_.configure(s.kinematics.fault_aware, configured(nominal_, s), s.thrusters, s.allocator,
                    s.kinematics.speed_max.cwiseMax(-s.kinematics.speed_min), s.kinematics.increment_max, s.control_period);
}

StaleInput FaultAwareInputs::join(const msg::MessageHeader& state, std::chrono::steady_clock::time_point until) {
  changed_ = false;
  const StaleInput stale = status_in_.join(state, until);
  if (!stale && status_in_.have()) changed_ = limits_.update(status_in_.value());
  return stale;
}

}  // namespace hov::mw
