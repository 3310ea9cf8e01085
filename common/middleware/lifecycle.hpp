#pragma once
// The lifecycle of every node, one state machine (after ros2_control's lifecycle: a defined output
// in every state), published as ComponentStatus.lifecycle_state (idl/hov_msgs.idl LifecycleState).
//
//   state \ event  configured  ready  not_ready  active  safe_stop  error  finalize
//   unconfigured   inactive    .      .          .       .          error  finalized
//   inactive       .           ready  .          active  safe_stop  error  finalized
//   ready          .           .      inactive   active  safe_stop  error  finalized
//   active         .           .      .          .       safe_stop  error  finalized
//   safe_stop      .           .      .          active  .          error  finalized
//   error          (final)
//   finalized      (final)
//
// - inactive: configured, on the domain, no normal output yet (a stage before its first input).
// - ready: a passive reader (monitor, recorder, latency probe) whose readers have matched and
//   settled (mw::ReadySettle); the vehicle's start-up barrier passes on ready or active.
// - active: the node publishes its normal outputs.
// - safe_stop: an input is missing or stale; the node publishes safety stops (or nothing, when the
//   next stage's deadline then stops the chain). From inactive too: a stage whose first input is
//   already stale stops before it ever stepped.
// - error and finalized are final: the last status of the process (exit 2, exit 0).
// A request that is not a transition of this table is ignored and returns false (a late
// safety_stop() after finalize() does not reopen the node). Never allocates, never throws.
#include "hov_msgs.h"

namespace hov::mw {

const char* to_string(msg::LifecycleState state);

class Lifecycle {
 public:
  msg::LifecycleState state() const { return state_; }
  bool is_final() const { return state_ == msg::LIFECYCLE_ERROR || state_ == msg::LIFECYCLE_FINALIZED; }

  /// unconfigured -> inactive: the node's files are read and its participant exists.
  bool configured() { return go(msg::LIFECYCLE_INACTIVE, state_ == msg::LIFECYCLE_UNCONFIGURED); }
  /// inactive -> ready (a passive reader's readers matched and settled).
  bool ready() { return go(msg::LIFECYCLE_READY, state_ == msg::LIFECYCLE_INACTIVE); }
  /// ready -> inactive (a reader lost its match before the run started).
  bool not_ready() { return go(msg::LIFECYCLE_INACTIVE, state_ == msg::LIFECYCLE_READY); }
  /// inactive | ready | safe_stop -> active: a normal output was published.
  bool active() {
    return go(msg::LIFECYCLE_ACTIVE, state_ == msg::LIFECYCLE_INACTIVE || state_ == msg::LIFECYCLE_READY ||
                                         state_ == msg::LIFECYCLE_SAFE_STOP);
  }
  /// inactive | ready | active -> safe_stop: an input missing or stale.
  bool safe_stop() {
    return go(msg::LIFECYCLE_SAFE_STOP, state_ == msg::LIFECYCLE_INACTIVE || state_ == msg::LIFECYCLE_READY ||
                                            state_ == msg::LIFECYCLE_ACTIVE);
  }
  /// Any state but finalized -> error.
  bool error() { return go(msg::LIFECYCLE_ERROR, state_ != msg::LIFECYCLE_FINALIZED); }
  /// Any state but error -> finalized.
  bool finalize() { return go(msg::LIFECYCLE_FINALIZED, state_ != msg::LIFECYCLE_ERROR); }

 private:
  bool go(msg::LifecycleState to, bool allowed) {
    if (!allowed || state_ == to) return false;
    state_ = to;
    return true;
  }
  msg::LifecycleState state_ = msg::LIFECYCLE_UNCONFIGURED;
};

inline const char* to_string(msg::LifecycleState state) {
  switch (state) {
    case msg::LIFECYCLE_UNCONFIGURED: return "unconfigured";
    case msg::LIFECYCLE_INACTIVE: return "inactive";
    case msg::LIFECYCLE_READY: return "ready";
    case msg::LIFECYCLE_ACTIVE: return "active";
    case msg::LIFECYCLE_SAFE_STOP: return "safe_stop";
    case msg::LIFECYCLE_ERROR: return "error";
    case msg::LIFECYCLE_FINALIZED: return "finalized";
  }
  return "invalid";  // a value outside the enum (a sample from a newer or broken writer)
}

}  // namespace hov::mw
