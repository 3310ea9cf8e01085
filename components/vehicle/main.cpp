// hov_vehicle: the simulated vehicle (4-DOF dynamics, ocean current, thruster faults) as a process.
// It numbers the states: state k starts the chain whose thruster command k it integrates.
//
// Topics (QoS profiles of deploy/qos/hov_profiles.xml; deadline = deadline_periods x control period):
//   writes  hov/state             VehicleState     pose (m, rad), nu and nu_r (m/s, rad/s),   control_writer, one per period
//                                                  thrust applied, true current (m/s)
//   writes  hov/thruster_health   ThrusterHealth   the scenario's faults as they fall due      health_writer (transient local)
//                                                  (source scenario)
//   reads   hov/thruster_command  ThrusterCommand  normalised thrust in [-1, 1]                control_reader
//   reads   hov/thruster_health   ThrusterHealth   faults from the fault tool (source operator:  health_reader
//                                                  efficiency, stuck; silent ones too), republished
//                                                  on its own writer as the fault state of record;
//                                                  a detector's diagnosis is not physics: ignored
//   reads   hov/allocation_status AllocationStatus handled fault state (lockstep acknowledgement) control_reader
//   writes  hov/component_status  ComponentStatus  counters, step times                        status_writer, every status_period
// Lockstep: publish state k, wait for thruster command k (re-publishing state k every
// lockstep_retry until lockstep_timeout, so a sample lost at start-up costs nothing; the nodes
// answer a repeated state with their cached output), then integrate one period. When a reported
// fault falls due, the vehicle publishes it and waits for the allocator's acknowledgement before
// publishing the state, so the allocation of state k uses the fault state of state k.
// Real time: state k at each boundary of an absolute monotonic clock (period 1 / --rate, default
// the scenario's T; each period integrates T); the latest valid command is applied over the next
// period. Latency trace: state k + 1's header carries the stamp of the command it integrated.
// Incarnation: a random non-zero id, new at every start, in every state's header
// (source_incarnation); every stage copies it, so a restarted vehicle (states numbered from 0
// again) is followed by the stack instead of rejected, and a command of another incarnation is
// never applied.
// Safety: a command that is non-finite, outside [-1, 1], of the wrong size, for another vehicle,
// of another incarnation, from another allocator while the followed one is alive, from the past,
// from the future (above the state it waits for; 0 before the first state) or ahead of what time
// allows is dropped and counted. Real time: the command applied over period k derives from state
// k - freshness_periods or later and was received within the deadline; otherwise, or with no
// command at all (lockstep: none for state k within lockstep_timeout), a missed deadline and zero
// thrust (thrust_timed_out, thrust_stop = vehicle / hov/thruster_command). A command that carries
// a safety stop from upstream gives zero thrust with that stop in thrust_stop. Another writer of
// hov/state with this vehicle id (a second vehicle) is logged as an error and reported in
// ComponentStatus.duplicate_source. When the scenario's duration is reached the node exits 0.
#include <atomic>
#include <string>
#include <thread>
#include <vector>

#include "environment/ocean_current.hpp"
#include "middleware/convert.hpp"
#include "middleware/node_app.hpp"
#include "middleware/startup_barrier.hpp"
#include "safety/source_guard.hpp"
#include "sim/fault_state.hpp"
#include "vehicle/vehicle_simulator.hpp"

namespace {

using namespace hov;

struct VehicleNodeParams {
  double lockstep_retry = 0.5;   ///< s: re-publish the state when its command has not come back
  double startup_timeout = 10.0; ///< s: wait for the stack before step 0
  /// Readers of hov/state to wait for before step 0 (observer, reference, kinematics, dynamics,
  /// monitor), so that no one misses the first states of a lockstep run.
  int startup_readers = 5;
  /// Components whose ComponentStatus must say "ready" (all their readers matched) before step 0:
  /// the monitor and a recorder must not miss the first steps of a lockstep run.
  std::vector<std::string> startup_components = {"monitor"};

