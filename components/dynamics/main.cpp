// hov_dynamics: the adaptive dynamics controller (Slotine-Li form of eq. 28-31) as a process.
//
// Topics (QoS profiles of deploy/qos/hov_profiles.xml; deadline = deadline_periods x control period):
//   reads   hov/speed_command     SpeedCommand     v_c through the water (m/s, rad/s)       control_reader
//   reads   hov/state             VehicleState     nu_r (m/s, rad/s)                        control_reader
//   reads   hov/allocation_status AllocationStatus unallocated wrench of step k-1           control_reader
//   writes  hov/wrench            Wrench           tau = [X Y Z N] (N, N m), sliding s      control_writer, one per command
//   writes  hov/component_status  ComponentStatus  counters, step times                     status_writer, every status_period
// Rate: driven by hov/speed_command. For command k the node joins state k and the allocation status
// of step k-1 (its unallocated wrench freezes the integral and the adaptation: anti-windup);
// lockstep waits up to lockstep_timeout for them, real time up to join_periods x T, then uses the
// latest.
// Safety: bad samples are dropped and counted. No speed command within the deadline: a missed
// deadline and the output is zeroed, i.e. no wrench is published, so the allocator's wrench
// deadline passes and it commands zero thrust. The adaptive estimate is kept (not reset).
#include "allocation/allocator.hpp"
#include "dynamics/adaptive_controller.hpp"
#include "middleware/convert.hpp"
#include "middleware/node_app.hpp"

int main(int argc, char** argv) {
  using namespace hov;
  mw::NodeApp app("dynamics",
                  "Adaptive dynamics controller node: hov/speed_command + hov/state + hov/allocation_status -> hov/wrench.");
  if (const int rc = app.init(argc, argv); rc >= 0) return rc;
  return app.run([&](mw::Participant& participant, mw::NodeStatus& status) {
    const sim::Scenario& scenario = app.scenario();
    vehicle::HydrodynamicModel nominal_model;
    nominal_model.configure(scenario.nominal_vehicle());
    dyn::AdaptiveDynamicsController controller;
    controller.configure(scenario.dynamics, nominal_model, scenario.control_period);

    mw::Input<msg::SpeedCommandPubSubType> command_in(app, participant, status, "hov/speed_command");
    mw::Input<msg::VehicleStatePubSubType> state_in(app, participant, status, "hov/state");
    mw::Input<msg::AllocationStatusPubSubType> allocation_in(app, participant, status, "hov/allocation_status");
    mw::Writer<msg::WrenchPubSubType> wrench_out(participant, "hov/wrench", "control_writer", app.deadline());
    msg::Wrench wrench;
    wrench.vehicle_id(app.vehicle_id());
    const auto deadline = app.input_deadline();
    const bool lockstep = app.mode() == mw::RunMode::lockstep;
    mw::RepeatGuard repeat;
    while (!mw::stop_requested()) {
      mw::report_inputs(status, command_in, state_in, allocation_in);
      status.publish_if_due();
      if (!command_in.wait_new(std::chrono::steady_clock::now() + deadline)) {
        if (command_in.have()) status.input_missing("hov/speed_command missed its deadline: no wrench (zero thrust downstream)");  // not before the stack has started
        continue;
      }
      const msg::SpeedCommand& command = command_in.latest();
      const std::uint64_t k = command.header().source_sequence();
      if (repeat.repeated(k)) {
        wrench_out.write(wrench);  // a repeated speed command k (lockstep): answer from cache
        status.sample_out();
        continue;
      }
      const auto join_until = std::chrono::steady_clock::now() + app.step_wait();
      const bool have_state = state_in.wait_for_sequence(k, join_until);
      // Step 0 has no allocation before it; afterwards the status of step k-1 (or later).
      const bool have_allocation = k == 0 || allocation_in.wait_for_sequence(k - 1, join_until);
      if ((lockstep && !(have_state && have_allocation)) || !state_in.have()) {
        status.input_missing(!have_state ? "no hov/state for the speed command: no wrench"
                                         : "no hov/allocation_status of the previous step: no wrench");
        continue;
      }
      bool saturated = false;
      if (k > 0 && allocation_in.have()) {
        for (double u : allocation_in.latest().unallocated()) saturated = saturated || std::abs(u) > alloc::kSaturationTolerance;
      }
      const mw::StepStart start;
      const dyn::DynamicsOutput& output = controller.step(
          mw::to_eigen(command.speed()), mw::to_eigen(state_in.latest().speed_through_water()), saturated);
      status.step_time(start.elapsed());
      if (allocation_in.have()) {
        mw::trace_header(wrench.header(), command.header(), start.wall_ns, command_in, state_in, allocation_in);
      } else {
        mw::trace_header(wrench.header(), command.header(), start.wall_ns, command_in, state_in);
      }
      mw::to_array(output.wrench, wrench.wrench());
      mw::to_array(output.sliding, wrench.sliding());
      wrench_out.write(wrench);
      status.sample_out();
      repeat.done(k);
      status.set_source(command.header());
      status.input_back();
    }
  });
}
