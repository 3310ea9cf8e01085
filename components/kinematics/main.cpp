// hov_kinematics: the kinematics controller (QPSO-MPC with speed constraints, exact QP-MPC, or the
// traditional law; eq. 4-21) as a process.
//
// Topics (QoS profiles of deploy/qos/hov_profiles.xml; deadline = deadline_periods x control period):
//   reads   hov/state             VehicleState     pose (m, rad), nu_r (m/s, rad/s)         control_reader
//   reads   hov/reference         Reference        Np + 1 preview points spaced the MPC's   control_reader
//                                                  prediction step (scenario preview_spacing(),
//                                                  s: another step_period is rejected)
//   reads   hov/current_estimate  CurrentEstimate  inertial current (m/s)                   control_reader
//   reads   hov/allocation_status AllocationStatus handled fault state 0..1 per thruster     control_reader
//                                                  of step k-1 (only with the scenario's
//                                                  kinematics.fault_aware)
//   writes  hov/speed_command     SpeedCommand     v_c through the water (m/s, rad/s),      control_writer, one per state
//                                                  v_c' (m/s^2, rad/s^2: the MPC's dv_0 / T,
//                                                  the traditional law's filtered difference),
//                                                  cost, iterations, solve time (s);
//                                                  or a safety stop (header.stop)
//   writes  hov/component_status  ComponentStatus  counters, step times                     status_writer, every status_period
// Rate: driven by hov/state. For state k the node joins the reference and the current estimate of
// the same sequence k: lockstep waits up to lockstep_timeout for them; real time waits up to
// join_periods x T and then uses the latest ones (counted as superseded inputs, not errors).
// Fault-aware limits (kinematics.fault_aware; mw::FaultAwareInputs): before stepping state k the
// node updates its kin::FaultAwareLimits from the handled efficiency of hov/allocation_status k-1
// (none at state 0: the healthy limits of configure) and gives a change to the MPC (set_limits), as
// the in-process loop does with the previous step's fault state. Lockstep waits for that status
// within the same join (the first status of sequence k-1: the allocator's later acknowledgement of
// a fault of state k carries the same header), real time takes the latest without waiting. The MPC
// also gets the state's speed through the water (the drift on an axis the limits have lost).
// Without fault_aware the node reads no allocation status.
// Freshness: the reference and the estimate used for state k must derive from the state's
// incarnation and from state k - freshness_periods or later, and have been received within the
// deadline (lockstep: the very state k). Otherwise (a reference or observer lost, frozen or still
// following an old vehicle) the node publishes a safety stop for state k (stage kinematics, the
// stale input): the dynamics controller and the allocator pass it on, and the vehicle applies zero
// thrust. With fault_aware, lockstep likewise stops when the allocation status of step k-1 has not
// come within lockstep_timeout (stale input hov/allocation_status); real time keeps the limits it
// has. Bad samples are dropped and counted (mw::Input). No state within the deadline: a missed
// deadline and nothing is published (the dynamics controller's deadline stops the chain).
// Start, restart, recovery: the MPC starts from the live speed through the water of the first
// state it steps (state 0: the scenario's initial speed, as in-process), and again after a stop or
// when the vehicle's incarnation changes, so a restarted controller does not ramp up from rest;
// and while the state says the vehicle applies a safety zero (thrust_stop, thrust_timed_out), so
// the first command after an outage downstream starts from the speed the vehicle coasted to.
#include <optional>

#include "kinematics/kinematics_controller.hpp"
#include "middleware/convert.hpp"
#include "middleware/fault_aware_inputs.hpp"
#include "middleware/node_app.hpp"
#include "middleware/triggered_loop.hpp"

