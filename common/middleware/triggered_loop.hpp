#pragma once
// The loop of every triggered stage, written once (the reference, the observer, the kinematics and
// dynamics controllers, the allocator and the NMPC: components/<name>/main.cpp). A stage is stepped
// by one input, its trigger (hov/state, hov/speed_command or hov/wrench); what it does with a sample
// is the stage's own, the rest is this loop:
//
//   repeat until a stop is requested:
//     report the inputs' totals, publish ComponentStatus when due          stage.report
//     serve the side inputs (thruster health): a change is applied and     stage.serve
//       acknowledged at once, and a repeat of the last trigger is stepped again
//     wait for a new trigger sample until `due` (with a Wakeup: wakes on side inputs too, and
//       reports and serves them at every wake-up and every kStopCheck)
//     - none by `due` (after the first one arrived): a missed deadline, counted in
//       ComponentStatus; stage.missed may publish a stop, then repeated every `stop_repeat`
//       until the trigger returns, else the next miss is one input deadline later
//     - a repeat (lockstep: the vehicle re-sent state k, the same source and kind): answered
//       from the stage's cached outputs, nothing stepped                  stage.answer_from_cache
//     - else: stage.step, which publishes and says whether its outputs answer a repeat
//
// `due` is one input deadline (NodeApp::input_deadline: the deadline in real time, lockstep_timeout
// in lockstep) after the end of the last step (or answer from cache), or after the last miss. Waits are cut into kStopCheck slices, so a
// stop request ends the loop within 100 ms and a wait it cut short is no missed deadline.
// The hooks are std::function built once before the loop; calling them never allocates.
#include <algorithm>
#include <chrono>
#include <functional>

#include "middleware/node_app.hpp"

namespace hov::mw {

/// What a stage's step did with one trigger sample.
enum class Answer {
  cached,    ///< outputs published; they answer a repeat of this sample (RepeatGuard::done)
  uncached,  ///< outputs published (a stop passed on), but a repeat is handled as a new sample
  none,      ///< nothing published yet (the observer before its first measured period)
};

template <class PubSubType>
struct TriggeredStage {
  using Sample = typename PubSubType::type;
  /// Every iteration, first: report_inputs(status, <the stage's inputs>) and publish_if_due().
  std::function<void()> report;
  /// Side inputs served before each wait (the fault state of the allocator and the NMPC): true if
  /// the stage's state changed, so that a repeat of the last trigger sample is stepped again.
  std::function<bool()> serve;
  /// A repeat of the last cached trigger sample: re-publish the cached outputs.
  std::function<void()> answer_from_cache;
  /// A new trigger sample (valid, admitted by the Input's checks).
  std::function<Answer(const Sample&)> step;
  /// The trigger missed its deadline (logged once an episode as `missed_message`). Returns true
  /// if it published a stop that is to be repeated every stop_repeat until the trigger returns.
  std::function<bool()> missed;
  const char* missed_message = "trigger missed its deadline";
  /// Between repeated stops while the trigger is missing (used when `missed` returns true).
  std::chrono::nanoseconds stop_repeat{0};
  /// When the side inputs must be served while the stage waits (the allocator: a fault is acted on
  /// at once, not at the next wrench), the Wakeup every one of its inputs notifies; nullptr: side
  /// inputs are served once per trigger sample or miss.
  Wakeup* wakeup = nullptr;
};

/// Runs `stage` on `trigger` until a stop is requested (the loop of the header comment).
template <class PubSubType>
void run_triggered(const NodeApp& app, NodeStatus& status, Input<PubSubType>& trigger, const TriggeredStage<PubSubType>& stage) {
  using Clock = std::chrono::steady_clock;
  const auto deadline = std::chrono::duration_cast<Clock::duration>(app.input_deadline());
  const auto stop_repeat = std::chrono::duration_cast<Clock::duration>(stage.stop_repeat);
  RepeatGuard repeat;
  bool changed = false;  // the stage's state changed since its last step (a repeat is stepped again)
  auto due = Clock::now() + deadline;
  std::uint64_t seen = stage.wakeup != nullptr ? stage.wakeup->generation() : 0;

  // A new trigger sample before `due`; with a Wakeup, side inputs are served while waiting.
  auto wait_trigger = [&]() -> bool {
    if (stage.wakeup == nullptr) return trigger.wait_new(due);
    while (!stop_requested()) {
      if (trigger.poll()) return true;
      const auto now = Clock::now();
      if (now >= due) return false;
      stage.wakeup->wait_until(seen, std::min(due, now + kStopCheck));
      stage.report();
      if (stage.serve && stage.serve()) changed = true;
    }
    return false;
  };

  while (!stop_requested()) {
    stage.report();
    if (stage.serve && stage.serve()) changed = true;
    if (!wait_trigger()) {
      if (stop_requested()) break;
      due = Clock::now() + deadline;
      if (!trigger.have()) continue;  // not started yet: nothing to miss
      status.input_missing(stage.missed_message);
      if (stage.missed && stage.missed()) due = Clock::now() + stop_repeat;
      continue;
    }
    status.input_back();
    const auto& sample = trigger.latest();
    if (repeat.repeated(sample.header()) && !changed) {
      stage.answer_from_cache();
    } else {
      changed = false;
      if (stage.step(sample) == Answer::cached) repeat.done(sample.header());
    }
    // From the end of the step: a step that waited for its other inputs (the join, up to
    // lockstep_timeout in lockstep) does not use up the wait for the next trigger.
    due = Clock::now() + deadline;
  }
}

}  // namespace hov::mw
