// hov_nmpc: the paper's NMPC baseline (section 4.2, common/nmpc) as a process. It takes the place
// of the kinematics controller, the dynamics controller and the allocator: thrusts straight from
// the state, the reference preview, the current estimate and the reported faults.
//
// Topics (QoS profiles of deploy/qos/hov_profiles.xml; deadline = deadline_periods x control period):
//   reads   hov/state             VehicleState     pose (m, rad), nu_r (m/s, rad/s)         control_reader
//   reads   hov/reference         Reference        Np + 1 preview points                    control_reader
//   reads   hov/current_estimate  CurrentEstimate  inertial current (m/s)                   control_reader
//   reads   hov/thruster_health   ThrusterHealth   efficiency 0..1 per thruster             health_reader (reliable, transient local)
//   writes  hov/thruster_command  ThrusterCommand  normalised thrust in [-1, 1], or a       control_writer, one per state
//                                                  safety stop (header.stop, zero thrust)
//   writes  hov/allocation_status AllocationStatus |T|_inf, method "nmpc", the handled      control_writer, one per state, and one
//                                                  fault state, solve time (s)              whenever the handled fault state changes
//   writes  hov/speed_command     SpeedCommand     the live speed (no speed is commanded),  control_writer, one per state
//                                                  cost, SQP iterations, solver_ok
//   writes  hov/wrench            Wrench           B diag(w) T (N, N m): the model's wrench control_writer, one per state
//   writes  hov/component_status  ComponentStatus  counters, step times                     status_writer, every status_period
// The speed command and the wrench are what the monitor and the recorder join into a step (the
// same records as for the cascade); nothing downstream acts on them.
// Rate: driven by hov/state; for state k the node joins the reference and the estimate of the
// same sequence k as the kinematics controller does (lockstep waits up to lockstep_timeout, real
// time up to join_periods x T, then the latest ones).
// Freshness: a stale reference or estimate (DESIGN.md invariant 2) gives a safety stop for state k
// on hov/thruster_command (stage kinematics, whose place the NMPC takes; the stale input): zero
// thrust. No state within the deadline: a missed deadline and nothing is published (the vehicle's
// own command deadline applies zero thrust).
// Thruster health: as the allocator, every change is applied at once (the model's fault weights)
// and acknowledged on hov/allocation_status (handled_efficiency), which the vehicle waits for in
// lockstep; silent faults are ignored, a stuck thruster gets weight 0.
// Restart, recovery: the plan starts from zero thrust on the first state, and again after a stop,
// a new incarnation, or while the vehicle applies a safety zero (its last plan did not act).
#include "middleware/convert.hpp"
#include "middleware/handled_faults.hpp"
#include "middleware/node_app.hpp"
#include "middleware/triggered_loop.hpp"
#include "nmpc/nmpc_controller.hpp"

