#pragma once
// An in-process run written as the distributed stack's MCAP recording: the same channels, schemas
// and samples (vehicle id 1, header.source_sequence = step, source_time = simulation time). Log
// and publish times are the simulation time in ns (there is no wall clock in a lockstep run).
#include <memory>
#include <string>

#include "middleware/convert.hpp"
#include "middleware/mcap_topic.hpp"
#include "sim/closed_loop.hpp"

namespace hov::sim {

class McapRun {
 public:
  McapRun(const std::string& path, int num_thrusters)
      : writer_(path),
        state_(writer_, "hov/state"),
        reference_(writer_, "hov/reference"),
        estimate_(writer_, "hov/current_estimate"),
        speed_(writer_, "hov/speed_command"),
        wrench_(writer_, "hov/wrench"),
        command_(writer_, "hov/thruster_command"),
        allocation_(writer_, "hov/allocation_status"),
        n_(num_thrusters) {}

  void write(const StepRecord& r, const ClosedLoop& loop) {
    msg::MessageHeader h;
    h.source_sequence(r.sequence);
    h.source_time(r.time);
    const auto t = static_cast<std::uint64_t>(std::llround(r.time * 1e9));
    h.publish_time_ns(static_cast<long long>(t));

    msg::VehicleState s;
    s.vehicle_id(1);
    s.header(h);
    mw::to_array(r.pose, s.pose());
    mw::to_array(r.speed_over_ground, s.speed_over_ground());
    mw::to_array(r.speed_through_water, s.speed_through_water());
    mw::to_vector(previous_thrust_.size() ? previous_thrust_ : ThrusterVector::Zero(n_), s.thrust_applied());
    mw::to_array(r.current, s.true_current());
    mw::to_vector(r.efficiency, s.true_efficiency());
    state_.write(s, t, t);
    previous_thrust_ = r.thrust;

    msg::Reference ref;
    ref.vehicle_id(1);
    ref.header(h);
    ref.step_period(loop.scenario().control_period);
    mw::to_message(loop.preview(), ref);
    reference_.write(ref, t, t);

    msg::CurrentEstimate e;
    e.vehicle_id(1);
    e.header(h);
    mw::to_array(r.current_estimate, e.current());
    e.kp(loop.observer().kp_now());
    e.ki(loop.observer().ki_now());
    estimate_.write(e, t, t);

    msg::SpeedCommand c;
    c.vehicle_id(1);
    c.header(h);
    mw::to_array(r.speed_command, c.speed());
    mw::to_array(r.reference_speed, c.reference_speed());
    c.cost(r.mpc_cost);
    c.iterations(r.kinematics_iterations);
    c.solver_ok(r.kinematics_solver_ok);
    c.solve_time(r.kinematics_seconds);
    speed_.write(c, t, t);

    msg::Wrench w;
    w.vehicle_id(1);
    w.header(h);
    mw::to_array(r.wrench, w.tau());
    mw::to_array(r.sliding, w.sliding());
    wrench_.write(w, t, t);

    msg::AllocationStatus a;
    a.vehicle_id(1);
    a.header(h);
    mw::to_array(r.achieved, a.achieved());
    mw::to_array(r.unallocated, a.unallocated());
    a.thrust_inf_norm(r.thrust_inf_norm);
    a.pinv_inf_norm(r.pinv_inf_norm);
    a.delivered_fraction(r.delivered_fraction);
    a.reallocated(r.reallocated);
    a.method(r.allocation_method);
    mw::to_vector(loop.reported_efficiency(), a.handled_efficiency());
    a.solve_time(r.allocation_seconds);
    a.solver_fallbacks(r.allocator_fallbacks);
    allocation_.write(a, t, t);

    msg::ThrusterCommand cmd;
    cmd.vehicle_id(1);
    cmd.header(h);
    mw::to_vector(r.thrust, cmd.thrust());
    command_.write(cmd, t, t);
  }
  void close() { writer_.close(); }

 private:
  record::McapWriter writer_;
  mw::McapTopic<msg::VehicleStatePubSubType> state_;
  mw::McapTopic<msg::ReferencePubSubType> reference_;
  mw::McapTopic<msg::CurrentEstimatePubSubType> estimate_;
  mw::McapTopic<msg::SpeedCommandPubSubType> speed_;
  mw::McapTopic<msg::WrenchPubSubType> wrench_;
  mw::McapTopic<msg::ThrusterCommandPubSubType> command_;
  mw::McapTopic<msg::AllocationStatusPubSubType> allocation_;
  int n_;
  ThrusterVector previous_thrust_;
};

}  // namespace hov::sim
