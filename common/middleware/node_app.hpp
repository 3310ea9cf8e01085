#pragma once
// The shell every node of the stack shares (components/<name>/main.cpp):
//
//   hov_<name> --scenario FILE [--config FILE] [--domain N] [--vehicle-id N] [--mode lockstep|realtime]
//              [--duration S] [--rate HZ] [--log-level L] [--cpu N] [--fifo PRIORITY] [--mlockall] [--starved-exit S]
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
// - Supervision (docs/ARCHITECTURE.md, "Detect and recover"): the loop sends the keep-alive of
//   the supervisor's watchdog when NOTIFY_SOCKET and WATCHDOG_USEC are set (hov_launch's
//   `watchdog:`, systemd's WatchdogSec=); with --starved-exit S a node starved of its own inputs
//   for S s stops and exits with status 3 (kExitStarved), so that `restart: on-failure` brings it
//   back with a new participant.
// - Exit status: 0 normal end, 1 bad arguments or files, 2 an error while running, 3 starved.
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
#include "core/realtime_options.hpp"
#include "middleware/dds.hpp"
#include "middleware/node.hpp"
#include "middleware/topics.hpp"
#include "middleware/validation.hpp"
#include "safety/source_guard.hpp"
#include "sim/scenario.hpp"

namespace hov::mw {

enum class RunMode { lockstep, realtime };

/// Longest time a waiting node takes to notice a stop request.
constexpr std::chrono::milliseconds kStopCheck{100};
const char* to_string(RunMode mode);

/// Parameters every node config file may set (defaults in brackets).
struct NodeParams {
  unsigned vehicle_id = 1;         ///< [1] vehicle_id of every sample the node reads and writes
  double status_period = 1.0;      ///< [1 s] between ComponentStatus samples
  double deadline_periods = 2.5;   ///< [2.5] deadline of the control topics, in control periods
  double lockstep_timeout = 10.0;  ///< [10 s] lockstep: wait for an input of the current step
  /// [0.5] real time: after the triggering input, wait up to this many periods for the other inputs
  /// of the same sequence before using the latest ones.
  double join_periods = 0.5;
  /// [2] an input is fresh when it derives from a state at most this many periods older than the
  /// newest state the node has seen (safety::check_freshness)
  double freshness_periods = 2.0;
  /// [2.5] a followed writer silent this many loop periods is gone: another may take over
  /// (safety::SourceGuard R2; a restarted stage or vehicle)
  double source_timeout_periods = 2.5;
  /// [10] sequences an input may run ahead of what its source's rate allows (SourceGuard R5)
  std::uint64_t sequence_slack = 10;
  /// [10000 Hz] lockstep: the fastest rate at which states can be numbered (SourceGuard R5; real
  /// time uses 2 / loop period)
  double lockstep_max_rate = 1e4;
  NodeLimits limits;
};

/// --cpu, --fifo, --mlockall (core/realtime_options.hpp).
using RealtimeOptions = hov::RealtimeOptions;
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
  /// Boundaries skipped since the clock started (the sum of wait_next()'s returns): overruns.
  std::uint64_t skipped() const { return skipped_; }

