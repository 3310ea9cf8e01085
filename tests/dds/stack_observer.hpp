#pragma once
// A test's view of a running stack: the vehicle's states, the references (for the position error of
// each state), the allocation statuses and every component's latest ComponentStatus.
#include <array>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "hov_msgsPubSubTypes.h"
#include "middleware/dds.hpp"
#include "stack_support.hpp"

namespace hov::test {

struct Observed {
  std::uint64_t sequence = 0;
  std::uint64_t incarnation = 0;
  std::int64_t publish_time_ns = 0;
  std::int64_t received_ns = 0;  // wall clock when the test drained it
  bool zero_thrust = false;
  bool timed_out = false;
  std::uint32_t stop_stage = 0, stop_input = 0;  // hov/state.thrust_stop
  std::vector<double> thrust;
  double position_error = -1.0;  // against the reference of the same sequence, when it arrived
};

/// Collects the vehicle's states, the references and the component statuses of one run.
class StackObserver {
  static mw::ParticipantOptions on_domain(int domain) {
    mw::ParticipantOptions options;
    options.domain = domain;
    return options;
  }

 public:
  explicit StackObserver(int domain) : StackObserver(on_domain(domain)) {}
  /// On another network than the local default (a test host's bridge, a discovery server).
  explicit StackObserver(const mw::ParticipantOptions& network)
      : participant_(network),
        states_(participant_, "hov/state", hov::mw::queue("monitor_reader")),
        references_(participant_, "hov/reference", hov::mw::queue("monitor_reader")),
        statuses_(participant_, "hov/component_status", hov::mw::queue("status_reader")),
        allocations_(participant_, "hov/allocation_status", hov::mw::queue("monitor_reader")),
        wrenches_(participant_, "hov/wrench", hov::mw::queue("monitor_reader")),
        commands_(participant_, "hov/thruster_command", hov::mw::queue("monitor_reader")) {}

  void drain() {
    msg::VehicleState state;
    while (states_.take_next(state)) {
      if (state.vehicle_id() != vehicle_id_) continue;  // another vehicle on the domain (a test's flood)
      Observed& o = observed_[state.header().source_sequence()];
      o.sequence = state.header().source_sequence();
      o.incarnation = state.header().source_incarnation();
      o.publish_time_ns = state.header().publish_time_ns();
      o.received_ns = mw::wall_time_ns();
      o.timed_out = state.thrust_timed_out();
      o.stop_stage = state.thrust_stop().stage();
      o.stop_input = state.thrust_stop().input();
      o.thrust = state.thrust_applied();
      o.zero_thrust = true;
      for (double t : state.thrust_applied()) o.zero_thrust = o.zero_thrust && t == 0.0;
      o.position_error = -1.0;
      poses_[o.sequence] = state.pose();
      timeline_.push_back(o);
      timeline_poses_[{o.incarnation, o.sequence}] = {timeline_.size() - 1, state.pose()};
      join(o.sequence);
      join_timeline(o.incarnation, o.sequence);
    }
    msg::Reference reference;
    while (references_.take_next(reference)) {
      if (reference.points().empty()) continue;
      reference_poses_[reference.header().source_sequence()] = reference.points()[0].pose();
      timeline_references_[{reference.header().source_incarnation(), reference.header().source_sequence()}] =
          reference.points()[0].pose();
      join(reference.header().source_sequence());
      join_timeline(reference.header().source_incarnation(), reference.header().source_sequence());
    }
    msg::ComponentStatus status;
    while (statuses_.take_next(status)) last_status_[status.component_name().to_string()] = status;
    msg::AllocationStatus allocation;
    while (allocations_.take_next(allocation)) allocation_log_.push_back(allocation);
    msg::Wrench wrench;
    while (wrenches_.take_next(wrench)) wrenches_by_sequence_[wrench.header().source_sequence()] = wrench;
    msg::ThrusterCommand command;
    while (commands_.take_next(command)) commands_by_sequence_[command.header().source_sequence()] = command;
  }
  /// Every AllocationStatus in arrival order (per-wrench ones and fault acknowledgements).
  const std::vector<msg::AllocationStatus>& allocations() const { return allocation_log_; }
  const std::map<std::uint64_t, msg::Wrench>& wrenches() const { return wrenches_by_sequence_; }
  /// The last thruster command per sequence (a zero-thrust one after a missed deadline repeats the last sequence).
  const std::map<std::uint64_t, msg::ThrusterCommand>& commands() const { return commands_by_sequence_; }
  std::uint64_t latest_sequence() const { return observed_.empty() ? 0 : observed_.rbegin()->first; }
  /// Drains until a state with sequence >= k arrived (true) or `timeout` passed (false).
  bool wait_for_state(std::uint64_t k, std::chrono::seconds timeout) {
    return eventually(
        [&] {
          drain();
          return latest_sequence() >= k;
        },
        timeout);
  }
  const std::map<std::uint64_t, Observed>& observed() const { return observed_; }
  /// Every state in arrival order, across restarts of the vehicle (incarnations), with the position
  /// error against the reference of the same incarnation and sequence.
  const std::vector<Observed>& timeline() const { return timeline_; }
  const std::map<std::string, msg::ComponentStatus>& statuses() const { return last_status_; }

 private:
  void join(std::uint64_t k) {
    auto p = poses_.find(k);
    auto r = reference_poses_.find(k);
    if (p == poses_.end() || r == reference_poses_.end()) return;
    double sq = 0.0;
    for (int i = 0; i < 3; ++i) sq += (p->second[i] - r->second[i]) * (p->second[i] - r->second[i]);
    observed_[k].position_error = std::sqrt(sq);
  }

  void join_timeline(std::uint64_t incarnation, std::uint64_t k) {
    auto p = timeline_poses_.find({incarnation, k});
    auto r = timeline_references_.find({incarnation, k});
    if (p == timeline_poses_.end() || r == timeline_references_.end()) return;
    double sq = 0.0;
    for (int i = 0; i < 3; ++i) sq += (p->second.second[i] - r->second[i]) * (p->second.second[i] - r->second[i]);
    timeline_[p->second.first].position_error = std::sqrt(sq);
  }

  unsigned vehicle_id_ = 1;  // the stacks of the tests run vehicle 1
  mw::Participant participant_;
  mw::Reader<msg::VehicleStatePubSubType> states_;
  mw::Reader<msg::ReferencePubSubType> references_;
  mw::Reader<msg::ComponentStatusPubSubType> statuses_;
  mw::Reader<msg::AllocationStatusPubSubType> allocations_;
  mw::Reader<msg::WrenchPubSubType> wrenches_;
  mw::Reader<msg::ThrusterCommandPubSubType> commands_;
  std::vector<msg::AllocationStatus> allocation_log_;
  std::map<std::uint64_t, msg::Wrench> wrenches_by_sequence_;
  std::map<std::uint64_t, msg::ThrusterCommand> commands_by_sequence_;
  std::map<std::uint64_t, Observed> observed_;
  std::map<std::uint64_t, std::array<double, 4>> poses_, reference_poses_;
  std::map<std::string, msg::ComponentStatus> last_status_;
  std::vector<Observed> timeline_;
  std::map<std::pair<std::uint64_t, std::uint64_t>, std::pair<std::size_t, std::array<double, 4>>> timeline_poses_;
  std::map<std::pair<std::uint64_t, std::uint64_t>, std::array<double, 4>> timeline_references_;
};

}  // namespace hov::test
