#pragma once
// Validation of every input sample at a node's boundary. Each check returns nullptr when the sample
// is acceptable, else a short static reason ("non-finite pose", ...) that the node counts and logs.
// None of them allocates. The limits come from the node's config file (NodeLimits).
#include <cstdint>

#include "hov_msgs.h"

namespace hov::mw {

struct NodeLimits {
  double max_position = 1e5;   ///< m: |x|, |y|, |z| of any pose
  double max_speed = 50.0;     ///< m/s and rad/s: any speed, speed command or current
  double max_acceleration = 1e3;  ///< m/s^2 and rad/s^2: a speed command's derivative
  double max_wrench = 1e7;     ///< N, N m: any wrench component
  int num_thrusters = 0;       ///< thruster commands and health must have exactly this many / index below it
  int min_reference_points = 1;  ///< a reference needs at least this many preview points
  /// > 0: a reference's step_period must be this (s, to 1e-9 relative): the spacing its consumer's
  /// MPC predicts with (the kinematics node: the scenario's preview_spacing()). 0: any positive one.
  double reference_step_period = 0.0;
  /// Sequence numbers above this are garbage whatever came before (2^48 steps is 890 years at 10 kHz).
  std::uint64_t max_sequence = std::uint64_t{1} << 48;
};

const char* check_header(const msg::MessageHeader& header, const NodeLimits& limits);
const char* check_sample(const msg::VehicleState& state, const NodeLimits& limits);
const char* check_sample(const msg::Reference& reference, const NodeLimits& limits);
const char* check_sample(const msg::CurrentEstimate& estimate, const NodeLimits& limits);
const char* check_sample(const msg::SpeedCommand& command, const NodeLimits& limits);
const char* check_sample(const msg::Wrench& wrench, const NodeLimits& limits);
const char* check_sample(const msg::ThrusterCommand& command, const NodeLimits& limits);
const char* check_sample(const msg::AllocationStatus& status, const NodeLimits& limits);
const char* check_sample(const msg::ThrusterHealth& health, const NodeLimits& limits);
const char* check_sample(const msg::FaultDiagnosis& diagnosis, const NodeLimits& limits);

}  // namespace hov::mw
