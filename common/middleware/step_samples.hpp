#pragma once
// The samples of one control step k of a stack, joined by header.source_sequence = k, and the
// in-process runner's StepRecord made from them: what hov_monitor records from a running stack and
// hov_report reads from a recording, so both give the rows sim::ClosedLoop gives.
#include <optional>
#include <string>

#include "hov_msgs.h"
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
  /// The step as the in-process runner records it. Needs has_state_and_reference(); every field
  /// of a missing sample is NaN (the thrust of a missing command too).
  sim::StepRecord to_record() const;
};

}  // namespace hov::mw
