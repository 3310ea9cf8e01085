#pragma once
// The start of a run: the vehicle publishes state 0 only once the stack is there, so that no stage,
// monitor or recorder misses the first states of a lockstep run.
//
// Reads hov/component_status (status_reader: reliable, transient local) of one vehicle. The barrier
// is passed when every named component has said "ready" (all its readers matched) or "active",
// and the caller's endpoint condition holds (e.g. the thruster-command writer and the hov/state
// readers are matched), or when the timeout passes (the run starts anyway, with what is missing
// named), or on a stop request.
#include <chrono>
#include <functional>
#include <set>
#include <string>
#include <vector>

#include "hov_msgsPubSubTypes.h"
#include "middleware/dds.hpp"

namespace hov::mw {

class StartupBarrier {
 public:
  /// `components`: the ComponentStatus names that must be ready (e.g. {"monitor"}).
  StartupBarrier(Participant& participant, unsigned vehicle_id, std::vector<std::string> components);

  /// Polls every `poll` until every component is ready and `endpoints_matched()`, `timeout` passed
  /// or a stop was requested. True when passed.
  bool wait(const std::function<bool()>& endpoints_matched, std::chrono::steady_clock::duration timeout,
            std::chrono::milliseconds poll = std::chrono::milliseconds(10));
  /// The components not (yet) ready, space-separated ("" when all are).
  std::string missing_components() const;

 private:
  void take_statuses();

  Reader<msg::ComponentStatusPubSubType> statuses_;
  std::vector<std::string> components_;
  std::set<std::string> ready_;
};

}  // namespace hov::mw
