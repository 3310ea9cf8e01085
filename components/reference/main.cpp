// hov_reference: the reference generator (polygon, helix or waypoints of the scenario) as a process;
// with the scenario's path governor, the governed reference.
//
// Topics (QoS profiles of deploy/qos/hov_profiles.xml; deadline = deadline_periods x control period):
//   reads   hov/state             VehicleState     its source_time t_k (s); with the governor   control_reader
//                                                  also its pose (m, rad)
//   reads   hov/current_estimate  CurrentEstimate  inertial current (m/s) of step k-1           control_reader (path_governor only)
//   reads   hov/allocation_status AllocationStatus handled fault state 0..1 per thruster        control_reader (path_governor only)
//                                                  of step k-1
//   writes  hov/reference         Reference        Np + 1 points at tau_k, tau_k + T_p, ...:    control_writer, one per state
//                                                  pose (m, rad), inertial rate (m/s, rad/s);
//                                                  step_period T_p (s): the scenario's
//                                                  preview_spacing() (the MPC's prediction step,
//                                                  else the control period); tau_k = t_k unless
//                                                  governed (Np of the kinematics MPC, or of the NMPC)
//   writes  hov/component_status  ComponentStatus  counters, step times                         status_writer, every status_period
// Rate: driven by hov/state, so the preview is taken at the state's own time (lockstep and real
// time alike). A bad state is dropped and counted; no state within the deadline: a missed
// deadline, nothing is published (the kinematics controller holds its command).
// Path governor (scenario path_governor.enabled, cascade only; ref::PathGovernor): the preview of
// state k is the governor's, from the state's time, heading and position, the current estimate of
// step k-1 (zero at state 0) and the speed limits of its own kin::FaultAwareLimits after the handled
// efficiency of hov/allocation_status k-1 (mw::FaultAwareInputs), in the in-process loop's order
// (sim::ClosedLoop::step_cascade). Lockstep joins exactly those samples of step k-1 (up to
// lockstep_timeout, mw::PreviousStepInput); one missing is a stale input: nothing is published
// for the state (the kinematics controller finds its reference stale and stops the chain), and a
// repeat of the state is stepped again. Real time takes the latest of each, without waiting. The
// governor has state (its lag along the path): a repeated state is answered with the reference
// already published, a new vehicle incarnation restarts it, and so does a restart of this node
// (the lag is lost: the governed path time jumps to the vehicle's time).
#include <optional>

#include "middleware/convert.hpp"
#include "middleware/fault_aware_inputs.hpp"
#include "middleware/node_app.hpp"
#include "middleware/previous_step_input.hpp"
#include "middleware/triggered_loop.hpp"
#include "reference/path_governor.hpp"
#include "reference/reference.hpp"

int main(int argc, char** argv) {
  using namespace hov;
  mw::NodeApp app("reference", "Reference generator node: hov/state (+ hov/current_estimate + hov/allocation_status with "
                               "the path governor) -> hov/reference (the MPC's preview).");
  if (const int rc = app.init(argc, argv); rc >= 0) return rc;
  return app.run([&](mw::Participant& participant, mw::NodeStatus& status) {
    const sim::Scenario& scenario = app.scenario();
    ref::ReferenceGenerator generator;
    generator.configure(scenario.reference);
    const int points = scenario.preview_points_needed();
    const double spacing = scenario.preview_spacing();
    ref::ReferencePreview preview;

    mw::Input state_in(app, participant, status, mw::topic::state);
    // The path governor and its inputs of step k-1 (path_governor only; the NMPC takes no governed reference).
    const bool governed = scenario.governor.enabled && scenario.controller == sim::ControllerType::kCascade;
    ref::PathGovernor governor;
    std::optional<mw::PreviousStepInput<msg::CurrentEstimatePubSubType, Vec3>> estimate_in;
    std::optional<mw::FaultAwareInputs> limits_in;
    if (governed) {
      governor.configure(scenario.governor, generator, scenario.control_period);
      estimate_in.emplace(app, participant, status, mw::topic::current_estimate,
                          [](const msg::CurrentEstimate& e) -> Vec3 { return mw::to_eigen(e.current()); }, Vec3::Zero());
      limits_in.emplace(app, participant, status);
    }
    std::uint64_t incarnation = 0;
    mw::Writer reference_out(participant, mw::topic::reference, app.deadline());
    msg::Reference reference;
    reference.vehicle_id(app.vehicle_id());
    reference.step_period(spacing);
    reference.points().resize(static_cast<std::size_t>(points));

    auto publish = [&] {
      reference_out.write(reference);
      status.sample_out();
    };
    mw::TriggeredStage<msg::VehicleStatePubSubType> stage;
    stage.report = [&] {
      if (governed) {
        mw::report_inputs(status, state_in, estimate_in->input(), limits_in->input());
      } else {
        mw::report_inputs(status, state_in);
      }
      status.publish_if_due();
    };
    stage.missed_message = "hov/state missed its deadline: no reference";
    stage.answer_from_cache = publish;
    stage.step = [&](const msg::VehicleState& state) {
      const double t = state.header().source_time();
      if (!governed) {
        const mw::StepStart start;
        generator.preview(t, spacing, points, preview);
        mw::to_message(preview, reference);
        status.step_time(start.elapsed());
        mw::trace_header(reference.header(), state.header(), start.wall_ns, state_in);
      } else {
        if (state.header().source_incarnation() != incarnation) {  // a new run of the vehicle: a new path
          governor.reset();
          incarnation = state.header().source_incarnation();
        }
        const auto join_until = std::chrono::steady_clock::now() + app.step_wait();
        mw::StaleInput stale = estimate_in->join(state.header(), join_until);
        if (!stale) stale = limits_in->join(state.header(), join_until);
        if (stale) {  // lockstep only: no reference for this state (the kinematics controller stops)
          status.stale(stale.topic, stale.reason);
          return mw::Answer::none;
        }
        const mw::StepStart start;
        const Pose pose = mw::to_eigen(state.pose());
        ref::GovernorInput input;
        input.time = t;
        input.heading = pose(3);
        input.position = pose.head<3>();
        input.current_estimate = estimate_in->value();
        input.speed_limit = limits_in->limits().speed_limit();
        governor.step(input, spacing, points, preview);
        mw::to_message(preview, reference);
        status.step_time(start.elapsed());
        mw::trace_header(reference.header(), state.header(), start.wall_ns, state_in);
      }
      publish();
      status.set_source(state.header());
      status.active();
      return mw::Answer::cached;
    };
    mw::run_triggered(app, status, state_in, stage);
  });
}
