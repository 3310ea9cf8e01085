// hov_kinematics: the kinematics controller (QPSO-MPC with speed constraints, exact QP-MPC, or the
// traditional law; eq. 4-21) as a process.
//
// Topics (QoS profiles of deploy/qos/hov_profiles.xml; deadline = deadline_periods x control period):
//   reads   hov/state             VehicleState     pose (m, rad)                            control_reader
//   reads   hov/reference         Reference        Np + 1 preview points                    control_reader
//   reads   hov/current_estimate  CurrentEstimate  inertial current (m/s)                   control_reader
//   writes  hov/speed_command     SpeedCommand     v_c through the water (m/s, rad/s),      control_writer, one per state
//                                                  cost, iterations, solve time (s)
//   writes  hov/component_status  ComponentStatus  counters, step times                     status_writer, every status_period
// Rate: driven by hov/state. For state k the node joins the reference and the current estimate of
// the same sequence k: lockstep waits up to lockstep_timeout for them; real time waits up to
// join_periods x T and then uses the latest ones (counted as superseded inputs, not errors).
// Safety: bad samples are dropped and counted. No state within the deadline, or (lockstep) no
// reference / estimate of the step, or a reference shorter than Np + 1 points: a missed deadline,
// and the command is held: nothing new is published, and the dynamics controller stops when its
// speed-command deadline passes. The MPC itself never exceeds the speed limits (eq. 17-21).
#include "kinematics/kinematics_controller.hpp"
#include "middleware/convert.hpp"
#include "middleware/node_app.hpp"

int main(int argc, char** argv) {
  using namespace hov;
  mw::NodeApp app("kinematics",
                  "Kinematics controller node: hov/state + hov/reference + hov/current_estimate -> hov/speed_command.");
  if (const int rc = app.init(argc, argv); rc >= 0) return rc;
  app.require_reference_points(kin::KinematicsController::preview_points_needed(app.scenario().kinematics));
  return app.run([&](mw::Participant& participant, mw::NodeStatus& status) {
    const sim::Scenario& scenario = app.scenario();
    kin::KinematicsController controller;
    controller.configure(scenario.kinematics, scenario.control_period);
    controller.reset(scenario.initial_speed_through_water);
    ref::ReferencePreview preview;

    mw::Input<msg::VehicleStatePubSubType> state_in(app, participant, status, "hov/state");
    mw::Input<msg::ReferencePubSubType> reference_in(app, participant, status, "hov/reference");
    mw::Input<msg::CurrentEstimatePubSubType> estimate_in(app, participant, status, "hov/current_estimate");
    mw::Writer<msg::SpeedCommandPubSubType> command_out(participant, "hov/speed_command", "control_writer",
                                                        app.deadline());
    msg::SpeedCommand command;
    command.vehicle_id(app.vehicle_id());
    const auto deadline = app.input_deadline();
    const bool lockstep = app.mode() == mw::RunMode::lockstep;
    mw::RepeatGuard repeat;
    while (!mw::stop_requested()) {
      mw::report_inputs(status, state_in, reference_in, estimate_in);
      status.publish_if_due();
      if (!state_in.wait_new(std::chrono::steady_clock::now() + deadline)) {
        if (state_in.have()) status.input_missing("hov/state missed its deadline: speed command held");  // not before the stack has started
        continue;
      }
      const msg::VehicleState& state = state_in.latest();
      const std::uint64_t k = state.header().source_sequence();
      if (repeat.repeated(k)) {
        command_out.write(command);  // the vehicle repeated state k (lockstep): answer from cache
        status.sample_out();
        continue;
      }
      const auto join_until = std::chrono::steady_clock::now() + app.step_wait();
      const bool have_reference = reference_in.wait_for_sequence(k, join_until);
      const bool have_estimate = estimate_in.wait_for_sequence(k, join_until);
      if ((lockstep && !(have_reference && have_estimate)) || !reference_in.have() || !estimate_in.have()) {
        status.input_missing(!have_reference ? "no hov/reference for the state: speed command held"
                                             : "no hov/current_estimate for the state: speed command held");
        continue;
      }
      kin::KinematicsInput input;
      input.pose = mw::to_eigen(state.pose());
      input.current_estimate = mw::to_eigen(estimate_in.latest().current());
      input.preview = &preview;
      const mw::StepStart start;
      mw::from_message(reference_in.latest(), preview);  // at least Np + 1 points: checked at the boundary
      const kin::KinematicsOutput& output = controller.step(input);
      const double seconds = start.elapsed();
      status.step_time(seconds);
      mw::trace_header(command.header(), state.header(), start.wall_ns, state_in, reference_in, estimate_in);
      mw::to_array(output.speed_command, command.speed());
      mw::to_array(output.reference_speed, command.reference_speed());
      command.cost(output.cost);
      command.iterations(output.iterations);
      command.solver_ok(output.solver_ok);
      command.solve_time(seconds);
      command_out.write(command);
      status.sample_out();
      repeat.done(k);
      status.set_source(state.header());
      status.input_back();
    }
  });
}
