// hov_fdi: the thruster fault detector (common/fdi/thruster_diagnosis.hpp, issue 17) as a process:
// each thruster's efficiency from the vehicle's motion, so that a fault nobody reports is handled.
//
// Topics (QoS profiles of deploy/qos/hov_profiles.xml; deadline = deadline_periods x control period):
//   reads   hov/state             VehicleState     nu_r (m/s, rad/s), thrust_applied (normalised:    control_reader
//                                                  what the vehicle told its thrusters)
//   reads   hov/allocation_status AllocationStatus diagnosed_efficiency: what a restarted detector    control_reader
//                                                  resumes from (the allocator handles it)
//   writes  hov/diagnosis         FaultDiagnosis   per thruster e_hat and its std (0..1), verdict,   control_writer, one per state
//                                                  diagnosed efficiency (0..1), bias (N, N m)
//   writes  hov/thruster_health   ThrusterHealth   a diagnosis, source detector: efficiency 0..1    health_writer (reliable, transient local)
//                                                  of a thruster found faulty, 1 when it recovers
//   writes  hov/component_status  ComponentStatus  counters, step times                          status_writer, every status_period
// Rate: driven by hov/state; one diagnoser step per pair of consecutive states k - 1, k of one
// vehicle incarnation (state k's thrust_applied is what was told over that period), and one
// hov/diagnosis per state (its header derived from the state: in lockstep the allocator joins the
// diagnosis of state k before allocating wrench k, the in-process runner's order). The thruster
// health samples say only what changes: a thruster found faulty, its reported efficiency moved by
// report_step, or a thruster this process found faulty found healthy again (hysteresis in the
// diagnoser; "unknown" and first "healthy" verdicts are not published, so the allocator is not
// flapped). The allocator handles the diagnosis as min(reported, diagnosed); the vehicle never
// applies it (it is not physics).
// Parameters: the scenario's diagnosis section (the same as in process); --check validates them.
// Start, restart, gaps: at state 0 (a run's start) the diagnoser starts from the prior. A detector
// that starts mid-run (restarted) first reads the allocator's status: every thruster the allocator
// handles as diagnosed resumes as faulty at that efficiency (ThrusterDiagnoser::resume), so a
// restart neither withdraws nor repeats a diagnosis; it publishes nothing until then (at most
// resume_timeout, after which, with no allocator, it starts from the prior). A new vehicle
// incarnation resets the diagnoser (another run); a gap in the states (samples lost, this process
// paused) skips the period across it. A detector that dies leaves its last diagnosis standing: the
// allocator keeps what it applied.
// Bad input: a state that is non-finite, out of range (thrust_applied outside [-1, 1] included),
// for another vehicle, from the past or from a second writer is dropped and counted (mw::Input); a
// period the diagnoser cannot use (a non-finite regression) is counted as skipped, never diagnosed.
#include <vector>

#include "fdi/thruster_diagnosis.hpp"
#include "middleware/convert.hpp"
#include "middleware/node_app.hpp"
#include "middleware/triggered_loop.hpp"

