#pragma once
// Every topic of the system, declared once: its name, its IDL type, the QoS profiles of its
// writers and readers (deploy/qos/hov_profiles.xml), its latency-trace code and who publishes it.
// Nodes name a topic by its constant (mw::topic::state); the recorder, the topic tool, the monitor
// and the latency trace walk the table (for_each_topic, with_topic). A new topic is one line here
// and one in for_each_topic (plus its IDL struct, and its rights in deploy/security/policy.yaml).
//
//   topic                  type              written by           writer / reader profile          trace code
//   hov/state              VehicleState      vehicle              control_writer / control_reader  TRACE_STATE
//   hov/reference          Reference         reference            control_writer / control_reader  TRACE_REFERENCE
//   hov/current_estimate   CurrentEstimate   observer             control_writer / control_reader  TRACE_CURRENT_ESTIMATE
//   hov/speed_command      SpeedCommand      kinematics           control_writer / control_reader  TRACE_SPEED_COMMAND
//   hov/wrench             Wrench            dynamics             control_writer / control_reader  TRACE_WRENCH
//   hov/thruster_command   ThrusterCommand   allocator, nmpc      control_writer / control_reader  TRACE_THRUSTER_COMMAND
//   hov/thruster_health    ThrusterHealth    vehicle, hov_fault,  health_writer / health_reader    -
//                                            fdi
//   hov/diagnosis          FaultDiagnosis    fdi                  control_writer / control_reader  -
//   hov/allocation_status  AllocationStatus  allocator, nmpc      control_writer / control_reader  TRACE_ALLOCATION_STATUS
//   hov/component_status   ComponentStatus   every component      status_writer / status_reader    -
// A tool that must see every sample (recorder, monitor, topic tool) reads the control topics with
// monitor_reader (reliable, deep history, no deadline) and the transient-local ones with their
// own reader profile, so it gets the current faults and statuses at once.
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

#include "hov_msgsPubSubTypes.h"

namespace hov::mw {

/// A topic of the fastddsgen type PubSub.
template <class PubSub>
struct TopicSpec {
  using PubSubType = PubSub;
  using Sample = typename PubSub::type;
  const char* name;
  const char* writer_profile;
  const char* reader_profile;   ///< what a stage subscribes with
  const char* monitor_profile;  ///< what a tool that must see every sample subscribes with
  std::uint32_t trace_code;     ///< msg::TRACE_*; TRACE_NONE outside the latency trace
  const char* publishers;       ///< the components that write it
  /// Written only by a component that not every stack runs (the fault detector): a reader of
  /// every topic (the recorder) does not wait for its writer before saying it is ready.
  bool optional = false;
};

namespace topic {
// clang-format off
inline constexpr TopicSpec<msg::VehicleStatePubSubType> state{
    "hov/state", "control_writer", "control_reader", "monitor_reader", msg::TRACE_STATE, "vehicle"};
inline constexpr TopicSpec<msg::ReferencePubSubType> reference{
    "hov/reference", "control_writer", "control_reader", "monitor_reader", msg::TRACE_REFERENCE, "reference"};
inline constexpr TopicSpec<msg::CurrentEstimatePubSubType> current_estimate{
    "hov/current_estimate", "control_writer", "control_reader", "monitor_reader", msg::TRACE_CURRENT_ESTIMATE, "observer"};
inline constexpr TopicSpec<msg::SpeedCommandPubSubType> speed_command{
    "hov/speed_command", "control_writer", "control_reader", "monitor_reader", msg::TRACE_SPEED_COMMAND, "kinematics"};
inline constexpr TopicSpec<msg::WrenchPubSubType> wrench{
    "hov/wrench", "control_writer", "control_reader", "monitor_reader", msg::TRACE_WRENCH, "dynamics"};
inline constexpr TopicSpec<msg::ThrusterCommandPubSubType> thruster_command{
    "hov/thruster_command", "control_writer", "control_reader", "monitor_reader", msg::TRACE_THRUSTER_COMMAND, "allocator, nmpc"};
inline constexpr TopicSpec<msg::AllocationStatusPubSubType> allocation_status{
    "hov/allocation_status", "control_writer", "control_reader", "monitor_reader", msg::TRACE_ALLOCATION_STATUS, "allocator, nmpc"};
inline constexpr TopicSpec<msg::ThrusterHealthPubSubType> thruster_health{
    "hov/thruster_health", "health_writer", "health_reader", "health_reader", msg::TRACE_NONE, "vehicle, hov_fault, fdi"};
inline constexpr TopicSpec<msg::FaultDiagnosisPubSubType> diagnosis{
    "hov/diagnosis", "control_writer", "control_reader", "monitor_reader", msg::TRACE_NONE, "fdi", true};
inline constexpr TopicSpec<msg::ComponentStatusPubSubType> component_status{
    "hov/component_status", "status_writer", "status_reader", "status_reader", msg::TRACE_NONE, "every component"};
// clang-format on
}  // namespace topic

/// Calls f(spec) for every topic, in the order of the table above.
template <class F>
void for_each_topic(F&& f) {
  f(topic::state);
  f(topic::reference);
  f(topic::current_estimate);
  f(topic::speed_command);
  f(topic::wrench);
  f(topic::thruster_command);
  f(topic::thruster_health);
  f(topic::diagnosis);
  f(topic::allocation_status);
  f(topic::component_status);
}

/// Calls f(spec) for the topic named `name`; false when there is none.
template <class F>
bool with_topic(std::string_view name, F&& f) {
  bool found = false;
  for_each_topic([&](const auto& spec) {
    if (!found && name == spec.name) {
      found = true;
      f(spec);
    }
  });
  return found;
}

/// Every topic's name, ", "-separated (for --help and errors).
inline std::string topic_names() {
  std::string names;
  for_each_topic([&](const auto& spec) { names += (names.empty() ? "" : ", ") + std::string(spec.name); });
  return names;
}

/// The TRACE_* code of a topic (TRACE_NONE for a topic outside the latency trace or unknown).
inline std::uint32_t trace_topic_code(std::string_view name) {
  std::uint32_t code = msg::TRACE_NONE;
  with_topic(name, [&](const auto& spec) { code = spec.trace_code; });
  return code;
}

}  // namespace hov::mw
