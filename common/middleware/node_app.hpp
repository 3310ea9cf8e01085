#pragma once
// The shell every node of the stack shares (components/<name>/main.cpp):
//
//   hov_<name> --scenario FILE [--config FILE] [--domain N] [--vehicle-id N] [--mode lockstep|realtime]
//              [--duration S] [--rate HZ] [--log-level L] [--cpu N] [--fifo PRIORITY] [--mlockall]
//              [--profiles XML] [--participant-profile NAME] [--interface ADDR]... [--discovery-server IP:PORT]...
//              [--security DIR]        (the network options of middleware/participant_cli.hpp)
//
// - The scenario file (deploy/scenarios/) gives the algorithm's parameters, so every process of a
//   stack configures its common/ class exactly as the in-process runner does (same seeds).
// - The node config file (deploy/config/<name>.yaml) gives the node's own parameters: vehicle id,
//   status period, deadline (as a multiple of the control period), lockstep timeout, input limits,
//   plus the node's specific keys. Unknown keys are errors naming the file, key and line.
// - Logging (spdlog, to stderr) as "[time] [name] [level] message", level from --log-level.
// - Real-time options degrade with a warning when not permitted.
//
// Input<T> wraps a reader with the node's validation: a sample that fails check_sample(), is for
// another vehicle, or whose sequence is from the past is dropped, counted and logged (rate limited).
#include <CLI/CLI.hpp>

#include <chrono>
#include <functional>
#include <memory>
#include <array>
#include <optional>
#include <tuple>
#include <string>

#include "core/config.hpp"
#include "middleware/dds.hpp"
#include "middleware/node.hpp"
#include "middleware/validation.hpp"
#include "sim/scenario.hpp"

namespace hov::mw {

enum class RunMode { lockstep, realtime };

/// Longest time a waiting node takes to notice a stop request.
constexpr std::chrono::milliseconds kStopCheck{100};
const char* to_string(RunMode mode);

/// Parameters every node config file may set (defaults in brackets).
struct NodeParams {
  unsigned vehicle_id = 1;         ///< [1] key of every sample the node reads and writes
  double status_period = 1.0;      ///< [1 s] between ComponentStatus samples
  double deadline_periods = 2.5;   ///< [2.5] deadline of the control topics, in control periods
  double lockstep_timeout = 10.0;  ///< [10 s] lockstep: wait for an input of the current step
  /// [0.5] real time: after the triggering input, wait up to this many periods for the other inputs
  /// of the same sequence before using the latest ones.
  double join_periods = 0.5;
  NodeLimits limits;
};

struct RealtimeOptions {
  int cpu = -1;             ///< pin the process to this CPU (-1: no pinning)
  int fifo_priority = 0;    ///< SCHED_FIFO priority 1..99 (0: normal scheduling)
  bool lock_memory = false; ///< mlockall(MCL_CURRENT | MCL_FUTURE)
};
/// Applies what it can; each refused request is a warning, never an error. Called before the
/// participant exists, so Fast DDS's threads inherit the CPU and the SCHED_FIFO priority.
void apply_realtime(const RealtimeOptions& options);
/// With SCHED_FIFO: raises the calling (control) thread one priority above the middleware's threads,
/// so that a listener that hands it a sample is preempted at once instead of finishing its own
/// work first (on a pinned process both share one CPU). Called once the participant exists.
void raise_control_thread(const RealtimeOptions& options);

/// Sleeps on the absolute monotonic clock: period k ends at start + k * period (no drift).
class PeriodicClock {
 public:
  explicit PeriodicClock(double period_seconds);
  /// Sleeps until the next period boundary; returns the number of boundaries that had already
  /// passed (0 on time, > 0 when the loop overran and skipped them).
  int wait_next();
  std::chrono::steady_clock::time_point next() const { return next_; }

 private:
  std::chrono::nanoseconds period_;
  std::chrono::steady_clock::time_point next_;
};

class NodeApp {
 public:
  NodeApp(std::string component, const std::string& description);

  CLI::App& cli() { return app_; }
  /// Parses the command line, sets up logging, loads the scenario and the node config;
  /// `load_specific` reads the node's own keys (before unknown keys are rejected). Returns the
  /// exit code main() should return (0 for --help, 1 for bad arguments or files), or -1 to go on.
  int init(int argc, char** argv, const std::function<void(const ConfigNode&)>& load_specific = {});
  /// Installs stop handlers and the crash reporter, applies the real-time options, creates the
  /// participant and NodeStatus, and runs `body`. An exception ends the node with exit 2.
  int run(const std::function<void(Participant&, NodeStatus&)>& body);

