// hov_allocator: the fault-tolerant thrust allocator (paper section 3, eq. 33-38) as a process.
//
// Topics (QoS profiles of deploy/qos/hov_profiles.xml; deadline = deadline_periods x control period):
//   reads   hov/wrench            Wrench           [X Y Z N] (N, N m)                 control_reader
//   reads   hov/thruster_health   ThrusterHealth   efficiency 0..1 per thruster       health_reader (reliable, transient local)
//   reads   hov/diagnosis         FaultDiagnosis   the fault detector's diagnosed     control_reader, one per state
//                                                  efficiency 0..1 per thruster
//   writes  hov/allocation_status AllocationStatus normalised wrench achieved /        control_writer, one per wrench, and one
//                                                  unallocated, handled fault state     whenever the handled fault state changes
//                                                  (handled = min(reported, diagnosed))
//   writes  hov/thruster_command  ThrusterCommand  normalised thrust in [-1, 1], or   control_writer, one per wrench
//                                                  a safety stop (header.stop, zero thrust)
//   writes  hov/component_status  ComponentStatus  counters, step times               status_writer, every status_period
// Rate: driven by hov/wrench (one command per wrench, same source_sequence). The command is written
// before the status: it is on the critical path to the vehicle, while the dynamics controller needs
// status k only at step k + 1 (a change of the handled fault state has its own status, at once).
// Thruster health and diagnoses (mw::HandledFaults): every change is applied at once (re-allocation
// with the new weights) and acknowledged by an AllocationStatus whose handled_efficiency is the new
// fault state, reported_efficiency what it was told (the vehicle waits for that acknowledgement in
// lockstep mode) and diagnosed_efficiency the detector's diagnosis (a restarted detector resumes
// from it). A stuck thruster is not allocated (weight 0). Silent faults are the vehicle's alone
// and are ignored here. With the detector in the loop (scenario diagnosis.enabled), lockstep joins
// the diagnosis of state k before allocating wrench k (the in-process runner's order); a
// diagnosis missing within lockstep_timeout is counted and the last one stands. In real time the
// latest diagnosis is applied when it arrives, and a detector that dies leaves its last standing.
// Safety: a wrench that is non-finite, beyond limits.max_wrench, for another vehicle, from a second
// writer while the followed one is alive, from the past or ahead of time is dropped and counted
// (mw::Input), and never reaches a thruster; health with an unknown thruster or an efficiency
// outside [0, 1] is rejected. A wrench that is a safety stop becomes a zero-thrust command carrying
// the same stop (nothing allocated). No wrench within the deadline: a missed deadline, and a
// zero-thrust stop (stage allocator, hov/wrench) is published, then once per loop period until
// wrenches return; then allocation resumes. The vehicle reports either stop in hov/state.thrust_stop.
#include "allocation/allocator.hpp"
#include "middleware/convert.hpp"
#include "middleware/handled_faults.hpp"
#include "middleware/node_app.hpp"
#include "middleware/triggered_loop.hpp"

