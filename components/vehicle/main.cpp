// hov_vehicle: the simulated vehicle (4-DOF dynamics, ocean current, thruster faults) as a process.
// It numbers the states: state k starts the chain whose thruster command k it integrates.
//
// Topics (QoS profiles of deploy/qos/hov_profiles.xml; deadline = deadline_periods x control period):
//   writes  hov/state             VehicleState     pose (m, rad), nu and nu_r (m/s, rad/s),   control_writer, one per period
//                                                  thrust applied, true current (m/s)
//   writes  hov/thruster_health   ThrusterHealth   the scenario's faults as they fall due      health_writer (transient local)
//   reads   hov/thruster_command  ThrusterCommand  normalised thrust in [-1, 1]                control_reader
//   reads   hov/thruster_health   ThrusterHealth   faults from the fault tool (physical:       health_reader
//                                                  efficiency, stuck; silent ones too), republished
//                                                  on its own writer as the fault state of record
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
#include "environment/ocean_current.hpp"
#include "middleware/convert.hpp"
#include "middleware/node_app.hpp"
#include "middleware/startup_barrier.hpp"
#include "safety/source_guard.hpp"
#include "sim/fault_state.hpp"
#include "vehicle/vehicle_simulator.hpp"

namespace {

struct VehicleNodeParams {
  double lockstep_retry = 0.5;   ///< s: re-publish the state when its command has not come back
  double startup_timeout = 10.0; ///< s: wait for the stack before step 0
  /// Readers of hov/state to wait for before step 0 (observer, reference, kinematics, dynamics,
  /// monitor), so that no one misses the first states of a lockstep run.
  int startup_readers = 5;
  /// Components whose ComponentStatus must say "ready" (all their readers matched) before step 0:
  /// the monitor and a recorder must not miss the first steps of a lockstep run.
  std::vector<std::string> startup_components = {"monitor"};
};

}  // namespace