int main(int argc, char** argv) {
  using namespace hov;
  mw::NodeApp app("kinematics",
                  "Kinematics controller node: hov/state + hov/reference + hov/current_estimate (+ hov/allocation_status "
                  "with fault-aware limits) -> hov/speed_command.");
  app.require_controller(sim::ControllerType::kCascade);
  if (const int rc = app.init(argc, argv); rc >= 0) return rc;
  app.require_reference_points(kin::KinematicsController::preview_points_needed(app.scenario().kinematics));
  app.require_reference_spacing(app.scenario().preview_spacing());
  return app.run([&](mw::Participant& participant, mw::NodeStatus& status) {
    const sim::Scenario& scenario = app.scenario();
    kin::KinematicsController controller;
    controller.configure(scenario.kinematics, scenario.control_period);
    ref::ReferencePreview preview;

    mw::Input state_in(app, participant, status, mw::topic::state);
    mw::Input reference_in(app, participant, status, mw::topic::reference);
    mw::Input estimate_in(app, participant, status, mw::topic::current_estimate);
    std::optional<mw::FaultAwareInputs> fault_aware;  // kinematics.fault_aware only
    if (scenario.kinematics.fault_aware.enabled) {
      fault_aware.emplace(app, participant, status);
      controller.set_limits(fault_aware->limits().speed_limit(), fault_aware->limits().increment_limit());
    }
    mw::Writer command_out(participant, mw::topic::speed_command, app.deadline());
    msg::SpeedCommand command;
    command.vehicle_id(app.vehicle_id());
    bool running = false;  // false: the next step starts the MPC from the live speed
    std::uint64_t incarnation = 0;

    auto publish = [&] {
      command_out.write(command);
      status.sample_out();
    };
    // A safety stop for state k: an input the step needs is stale.
    auto publish_stop = [&](const msg::VehicleState& state, const mw::StaleInput& stale, const mw::StepStart& start) {
      status.stale(stale.topic, stale.reason);
      mw::trace_header(command.header(), state.header(), start.wall_ns, state_in);
      mw::mark_stop(command.header(), msg::STAGE_KINEMATICS, stale.trace_code);
      command.speed({0.0, 0.0, 0.0, 0.0});
      command.acceleration({0.0, 0.0, 0.0, 0.0});
      command.solver_ok(false);
      publish();
      status.safety_stop(stale.trace_code == reference_in.trace_code()  ? "hov/reference stale: safety stop published"
                         : stale.trace_code == estimate_in.trace_code() ? "hov/current_estimate stale: safety stop published"
                                                                        : "hov/allocation_status stale: safety stop published");
      running = false;
    };

    mw::TriggeredStage<msg::VehicleStatePubSubType> stage;
    stage.report = [&] {
      if (fault_aware) {
        mw::report_inputs(status, state_in, reference_in, estimate_in, fault_aware->input());
      } else {
        mw::report_inputs(status, state_in, reference_in, estimate_in);
      }
      status.publish_if_due();
    };
    stage.missed_message = "hov/state missed its deadline: nothing published";
    stage.answer_from_cache = publish;
    stage.step = [&](const msg::VehicleState& state) {
      const auto join_until = std::chrono::steady_clock::now() + app.step_wait();
      mw::StaleInput stale = mw::join_inputs(app, state.header(), reference_in, estimate_in, join_until);
      // The fault state of step k-1 narrows the limits before the step (ClosedLoop::step_cascade).
      if (!stale && fault_aware) stale = fault_aware->join(state.header(), join_until);
      const mw::StepStart start;
      if (stale) {
        publish_stop(state, stale, start);
        return mw::Answer::cached;
      }
      if (fault_aware && fault_aware->changed()) {
        controller.set_limits(fault_aware->limits().speed_limit(), fault_aware->limits().increment_limit());
      }
      // While the vehicle applies a safety zero (a stage downstream lost), the speed it coasts at
      // is not what the MPC commanded: start again from the live speed until thrust is back.
      const bool thrust_withheld = mw::thrust_withheld(state);
      if (!running || state.header().source_incarnation() != incarnation || thrust_withheld) {
        controller.reset(mw::to_eigen(state.speed_through_water()));  // from the live speed
        running = !thrust_withheld;
        incarnation = state.header().source_incarnation();
      }
      kin::KinematicsInput input;
      input.pose = mw::to_eigen(state.pose());
      input.current_estimate = mw::to_eigen(estimate_in.latest().current());
      input.speed_through_water = mw::to_eigen(state.speed_through_water());
      input.preview = &preview;
      mw::from_message(reference_in.latest(), preview);  // at least Np + 1 points: checked at the boundary
      const kin::KinematicsOutput& output = controller.step(input);
      const double seconds = start.elapsed();
      status.step_time(seconds);
      mw::trace_header(command.header(), state.header(), start.wall_ns, state_in, reference_in, estimate_in);
      mw::to_array(output.speed_command, command.speed());
      mw::to_array(output.command_rate, command.acceleration());
      mw::to_array(output.reference_speed, command.reference_speed());
      command.cost(output.cost);
      command.iterations(output.iterations);
      command.solver_ok(output.solver_ok);
      command.solve_time(seconds);
      publish();
      status.set_source(state.header());
      status.active();
      return mw::Answer::cached;
    };
    mw::run_triggered(app, status, state_in, stage);
  });
}