int main(int argc, char** argv) {
  using namespace hov;
  mw::NodeApp app("allocator",
                  "Fault-tolerant thrust allocator node: hov/wrench + hov/thruster_health -> hov/thruster_command.");
  app.require_controller(sim::ControllerType::kCascade);
  if (const int rc = app.init(argc, argv); rc >= 0) return rc;
  return app.run([&](mw::Participant& participant, mw::NodeStatus& status) {
    const sim::Scenario& scenario = app.scenario();
    const alloc::ThrusterConfiguration& thrusters = scenario.thrusters;
    const int n = thrusters.size();
    alloc::Allocator allocator;
    allocator.configure(thrusters.normalised, scenario.allocator);

    mw::Wakeup wakeup;
    mw::InputOptions wrench_options;
    wrench_options.wakeup = &wakeup;
    mw::Input wrench_in(app, participant, status, mw::topic::wrench, wrench_options);
    mw::Reader health_in(participant, mw::topic::thruster_health, mw::queue());
    health_in.accept_only_vehicle(app.vehicle_id());
    health_in.set_wakeup(&wakeup);
    mw::Input diagnosis_in(app, participant, status, mw::topic::diagnosis, wrench_options);
    const bool join_diagnosis = app.mode() == mw::RunMode::lockstep && scenario.diagnosis_enabled;
    mw::Writer status_out(participant, mw::topic::allocation_status,
                                                           app.deadline());
    mw::Writer command_out(participant, mw::topic::thruster_command,
                                                           app.deadline());
    spdlog::info("{} thrusters, method {}", n, alloc::to_string(scenario.allocator.method));

    mw::HandledFaults faults(n);
    faults.set_diagnosis_joined(join_diagnosis);
    msg::ThrusterCommand command;
    command.vehicle_id(app.vehicle_id());
    command.thrust(std::vector<double>(static_cast<std::size_t>(n), 0.0));
    msg::AllocationStatus allocation;
    allocation.vehicle_id(app.vehicle_id());
    allocation.method(alloc::to_string(scenario.allocator.method));
    faults.to_status(allocation);
    msg::ThrusterCommand zero_command = command;
    std::uint64_t allocations = 0;
    msg::MessageHeader last_source{};  // of the last wrench taken: the zero command's source

    mw::TriggeredStage<msg::WrenchPubSubType> stage;
    stage.wakeup = &wakeup;  // a fault is acted on at once, not at the next wrench
    stage.report = [&] {
      mw::report_inputs(status, wrench_in, health_in, diagnosis_in);
      status.publish_if_due();
    };
    // The fault state told to the allocator and diagnosed: apply every change, then acknowledge it.
    auto apply_faults = [&] {
      allocator.set_efficiency(faults.handled());
      faults.to_status(allocation);
      status_out.write(allocation);
      status.sample_out();
    };
    auto take_diagnosis = [&] { return diagnosis_in.poll() && faults.take_diagnosis(diagnosis_in.latest()); };
    stage.serve = [&] {
      const bool told = faults.take_health(health_in, status, app.params().limits);
      const bool diagnosed = !join_diagnosis && take_diagnosis();  // lockstep: joined with its wrench
      if (!told && !diagnosed) return false;
      apply_faults();
      return true;
    };
    stage.missed_message = "hov/wrench missed its deadline: zero thrust";
    // A stop is repeated every loop period, so the vehicle always holds a recent one (and reports
    // this stage, not its own command timeout).
    stage.stop_repeat = std::chrono::duration_cast<std::chrono::nanoseconds>(
        std::chrono::duration<double>(app.mode() == mw::RunMode::lockstep ? app.deadline() : app.loop_period()));
    stage.missed = [&] {
      mw::trace_header(zero_command.header(), last_source, mw::wall_time_ns());
      mw::mark_stop(zero_command.header(), msg::STAGE_ALLOCATOR, wrench_in.trace_code());
      command_out.write(zero_command);
      status.sample_out();
      return true;
    };
    stage.answer_from_cache = [&] {
      status_out.write(allocation);
      command_out.write(command);
      status.sample_out(2);
    };
    stage.step = [&](const msg::Wrench& wrench) {
      last_source = wrench.header();
      if (mw::is_stop(wrench.header())) {  // a stop from upstream: zero thrust, passed on
        mw::trace_header(zero_command.header(), wrench.header(), mw::wall_time_ns(), wrench_in);
        command_out.write(zero_command);
        status.sample_out();
        status.passed_on_stop("a stage upstream stopped the chain: zero thrust");
        return mw::Answer::uncached;
      }
      if (join_diagnosis) {  // the detector's diagnosis of state k, before wrench k is allocated
        const std::uint64_t k = wrench.header().source_sequence();
        if (diagnosis_in.wait_for_sequence(k, std::chrono::steady_clock::now() + app.step_wait())) {
          // No acknowledgement of its own (nobody waits for one): status k below carries it.
          if (faults.take_diagnosis(diagnosis_in.latest())) {
            allocator.set_efficiency(faults.handled());
            faults.to_status(allocation);
          }
        } else {
          status.input_missing("no diagnosis of the state within lockstep_timeout: the last one stands");
        }
      }
      const mw::StepStart start;
      const alloc::AllocationResult& result = allocator.allocate(thrusters.normalise(mw::to_eigen(wrench.tau())));
      const double seconds = start.elapsed();
      status.step_time(seconds);
      status.set_source(wrench.header());
      ++allocations;
      // The command first: it is on the critical path (the vehicle); the status k is needed by the
      // dynamics controller only at step k + 1.
      mw::trace_header(command.header(), wrench.header(), start.wall_ns, wrench_in);
      mw::to_vector(result.thrust, command.thrust());
      command_out.write(command);
      allocation.header(command.header());
      mw::to_array(result.achieved, allocation.achieved());
      mw::to_array(result.unallocated, allocation.unallocated());
      allocation.thrust_inf_norm(result.thrust_inf_norm);
      allocation.pinv_inf_norm(result.pinv_inf_norm);
      allocation.delivered_fraction(result.delivered_fraction);
      allocation.reallocated(result.reallocated);
      allocation.method(alloc::to_string(result.method_used));
      allocation.solve_time(seconds);
      allocation.solver_fallbacks(allocator.solver_fallbacks());
      status_out.write(allocation);
      status.sample_out(2);
      status.active();
      return mw::Answer::cached;
    };
    mw::run_triggered(app, status, wrench_in, stage);
    spdlog::info("stopping: {} wrenches allocated, {} rejected samples, {} deadline misses", allocations,
                 status.rejected_count(), status.deadline_misses());
  });
}
