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

/// A passive reader's side of the barrier (monitor, recorder, latency probe): "ready" once all its
/// readers have matched a writer and stayed matched for `settle`. A reader learns of its own side
/// of a match only; the writer's side (after which it sends to this reader: the control writers are
/// VOLATILE, so what it wrote before is never delivered) completes in the same discovery exchange
/// but later, by up to a second under DDS Security on a loaded machine (a secured lockstep run
/// whose monitor said "ready" at once missed the wrenches of steps 0..210). Fast DDS 2.9 gives a
/// reader no view of the writer's side, hence the settle time.
class ReadySettle {
 public:
  explicit ReadySettle(std::chrono::steady_clock::duration settle) : settle_(settle) {}
  /// Call every loop with whether all readers are matched now; true once they have been for `settle`.
  bool ready(bool all_matched, std::chrono::steady_clock::time_point now = std::chrono::steady_clock::now()) {
    if (!all_matched) {
      matched_ = false;
      return false;
    }
    if (!matched_) {
      matched_ = true;
      since_ = now;
    }
    return now - since_ >= settle_;
  }

 private:
  std::chrono::steady_clock::duration settle_;
  bool matched_ = false;  // since since_
  std::chrono::steady_clock::time_point since_{};
};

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
