// hov_dynamics: the adaptive dynamics controller (Slotine-Li form of eq. 28-31) as a process.
//
// Topics (QoS profiles of deploy/qos/hov_profiles.xml; deadline = deadline_periods x control period):
//   reads   hov/speed_command     SpeedCommand     v_c through the water (m/s, rad/s) and   control_reader
//                                                  its derivative v_c' (m/s^2, rad/s^2)
//   reads   hov/state             VehicleState     nu_r (m/s, rad/s)                        control_reader
//   reads   hov/allocation_status AllocationStatus unallocated wrench of step k-1           control_reader
//                                                  (normalised, per axis X Y Z N)
//   writes  hov/wrench            Wrench           tau = [X Y Z N] (N, N m), sliding s;     control_writer, one per command
//                                                  or a safety stop (header.stop)
//   writes  hov/component_status  ComponentStatus  counters, step times                     status_writer, every status_period
// Rate: driven by hov/speed_command. For command k the node joins state k and the allocation status
// of step k-1 (its unallocated wrench freezes the integral and the adaptation: anti-windup; with
// the scenario's dynamics.anti_windup_per_axis only on the axes it did not deliver,
// dyn::saturated_axes, else on all of them when any); lockstep waits up to lockstep_timeout for
// them, real time up to join_periods x T, then uses the latest.
// Safety: bad samples are dropped and counted (mw::Input). A speed command that is a safety stop
// is passed on as a stop wrench (the controller is not stepped). The command must be fresh
// against the newest state (same incarnation, within freshness_periods, received within the
// deadline) and the state itself received within the deadline (lockstep: state k itself);
// otherwise a stop wrench (stage dynamics, the stale input). No speed command within the deadline:
// a missed deadline and a stop wrench (stage dynamics, hov/speed_command) derived from the last
// command (so the wrench sequences never go back), then one per loop period until commands return,
// so the allocator commands zero thrust at once.
// After any stop, and when the vehicle's incarnation changes, the controller resumes (the integral
// restarts; the adaptive estimate is kept; v_c' comes with each command, so no memory of
// commands). While the state says the vehicle applied a safety zero (thrust_stop or
// thrust_timed_out: a stage downstream lost), wrenches are still
// computed but the integral and the adaptation are frozen, and the controller resumes when thrust
// is applied again: nothing winds up over an outage it could not act in.
#include <array>

#include "allocation/allocator.hpp"
#include "dynamics/adaptive_controller.hpp"
#include "middleware/convert.hpp"
#include "middleware/node_app.hpp"
#include "middleware/triggered_loop.hpp"