int main(int argc, char** argv) {
  using namespace hov;
  mw::NodeApp app("vehicle", "Vehicle simulator node: hov/thruster_command -> hov/state (the scenario's plant).");
  VehicleNodeParams node_params;
  if (const int rc = app.init(argc, argv, [&](const ConfigNode& node) {
        node_params.lockstep_retry = node.get_double("lockstep_retry", node_params.lockstep_retry, 1e-3, 3600.0);
        node_params.startup_timeout = node.get_double("startup_timeout", node_params.startup_timeout, 0.0, 3600.0);
        node_params.startup_readers = node.get_int("startup_readers", node_params.startup_readers, 0, 1000);
        if (node.has("startup_components")) {
          const ConfigNode list = node.child("startup_components");
          if (!list.is_sequence()) list.fail("", "expected a list of component names");
          node_params.startup_components.clear();
          for (std::size_t i = 0; i < list.size(); ++i) node_params.startup_components.push_back(list.at(i).as_string());
        }
      });
      rc >= 0) {
    return rc;
  }
  return app.run([&](mw::Participant& participant, mw::NodeStatus& status) {
    const sim::Scenario& scenario = app.scenario();
    const int n = scenario.thrusters.size();
    const double dt = scenario.control_period;
    vehicle::VehicleSimulator simulator;
    simulator.configure(scenario.vehicle, scenario.thrusters.effectiveness, scenario.simulator);
    env::OceanCurrent current;
    current.configure(scenario.current, scenario.seed_for(sim::Scenario::SeedStream::current));
    sim::FaultState faults;  // the fault state of record: the scenario's schedule and the fault tool's
    faults.configure(scenario.faults, n);
    simulator.set_efficiency(faults.efficiency());
    simulator.reset(scenario.initial_pose, scenario.initial_speed_through_water, current.velocity());

    const std::uint64_t incarnation = safety::new_incarnation();
    spdlog::info("incarnation {:016x}", incarnation);
    mw::Writer state_out(participant, mw::topic::state, app.deadline());
    mw::Writer health_out(participant, mw::topic::thruster_health);
    // No command is admitted before state 0 (ceiling 0, and the incarnation nobody knows yet).
    mw::InputOptions command_options;
    command_options.ceiling = 0;
    mw::Input command_in(app, participant, status, mw::topic::thruster_command,
                                                         command_options);
    command_in.require_incarnation(incarnation);
    // Another vehicle with this id: any hov/state of this vehicle id from a writer that is not ours.
    const safety::WriterId own_state_writer = state_out.id();
    // Three of them, each within 4 source timeouts of the one before, make a duplicate (not a stray).
    const std::int64_t foreign_window_ns = 4 * app.source_guard().source_timeout_ns;
    std::atomic<std::uint64_t> foreign_run{0};
    std::atomic<std::int64_t> last_foreign_ns{0};
    mw::Reader<msg::VehicleStatePubSubType>::Options state_watch;
    state_watch.vehicle_id = app.vehicle_id();
    state_watch.deadline_seconds = app.deadline();
    state_watch.admission = [&](const msg::VehicleState&, const mw::SampleOrigin& origin) -> const char* {
      if (origin.writer == own_state_writer) return "own";
      foreign_run = origin.received_ns - last_foreign_ns.load() <= foreign_window_ns ? foreign_run + 1 : 1;
      last_foreign_ns = origin.received_ns;
      return "another vehicle's state";
    };
    mw::Reader<msg::VehicleStatePubSubType> state_watch_in(participant, mw::topic::state.name, state_watch);
    auto foreign_vehicle = [&]() -> const char* {
      const bool duplicate = foreign_run.load() >= 3 && mw::steady_time_ns() - last_foreign_ns.load() <= foreign_window_ns;
      return duplicate ? "hov/state" : nullptr;
    };
    mw::Input allocation_in(app, participant, status, mw::topic::allocation_status);
    mw::Reader health_in(participant, mw::topic::thruster_health, mw::queue());
    health_in.accept_only_vehicle(app.vehicle_id());

    const bool lockstep = app.mode() == mw::RunMode::lockstep;
    const auto retry = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(node_params.lockstep_retry));
    {
      mw::StartupBarrier barrier(participant, app.vehicle_id(), node_params.startup_components);
      // + 1: this node's own watch of hov/state (another vehicle with this id) is a reader too.
      auto endpoints_matched = [&] {
        return command_in.reader().matched() > 0 && state_out.matched() >= node_params.startup_readers + 1;
      };
      if (!barrier.wait(endpoints_matched, std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                               std::chrono::duration<double>(node_params.startup_timeout)))) {
        const std::string missing = barrier.missing_components();
        spdlog::warn("after {} s: {} thruster-command writer(s), {} of {} hov/state readers, not ready: {}; starting anyway",
                     node_params.startup_timeout, command_in.reader().matched(), state_out.matched() - 1,
                     node_params.startup_readers, missing.empty() ? "-" : missing);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the remaining endpoint matches of the stack
    }

    msg::VehicleState state;
    state.vehicle_id(app.vehicle_id());
    state.thrust_applied(std::vector<double>(static_cast<std::size_t>(n), 0.0));
    state.true_efficiency(std::vector<double>(static_cast<std::size_t>(n), 1.0));
    msg::ThrusterHealth health;
    health.vehicle_id(app.vehicle_id());
    ThrusterVector thrust = ThrusterVector::Zero(n);
    bool timed_out = false;
    msg::SafetyStop thrust_stop;  // why the thrust of the last period was a safety zero (none)
    const int total_steps = scenario.total_steps();
    mw::PeriodicClock clock(app.loop_period());  // real time: 1 / --rate, else T

    state.header().source_incarnation(incarnation);
    const safety::Freshness freshness = app.freshness();
    for (int step = 0; step < total_steps && !mw::stop_requested(); ++step) {
      const std::uint64_t k = static_cast<std::uint64_t>(step);
      const double t = simulator.state().time;
      mw::report_inputs_and(status, foreign_vehicle(), command_in, allocation_in, health_in);
      status.publish_if_due();

      // Faults: the scenario's, as they fall due (published for the allocator and the tools), and
      // the fault tool's (physical: efficiency and stuck thrusters, silent ones included).
      if (faults.advance(t) > 0) {
        for (int i = 0; i < n; ++i) {
          if (!faults.changed(i)) continue;
          const sim::ThrusterFault fault = faults.fault(i);
          health.thruster(static_cast<unsigned>(i));
          health.header().source_sequence(k);
          health.header().source_time(t);
          health.efficiency(fault.efficiency);
          health.stuck(false);
          health.silent(fault.silent);
          health_out.write(health);
          status.sample_out();
          spdlog::info("t = {} s: thruster {} efficiency {}{}", t, i + 1, fault.efficiency, fault.silent ? " (silent)" : "");
        }
        simulator.set_efficiency(faults.efficiency());
      }
      msg::ThrusterHealth external;
      while (health_in.take_next(external)) {
        status.sample_in();
        if (const char* reason = mw::check_sample(external, app.params().limits)) {
          status.rejected("hov/thruster_health", reason, external.header().source_sequence());
          continue;
        }
        if (faults.inject(mw::to_fault(external))) {
          simulator.set_efficiency(faults.efficiency());
          spdlog::info("thruster {}: efficiency {}{}{}", external.thruster() + 1, external.efficiency(),
                       external.stuck() ? " (stuck)" : "", external.silent() ? " (silent)" : "");
          // The vehicle keeps the fault state of record: republished on its own transient-local
          // writer, so it outlives the fault tool and a restarted allocator still learns it.
          health_out.write(external);
          status.sample_out();
        }
      }
      if (lockstep && faults.reported_changed()) {
        // Wait for the allocator to acknowledge the reported fault state before state k.
        const auto until = std::chrono::steady_clock::now() + app.lockstep_timeout();
        bool acknowledged = false;
        while (!acknowledged && allocation_in.wait_new(until)) {
          const auto& handled = allocation_in.latest().handled_efficiency();
          acknowledged = true;
          for (int i = 0; i < n; ++i) {
            acknowledged = acknowledged && handled[static_cast<std::size_t>(i)] == faults.allocation_weights()(i);
          }
        }
        if (!acknowledged) status.input_missing("the allocator did not acknowledge the fault state in time");
      }

      // State k.
      const vehicle::VehicleState& now = simulator.state();
      state.header().source_sequence(k);
      state.header().source_time(now.time);
      mw::to_array(now.pose, state.pose());
      mw::to_array(now.speed_over_ground, state.speed_over_ground());
      mw::to_array(now.speed_through_water, state.speed_through_water());
      mw::to_array(current.velocity(), state.true_current());
      mw::to_vector(simulator.efficiency(), state.true_efficiency());
      state.thrust_timed_out(timed_out);
      state.thrust_stop(thrust_stop);
      // Thruster command k may arrive (on the listener thread) before write() returns: the ceiling
      // is raised first, or command k is rejected as "from the future" (seen in a secured lockstep
      // run, where writes are slower).
      command_in.set_sequence_ceiling(k);
      state_out.write(state);
      status.sample_out();
      status.set_source(state.header());

      // Thruster command k.
      bool have_command = false;
      if (lockstep) {
        const auto give_up = std::chrono::steady_clock::now() + app.lockstep_timeout();
        for (auto attempt = std::chrono::steady_clock::now(); !mw::stop_requested(); attempt += retry) {
          const auto until = std::min(give_up, attempt + retry);
          have_command = command_in.wait_for_sequence(k, until) && command_in.latest().header().source_sequence() == k;
          if (have_command || std::chrono::steady_clock::now() >= give_up) break;
          state_out.write(state);  // lost or not yet discovered: ask again (nodes answer from cache)
          status.sample_out();
        }
      } else {
        clock.wait_next();
        status.clock_overruns(clock.skipped());
        command_in.poll();
        allocation_in.poll();  // only lockstep waits on it; taking it keeps the superseded count meaningful
        // Fresh: derives from state k - freshness_periods or later, received within the deadline.
        // A stop is honoured whatever state it derives from (it can only zero the thrust), as long
        // as it is recent: the allocator's own stop repeats the source of the last wrench it had.
        const bool recent_stop = command_in.have() && mw::is_stop(command_in.latest().header()) &&
                                 command_in.age_ns() <= freshness.max_age_ns;
        const char* stale = command_in.have() && !recent_stop ? command_in.stale(state.header(), freshness) : nullptr;
        if (stale != nullptr) status.stale("hov/thruster_command", stale);
        have_command = recent_stop || (command_in.have() && stale == nullptr);
      }
      const mw::StepStart start;
      if (have_command && mw::is_stop(command_in.latest().header())) {
        // A stop decided upstream (a stage lost an input): zero thrust, and the operator is told whose.
        thrust.setZero();
        timed_out = false;
        thrust_stop = command_in.latest().header().stop();
        mw::trace_header(state.header(), state.header(), start.wall_ns, command_in);
        status.input_back();
        status.safety_stop("the allocator passed a safety stop: zero thrust");
      } else if (have_command) {
        // Latency trace: state k + 1 carries the command it was integrated with.
        mw::trace_header(state.header(), state.header(), start.wall_ns, command_in);
        thrust = mw::to_thrusters(command_in.latest().thrust());
        timed_out = false;
        thrust_stop = msg::SafetyStop{};
        status.active();
      } else {
        thrust.setZero();
        timed_out = true;
        thrust_stop.stage(msg::STAGE_VEHICLE);
        thrust_stop.input(msg::TRACE_THRUSTER_COMMAND);
        mw::trace_header(state.header(), state.header(), start.wall_ns);
        status.input_missing(lockstep ? "no thruster command for the state within lockstep_timeout: zero thrust"
                                      : "no fresh thruster command within the deadline: zero thrust");
      }
      state.header().stop(msg::SafetyStop{});
      faults.apply_stuck(thrust);
      mw::to_vector(thrust, state.thrust_applied());
      simulator.step(thrust, current.velocity(), dt);
      current.step(dt);
      if (!(simulator.state().pose.allFinite() && simulator.state().speed_through_water.allFinite())) {
        // Parameters the range checks let through but the model cannot integrate: an error, not NaN states.
        throw std::runtime_error("the vehicle's state became non-finite in step " + std::to_string(k));
      }
      status.step_time(start.elapsed());
    }
    spdlog::info("scenario done: {} steps, t = {} s, {} deadline misses, {} rejected samples", total_steps,
                 simulator.state().time, status.deadline_misses(), status.rejected_count());
  });
}
