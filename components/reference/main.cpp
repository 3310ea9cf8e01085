// hov_reference: the reference generator (polygon, helix or waypoints of the scenario) as a process.
//
// Topics (QoS profiles of deploy/qos/hov_profiles.xml; deadline = deadline_periods x control period):
//   reads   hov/state             VehicleState     its source_time t_k (s)                 control_reader
//   writes  hov/reference         Reference        Np + 1 points at t_k, t_k + T, ...:     control_writer, one per state
//                                                  pose (m, rad), inertial rate (m/s, rad/s)
//                                                  (Np of the kinematics MPC, or of the NMPC)
//   writes  hov/component_status  ComponentStatus  counters, step times                    status_writer, every status_period
// Rate: driven by hov/state, so the preview is taken at the state's own time (lockstep and real
// time alike). A bad state is dropped and counted; no state within the deadline: a missed
// deadline, nothing is published (the kinematics controller holds its command).
#include "kinematics/kinematics_controller.hpp"
#include "middleware/convert.hpp"
#include "middleware/node_app.hpp"
#include "reference/reference.hpp"

int main(int argc, char** argv) {
  using namespace hov;
  mw::NodeApp app("reference", "Reference generator node: hov/state -> hov/reference (the MPC's preview).");
  if (const int rc = app.init(argc, argv); rc >= 0) return rc;
  return app.run([&](mw::Participant& participant, mw::NodeStatus& status) {
    const sim::Scenario& scenario = app.scenario();
    ref::ReferenceGenerator generator;
    generator.configure(scenario.reference);
    const int points = scenario.preview_points_needed();
    ref::ReferencePreview preview;

    mw::Input state_in(app, participant, status, mw::topic::state);
    mw::Writer reference_out(participant, mw::topic::reference, app.deadline());
    msg::Reference reference;
    reference.vehicle_id(app.vehicle_id());
    reference.step_period(scenario.control_period);
    reference.points().resize(static_cast<std::size_t>(points));
    const auto deadline = app.input_deadline();
    while (!mw::stop_requested()) {
      if (state_in.wait_new(std::chrono::steady_clock::now() + deadline)) {
        const msg::VehicleState& state = state_in.latest();
        const mw::StepStart start;
        generator.preview(state.header().source_time(), scenario.control_period, points, preview);
        mw::to_message(preview, reference);
        status.step_time(start.elapsed());
        mw::trace_header(reference.header(), state.header(), start.wall_ns, state_in);
        reference_out.write(reference);
        status.sample_out();
        status.set_source(state.header());
        status.active();
      } else {
        if (state_in.have()) status.input_missing("hov/state missed its deadline: no reference");  // not before the stack has started
      }
      mw::report_inputs(status, state_in);
      status.publish_if_due();
    }
  });
}