 private:
  std::chrono::nanoseconds period_;
  std::chrono::steady_clock::time_point next_;
  std::uint64_t skipped_ = 0;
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
  /// The SourceGuard rules of this node's inputs (NodeParams: source_timeout_periods, sequence_slack,
  /// the fastest source rate of this mode).
  safety::SourceGuardParams source_guard() const;
  /// The freshness rule of this node's inputs: freshness_periods, and the input deadline as age.
  safety::Freshness freshness() const;
  /// A reference with fewer points is rejected at the boundary (the kinematics node: Np + 1).
  void require_reference_points(int points) { params_.limits.min_reference_points = points; }
  /// A reference whose points are spaced otherwise (step_period, s) is rejected at the boundary (the
  /// kinematics node: the scenario's preview_spacing(), what its MPC predicts with).
  void require_reference_spacing(double step_period) { params_.limits.reference_step_period = step_period; }
  /// Before init(): the scenario's controller must be `expected` (a stage of the cascade given an
  /// NMPC scenario, or the NMPC given a cascade one, would compute something nobody asked for);
  /// init() (and --check) then fails with the error naming the file and both controllers.
  void require_controller(sim::ControllerType expected) { required_controller_ = expected; }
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
  double starved_exit_ = 0.0;  ///< --starved-exit (s); 0: never
  RealtimeOptions realtime_;
  bool check_only_ = false;  ///< --check: read and check the files, then exit
  std::optional<sim::ControllerType> required_controller_;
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

/// Fills an output's header for the latency trace: the source fields (sequence, simulation time) of
/// `source`, step_start_ns (the wall clock taken when the step began, before the computation), and
/// one InputStamp per input used, trigger first (unused slots cleared). Never allocates.
template <class... Inputs>
void trace_header(msg::MessageHeader& out, const msg::MessageHeader& source, std::int64_t step_start_ns,
                  const Inputs&... inputs) {
  static_assert(sizeof...(Inputs) <= std::tuple_size<std::array<msg::InputStamp, 3>>::value, "three traced inputs at most");
  out.source_sequence(source.source_sequence());
  out.source_incarnation(source.source_incarnation());
  out.source_time(source.source_time());
  out.stop(source.stop());
  out.step_start_ns(step_start_ns);
  std::size_t slot = 0;
  ((out.inputs()[slot++] = inputs.stamp()), ...);
  for (; slot < out.inputs().size(); ++slot) out.inputs()[slot] = msg::InputStamp{};
}

/// How an Input is built (all fixed before its reader exists: no sample escapes the checks).
struct InputOptions {
  Wakeup* wakeup = nullptr;                  ///< notified whenever a sample enters the mailbox
  std::string profile = "control_reader";    ///< data_reader profile of the QoS XML
  /// Samples whose sequence is above this are rejected as "from the future" (the vehicle, which
  /// numbers the states, sets 0 before its first state and then the state it waits for).
  std::uint64_t ceiling = ~std::uint64_t{0};
};

/// A validated input topic of a node: a mailbox reader whose listener admits only valid samples,
/// plus the latest one the node took. Admission, in order (listener thread, before the mailbox):
/// check_sample() (finite, in range, right size), the ceiling, the required incarnation (the
/// vehicle: its own), then the SourceGuard rules R1-R5 (safety/source_guard.hpp: one followed
/// writer, takeover when it falls silent, new incarnations followed, nothing from the past or
/// ahead of time). What the node takes it checks for freshness with stale().
template <class PubSubType>
class Input {
 public:
  using Sample = typename PubSubType::type;

  /// Called on the listener thread with every sample the checks admitted, before it enters the
  /// mailbox: what a node must know of every sample, not only of the newest (a sample superseded in
  /// the mailbox before the node took it is seen too; middleware/previous_step_input.hpp). Quick,
  /// never blocking on the node's thread, never allocating.
  using Observer = std::function<void(const Sample&)>;

  /// An input of `topic`, read with the table's stage profile (middleware/topics.hpp).
  Input(const NodeApp& app, Participant& participant, NodeStatus& status, const TopicSpec<PubSubType>& topic,
        InputOptions options = {}, Observer observer = {})
      : Input(app, participant, status, topic.name, std::move(options), std::move(observer)) {}
  Input(const NodeApp& app, Participant& participant, NodeStatus& status, const char* topic, InputOptions options = {},
        Observer observer = {})
      : status_(status),
        limits_(app.params().limits),
        topic_(topic),
        guard_(app.source_guard()),
        source_timeout_ns_(app.source_guard().source_timeout_ns),
        ceiling_(options.ceiling),
        observer_(std::move(observer)),
        reader_(participant, topic, reader_options(app, options)) {}

