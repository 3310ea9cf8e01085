#include "mcap_series.hpp"

#include <map>

#include "hov_msgsPubSubTypes.h"
#include "middleware/mcap_topic.hpp"
#include "middleware/step_samples.hpp"
#include "middleware/validation.hpp"
#include "record/mcap_reader.hpp"
#include "sim/csv_writer.hpp"

namespace hov::report {

namespace {

/// Decodes and checks one sample into its step: the first real sample of each step counts
/// (repeats, safety stops and samples out of range, as the monitor would refuse them, do not).
template <class PubSub, class Field>
void take(const record::McapMessage& m, std::map<std::uint64_t, mw::StepSamples>& steps, Field field,
          int& refused) {
  typename PubSub::type sample;
  std::string error;
  if (mw::decode_sample<PubSub>(m.data, m.size, sample, error) != nullptr ||
      mw::check_sample(sample, mw::NodeLimits{}) != nullptr) {
    ++refused;
    return;
  }
  if (sample.header().stop().stage() != 0) return;
  auto& slot = steps[sample.header().source_sequence()].*field;
  if (!slot) slot = sample;
}

}  // namespace

study::Series read_mcap_series(const std::filesystem::path& path, const std::string& label, int* refused_out) {
  record::McapReader reader(path.string());
  std::map<std::uint64_t, mw::StepSamples> steps;
  int refused = 0;
  reader.read([&](const record::McapMessage& m) {
    const auto channel = reader.channels().find(m.channel_id);
    if (channel == reader.channels().end()) return;
    const std::string& topic = channel->second.topic;
    using S = mw::StepSamples;
    if (topic == "hov/state") take<msg::VehicleStatePubSubType>(m, steps, &S::state, refused);
    if (topic == "hov/reference") take<msg::ReferencePubSubType>(m, steps, &S::reference, refused);
    if (topic == "hov/current_estimate") take<msg::CurrentEstimatePubSubType>(m, steps, &S::estimate, refused);
    if (topic == "hov/speed_command") take<msg::SpeedCommandPubSubType>(m, steps, &S::speed, refused);
    if (topic == "hov/wrench") take<msg::WrenchPubSubType>(m, steps, &S::wrench, refused);
    if (topic == "hov/thruster_command") take<msg::ThrusterCommandPubSubType>(m, steps, &S::command, refused);
    if (topic == "hov/allocation_status") take<msg::AllocationStatusPubSubType>(m, steps, &S::allocation, refused);
  });
  if (refused_out) *refused_out = refused;

  int thrusters = 0;
  for (const auto& [k, step] : steps) {
    if (step.state) thrusters = std::max(thrusters, static_cast<int>(step.state->true_efficiency().size()));
  }
  study::Series series;
  series.label = label;
  series.source = path;
  series.truncated = reader.truncated();
  for (const std::string& name : sim::step_columns(thrusters)) series.add_column(name);
  std::vector<double> row;
  for (const auto& [k, step] : steps) {
    if (!step.has_state_and_reference()) continue;
    sim::step_values(step.to_record(), thrusters, row);
    series.append_row(row);
  }
  return series;
}

}  // namespace hov::report
