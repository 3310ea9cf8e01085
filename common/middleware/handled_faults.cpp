#include "middleware/handled_faults.hpp"

#include <spdlog/spdlog.h>

#include "middleware/convert.hpp"
#include "sim/fault_state.hpp"

namespace hov::mw {

HandledFaults::HandledFaults(int thrusters)
    : reported_(ThrusterVector::Ones(thrusters)), diagnosed_(ThrusterVector::Ones(thrusters)), handled_(ThrusterVector::Ones(thrusters)) {}

bool HandledFaults::take_health(Reader<msg::ThrusterHealthPubSubType>& reader, NodeStatus& status, const NodeLimits& limits) {
  bool changed = false;
  msg::ThrusterHealth health;
  while (reader.take_next(health)) {
    status.sample_in();
    if (const char* reason = check_sample(health, limits)) {
      status.rejected("hov/thruster_health", reason, health.header().source_sequence());
      continue;
    }
    if (health.silent()) continue;
    const auto i = static_cast<int>(health.thruster());
    if (health.source() == msg::HEALTH_DETECTOR) {
      if (diagnosis_joined_) continue;  // its hov/diagnosis comes with the wrench of its state
      const msg::MessageHeader& h = health.header();
      if (have_diagnosis_ && h.source_incarnation() == diagnosis_incarnation_ && h.source_sequence() < diagnosis_sequence_) {
        continue;  // the detector has said something newer on hov/diagnosis
      }
      diagnosed_(i) = health.efficiency();
    } else {
      reported_(i) = sim::allocation_weight(health.efficiency(), health.stuck());
      // An operator's (or the scenario's) "healthy" clears a diagnosis too: a detector that still
      // sees the fault says so again in its next hov/diagnosis, one that is gone (or was wrong)
      // leaves the thruster healthy.
      if (reported_(i) == 1.0) diagnosed_(i) = 1.0;
    }
    changed = update() || changed;
  }
  return changed;
}

bool HandledFaults::take_diagnosis(const msg::FaultDiagnosis& diagnosis) {
  have_diagnosis_ = true;
  diagnosis_incarnation_ = diagnosis.header().source_incarnation();
  diagnosis_sequence_ = diagnosis.header().source_sequence();
  const auto& diagnosed = diagnosis.diagnosed_efficiency();
  if (static_cast<int>(diagnosed.size()) != diagnosed_.size()) return false;  // validated by the caller's Input
  for (int i = 0; i < diagnosed_.size(); ++i) diagnosed_(i) = diagnosed[static_cast<std::size_t>(i)];
  return update();
}

bool HandledFaults::update() {
  bool changed = false;
  for (int i = 0; i < handled_.size(); ++i) {
    const double handled = std::min(reported_(i), diagnosed_(i));
    if (handled == handled_(i)) continue;
    spdlog::info("thruster {}: efficiency {} -> {} (reported {}, diagnosed {})", i + 1, handled_(i), handled,
                 reported_(i), diagnosed_(i));
    handled_(i) = handled;
    changed = true;
  }
  return changed;
}

void HandledFaults::to_status(msg::AllocationStatus& status) const {
  to_vector(handled_, status.handled_efficiency());
  to_vector(reported_, status.reported_efficiency());
  to_vector(diagnosed_, status.diagnosed_efficiency());
}

}  // namespace hov::mw
