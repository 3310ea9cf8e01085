#pragma once
// The vehicle's fault state of record: what each thruster physically does (its efficiency, or
// stuck at a thrust whatever it is commanded) and what the allocator should be told, merged from
// the scenario's fault schedule and from faults injected at run time (the fault tool on
// hov/thruster_health). The vehicle node publishes every change on its own transient-local writer,
// so the state outlives the fault tool; sim::ClosedLoop uses the same class for the schedule.
//
// Rules, per thruster i:
//   - a scenario event sets the efficiency e_i (and clears a stuck state: the event says what the
//     thruster now does); a reported event also sets what the allocator is told, a silent one
//     (`reported: false`) only the physics. Only the thrusters an event changes are touched, so a
//     fault injected on another thruster stays.
//   - an injected fault sets the efficiency, the stuck state and the stuck thrust; unless silent it
//     also sets what the allocator is told: allocation_weight(e_i, stuck_i).
//   - a stuck thruster is given weight 0 by the allocator (its thrust cannot be commanded) and
//     produces its stuck thrust: apply_stuck().
// configure() may allocate and throws std::invalid_argument on bad parameters; the rest never
// allocates and never throws.
#include <vector>

#include "core/types.hpp"
#include "sim/scenario.hpp"

namespace hov::sim {

/// The weight the allocator gives a thruster of efficiency `efficiency`: 0 when it is stuck.
inline double allocation_weight(double efficiency, bool stuck) { return stuck ? 0.0 : efficiency; }

/// One thruster's fault, as hov/thruster_health carries it.
struct ThrusterFault {
  int thruster = 0;
  double efficiency = 1.0;   ///< 0..1 (1 healthy, 0 failed)
  bool stuck = false;        ///< produces stuck_value whatever it is commanded
  double stuck_value = 0.0;  ///< normalised thrust, [-1, 1]
  bool silent = false;       ///< a physical fault the allocator is not told of
};

class FaultState {
 public:
  /// All thrusters healthy, the schedule's first event not yet due. Throws std::invalid_argument
  /// when an event does not give one efficiency per thruster.
  void configure(const std::vector<FaultEvent>& schedule, int num_thrusters);

  /// Applies the scenario's events due at `time` (s). Returns the number of thrusters they changed;
  /// changed(i) says which, fault(i) what they now are.
  int advance(double time);
  /// Thruster i was changed by the last advance().
  bool changed(int thruster) const { return changed_[static_cast<std::size_t>(thruster)]; }
  /// The last advance() changed what the allocator is told (lockstep waits for its acknowledgement).
  bool reported_changed() const { return schedule_.reported_changed(); }

  /// A fault injected at run time. `fault.thruster` must be in range (validated samples). Returns
  /// whether the physical state changed (then it is republished as the state of record).
  bool inject(const ThrusterFault& fault);

  /// Thruster i's physical state; `silent` says whether its last change was kept from the allocator.
  ThrusterFault fault(int thruster) const;
  /// Physical efficiencies (what the vehicle's thrusters produce per unit of command).
  const ThrusterVector& efficiency() const { return efficiency_; }
  /// What the allocator should handle: the told efficiencies, 0 for a thruster known to be stuck.
  const ThrusterVector& allocation_weights() const { return weights_; }
  /// Replaces the command of every stuck thruster by its stuck thrust.
  void apply_stuck(ThrusterVector& thrust) const;

 private:
  FaultSchedule schedule_;
  ThrusterVector efficiency_, weights_, stuck_value_;
  std::vector<bool> stuck_, silent_, changed_;
};

}  // namespace hov::sim
