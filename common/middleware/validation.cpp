#include "middleware/validation.hpp"

#include <algorithm>
#include <cmath>

namespace hov::mw {

namespace {

template <class Array>
bool all_within(const Array& values, double limit) {
  for (double v : values) {
    if (!std::isfinite(v) || std::abs(v) > limit) return false;
  }
  return true;
}

bool pose_ok(const std::array<double, 4>& pose, const NodeLimits& limits) {
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(pose[i]) || std::abs(pose[i]) > limits.max_position) return false;
  }
  // Headings are unwrapped by the reference and the simulator; allow many turns but not garbage.
  return std::isfinite(pose[3]) && std::abs(pose[3]) <= 1e6;
}

bool all_efficiencies(const std::vector<double>& values) {
  for (double e : values) {
    if (!std::isfinite(e) || e < 0.0 || e > 1.0) return false;
  }
  return true;
}

}  // namespace

const char* check_header(const msg::MessageHeader& header, const NodeLimits& limits) {
  if (header.source_sequence() > limits.max_sequence) return "sequence number out of range";
  if (!std::isfinite(header.source_time()) || header.source_time() < 0.0 || header.source_time() > 1e12) {
    return "source time not finite or out of range";
  }
  return nullptr;
}

const char* check_sample(const msg::VehicleState& state, const NodeLimits& limits) {
  if (const char* e = check_header(state.header(), limits)) return e;
  if (!pose_ok(state.pose(), limits)) return "pose not finite or out of range";
  if (!all_within(state.speed_over_ground(), limits.max_speed)) return "speed over ground not finite or out of range";
  if (!all_within(state.speed_through_water(), limits.max_speed)) {
    return "speed through the water not finite or out of range";
  }
  if (!all_within(state.true_current(), limits.max_speed)) return "current not finite or out of range";
  // What the thrusters were told: a command's thrust (validated in [-1, 1]) or zero.
  if (limits.num_thrusters > 0 && static_cast<int>(state.thrust_applied().size()) != limits.num_thrusters) {
    return "wrong number of thrusters in thrust_applied";
  }
  if (!all_within(state.thrust_applied(), 1.0)) return "thrust_applied not finite or outside [-1, 1]";
  return nullptr;
}

const char* check_sample(const msg::Reference& reference, const NodeLimits& limits) {
  if (const char* e = check_header(reference.header(), limits)) return e;
  if (!std::isfinite(reference.step_period()) || reference.step_period() <= 0.0) return "bad step period";
  if (limits.reference_step_period > 0.0 &&
      std::abs(reference.step_period() - limits.reference_step_period) > 1e-9 * limits.reference_step_period) {
    return "step period is not the scenario's preview spacing";
  }
  if (static_cast<int>(reference.points().size()) < std::max(1, limits.min_reference_points)) {
    return reference.points().empty() ? "no reference points" : "fewer preview points than the horizon needs";
  }
  for (const auto& p : reference.points()) {
    if (!pose_ok(p.pose(), limits)) return "reference pose not finite or out of range";
    if (!all_within(p.pose_rate(), limits.max_speed)) return "reference rate not finite or out of range";
  }
  return nullptr;
}

const char* check_sample(const msg::CurrentEstimate& estimate, const NodeLimits& limits) {
  if (const char* e = check_header(estimate.header(), limits)) return e;
  if (!all_within(estimate.current(), limits.max_speed)) return "current estimate not finite or out of range";
  return nullptr;
}

const char* check_sample(const msg::SpeedCommand& command, const NodeLimits& limits) {
  if (const char* e = check_header(command.header(), limits)) return e;
  if (!all_within(command.speed(), limits.max_speed)) return "speed command not finite or out of range";
  if (!all_within(command.acceleration(), limits.max_acceleration)) return "speed command's derivative not finite or out of range";
  return nullptr;
}

const char* check_sample(const msg::Wrench& wrench, const NodeLimits& limits) {
  if (const char* e = check_header(wrench.header(), limits)) return e;
  if (!all_within(wrench.tau(), limits.max_wrench)) return "wrench not finite or out of range";
  return nullptr;
}

const char* check_sample(const msg::ThrusterCommand& command, const NodeLimits& limits) {
  if (const char* e = check_header(command.header(), limits)) return e;
  if (static_cast<int>(command.thrust().size()) != limits.num_thrusters) return "wrong number of thrusters";
  if (!all_within(command.thrust(), 1.0)) return "thrust not finite or outside [-1, 1]";
  return nullptr;
}

const char* check_sample(const msg::AllocationStatus& status, const NodeLimits& limits) {
  if (const char* e = check_header(status.header(), limits)) return e;
  if (!all_within(status.unallocated(), 1e6) || !all_within(status.achieved(), 1e6)) {
    return "allocation status not finite or out of range";
  }
  for (const auto* efficiencies : {&status.handled_efficiency(), &status.reported_efficiency(), &status.diagnosed_efficiency()}) {
    if (static_cast<int>(efficiencies->size()) != limits.num_thrusters) return "wrong number of thrusters";
    if (!all_efficiencies(*efficiencies)) return "handled, reported or diagnosed efficiency outside [0, 1]";
  }
  return nullptr;
}

const char* check_sample(const msg::FaultDiagnosis& diagnosis, const NodeLimits& limits) {
  if (const char* e = check_header(diagnosis.header(), limits)) return e;
  const auto n = static_cast<std::size_t>(limits.num_thrusters);
  if (diagnosis.estimated_efficiency().size() != n || diagnosis.standard_error().size() != n ||
      diagnosis.verdict().size() != n || diagnosis.diagnosed_efficiency().size() != n) {
    return "wrong number of thrusters";
  }
  if (!all_efficiencies(diagnosis.estimated_efficiency()) || !all_efficiencies(diagnosis.diagnosed_efficiency())) {
    return "estimated or diagnosed efficiency outside [0, 1]";
  }
  for (double s : diagnosis.standard_error()) {
    if (!std::isfinite(s) || s < 0.0) return "standard error not finite or negative";
  }
  for (msg::ThrusterVerdict v : diagnosis.verdict()) {
    if (v != msg::VERDICT_UNKNOWN && v != msg::VERDICT_HEALTHY && v != msg::VERDICT_FAULTY) return "unknown verdict";
  }
  if (!all_within(diagnosis.bias(), limits.max_wrench)) return "bias not finite or out of range";
  return nullptr;
}

const char* check_sample(const msg::ThrusterHealth& health, const NodeLimits& limits) {
  if (const char* e = check_header(health.header(), limits)) return e;
  if (static_cast<int>(health.thruster()) >= limits.num_thrusters) return "unknown thruster";
  if (!std::isfinite(health.efficiency()) || health.efficiency() < 0.0 || health.efficiency() > 1.0) {
    return "efficiency outside [0, 1]";
  }
  if (health.stuck() && (!std::isfinite(health.stuck_value()) || std::abs(health.stuck_value()) > 1.0)) {
    return "stuck value outside [-1, 1]";
  }
  if (health.source() != msg::HEALTH_OPERATOR && health.source() != msg::HEALTH_SCENARIO &&
      health.source() != msg::HEALTH_DETECTOR) {
    return "unknown source";
  }
  return nullptr;
}

}  // namespace hov::mw