int main(int argc, char** argv) {
  using namespace hov;
  mw::NodeApp app("fdi", "Thruster fault detector node: hov/state -> hov/diagnosis (every state) + hov/thruster_health (source detector).");
  double resume_timeout = 5.0;  // s: a detector started mid-run waits this long for the allocator's status
  if (const int rc = app.init(argc, argv,
                              [&](const ConfigNode& node) { resume_timeout = node.get_double("resume_timeout", resume_timeout, 0.0, 600.0); });
      rc >= 0) {
    return rc;
  }
  const auto resume_timeout_ns = static_cast<std::int64_t>(resume_timeout * 1e9);
  return app.run([&](mw::Participant& participant, mw::NodeStatus& status) {
    const sim::Scenario& scenario = app.scenario();
    const int n = scenario.thrusters.size();
    fdi::ThrusterDiagnoser diagnoser;
    diagnoser.configure(scenario.diagnosis, scenario.detector_vehicle(), scenario.thrusters.effectiveness,
                        scenario.control_period);
    spdlog::info("{} thrusters, alarm threshold z = {:.2f}, memory {:.1f} s", n, diagnoser.z_alarm(),
                 scenario.control_period / (1.0 - scenario.diagnosis.forgetting));

    // The writers first: once the vehicle's start-up barrier sees this node's hov/state reader, its
    // writers are on the domain too.
    mw::Writer diagnosis_out(participant, mw::topic::diagnosis, app.deadline());
    mw::Writer health_out(participant, mw::topic::thruster_health);
    mw::Input state_in(app, participant, status, mw::topic::state);
    mw::Input allocation_in(app, participant, status, mw::topic::allocation_status);
    msg::ThrusterHealth health;
    health.vehicle_id(app.vehicle_id());
    health.source(msg::HEALTH_DETECTOR);
    msg::FaultDiagnosis diagnosis;
    diagnosis.vehicle_id(app.vehicle_id());
    const auto thrusters = static_cast<std::size_t>(n);
    diagnosis.estimated_efficiency(std::vector<double>(thrusters, 1.0));
    diagnosis.standard_error(std::vector<double>(thrusters, 1.0));
    diagnosis.verdict(std::vector<msg::ThrusterVerdict>(thrusters, msg::VERDICT_UNKNOWN));
    diagnosis.diagnosed_efficiency(std::vector<double>(thrusters, 1.0));
    std::vector<bool> published_faulty(thrusters, false);
    bool have_previous = false, started = false;
    std::int64_t first_state_ns = 0;
    msg::VehicleState previous;
    fdi::DiagnosisInput input;

    // Mid-run: resume what the allocator handles of an earlier detector's diagnosis.
    auto start = [&](const msg::MessageHeader& h) {
      if (h.source_sequence() == 0) return true;  // the run's start: nothing to resume
      allocation_in.poll();
      if (allocation_in.have() && allocation_in.latest().header().source_incarnation() == h.source_incarnation()) {
        const auto& diagnosed = allocation_in.latest().diagnosed_efficiency();
        for (int i = 0; i < n; ++i) {
          const double e = diagnosed[static_cast<std::size_t>(i)];
          if (e >= 1.0) continue;
          diagnoser.resume(i, e);
          published_faulty[static_cast<std::size_t>(i)] = true;
          spdlog::info("t = {:.1f} s: thruster {} resumed as faulty (efficiency {:.3f}, from the allocator)", h.source_time(),
                       i + 1, e);
        }
        return true;
      }
      if (first_state_ns == 0) first_state_ns = mw::steady_time_ns();
      if (mw::steady_time_ns() - first_state_ns < resume_timeout_ns) return false;
      spdlog::warn("no allocation status to resume from: starting from the prior");
      return true;
    };
    // Diagnosis of state `h` (after its period, if it had one).
    auto publish_diagnosis = [&](const msg::MessageHeader& h, std::int64_t step_start_ns) {
      for (int i = 0; i < n; ++i) {
        const fdi::ThrusterDiagnosis& d = diagnoser.thruster(i);
        const auto u = static_cast<std::size_t>(i);
        diagnosis.estimated_efficiency()[u] = d.efficiency;
        diagnosis.standard_error()[u] = d.std;
        diagnosis.verdict()[u] = mw::to_message(d.verdict);
        diagnosis.diagnosed_efficiency()[u] = d.verdict == fdi::ThrusterVerdict::faulty ? d.reported : 1.0;
      }
      mw::to_array(diagnoser.bias(), diagnosis.bias());
      diagnosis.periods(diagnoser.steps());
      diagnosis.skipped(diagnoser.skipped());
      mw::trace_header(diagnosis.header(), h, step_start_ns, state_in);
      diagnosis_out.write(diagnosis);
      status.sample_out();
    };
    // The thrusters whose diagnosis changed, as health (what hov_fault list and the record show).
    auto publish_changes = [&](const msg::MessageHeader& h) {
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
    };

    mw::TriggeredStage<msg::VehicleStatePubSubType> stage;
    stage.report = [&] {
      mw::report_inputs(status, state_in, allocation_in);
      status.publish_if_due();
    };
    stage.missed_message = "hov/state missed its deadline: no diagnosis";
    stage.answer_from_cache = [&] {  // a repeated state adds no period; its diagnosis again
      diagnosis_out.write(diagnosis);
      status.sample_out();
    };
    stage.step = [&](const msg::VehicleState& state) {
      const msg::MessageHeader& h = state.header();
      const mw::StepStart step_start;
      if (have_previous && h.source_incarnation() != previous.header().source_incarnation()) {
        diagnoser.reset();  // another run of the vehicle
        std::fill(published_faulty.begin(), published_faulty.end(), false);
        spdlog::info("vehicle incarnation {:016x}: diagnosis reset", h.source_incarnation());
      }
      if (!started && !(started = start(h))) return mw::Answer::none;  // waiting for what to resume
      const bool consecutive = have_previous && h.source_incarnation() == previous.header().source_incarnation() &&
                               h.source_sequence() == previous.header().source_sequence() + 1;
      if (consecutive) input.speed_before = mw::to_eigen(previous.speed_through_water());
      previous = state;
      have_previous = true;
      if (consecutive) {  // else the first state, or a gap: no period to use
        input.speed_after = mw::to_eigen(state.speed_through_water());
        input.thrust = mw::to_thrusters(state.thrust_applied());
        if (!diagnoser.step(input)) status.rejected("hov/state", "period the diagnosis cannot use", h.source_sequence());
        status.step_time(step_start.elapsed());
        publish_changes(h);
      }
      publish_diagnosis(h, step_start.wall_ns);
      status.set_source(h);
      status.active();
      return mw::Answer::cached;
    };
    mw::run_triggered(app, status, state_in, stage);
    spdlog::info("stopping: {} periods diagnosed, {} skipped, {} rejected samples", diagnoser.steps(), diagnoser.skipped(),
                 status.rejected_count());
  });
}
