#pragma once
// The samples of one control step k of a stack, joined by header.source_sequence = k, and the
// in-process runner's StepRecord made from them: what hov_monitor records from a running stack and
// hov_report reads from a recording, so both give the rows sim::ClosedLoop gives.
#include <optional>
#include <string>

#include "hov_msgs.h"
#include "reference/reference.hpp"
#include "sim/closed_loop.hpp"

namespace hov::mw {

struct StepSamples {
  std::optional<msg::VehicleState> state;
  std::optional<msg::Reference> reference;
  std::optional<msg::CurrentEstimate> estimate;
  std::optional<msg::SpeedCommand> speed;
  std::optional<msg::Wrench> wrench;
  std::optional<msg::ThrusterCommand> command;
  std::optional<msg::AllocationStatus> allocation;
  /// All seven are in (the monitor records only such steps).
  bool complete() const { return state && reference && estimate && speed && wrench && command && allocation; }
  /// The topics whose sample is not in, comma-separated ("" when complete): why a step is open.
  std::string missing_topics() const;
  /// The state and its reference are in: enough for a row (the rest is NaN where missing).
  bool has_state_and_reference() const { return state && reference && !reference->points().empty(); }
  /// The step as the in-process runner records it, every field of StepRecord. Needs
  /// has_state_and_reference(); every field of a missing sample is NaN (the thrust of a missing
  /// command too).
  sim::StepRecord to_record() const;

  /// What a record does not hold but the stack's samples carry (the in-process run's MCAP).
  struct RecordContext {
    unsigned vehicle_id = 1;
    double control_period = 0.1;
    double preview_spacing = 0.1;  ///< s between the preview's points (Scenario::preview_spacing())
    const ref::ReferencePreview* preview = nullptr;  ///< the step's preview (points[0]: the record's reference)
    double kp = 0.0, ki = 0.0;                         ///< the observer's gains now
    ThrusterVector handled_efficiency;                 ///< the fault state the allocator handles
    ThrusterVector reported_efficiency;                ///< what it was told (the scenario's reported faults)
    ThrusterVector thrust_applied;                     ///< over the period that ended in the state (the last step's)
  };
  /// The samples the stack would have published for `record` (header: source_sequence = the
  /// step, source_time = its time, publish_time_ns = the simulation time in ns): the inverse of
  /// to_record(), field for field (tests/dds/step_samples_test.cpp).
  static StepSamples from_record(const sim::StepRecord& record, const RecordContext& context);
};

}  // namespace hov::mw
