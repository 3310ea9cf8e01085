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
  double max_wrench = 1e7;     ///< N, N m: any wrench component
  int num_thrusters = 0;       ///< thruster commands and health must have exactly this many / index below it
  int min_reference_points = 1;  ///< a reference needs at least this many preview points
  /// Sequence numbers above this are garbage whatever came before (2^48 steps is 890 years at 10 kHz).
  std::uint64_t max_sequence = std::uint64_t{1} << 48;
  /// A sample whose sequence is more than this ahead of the last accepted one is rejected.
  std::uint64_t max_sequence_jump = 100000;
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

/// "Sequence not from the past": each input remembers the last sequence it accepted.
class SequenceGuard {
 public:
  /// nullptr when `sequence` may be accepted after the last accepted one (equal is allowed: a
  /// node may publish twice for one state, e.g. the allocator's fault acknowledgement).
  const char* check(std::uint64_t sequence, const NodeLimits& limits) const {
    if (!have_) return nullptr;
    if (sequence < last_) return "sequence from the past";
    if (sequence - last_ > limits.max_sequence_jump) return "sequence jumps too far ahead";
    return nullptr;
  }
  void accept(std::uint64_t sequence) {
    have_ = true;
    last_ = sequence;
  }
  bool have() const { return have_; }
  std::uint64_t last() const { return last_; }

 private:
  bool have_ = false;
  std::uint64_t last_ = 0;
};

}  // namespace hov::mw
