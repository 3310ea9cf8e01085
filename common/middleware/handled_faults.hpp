#pragma once
// The fault state a stage handles (the allocator's weights, the NMPC's model), from its two kinds
// of source (issue 17):
//   reported  what it is told on hov/thruster_health by the scenario (the vehicle) and the operator
//             (hov_fault): the latest sample per thruster; a silent fault is the vehicle's alone
//             (ignored), a stuck thruster gets weight 0;
//   diagnosed what the fault detector (hov_fdi) diagnoses: its hov/diagnosis of every period, and
//             its hov/thruster_health samples (source detector) for the thrusters it found faulty
//             or healthy again, which a stage restarted while the detector is down still gets.
//   handled = min(reported, diagnosed) per thruster: a diagnosis never lifts a reported fault, and
//             a reported fault never hides a diagnosis. An operator's "healthy" (hov_fault clear)
//             clears the thruster's diagnosis as well: a live detector that still sees the fault
//             says so again in its next hov/diagnosis (within a period), while a diagnosis left by
//             a detector that is gone, or wrong, can be cleared by hand.
// The same rule as the in-process runner (sim::ClosedLoop). A detector health sample older than the
// last diagnosis taken (same vehicle incarnation, lower sequence: the two topics' samples arrive in
// no defined order) is not applied over it. Never allocates after construction.
#include "core/types.hpp"
#include "hov_msgsPubSubTypes.h"
#include "middleware/dds.hpp"
#include "middleware/node.hpp"
#include "middleware/validation.hpp"

namespace hov::mw {

class HandledFaults {
 public:
  explicit HandledFaults(int thrusters);

  /// Takes every queued hov/thruster_health sample: invalid ones are rejected and counted in
  /// `status`. True if handled() changed (the caller applies it, then acknowledges it on
  /// hov/allocation_status).
  bool take_health(Reader<msg::ThrusterHealthPubSubType>& reader, NodeStatus& status, const NodeLimits& limits);
  /// A detector's diagnosis (validated by the caller's mw::Input). True if handled() changed.
  bool take_diagnosis(const msg::FaultDiagnosis& diagnosis);
  /// Lockstep with the detector: the diagnosis of state k is joined with wrench k, so the
  /// detector's health samples (written at state k, arriving while wrench k is awaited) are taken
  /// and counted but not applied: applied at once, they were acknowledged under the previous step's
  /// header, which the monitor recorded as that step's diagnosis (one step early).
  void set_diagnosis_joined(bool joined) { diagnosis_joined_ = joined; }

  const ThrusterVector& handled() const { return handled_; }
  const ThrusterVector& reported() const { return reported_; }
  const ThrusterVector& diagnosed() const { return diagnosed_; }
  /// handled_, reported_ and diagnosed_efficiency of an allocation status.
  void to_status(msg::AllocationStatus& status) const;

 private:
  bool update();

  ThrusterVector reported_, diagnosed_, handled_;
  bool have_diagnosis_ = false, diagnosis_joined_ = false;
  std::uint64_t diagnosis_incarnation_ = 0, diagnosis_sequence_ = 0;
};

}  // namespace hov::mw