  const std::string& component() const { return component_; }
  /// The scenario with the per-process seeds derived (Scenario::with_derived_seeds()).
  const sim::Scenario& scenario() const { return scenario_; }
  const NodeParams& params() const { return params_; }
  unsigned vehicle_id() const { return params_.vehicle_id; }
  RunMode mode() const { return mode_; }
  double control_period() const { return scenario_.control_period; }
  /// Wall-clock period of the loop (s): 1 / --rate in real time when given, else the control period
  /// T. With --rate each period still advances the simulation by T (faster or slower than real time).
  double loop_period() const { return mode_ == RunMode::realtime && rate_ > 0.0 ? 1.0 / rate_ : scenario_.control_period; }
  /// Deadline of the control topics (s) = deadline_periods x loop period.
  double deadline() const { return params_.deadline_periods * loop_period(); }
  std::chrono::nanoseconds lockstep_timeout() const;
  /// How long a node waits for the input that drives it before it counts a missed deadline: the
  /// deadline in real time; lockstep_timeout in lockstep, where the vehicle sets the pace and a
  /// pause (a fault acknowledgement, a slow solver) is no fault.
  std::chrono::nanoseconds input_deadline() const {
    return mode_ == RunMode::lockstep ? lockstep_timeout()
                                      : std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(deadline()));
  }
  /// Real time: how long to wait for the remaining inputs of a step once the first one arrived.
  std::chrono::nanoseconds join_wait() const;
  /// How long to wait for a step's remaining inputs in this mode.
  std::chrono::nanoseconds step_wait() const { return mode_ == RunMode::lockstep ? lockstep_timeout() : join_wait(); }
  int domain() const { return domain_; }
  /// A reference with fewer points is rejected at the boundary (the kinematics node: Np + 1).
  void require_reference_points(int points) { params_.limits.min_reference_points = points; }
  /// With discovery servers, learn every endpoint of the domain (the monitor), not only matches.
  void discover_everything() { participant_.role = ParticipantOptions::Role::super_client; }

 private:
  std::string component_;
  CLI::App app_;
  std::string config_path_, scenario_path_, log_level_ = "info", mode_name_ = "lockstep";
  ParticipantOptions participant_;
  int domain_ = 0;
  int vehicle_id_override_ = -1;
  double duration_override_ = 0.0;
  double rate_ = 0.0;  ///< --rate (Hz); 0: 1 / control period
  RealtimeOptions realtime_;
  sim::Scenario scenario_;
  NodeParams params_;
  RunMode mode_ = RunMode::lockstep;
};

/// The start of a step: the wall clock for the latency trace (MessageHeader.step_start_ns) and the
/// monotonic clock for its duration (NodeStatus::step_time).
struct StepStart {
  std::int64_t wall_ns = wall_time_ns();
  std::chrono::steady_clock::time_point steady = std::chrono::steady_clock::now();
  /// Seconds since the start.
  double elapsed() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - steady).count(); }
};

/// The TRACE_* code (idl/hov_msgs.idl) of a control topic name ("hov/state" -> TRACE_STATE);
/// TRACE_NONE for the others.
std::uint32_t trace_topic_code(const char* topic);

/// Fills an output's header for the latency trace: the source fields (sequence, simulation time) of
/// `source`, step_start_ns (the wall clock taken when the step began, before the computation), and
/// one InputStamp per input used, trigger first (unused slots cleared). Never allocates.
template <class... Inputs>
void trace_header(msg::MessageHeader& out, const msg::MessageHeader& source, std::int64_t step_start_ns,
                  const Inputs&... inputs) {
  static_assert(sizeof...(Inputs) <= std::tuple_size<std::array<msg::InputStamp, 3>>::value, "three traced inputs at most");
  out.source_sequence(source.source_sequence());
  out.source_time(source.source_time());
  out.step_start_ns(step_start_ns);
  std::size_t slot = 0;
  ((out.inputs()[slot++] = inputs.stamp()), ...);
  for (; slot < out.inputs().size(); ++slot) out.inputs()[slot] = msg::InputStamp{};
}

/// A validated input topic of a node: a mailbox reader whose listener admits only valid samples,
/// plus the latest one the node took.
template <class PubSubType>
class Input {
 public:
  using Sample = typename PubSubType::type;

  /// `wakeup` (optional) is notified whenever a sample arrives, for nodes waiting on several inputs.
  Input(NodeApp& app, Participant& participant, NodeStatus& status, const char* topic, Wakeup* wakeup = nullptr,
        const std::string& profile = "control_reader")
      : reader_(participant, topic, profile, {}, true, app.deadline()),
        status_(status),
        limits_(app.params().limits),
        topic_(topic) {
    reader_.accept_only_vehicle(app.vehicle_id());
    // Runs on the listener thread, before the mailbox: the guard and the ceiling live there.
    reader_.set_admission([this](const Sample& sample) -> const char* {
      const std::uint64_t sequence = sample.header().source_sequence();
      if (const char* reason = check_sample(sample, limits_)) return reason;
      if (const char* reason = guard_.check(sequence, limits_)) return reason;
      if (sequence > ceiling_.load()) return "sequence from the future";
      guard_.accept(sequence);
      return nullptr;
    });
    if (wakeup != nullptr) reader_.set_wakeup(wakeup);
  }

