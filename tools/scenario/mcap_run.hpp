#pragma once
// An in-process run written as the distributed stack's MCAP recording: the same channels, schemas
// and samples (vehicle id 1, header.source_sequence = step, source_time = simulation time). Log
// and publish times are the simulation time in ns (there is no wall clock in a lockstep run).
#include <memory>
#include <string>

#include "middleware/convert.hpp"
#include "middleware/mcap_topic.hpp"
#include "middleware/step_samples.hpp"
#include "middleware/topics.hpp"
#include "sim/closed_loop.hpp"

namespace hov::sim {

class McapRun {
 public:
  McapRun(const std::string& path, int num_thrusters)
      : writer_(path),
        state_(writer_, mw::topic::state.name),
        reference_(writer_, mw::topic::reference.name),
        estimate_(writer_, mw::topic::current_estimate.name),
        speed_(writer_, mw::topic::speed_command.name),
        wrench_(writer_, mw::topic::wrench.name),
        command_(writer_, mw::topic::thruster_command.name),
        allocation_(writer_, mw::topic::allocation_status.name),
        n_(num_thrusters) {}

  void write(const StepRecord& r, const ClosedLoop& loop) {
    mw::StepSamples::RecordContext context;
    context.control_period = loop.scenario().control_period;
    context.preview_spacing = loop.scenario().preview_spacing();
    context.preview = &loop.preview();
    context.kp = loop.observer().kp_now();
    context.ki = loop.observer().ki_now();
    context.handled_efficiency = loop.handled_efficiency();
    context.reported_efficiency = loop.reported_efficiency();
    context.thrust_applied = previous_thrust_.size() ? previous_thrust_ : ThrusterVector::Zero(n_);
    const mw::StepSamples samples = mw::StepSamples::from_record(r, context);
    previous_thrust_ = r.thrust;
    const auto t = static_cast<std::uint64_t>(samples.state->header().publish_time_ns());
    state_.write(*samples.state, t, t);
    reference_.write(*samples.reference, t, t);
    estimate_.write(*samples.estimate, t, t);
    speed_.write(*samples.speed, t, t);
    wrench_.write(*samples.wrench, t, t);
    allocation_.write(*samples.allocation, t, t);
    command_.write(*samples.command, t, t);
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
