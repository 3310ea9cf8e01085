// hov_observer: the ocean-current observer (adaptive PI, eq. 32) as a process.
//
// Topics (QoS profiles of deploy/qos/hov_profiles.xml; deadline = deadline_periods x control period):
//   reads   hov/state             VehicleState     pose (m, rad), nu_r (m/s, rad/s)   control_reader
//   writes  hov/current_estimate  CurrentEstimate  inertial current (m/s), gains      control_writer, one per state
//   writes  hov/component_status  ComponentStatus  counters, step times               status_writer, every status_period
// Rate: driven by hov/state (one estimate per state, same source_sequence).
// With the scenario's observer.use_true_current the estimate is the vehicle's true current (as the
// in-process runner does). A state that is non-finite, out of range, for another vehicle or from the
// past is dropped and counted. No state within the deadline: a missed deadline; nothing is published
// (the kinematics controller holds its command; nothing downstream reads a stale estimate as new).
#include "middleware/convert.hpp"
#include "middleware/node_app.hpp"
#include "observer/current_observer.hpp"

int main(int argc, char** argv) {
  using namespace hov;
  mw::NodeApp app("observer", "Ocean-current observer node: hov/state -> hov/current_estimate.");
  if (const int rc = app.init(argc, argv); rc >= 0) return rc;
  return app.run([&](mw::Participant& participant, mw::NodeStatus& status) {
    const sim::Scenario& scenario = app.scenario();
    obs::CurrentObserver observer;
    observer.configure(scenario.observer, scenario.control_period);
    observer.reset(scenario.initial_pose);

    mw::Input<msg::VehicleStatePubSubType> state_in(app, participant, status, "hov/state");
    mw::Writer<msg::CurrentEstimatePubSubType> estimate_out(participant, "hov/current_estimate", "control_writer",
                                                            app.deadline());
    msg::CurrentEstimate estimate;
    estimate.vehicle_id(app.vehicle_id());
    const auto deadline = app.input_deadline();
    mw::RepeatGuard repeat;
    while (!mw::stop_requested()) {
      if (state_in.wait_new(std::chrono::steady_clock::now() + deadline)) {
        const msg::VehicleState& state = state_in.latest();
        if (repeat.repeated(state.header().source_sequence())) {
          estimate_out.write(estimate);  // the vehicle repeated state k (lockstep): answer from cache
          status.sample_out();
          continue;
        }
        const mw::StepStart start;
        const Vec3 current = scenario.use_true_current
                                 ? mw::to_eigen(state.true_current())
                                 : observer.step(mw::to_eigen(state.pose()), mw::to_eigen(state.speed_through_water()));
        status.step_time(start.elapsed());
        mw::trace_header(estimate.header(), state.header(), start.wall_ns, state_in);
        mw::to_array(current, estimate.current());
        estimate.kp(observer.kp_now());
        estimate.ki(observer.ki_now());
        estimate_out.write(estimate);
        status.sample_out();
        repeat.done(state.header().source_sequence());
        status.set_source(state.header());
        status.input_back();
      } else {
        if (state_in.have()) status.input_missing("hov/state missed its deadline: no estimate");  // not before the stack has started
      }
      mw::report_inputs(status, state_in);
      status.publish_if_due();
    }
  });
}