int main(int argc, char** argv) {
  using namespace hov;
  mw::NodeApp app("dynamics",
                  "Adaptive dynamics controller node: hov/speed_command + hov/state + hov/allocation_status -> hov/wrench.");
  app.require_controller(sim::ControllerType::kCascade);
  if (const int rc = app.init(argc, argv); rc >= 0) return rc;
  return app.run([&](mw::Participant& participant, mw::NodeStatus& status) {
    const sim::Scenario& scenario = app.scenario();
    vehicle::HydrodynamicModel nominal_model;
    nominal_model.configure(scenario.nominal_vehicle());
    dyn::AdaptiveDynamicsController controller;
    controller.configure(scenario.dynamics, nominal_model, scenario.control_period);

    mw::Input command_in(app, participant, status, mw::topic::speed_command);
    mw::Input state_in(app, participant, status, mw::topic::state);
    mw::Input allocation_in(app, participant, status, mw::topic::allocation_status);
    mw::Writer wrench_out(participant, mw::topic::wrench, app.deadline());
    msg::Wrench wrench;
    wrench.vehicle_id(app.vehicle_id());
    const safety::Freshness freshness = app.freshness();
    const bool lockstep = app.mode() == mw::RunMode::lockstep;
    bool running = false;  // false: the next step resumes the controller (after a stop or a restart)
    std::uint64_t incarnation = 0;

    auto publish = [&] {
      wrench_out.write(wrench);
      status.sample_out();
    };
    // A stop wrench deriving from `source` (stage dynamics unless passed on from upstream).
    auto publish_stop = [&](const msg::MessageHeader& source, std::int64_t step_start_ns, std::uint32_t input,
                            const char* why) {
      mw::trace_header(wrench.header(), source, step_start_ns);
      if (input != msg::TRACE_NONE) mw::mark_stop(wrench.header(), msg::STAGE_DYNAMICS, input);
      wrench.tau({0.0, 0.0, 0.0, 0.0});
      wrench.sliding({0.0, 0.0, 0.0, 0.0});
      publish();
      if (input == msg::TRACE_NONE) {
        status.passed_on_stop(why);
      } else {
        status.safety_stop(why);
      }
      running = false;
    };

    mw::TriggeredStage<msg::SpeedCommandPubSubType> stage;
    stage.report = [&] {
      mw::report_inputs(status, command_in, state_in, allocation_in);
      status.publish_if_due();
    };
    stage.missed_message = "hov/speed_command missed its deadline: stop wrench (zero thrust downstream)";
    // While commands are missing the stop is repeated every loop period (lockstep: every deadline).
    stage.stop_repeat = lockstep ? app.input_deadline()
                                 : std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(app.loop_period()));
    stage.missed = [&] {
      // From the last command's header: every wrench of this writer derives from the speed
      // commands, so its sequences never go back (a stop from the newest state, followed by a
      // lagging command's wrench, made the allocator reject that one as "from the past").
      publish_stop(command_in.latest().header(), mw::wall_time_ns(), command_in.trace_code(),
                   "hov/speed_command missed its deadline");
      return true;
    };
    stage.answer_from_cache = publish;
    stage.step = [&](const msg::SpeedCommand& command) {
      const std::uint64_t k = command.header().source_sequence();
      if (mw::is_stop(command.header())) {  // a stop from upstream: passed on, nothing stepped
        publish_stop(command.header(), mw::wall_time_ns(), msg::TRACE_NONE, "the kinematics controller stopped the chain");
        return mw::Answer::cached;
      }
      const auto join_until = std::chrono::steady_clock::now() + app.step_wait();
      const bool have_state = state_in.wait_for_sequence(k, join_until);
      // Step 0 has no allocation before it; afterwards the status of step k-1 (or later).
      const bool have_allocation = k == 0 || allocation_in.wait_for_sequence(k - 1, join_until);
      const mw::StepStart start;
      const char* state_stale = lockstep && !(have_state && have_allocation)
                                    ? "no state or allocation status for the command within lockstep_timeout"
                                    : state_in.stale(state_in.latest().header(), freshness);
      const char* command_stale = state_stale == nullptr ? command_in.stale(state_in.latest().header(), freshness) : nullptr;
      if (state_stale != nullptr || command_stale != nullptr) {
        const bool state_at_fault = state_stale != nullptr;
        status.stale(state_at_fault ? state_in.topic() : command_in.topic(), state_at_fault ? state_stale : command_stale);
        publish_stop(command.header(), start.wall_ns,
                     state_at_fault ? state_in.trace_code() : command_in.trace_code(),
                     state_at_fault ? "hov/state stale: stop wrench" : "hov/speed_command stale: stop wrench");
        return mw::Answer::cached;
      }
      // The vehicle applied a safety zero over the last period (a stage downstream lost or
      // frozen, or our own stop): nothing the controller commanded acted, so it learns nothing from
      // this step (integral and adaptation frozen) and resumes once thrust is applied again.
      const bool thrust_withheld = mw::thrust_withheld(state_in.latest());
      if (!running || command.header().source_incarnation() != incarnation || thrust_withheld) {
        controller.resume();
        running = !thrust_withheld;
        incarnation = command.header().source_incarnation();
      }
      // Anti-windup from the allocation of step k-1 (none at step 0); every axis frozen while thrust
      // is withheld.
      const bool have_saturation = k > 0 && allocation_in.have();
      const BodySpeed speed = mw::to_eigen(command.speed()), rate = mw::to_eigen(command.acceleration()),
                      nu_r = mw::to_eigen(state_in.latest().speed_through_water());
      auto step_controller = [&]() -> const dyn::DynamicsOutput& {
        if (!scenario.dynamics.anti_windup_per_axis) {
          const bool saturated = have_saturation && alloc::is_saturated(allocation_in.latest().unallocated());
          return controller.step(speed, rate, nu_r, saturated || thrust_withheld);
        }
        std::array<bool, 4> saturated{};
        if (have_saturation) saturated = dyn::saturated_axes(allocation_in.latest().unallocated());
        for (bool& axis : saturated) axis = axis || thrust_withheld;
        return controller.step(speed, rate, nu_r, saturated);
      };
      const dyn::DynamicsOutput& output = step_controller();
      status.step_time(start.elapsed());
      if (allocation_in.have()) {
        mw::trace_header(wrench.header(), command.header(), start.wall_ns, command_in, state_in, allocation_in);
      } else {
        mw::trace_header(wrench.header(), command.header(), start.wall_ns, command_in, state_in);
      }
      mw::to_array(output.wrench, wrench.tau());
      mw::to_array(output.sliding, wrench.sliding());
      publish();
      status.set_source(command.header());
      status.active();
      return mw::Answer::cached;
    };
    mw::run_triggered(app, status, command_in, stage);
  });
}
