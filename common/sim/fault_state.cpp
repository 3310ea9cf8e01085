#include "sim/fault_state.hpp"

#include <stdexcept>
#include <string>

namespace hov::sim {

void FaultState::configure(const std::vector<FaultEvent>& schedule, int num_thrusters) {
  if (num_thrusters < 1 || num_thrusters > kMaxThrusters) {
    throw std::invalid_argument("fault state: " + std::to_string(num_thrusters) + " thrusters (1.." +
                                std::to_string(kMaxThrusters) + ")");
  }
  for (std::size_t e = 0; e < schedule.size(); ++e) {
    if (schedule[e].efficiency.size() != static_cast<std::size_t>(num_thrusters)) {
      throw std::invalid_argument("fault event " + std::to_string(e) + " gives " +
                                  std::to_string(schedule[e].efficiency.size()) + " efficiencies for " +
                                  std::to_string(num_thrusters) + " thrusters");
    }
  }
  schedule_.configure(schedule, num_thrusters);
  const auto n = static_cast<std::size_t>(num_thrusters);
  efficiency_ = ThrusterVector::Ones(num_thrusters);
  weights_ = ThrusterVector::Ones(num_thrusters);
  stuck_value_ = ThrusterVector::Zero(num_thrusters);
  stuck_.assign(n, false);
  silent_.assign(n, false);
  changed_.assign(n, false);
}

int FaultState::advance(double time) {
  const ThrusterVector true_before = schedule_.true_efficiency(), reported_before = schedule_.reported_efficiency();
  schedule_.advance(time);
  int count = 0;
  for (int i = 0; i < efficiency_.size(); ++i) {
    const auto slot = static_cast<std::size_t>(i);
    const bool true_changed = schedule_.true_efficiency()(i) != true_before(i);
    const bool reported_changed = schedule_.reported_efficiency()(i) != reported_before(i);
    changed_[slot] = true_changed || reported_changed;
    if (!changed_[slot]) continue;
    ++count;
    efficiency_(i) = schedule_.true_efficiency()(i);
    stuck_[slot] = false;
    silent_[slot] = !reported_changed;
    if (reported_changed) weights_(i) = schedule_.reported_efficiency()(i);
  }
  return count;
}

bool FaultState::inject(const ThrusterFault& fault) {
  const int i = fault.thruster;
  const auto slot = static_cast<std::size_t>(i);
  if (!fault.silent) weights_(i) = allocation_weight(fault.efficiency, fault.stuck);
  const bool changed = efficiency_(i) != fault.efficiency || stuck_[slot] != fault.stuck ||
                       (fault.stuck && stuck_value_(i) != fault.stuck_value);
  if (!changed) return false;
  efficiency_(i) = fault.efficiency;
  stuck_[slot] = fault.stuck;
  stuck_value_(i) = fault.stuck ? fault.stuck_value : 0.0;
  silent_[slot] = fault.silent;
  return true;
}

ThrusterFault FaultState::fault(int thruster) const {
  const auto slot = static_cast<std::size_t>(thruster);
  ThrusterFault f;
  f.thruster = thruster;
  f.efficiency = efficiency_(thruster);
  f.stuck = stuck_[slot];
  f.stuck_value = stuck_value_(thruster);
  f.silent = silent_[slot];
  return f;
}

void FaultState::apply_stuck(ThrusterVector& thrust) const {
  for (int i = 0; i < thrust.size(); ++i) {
    if (stuck_[static_cast<std::size_t>(i)]) thrust(i) = stuck_value_(i);
  }
}

}  // namespace hov::sim