  void load(const ConfigNode& node) {
    lockstep_retry = node.get_double("lockstep_retry", lockstep_retry, 1e-3, 3600.0);
    startup_timeout = node.get_double("startup_timeout", startup_timeout, 0.0, 3600.0);
    startup_readers = node.get_int("startup_readers", startup_readers, 0, 1000);
    if (node.has("startup_components")) {
      const ConfigNode list = node.child("startup_components");
      if (!list.is_sequence()) list.fail("", "expected a list of component names");
      startup_components.clear();
      for (std::size_t i = 0; i < list.size(); ++i) startup_components.push_back(list.at(i).as_string());
    }
  }
};

/// Another vehicle with this id: any hov/state of this vehicle id from a writer that is not ours.
/// Three of them, each within 4 source timeouts of the one before, make a duplicate (not a stray).
class ForeignStateWatch {
 public:
  ForeignStateWatch(mw::Participant& participant, const mw::NodeApp& app, safety::WriterId own_writer)
      : own_writer_(own_writer),
        window_ns_(4 * app.source_guard().source_timeout_ns),
        reader_(participant, mw::topic::state.name, options(app)) {}
  /// "hov/state" while a second writer keeps publishing this vehicle id, else nullptr.
  const char* duplicated() const {
    const bool duplicate = run_.load() >= 3 && mw::steady_time_ns() - last_ns_.load() <= window_ns_;
    return duplicate ? "hov/state" : nullptr;
  }
  /// This watch is a reader of hov/state too (the start-up barrier counts it).
  static constexpr int kReaders = 1;

 private:
  mw::Reader<msg::VehicleStatePubSubType>::Options options(const mw::NodeApp& app) {
    mw::Reader<msg::VehicleStatePubSubType>::Options o;
    o.vehicle_id = app.vehicle_id();
    o.deadline_seconds = app.deadline();
    o.admission = [this](const msg::VehicleState&, const mw::SampleOrigin& origin) -> const char* {
      if (origin.writer == own_writer_) return "own";
      run_ = origin.received_ns - last_ns_.load() <= window_ns_ ? run_ + 1 : 1;
      last_ns_ = origin.received_ns;
      return "another vehicle's state";
    };
    return o;
  }

  const safety::WriterId own_writer_;
  const std::int64_t window_ns_;
  std::atomic<std::uint64_t> run_{0};
  std::atomic<std::int64_t> last_ns_{0};
  mw::Reader<msg::VehicleStatePubSubType> reader_;  // last: its listener uses every member above
};

std::chrono::steady_clock::duration to_duration(double s) {
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(s));
}

/// The vehicle as a node: the plant (simulator, current, fault state of record) and its topics.
class VehicleNode {
 public:
  VehicleNode(const mw::NodeApp& app, const VehicleNodeParams& params, mw::Participant& participant,
              mw::NodeStatus& status)
      : app_(app),
        params_(params),
        scenario_(app.scenario()),
        n_(scenario_.thrusters.size()),
        lockstep_(app.mode() == mw::RunMode::lockstep),
        incarnation_(safety::new_incarnation()),
        status_(status),
        state_out_(participant, mw::topic::state, app.deadline()),
        health_out_(participant, mw::topic::thruster_health),
        command_in_(app, participant, status, mw::topic::thruster_command, command_options()),
        allocation_in_(app, participant, status, mw::topic::allocation_status),
        health_in_(participant, mw::topic::thruster_health, mw::queue()),
        foreign_(participant, app, state_out_.id()),
        freshness_(app.freshness()) {
    simulator_.configure(scenario_.vehicle, scenario_.thrusters.effectiveness, scenario_.simulator);
    current_.configure(scenario_.current, scenario_.seed_for(sim::Scenario::SeedStream::current));
    faults_.configure(scenario_.faults, n_);
    simulator_.set_efficiency(faults_.efficiency());
    simulator_.reset(scenario_.initial_pose, scenario_.initial_speed_through_water, current_.velocity());
    spdlog::info("incarnation {:016x}", incarnation_);
    command_in_.require_incarnation(incarnation_);
    health_in_.accept_only_vehicle(app.vehicle_id());
    state_.vehicle_id(app.vehicle_id());
    state_.thrust_applied(std::vector<double>(static_cast<std::size_t>(n_), 0.0));
    state_.true_efficiency(std::vector<double>(static_cast<std::size_t>(n_), 1.0));
    state_.header().source_incarnation(incarnation_);
    health_.vehicle_id(app.vehicle_id());
    thrust_ = ThrusterVector::Zero(n_);
  }