  /// Takes what arrived (never blocks); true if a new valid sample is now latest().
  bool poll() {
    bool fresh = false;
    while (reader_.try_take_latest(candidate_, &candidate_received_ns_, &candidate_received_steady_ns_)) fresh = take();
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

  /// See InputOptions::ceiling.
  void set_sequence_ceiling(std::uint64_t ceiling) { ceiling_ = ceiling; }
  /// Non-zero: only samples deriving from this incarnation are admitted (the vehicle: its own).
  void require_incarnation(std::uint64_t incarnation) { required_incarnation_ = incarnation; }

  bool have() const { return have_; }
  const Sample& latest() const { return latest_; }
  /// nullptr if latest() is fresh against the newest state the node has seen (same incarnation,
  /// within the window, received within the rule's age: safety::check_freshness), else why not.
  const char* stale(const msg::MessageHeader& newest, const safety::Freshness& rule) const {
    if (!have_) return "nothing received yet";
    return safety::check_freshness(latest_.header().source_incarnation(), latest_.header().source_sequence(),
                                   steady_time_ns() - latest_received_steady_ns_, newest.source_incarnation(),
                                   newest.source_sequence(), rule);
  }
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
  /// Steady-clock nanoseconds since the listener received latest().
  std::int64_t age_ns() const { return steady_time_ns() - latest_received_steady_ns_; }
  std::uint64_t superseded() const { return reader_.superseded(); }
  std::uint64_t other_vehicle() const { return reader_.other_vehicle(); }
  const Reader<PubSubType>& reader() const { return reader_; }
  /// R1 of the SourceGuard: samples from a second writer while the followed one was alive, and
  /// whether that writer persists now (two publishers of one vehicle id).
  std::uint64_t source_conflicts() const { return conflicts_; }
  bool duplicate_source() const { return duplicate_ && steady_time_ns() - last_conflict_ns_ <= 4 * source_timeout_ns_; }
  std::uint32_t trace_code() const { return trace_code_; }
  const char* topic() const { return topic_; }
  Reader<PubSubType>& reader() { return reader_; }

 private:
  typename Reader<PubSubType>::Options reader_options(const NodeApp& app, const InputOptions& options) {
    typename Reader<PubSubType>::Options o;
    o.profile = options.profile;
    o.deadline_seconds = app.deadline();
    o.vehicle_id = app.vehicle_id();
    o.wakeup = options.wakeup;
    // Runs on the listener thread, before the mailbox: the checks, the ceiling and the guard live there.
    o.admission = [this](const Sample& sample, const SampleOrigin& origin) -> const char* {
      const msg::MessageHeader& header = sample.header();
      if (const char* reason = check_sample(sample, limits_)) return reason;
      if (header.source_sequence() > ceiling_.load()) return "sequence from the future";
      const std::uint64_t required = required_incarnation_.load();
      if (required != 0 && header.source_incarnation() != required) return "from another incarnation of the vehicle";
      const safety::SourceVerdict verdict =
          guard_.admit(origin.writer, header.source_incarnation(), header.source_sequence(), origin.received_ns);
      if (verdict == safety::SourceVerdict::other_source) {
        conflicts_ = guard_.conflicts();
        duplicate_ = guard_.duplicate_source(origin.received_ns);
        last_conflict_ns_ = origin.received_ns;
      }
      if (!safety::admitted(verdict)) return safety::reason(verdict);
      if (observer_) observer_(sample);
      return nullptr;
    };
    return o;
  }

  /// A sample into candidate_ before `deadline`; waits in slices so that a stop request (SIGTERM)
  /// ends a long lockstep wait within kStopCheck.
  bool wait_slice(std::chrono::steady_clock::time_point deadline) {
    while (!stop_requested()) {
      const auto slice = std::min(deadline, std::chrono::steady_clock::now() + kStopCheck);
      if (reader_.wait_take_until(candidate_, slice, &candidate_received_ns_, &candidate_received_steady_ns_)) return true;
      if (slice >= deadline) return false;
    }
    return false;
  }

  bool take() {
    status_.sample_in();
    std::swap(latest_, candidate_);
    latest_received_ns_ = candidate_received_ns_;
    latest_received_steady_ns_ = candidate_received_steady_ns_;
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

  NodeStatus& status_;
  const NodeLimits limits_;
  const char* topic_;
  safety::SourceGuard guard_;  // listener thread only
  const std::int64_t source_timeout_ns_;
  std::atomic<std::uint64_t> ceiling_;
  std::atomic<std::uint64_t> required_incarnation_{0};
  std::atomic<std::uint64_t> conflicts_{0};
  std::atomic<bool> duplicate_{false};
  std::atomic<std::int64_t> last_conflict_ns_{0};
  const Observer observer_;  // listener thread
  std::uint64_t reported_rejected_ = 0;
  const std::uint32_t trace_code_ = trace_topic_code(topic_);
  Sample candidate_{};
  Sample latest_{};
  std::int64_t candidate_received_ns_ = 0, latest_received_ns_ = 0;
  std::int64_t candidate_received_steady_ns_ = 0, latest_received_steady_ns_ = 0;
  bool have_ = false;
  Reader<PubSubType> reader_;  // last: its listener uses every member above
};

/// The inputs a state-driven stage joins to state k (the reference preview and the current
/// estimate): the first of them that is stale, if any (DESIGN.md invariant 2). In lockstep an
/// input must be the one of state k itself (`have_*`: it arrived within the join wait).
struct StaleInput {
  const char* topic = nullptr;   ///< nullptr: every input is fresh
  const char* reason = nullptr;
  std::uint32_t trace_code = 0;  ///< TRACE_* of the stale input (the stop's input)
  explicit operator bool() const { return topic != nullptr; }
};
template <class First, class Second>
StaleInput first_stale(const msg::MessageHeader& state, bool lockstep, const First& first, bool have_first,
                       const Second& second, bool have_second, const safety::Freshness& freshness) {
  constexpr const char* kNotJoined = "none for the state within lockstep_timeout";
  if (const char* why = lockstep && !have_first ? kNotJoined : first.stale(state, freshness)) {
    return {first.topic(), why, first.trace_code()};
  }
  if (const char* why = lockstep && !have_second ? kNotJoined : second.stale(state, freshness)) {
    return {second.topic(), why, second.trace_code()};
  }
  return {};
}

/// Joins the two inputs of state `state` (waits until `until` for the samples of its sequence;
/// lockstep needs them) and returns the first stale one, as first_stale().
template <class First, class Second>
StaleInput join_inputs(const NodeApp& app, const msg::MessageHeader& state, First& first, Second& second,
                       std::chrono::steady_clock::time_point until) {
  const bool have_first = first.wait_for_sequence(state.source_sequence(), until);
  const bool have_second = second.wait_for_sequence(state.source_sequence(), until);
  return first_stale(state, app.mode() == RunMode::lockstep, first, have_first, second, have_second, app.freshness());
}
/// The same, waiting up to app.step_wait() from now.
template <class First, class Second>
StaleInput join_inputs(const NodeApp& app, const msg::MessageHeader& state, First& first, Second& second) {
  return join_inputs(app, state, first, second, std::chrono::steady_clock::now() + app.step_wait());
}

/// Lockstep re-publication: the vehicle repeats state k when its command has not come back; a node
/// whose algorithm has state answers a repeated sequence from its cached output instead of stepping.
class RepeatGuard {
 public:
  /// The same source (sequence and incarnation) and the same kind (a stop is never answered by a
  /// cached command: a stop wrench that derives from the last command's state is no repeat of it).
  bool repeated(const msg::MessageHeader& source) const {
    return done_ && source.source_sequence() == sequence_ && source.source_incarnation() == incarnation_ &&
           source.stop().stage() == stop_stage_;
  }
  void done(const msg::MessageHeader& source) {
    done_ = true;
    sequence_ = source.source_sequence();
    incarnation_ = source.source_incarnation();
    stop_stage_ = source.stop().stage();
  }

 private:
  bool done_ = false;
  std::uint64_t sequence_ = 0, incarnation_ = 0;
  std::uint32_t stop_stage_ = 0;
};

/// Reports the inputs' superseded, other-vehicle and source-conflict totals and their matched and
/// data-sharing writers in the node's
/// ComponentStatus, and logs (as an error, once an episode) a second writer that keeps publishing
/// this vehicle id on one of them.
/// `duplicated` (optional): a topic the node found duplicated by its own means (the vehicle's watch
/// of hov/state).
/// Inputs and plain Readers (health, in queue mode) alike; only Inputs have a SourceGuard.
template <class... Inputs>
void report_inputs_and(NodeStatus& status, const char* duplicated, const Inputs&... inputs) {
  auto conflicts = [](const auto& input) -> std::uint64_t {
    if constexpr (requires { input.source_conflicts(); }) return input.source_conflicts();
    return 0;
  };
  auto duplicate = [](const auto& input) -> const char* {
    if constexpr (requires { input.duplicate_source(); }) return input.duplicate_source() ? input.topic() : nullptr;
    return nullptr;
  };
  status.set_input_totals((inputs.superseded() + ... + 0), (inputs.other_vehicle() + ... + 0));
  auto reader = [](const auto& input) -> const auto& {
    if constexpr (requires { input.reader(); }) return input.reader();
    else return input;
  };
  auto control_matched = [&](const auto& input) { return reader(input).data_sharing_eligible() ? reader(input).matched() : 0; };
  status.set_input_matches((control_matched(inputs) + ... + 0), (reader(inputs).data_sharing_writers() + ... + 0));
  status.set_source_conflicts((conflicts(inputs) + ... + 0));
  ((duplicated = duplicated == nullptr ? duplicate(inputs) : duplicated), ...);
  status.set_duplicate_source(duplicated);
}
template <class... Inputs>
void report_inputs(NodeStatus& status, const Inputs&... inputs) {
  report_inputs_and(status, nullptr, inputs...);
}

/// Makes `header` a safety stop decided by `stage` because of `input` (TRACE_* code; TRACE_NONE
/// for the stage itself): the header's other fields (source, trace) stay as the caller set them.
inline void mark_stop(msg::MessageHeader& header, std::uint32_t stage, std::uint32_t input) {
  header.stop().stage(stage);
  header.stop().input(input);
}
inline bool is_stop(const msg::MessageHeader& header) { return header.stop().stage() != msg::STAGE_NONE; }
/// The vehicle applied a safety zero over the period that ended in `state` (a stop from any stage,
/// or no fresh thruster command): what the controllers commanded did not act.
inline bool thrust_withheld(const msg::VehicleState& state) {
  return state.thrust_timed_out() || state.thrust_stop().stage() != msg::STAGE_NONE;
}

}  // namespace hov::mw
