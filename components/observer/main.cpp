// hov_observer: the ocean-current observer (adaptive PI, eq. 32) as a process.
//
// Topics (QoS profiles of deploy/qos/hov_profiles.xml; deadline = deadline_periods x control period):
//   reads   hov/state             VehicleState     pose (m, rad), nu_r (m/s, rad/s)   control_reader
//   writes  hov/current_estimate  CurrentEstimate  inertial current (m/s), gains      control_writer, one per state
//   writes  hov/component_status  ComponentStatus  counters, step times               status_writer, every status_period
// Rate: driven by hov/state (one estimate per state, same source_sequence and incarnation).
// With the scenario's observer.use_true_current the estimate is the vehicle's true current (as the
// in-process runner does). A state that is non-finite, out of range, for another vehicle, from the
// past or from a second writer is dropped and counted (mw::Input). No state within the deadline: a
// missed deadline; nothing is published (the kinematics controller finds its estimate stale and
// stops the chain).
// Start, restart, gaps (obs::CurrentObserver): a vehicle at state 0 is a cold start, as in-process
// (reset at the state's pose); a vehicle already running (this observer restarted, or the state's
// incarnation changed mid-run) is a warm start: the first measured period sets the estimate, and
// nothing is published before it. A gap in the states (sequence jump: samples lost, this process
// paused) is a gap: resync, not one long period.
#include "middleware/convert.hpp"
#include "middleware/node_app.hpp"
#include "middleware/triggered_loop.hpp"
#include "observer/current_observer.hpp"

int main(int argc, char** argv) {
  using namespace hov;
  mw::NodeApp app("observer", "Ocean-current observer node: hov/state -> hov/current_estimate.");
  if (const int rc = app.init(argc, argv); rc >= 0) return rc;
  return app.run([&](mw::Participant& participant, mw::NodeStatus& status) {
    const sim::Scenario& scenario = app.scenario();
    obs::CurrentObserver observer;
    observer.configure(scenario.observer, scenario.control_period);

    mw::Input state_in(app, participant, status, mw::topic::state);
    mw::Writer estimate_out(participant, mw::topic::current_estimate, app.deadline());
    msg::CurrentEstimate estimate;
    estimate.vehicle_id(app.vehicle_id());
    bool started = false;
    std::uint64_t incarnation = 0, last_sequence = 0;

    // Start, restart and gaps of the vehicle's states (the header comment).
    auto follow = [&](const msg::MessageHeader& header, const Pose& pose) {
      const std::uint64_t k = header.source_sequence();
      if (!started || header.source_incarnation() != incarnation) {
        if (k == 0) {
          observer.reset(pose);  // cold: the vehicle starts now (the in-process runner's order)
        } else {
          observer.warm_start(pose);  // the vehicle is already moving
          spdlog::info("joining vehicle incarnation {:016x} at state {}: warm start", header.source_incarnation(), k);
        }
        started = true;
        incarnation = header.source_incarnation();
      } else if (k > last_sequence + 1) {
        observer.resync();
        spdlog::info("gap of {} states before state {}: estimate kept, pose re-latched", k - last_sequence - 1, k);
      }
      last_sequence = k;
    };

    mw::TriggeredStage<msg::VehicleStatePubSubType> stage;
    stage.report = [&] {
      mw::report_inputs(status, state_in);
      status.publish_if_due();
    };
    stage.missed_message = "hov/state missed its deadline: no estimate";
    stage.answer_from_cache = [&] {
      estimate_out.write(estimate);
      status.sample_out();
    };
    stage.step = [&](const msg::VehicleState& state) {
      const mw::StepStart start;
      const Pose pose = mw::to_eigen(state.pose());
      follow(state.header(), pose);
      const Vec3 current = scenario.use_true_current ? mw::to_eigen(state.true_current())
                                                     : observer.step(pose, mw::to_eigen(state.speed_through_water()));
      status.step_time(start.elapsed());
      if (!scenario.use_true_current && observer.warming()) return mw::Answer::none;  // no estimate before a measured period
      mw::trace_header(estimate.header(), state.header(), start.wall_ns, state_in);
      mw::to_array(current, estimate.current());
      estimate.kp(observer.kp_now());
      estimate.ki(observer.ki_now());
      estimate_out.write(estimate);
      status.sample_out();
      status.set_source(state.header());
      status.active();
      return mw::Answer::cached;
    };
    mw::run_triggered(app, status, state_in, stage);
  });
}
