#pragma once
// An input a stage uses at state k as the sample of step k - 1: what the in-process loop
// (sim::ClosedLoop::step_cascade) hands on from one step to the next, e.g. the allocator's handled
// fault state (hov/allocation_status k-1) for the fault-aware limits, or the observer's estimate
// (hov/current_estimate k-1) for the path governor, which runs beside the observer.
//
// Exactly the sample of step k - 1, not just the newest one: the listener records the first
// admitted sample of each (incarnation, sequence) (mw::Input's observer, before the mailbox), so
//   - a sample of step k that overtook it in the mailbox (the observer's estimate k, published
//     while this stage waits for its own inputs of state k) does not replace it, and
//   - a later sample under the same header does not either: the allocator acknowledges a fault
//     state that changes at state k (lockstep: before the vehicle publishes state k) by a status
//     carrying the header of its last allocation, k - 1; in-process the step k still sees the fault
//     state of step k - 1, which is the first status of sequence k - 1.
// Lockstep: join() waits for the sample of step k - 1 (until the caller's join deadline) and reports
// it stale when it did not come, as the stages' other lockstep joins. Real time: the latest sample,
// taken without waiting (a side input never delays a step). At k = 0 there is none (have() false).
// A stage restarted mid-run in real time may have none at its first step (the allocator publishes
// no status while the chain is stopped: its stop wrenches are passed on unallocated): that step goes
// with `initial` (for the limits: the healthy ones of configure), the next with the sample.
// Never allocates after construction (Value: a fixed-size or fixed-capacity type).
#include <array>
#include <chrono>
#include <cstdint>
#include <mutex>

#include "middleware/node_app.hpp"

namespace hov::mw {

/// The first value recorded for each of the last N (incarnation, sequence) keys (thread-safe: the
/// listener records, the node's thread finds).
template <class Value, std::size_t N = 8>
class SequenceHistory {
 public:
  /// Keeps `value` unless the key is already held (the first of each key stands).
  void record(std::uint64_t incarnation, std::uint64_t sequence, const Value& value) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const Entry& e : entries_) {
      if (e.used && e.incarnation == incarnation && e.sequence == sequence) return;
    }
    Entry& e = entries_[next_];
    next_ = (next_ + 1) % N;
    e.used = true;
    e.incarnation = incarnation;
    e.sequence = sequence;
    e.value = value;
  }
  /// The value first recorded for the key, into `out`; false if it is not held (never recorded, or
  /// N newer keys since).
  bool find(std::uint64_t incarnation, std::uint64_t sequence, Value& out) const {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const Entry& e : entries_) {
      if (e.used && e.incarnation == incarnation && e.sequence == sequence) {
        out = e.value;
        return true;
      }
    }
    return false;
  }

 private:
  struct Entry {
    bool used = false;
    std::uint64_t incarnation = 0, sequence = 0;
    Value value{};
  };
  mutable std::mutex mutex_;
  std::array<Entry, N> entries_{};
  std::size_t next_ = 0;
};

/// See the header. `extract` turns a sample into the value the stage uses (a plain function: no
/// allocation); value() is `initial` until a sample has been joined.
template <class PubSubType, class Value>
class PreviousStepInput {
 public:
  using Sample = typename PubSubType::type;
  using Extract = Value (*)(const Sample&);

  PreviousStepInput(const NodeApp& app, Participant& participant, NodeStatus& status, const TopicSpec<PubSubType>& topic,
                    Extract extract, const Value& initial)
      : extract_(extract),
        initial_(initial),
        value_(initial),
        lockstep_(app.mode() == RunMode::lockstep),
        input_(app, participant, status, topic, InputOptions{}, [this](const Sample& sample) {
          history_.record(sample.header().source_incarnation(), sample.header().source_sequence(), extract_(sample));
        }) {}
  PreviousStepInput(const PreviousStepInput&) = delete;  // the listener holds `this`
  PreviousStepInput& operator=(const PreviousStepInput&) = delete;

  /// The sample of step k - 1 for `state` (k = its sequence), as the header says. Returns the stale
  /// input (lockstep: none of step k - 1 by `until`; value() and have() are then unchanged), or an
  /// empty StaleInput.
  StaleInput join(const msg::MessageHeader& state, std::chrono::steady_clock::time_point until) {
    if (!lockstep_) {
      input_.poll();
      if (input_.have()) set(extract_(input_.latest()));
      return {};
    }
    const std::uint64_t k = state.source_sequence();
    if (k == 0) {
      have_ = false;
      value_ = initial_;
      return {};
    }
    if (!input_.wait_for_sequence(k - 1, until)) {
      return {input_.topic(), "none of the previous state within lockstep_timeout", input_.trace_code()};
    }
    Value first;
    if (history_.find(state.source_incarnation(), k - 1, first)) {
      set(first);
    } else {
      set(extract_(input_.latest()));  // not recorded under the state's incarnation: the newest
    }
    return {};
  }
  /// A sample has been joined (false at state 0 and, in real time, before the first sample).
  bool have() const { return have_; }
  /// The joined sample's value (`initial` without one).
  const Value& value() const { return value_; }
  Input<PubSubType>& input() { return input_; }
  const Input<PubSubType>& input() const { return input_; }

 private:
  void set(const Value& value) {
    value_ = value;
    have_ = true;
  }

  const Extract extract_;
  const Value initial_;
  Value value_;
  bool have_ = false;
  const bool lockstep_;
  SequenceHistory<Value> history_;
  Input<PubSubType> input_;  // last: its listener uses the history
};

}  // namespace hov::mw
