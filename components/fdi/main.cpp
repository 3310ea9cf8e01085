// hov_fdi: the thruster fault detector (common/fdi/thruster_diagnosis.hpp, issue 17) as a process:
// each thruster's efficiency from the vehicle's motion, so that a fault nobody reports is handled.
//
// Topics (QoS profiles of deploy/qos/hov_profiles.xml; deadline = deadline_periods x control period):
//   reads   hov/state             VehicleState     nu_r (m/s, rad/s), thrust_applied (normalised:    control_reader
//                                                  what the vehicle told its thrusters)
//   writes  hov/thruster_health   ThrusterHealth   a diagnosis, source detector: efficiency 0..1    health_writer (reliable, transient local)
//                                                  of a thruster found faulty, 1 when it recovers
//   writes  hov/component_status  ComponentStatus  counters, step times                          status_writer, every status_period
// Rate: driven by hov/state; one diagnoser step per pair of consecutive states k - 1, k of one
// vehicle incarnation (state k's thrust_applied is what was told over that period). The
// diagnosis is published only when it says something: a thruster found faulty, its reported
// efficiency moved by report_step, or a thruster this process found faulty found healthy again
// (hysteresis in the diagnoser; "unknown" and first "healthy" verdicts are not published, so the
// allocator is not flapped). The allocator handles the diagnosis like a reported fault; the
// vehicle never applies it (it is not physics).
// Parameters: the scenario's diagnosis section (the same as in process); --check validates them.
// Start, restart, gaps: a new vehicle incarnation resets the diagnoser (another run); a gap in the
// states (samples lost, this process paused) skips the period across it. A restarted detector
// starts from the prior and publishes nothing until it finds a fault, so the diagnosis the
// allocator last handled stands meanwhile (and a writer that dies leaves it standing: the
// allocator keeps what it applied).
// Bad input: a state that is non-finite, out of range, for another vehicle, from the past or from
// a second writer is dropped and counted (mw::Input); a period the diagnoser cannot use (a
// non-finite regression) is counted as skipped, never diagnosed.
#include <vector>

#include "fdi/thruster_diagnosis.hpp"
#include "middleware/convert.hpp"
#include "middleware/node_app.hpp"
#include "middleware/triggered_loop.hpp"

int main(int argc, char** argv) {
  using namespace hov;
  mw::NodeApp app("fdi", "Thruster fault detector node: hov/state -> hov/thruster_health (source detector).");
  if (const int rc = app.init(argc, argv); rc >= 0) return rc;
  return app.run([&](mw::Participant& participant, mw::NodeStatus& status) {
    const sim::Scenario& scenario = app.scenario();
    const int n = scenario.thrusters.size();
    fdi::ThrusterDiagnoser diagnoser;
    diagnoser.configure(scenario.diagnosis, scenario.nominal_vehicle(), scenario.thrusters.effectiveness,
                        scenario.control_period);
    spdlog::info("{} thrusters, alarm threshold z = {:.2f}, memory {:.1f} s", n, diagnoser.z_alarm(),
                 scenario.control_period / (1.0 - scenario.diagnosis.forgetting));

    mw::Input state_in(app, participant, status, mw::topic::state);
    mw::Writer health_out(participant, mw::topic::thruster_health);
    msg::ThrusterHealth health;
    health.vehicle_id(app.vehicle_id());
    health.source(msg::HEALTH_DETECTOR);
    std::vector<bool> published_faulty(static_cast<std::size_t>(n), false);
    bool have_previous = false;
    msg::VehicleState previous;
    fdi::DiagnosisInput input;

    mw::TriggeredStage<msg::VehicleStatePubSubType> stage;
    stage.report = [&] {
      mw::report_inputs(status, state_in);
      status.publish_if_due();
    };
    stage.missed_message = "hov/state missed its deadline: no diagnosis";
    stage.answer_from_cache = [] {};  // a repeated state adds no period
    stage.step = [&](const msg::VehicleState& state) {
      const msg::MessageHeader& h = state.header();
      const bool consecutive = have_previous && h.source_incarnation() == previous.header().source_incarnation() &&
                               h.source_sequence() == previous.header().source_sequence() + 1;
      if (have_previous && h.source_incarnation() != previous.header().source_incarnation()) {
        diagnoser.reset();  // another run of the vehicle
        std::fill(published_faulty.begin(), published_faulty.end(), false);
        spdlog::info("vehicle incarnation {:016x}: diagnosis reset", h.source_incarnation());
      }
      if (consecutive) input.speed_before = mw::to_eigen(previous.speed_through_water());
      previous = state;
      have_previous = true;
      if (!consecutive) return mw::Answer::none;  // the first state, or a gap: no period to use
      const mw::StepStart start;
      input.speed_after = mw::to_eigen(state.speed_through_water());
      input.thrust = mw::to_thrusters(state.thrust_applied());
      if (!diagnoser.step(input)) status.rejected("hov/state", "period the diagnosis cannot use", h.source_sequence());
      status.step_time(start.elapsed());
      for (int i = 0; i < n; ++i) {
        const fdi::ThrusterDiagnosis& d = diagnoser.thruster(i);
        const auto u = static_cast<std::size_t>(i);
        const bool faulty = d.verdict == fdi::ThrusterVerdict::faulty;
        if (!d.changed || (!faulty && !published_faulty[u])) continue;  // nothing to tell
        health.thruster(static_cast<unsigned>(i));
        health.header(h);
        health.efficiency(faulty ? d.reported : 1.0);
        health_out.write(health);
        status.sample_out();
        published_faulty[u] = faulty;
        spdlog::info("t = {:.1f} s: thruster {} {} (efficiency {:.3f} +- {:.3f})", h.source_time(), i + 1,
                     faulty ? "faulty" : "healthy again", d.efficiency, d.std);
      }
      status.set_source(h);
      status.active();
      return mw::Answer::cached;
    };
    mw::run_triggered(app, status, state_in, stage);
    spdlog::info("stopping: {} periods diagnosed, {} skipped, {} rejected samples", diagnoser.steps(), diagnoser.skipped(),
                 status.rejected_count());
  });
}