  /// Waits for the stack before step 0 (mw::StartupBarrier: the named components ready, a
  /// thruster-command writer and startup_readers readers of hov/state matched), at most
  /// startup_timeout; then starts anyway, naming what is missing.
  void wait_for_stack(mw::Participant& participant) {
    mw::StartupBarrier barrier(participant, app_.vehicle_id(), params_.startup_components);
    auto endpoints_matched = [&] {
      return command_in_.reader().matched() > 0 &&
             state_out_.matched() >= params_.startup_readers + ForeignStateWatch::kReaders;
    };
    if (!barrier.wait(endpoints_matched, to_duration(params_.startup_timeout))) {
      const std::string missing = barrier.missing_components();
      spdlog::warn("after {} s: {} thruster-command writer(s), {} of {} hov/state readers, not ready: {}; starting anyway",
                   params_.startup_timeout, command_in_.reader().matched(),
                   state_out_.matched() - ForeignStateWatch::kReaders, params_.startup_readers,
                   missing.empty() ? "-" : missing);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the remaining endpoint matches of the stack
  }

  /// The scenario's steps: faults, state k, command k, one period integrated.
  void run() {
    const int total_steps = scenario_.total_steps();
    mw::PeriodicClock clock(app_.loop_period());  // real time: 1 / --rate, else T; from now
    for (int step = 0; step < total_steps && !mw::stop_requested(); ++step) {
      const auto k = static_cast<std::uint64_t>(step);
      mw::report_inputs_and(status_, foreign_.duplicated(), command_in_, allocation_in_, health_in_);
      status_.publish_if_due();
      update_faults(k);
      publish_state(k);
      const bool have_command = lockstep_ ? wait_command_lockstep(k) : take_command_realtime(clock);
      integrate(k, have_command);
    }
    spdlog::info("scenario done: {} steps, t = {} s, {} deadline misses, {} rejected samples", total_steps,
                 simulator_.state().time, status_.deadline_misses(), status_.rejected_count());
  }

 private:
  /// No command is admitted before state 0 (ceiling 0, and the incarnation nobody knows yet).
  static mw::InputOptions command_options() {
    mw::InputOptions o;
    o.ceiling = 0;
    return o;
  }

  /// Faults before state k: the scenario's, as they fall due (published for the allocator and the
  /// tools), and the fault tool's (physical: efficiency and stuck thrusters, silent ones included),
  /// republished as the fault state of record. Lockstep: a reported change waits for the
  /// allocator's acknowledgement, so the allocation of state k uses the fault state of state k.
  void update_faults(std::uint64_t k) {
    const double t = simulator_.state().time;
    if (faults_.advance(t) > 0) {
      for (int i = 0; i < n_; ++i) {
        if (!faults_.changed(i)) continue;
        const sim::ThrusterFault fault = faults_.fault(i);
        health_.thruster(static_cast<unsigned>(i));
        health_.header().source_sequence(k);
        health_.header().source_time(t);
        health_.efficiency(fault.efficiency);
        health_.stuck(false);
        health_.silent(fault.silent);
        health_.source(msg::HEALTH_SCENARIO);
        health_out_.write(health_);
        status_.sample_out();
        spdlog::info("t = {} s: thruster {} efficiency {}{}", t, i + 1, fault.efficiency, fault.silent ? " (silent)" : "");
      }
      simulator_.set_efficiency(faults_.efficiency());
    }
    msg::ThrusterHealth external;
    while (health_in_.take_next(external)) {
      status_.sample_in();
      if (const char* reason = mw::check_sample(external, app_.params().limits)) {
        status_.rejected("hov/thruster_health", reason, external.header().source_sequence());
        continue;
      }
      // Only an operator's injection is physics: the scenario's faults are the vehicle's own, and a
      // detector's diagnosis is what the motion suggests, for the allocator, never applied here.
      if (external.source() != msg::HEALTH_OPERATOR) continue;
      if (faults_.inject(mw::to_fault(external))) {
        simulator_.set_efficiency(faults_.efficiency());
        spdlog::info("thruster {}: efficiency {}{}{}", external.thruster() + 1, external.efficiency(),
                     external.stuck() ? " (stuck)" : "", external.silent() ? " (silent)" : "");
        // The vehicle keeps the fault state of record: republished on its own transient-local
        // writer, so it outlives the fault tool and a restarted allocator still learns it.
        health_out_.write(external);
        status_.sample_out();
      }
    }
    if (lockstep_ && faults_.reported_changed()) {
      const auto until = std::chrono::steady_clock::now() + app_.lockstep_timeout();
      bool acknowledged = false;
      while (!acknowledged && allocation_in_.wait_new(until)) {
        const auto& reported = allocation_in_.latest().reported_efficiency();  // a diagnosis may be lower
        acknowledged = true;
        for (int i = 0; i < n_; ++i) {
          acknowledged = acknowledged && reported[static_cast<std::size_t>(i)] == faults_.allocation_weights()(i);
        }
      }
      if (!acknowledged) status_.input_missing("the allocator did not acknowledge the fault state in time");
    }
  }

  /// State k: the plant now, and what was applied over the period that ended in it.
  void publish_state(std::uint64_t k) {
    const vehicle::VehicleState& now = simulator_.state();
    state_.header().source_sequence(k);
    state_.header().source_time(now.time);
    mw::to_array(now.pose, state_.pose());
    mw::to_array(now.speed_over_ground, state_.speed_over_ground());
    mw::to_array(now.speed_through_water, state_.speed_through_water());
    mw::to_array(current_.velocity(), state_.true_current());
    mw::to_vector(simulator_.efficiency(), state_.true_efficiency());
    state_.thrust_timed_out(timed_out_);
    state_.thrust_stop(thrust_stop_);
    // Thruster command k may arrive (on the listener thread) before write() returns: the ceiling
    // is raised first, or command k is rejected as "from the future" (seen in a secured lockstep
    // run, where writes are slower).
    command_in_.set_sequence_ceiling(k);
    state_out_.write(state_);
    status_.sample_out();
    status_.set_source(state_.header());
  }

  /// Lockstep: command k, re-publishing state k every lockstep_retry until lockstep_timeout (a
  /// sample lost at start-up costs nothing; the nodes answer a repeated state from cache).
  bool wait_command_lockstep(std::uint64_t k) {
    const auto retry = to_duration(params_.lockstep_retry);
    const auto give_up = std::chrono::steady_clock::now() + app_.lockstep_timeout();
    for (auto attempt = std::chrono::steady_clock::now(); !mw::stop_requested(); attempt += retry) {
      const auto until = std::min(give_up, attempt + retry);
      if (command_in_.wait_for_sequence(k, until) && command_in_.latest().header().source_sequence() == k) return true;
      if (std::chrono::steady_clock::now() >= give_up) break;
      state_out_.write(state_);  // lost or not yet discovered: ask again
      status_.sample_out();
    }
    return false;
  }

  /// Real time: at the period's end, the latest command if fresh (derives from state
  /// k - freshness_periods or later, received within the deadline). A stop is honoured whatever
  /// state it derives from (it can only zero the thrust), as long as it is recent: the allocator's
  /// own stop repeats the source of the last wrench it had.
  bool take_command_realtime(mw::PeriodicClock& clock) {
    clock.wait_next();
    status_.clock_overruns(clock.skipped());
    command_in_.poll();
    allocation_in_.poll();  // only lockstep waits on it; taking it keeps the superseded count meaningful
    const bool recent_stop = command_in_.have() && mw::is_stop(command_in_.latest().header()) &&
                             command_in_.age_ns() <= freshness_.max_age_ns;
    const char* stale = command_in_.have() && !recent_stop ? command_in_.stale(state_.header(), freshness_) : nullptr;
    if (stale != nullptr) status_.stale("hov/thruster_command", stale);
    return recent_stop || (command_in_.have() && stale == nullptr);
  }

  /// The thrust of period k (the command, a stop from upstream, or zero for want of a command),
  /// stuck thrusters applied, and one period integrated.
  void integrate(std::uint64_t k, bool have_command) {
    const mw::StepStart start;
    if (have_command && mw::is_stop(command_in_.latest().header())) {
      // A stop decided upstream (a stage lost an input): zero thrust, and the operator is told whose.
      thrust_.setZero();
      timed_out_ = false;
      thrust_stop_ = command_in_.latest().header().stop();
      mw::trace_header(state_.header(), state_.header(), start.wall_ns, command_in_);
      status_.input_back();
      status_.passed_on_stop("the allocator passed a safety stop: zero thrust");
    } else if (have_command) {
      // Latency trace: state k + 1 carries the command it was integrated with.
      mw::trace_header(state_.header(), state_.header(), start.wall_ns, command_in_);
      thrust_ = mw::to_thrusters(command_in_.latest().thrust());
      timed_out_ = false;
      thrust_stop_ = msg::SafetyStop{};
      status_.active();
    } else {
      thrust_.setZero();
      timed_out_ = true;
      thrust_stop_.stage(msg::STAGE_VEHICLE);
      thrust_stop_.input(msg::TRACE_THRUSTER_COMMAND);
      mw::trace_header(state_.header(), state_.header(), start.wall_ns);
      status_.input_missing(lockstep_ ? "no thruster command for the state within lockstep_timeout: zero thrust"
                                      : "no fresh thruster command within the deadline: zero thrust");
    }
    state_.header().stop(msg::SafetyStop{});
    // thrust_applied is what the thrusters were told (a vehicle knows that, not what they gave):
    // a stuck thruster's thrust is physics, applied after (the fault detector must find it).
    mw::to_vector(thrust_, state_.thrust_applied());
    faults_.apply_stuck(thrust_);
    const double dt = scenario_.control_period;
    simulator_.step(thrust_, current_.velocity(), dt);
    current_.step(dt);
    if (!(simulator_.state().pose.allFinite() && simulator_.state().speed_through_water.allFinite())) {
      // Parameters the range checks let through but the model cannot integrate: an error, not NaN states.
      throw std::runtime_error("the vehicle's state became non-finite in step " + std::to_string(k));
    }
    status_.step_time(start.elapsed());
  }

  const mw::NodeApp& app_;
  const VehicleNodeParams& params_;
  const sim::Scenario& scenario_;
  const int n_;
  const bool lockstep_;
  const std::uint64_t incarnation_;
  mw::NodeStatus& status_;
  vehicle::VehicleSimulator simulator_;
  env::OceanCurrent current_;
  sim::FaultState faults_;  // the fault state of record: the scenario's schedule and the fault tool's
  mw::Writer<msg::VehicleStatePubSubType> state_out_;
  mw::Writer<msg::ThrusterHealthPubSubType> health_out_;
  mw::Input<msg::ThrusterCommandPubSubType> command_in_;
  mw::Input<msg::AllocationStatusPubSubType> allocation_in_;
  mw::Reader<msg::ThrusterHealthPubSubType> health_in_;
  ForeignStateWatch foreign_;
  const safety::Freshness freshness_;
  msg::VehicleState state_;
  msg::ThrusterHealth health_;
  ThrusterVector thrust_;
  bool timed_out_ = false;
  msg::SafetyStop thrust_stop_;  // why the thrust of the last period was a safety zero (none)
};

}  // namespace

int main(int argc, char** argv) {
  mw::NodeApp app("vehicle", "Vehicle simulator node: hov/thruster_command -> hov/state (the scenario's plant).");
  VehicleNodeParams params;
  if (const int rc = app.init(argc, argv, [&](const ConfigNode& node) { params.load(node); }); rc >= 0) return rc;
  return app.run([&](mw::Participant& participant, mw::NodeStatus& status) {
    VehicleNode vehicle(app, params, participant, status);
    vehicle.wait_for_stack(participant);
    vehicle.run();
  });
}