  /// Takes what arrived (never blocks); true if a new valid sample is now latest().
  bool poll() {
    bool fresh = false;
    while (reader_.try_take_latest(candidate_, &candidate_received_ns_)) fresh = take();
    report_rejected();
    return fresh;
  }
  /// Waits until `deadline` for a new valid sample (returns early, false, on a stop request).
  bool wait_new(std::chrono::steady_clock::time_point deadline) {
    if (poll()) return true;
    const bool fresh = wait_slice(deadline) && take();
    report_rejected();
    return fresh;
  }
  /// True at once if latest() already derives from state `sequence` or a later one; else waits
  /// until `deadline` for such a sample (older valid ones are taken on the way).
  bool wait_for_sequence(std::uint64_t sequence, std::chrono::steady_clock::time_point deadline) {
    poll();
    if (have_ && latest_.header().source_sequence() >= sequence) return true;
    bool found = false;
    while (!found && wait_slice(deadline)) found = take() && latest_.header().source_sequence() >= sequence;
    report_rejected();
    return found;
  }

  /// Samples whose sequence is above `ceiling` are rejected as "from the future" (the vehicle, which
  /// numbers the states, sets it to the state it waits for).
  void set_sequence_ceiling(std::uint64_t ceiling) { ceiling_ = ceiling; }

  bool have() const { return have_; }
  const Sample& latest() const { return latest_; }
  /// The latency-trace stamp of latest() (idl/hov_msgs.idl InputStamp): its topic, sequence and
  /// publish time, and when this node's listener received it.
  msg::InputStamp stamp() const {
    msg::InputStamp s;
    s.topic(trace_code_);
    s.source_sequence(latest_.header().source_sequence());
    s.publish_time_ns(latest_.header().publish_time_ns());
    s.received_ns(latest_received_ns_);
    return s;
  }
  /// Monotonic time at which latest() was taken.
  std::chrono::steady_clock::time_point latest_time() const { return latest_time_; }
  std::uint64_t superseded() const { return reader_.superseded(); }
  std::uint64_t other_vehicle() const { return reader_.other_vehicle(); }
  Reader<PubSubType>& reader() { return reader_; }

 private:
  /// A sample into candidate_ before `deadline`; waits in slices so that a stop request (SIGTERM)
  /// ends a long lockstep wait within kStopCheck.
  bool wait_slice(std::chrono::steady_clock::time_point deadline) {
    while (!stop_requested()) {
      const auto slice = std::min(deadline, std::chrono::steady_clock::now() + kStopCheck);
      if (reader_.wait_take_until(candidate_, slice, &candidate_received_ns_)) return true;
      if (slice >= deadline) return false;
    }
    return false;
  }

  bool take() {
    status_.sample_in();
    std::swap(latest_, candidate_);
    latest_received_ns_ = candidate_received_ns_;
    latest_time_ = std::chrono::steady_clock::now();
    have_ = true;
    return true;
  }

  /// Counts (and logs, rate limited) what the listener rejected since the last report.
  void report_rejected() {
    const std::uint64_t total = reader_.rejected();
    if (total == reported_rejected_) return;
    status_.sample_in(total - reported_rejected_);
    status_.rejected(topic_, reader_.last_reject_reason(), reader_.last_reject_sequence(), total - reported_rejected_);
    reported_rejected_ = total;
  }

  Reader<PubSubType> reader_;
  NodeStatus& status_;
  const NodeLimits limits_;
  const char* topic_;
  SequenceGuard guard_;  // listener thread only
  std::atomic<std::uint64_t> ceiling_{~std::uint64_t{0}};
  std::uint64_t reported_rejected_ = 0;
  const std::uint32_t trace_code_ = trace_topic_code(topic_);
  Sample candidate_{};
  Sample latest_{};
  std::int64_t candidate_received_ns_ = 0, latest_received_ns_ = 0;
  bool have_ = false;
  std::chrono::steady_clock::time_point latest_time_{};
};

/// Lockstep re-publication: the vehicle repeats state k when its command has not come back; a node
/// whose algorithm has state answers a repeated sequence from its cached output instead of stepping.
class RepeatGuard {
 public:
  bool repeated(std::uint64_t sequence) const { return done_ && sequence == last_; }
  void done(std::uint64_t sequence) {
    done_ = true;
    last_ = sequence;
  }

 private:
  bool done_ = false;
  std::uint64_t last_ = 0;
};

/// Reports the inputs' superseded and other-vehicle totals in the node's ComponentStatus.
template <class... Inputs>
void report_inputs(NodeStatus& status, const Inputs&... inputs) {
  status.set_input_totals((inputs.superseded() + ... + 0), (inputs.other_vehicle() + ... + 0));
}

}  // namespace hov::mw
