#pragma once
// The fault-aware speed and increment limits on the stack (issue 31, scenario key
// kinematics.fault_aware): a kin::FaultAwareLimits of the stage's own (the kinematics stage, and the
// reference stage for its path governor), configured as sim::ClosedLoop::configure does, and fed,
// before the stage steps state k, the fault state the allocator handled at step k - 1:
// handled_efficiency of hov/allocation_status k-1 (mw::PreviousStepInput: in lockstep exactly that
// status, the first of its sequence, and stale when it did not come; in real time the latest). At
// state 0 there is none: the limits stay the healthy ones of configure. In-process the same is
// ClosedLoop's limits_efficiency_ (the handled efficiency of the previous step).
#include "kinematics/speed_envelope.hpp"
#include "middleware/previous_step_input.hpp"
#include "vehicle/hydrodynamics.hpp"

namespace hov::mw {

class FaultAwareInputs {
 public:
  /// The limits of app.scenario() (kinematics.fault_aware must be enabled: std::invalid_argument
  /// otherwise, or what FaultAwareLimits::configure throws) and the reader of hov/allocation_status.
  FaultAwareInputs(const NodeApp& app, Participant& participant, NodeStatus& status);
  FaultAwareInputs(const FaultAwareInputs&) = delete;  // the limits point into the nominal model
  FaultAwareInputs& operator=(const FaultAwareInputs&) = delete;

  /// Joins the allocation status of step k - 1 for `state` (PreviousStepInput::join) and, with one,
  /// updates the limits from its handled efficiency (changed(): they changed, to be given to the
  /// controller). A stale status (lockstep only) leaves the limits as they are.
  StaleInput join(const msg::MessageHeader& state, std::chrono::steady_clock::time_point until);
  /// The last join() changed the limits.
  bool changed() const { return changed_; }
  const kin::FaultAwareLimits& limits() const { return limits_; }
  Input<msg::AllocationStatusPubSubType>& input() { return status_in_.input(); }

 private:
  vehicle::HydrodynamicModel nominal_;
  kin::FaultAwareLimits limits_;
  PreviousStepInput<msg::AllocationStatusPubSubType, ThrusterVector> status_in_;
  bool changed_ = false;
};

}  // namespace hov::mw