int main(int argc, char** argv) {
  using namespace hov;
  mw::NodeApp app("nmpc",
                  "NMPC node: hov/state + hov/reference + hov/current_estimate + hov/thruster_health -> "
                  "hov/thruster_command.");
  app.require_controller(sim::ControllerType::kNmpc);
  if (const int rc = app.init(argc, argv); rc >= 0) return rc;
  app.require_reference_points(app.scenario().preview_points_needed());
  app.require_reference_spacing(app.scenario().preview_spacing());
  return app.run([&](mw::Participant& participant, mw::NodeStatus& status) {
    const sim::Scenario& scenario = app.scenario();
    const int n = scenario.thrusters.size();
    nmpc::NmpcController controller;
    controller.configure(scenario.nmpc, scenario.nominal_vehicle(), scenario.thrusters.effectiveness,
                         scenario.control_period);
    ref::ReferencePreview preview;

    // The state and the health wake the loop: a fault is applied and acknowledged at once, as the
    // allocator does. Without it the health waited for the next state, which in lockstep the
    // vehicle holds back until the acknowledgement: after its ack timeout the NMPC stepped state k
    // either with the old fault state or the new one, whichever 10 s wait ended first (a
    // distributed run then differed from the in-process one at the fault's step).
    mw::Wakeup wakeup;
    mw::InputOptions state_options;
    state_options.wakeup = &wakeup;
    mw::Input state_in(app, participant, status, mw::topic::state, state_options);
    mw::Input reference_in(app, participant, status, mw::topic::reference);
    mw::Input estimate_in(app, participant, status, mw::topic::current_estimate);
    mw::Reader health_in(participant, mw::topic::thruster_health, mw::queue());
    health_in.accept_only_vehicle(app.vehicle_id());
    health_in.set_wakeup(&wakeup);
    mw::Writer command_out(participant, mw::topic::thruster_command,
                                                           app.deadline());
    mw::Writer allocation_out(participant, mw::topic::allocation_status,
                                                               app.deadline());
    mw::Writer speed_out(participant, mw::topic::speed_command, app.deadline());
    mw::Writer wrench_out(participant, mw::topic::wrench, app.deadline());

    mw::HandledFaults faults(n);  // the fault detector's health samples too; no hov/diagnosis join (cascade only)
    msg::ThrusterCommand command;
    command.vehicle_id(app.vehicle_id());
    command.thrust(std::vector<double>(static_cast<std::size_t>(n), 0.0));
    msg::ThrusterCommand zero_command = command;
    msg::AllocationStatus allocation;
    allocation.vehicle_id(app.vehicle_id());
    allocation.method("nmpc");
    allocation.delivered_fraction(1.0);
    faults.to_status(allocation);
    msg::SpeedCommand speed;
    speed.vehicle_id(app.vehicle_id());
    msg::Wrench wrench;
    wrench.vehicle_id(app.vehicle_id());
    auto publish_all = [&] {
      command_out.write(command);
      allocation_out.write(allocation);
      speed_out.write(speed);
      wrench_out.write(wrench);
      status.sample_out(4);
    };
    bool running = false;  // false: the next step plans from zero thrust
    std::uint64_t incarnation = 0;

    mw::TriggeredStage<msg::VehicleStatePubSubType> stage;
    stage.wakeup = &wakeup;  // a fault is acted on at once, not at the next state
    stage.report = [&] {
      mw::report_inputs(status, state_in, reference_in, estimate_in, health_in);
      status.publish_if_due();
    };
    // The fault state of the model: apply every change, then acknowledge it.
    stage.serve = [&] {
      if (!faults.take_health(health_in, status, app.params().limits)) return false;
      faults.to_status(allocation);
      allocation_out.write(allocation);
      status.sample_out();
      return true;
    };
    stage.missed_message = "hov/state missed its deadline: nothing published";
    stage.answer_from_cache = publish_all;
    stage.step = [&](const msg::VehicleState& state) {
      const mw::StaleInput stale = mw::join_inputs(app, state.header(), reference_in, estimate_in);
      const mw::StepStart start;
      if (stale) {
        status.stale(stale.topic, stale.reason);
        mw::trace_header(zero_command.header(), state.header(), start.wall_ns, state_in);
        mw::mark_stop(zero_command.header(), msg::STAGE_KINEMATICS, stale.trace_code);
        command_out.write(zero_command);
        status.sample_out();
        status.safety_stop(stale.trace_code == reference_in.trace_code() ? "hov/reference stale: zero thrust"
                                                                         : "hov/current_estimate stale: zero thrust");
        running = false;
        return mw::Answer::uncached;
      }
      // While the vehicle applies a safety zero, the last plan did not act: plan again from zero.
      const bool thrust_withheld = mw::thrust_withheld(state);
      if (!running || state.header().source_incarnation() != incarnation || thrust_withheld) {
        controller.reset();
        running = !thrust_withheld;
        incarnation = state.header().source_incarnation();
      }
      nmpc::NmpcInput input;
      input.pose = mw::to_eigen(state.pose());
      input.speed_through_water = mw::to_eigen(state.speed_through_water());
      input.current_estimate = mw::to_eigen(estimate_in.latest().current());
      input.efficiency = faults.handled();
      input.preview = &preview;
      mw::from_message(reference_in.latest(), preview);  // at least Np + 1 points: checked at the boundary
      const nmpc::NmpcOutput& output = controller.step(input);
      const double seconds = start.elapsed();
      status.step_time(seconds);
      status.set_source(state.header());
      // The command first: it is on the critical path to the vehicle.
      mw::trace_header(command.header(), state.header(), start.wall_ns, state_in, reference_in, estimate_in);
      mw::to_vector(output.thrust, command.thrust());
      allocation.header(command.header());
      allocation.thrust_inf_norm(output.thrust.cwiseAbs().maxCoeff());
      allocation.pinv_inf_norm(0.0);  // no pseudo-inverse: the NMPC chooses the thrusts (as ClosedLoop records)
      allocation.solve_time(seconds);
      speed.header(command.header());
      speed.speed(state.speed_through_water());  // no speed is commanded
      mw::to_array(ref::body_speed(preview.points[0]), speed.reference_speed());
      speed.cost(output.cost);
      speed.iterations(output.sqp_iterations);
      speed.solver_ok(output.solver_ok);
      speed.solve_time(seconds);
      wrench.header(command.header());
      mw::to_array(output.wrench, wrench.tau());
      publish_all();
      status.active();
      return mw::Answer::cached;
    };
    mw::run_triggered(app, status, state_in, stage);
    spdlog::info("stopping: {} solver failures, {} rejected samples, {} deadline misses", controller.failures(),
                 status.rejected_count(), status.deadline_misses());
  });
}
