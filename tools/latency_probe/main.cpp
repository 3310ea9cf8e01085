// hov_latency_probe: the latency tool's recorder of the trace (tools/latency, common/trace). It is a
// component of the measured stack (like the monitor, whose place it takes) and writes, when the
// vehicle's final status has come or on SIGINT/SIGTERM, every traced header it received.
//
// Topics (QoS profiles of deploy/qos/hov_profiles.xml):
//   reads  hov/state, hov/reference, hov/current_estimate,   monitor_reader (reliable, depth 1000)  every sample
//          hov/speed_command, hov/wrench, hov/thruster_command
//   reads  hov/component_status                              status_reader                         the last one of each component
//   writes hov/component_status                              status_writer                         "ready" once every reader matched
// Output: --output FILE, one TraceRecord per message (common/trace/latency_trace.hpp csv_header());
// --components FILE, the last ComponentStatus of every component published before the last state,
// and the vehicle's final one (counters, deadline misses, overruns, step times: once the vehicle
// stops, the others miss their deadlines, which is not part of the run).
// --duration must be the vehicle's: the record buffer is sized from it.
// Hot path: the listener only notifies; the loop takes each sample into a reused sample and appends a
// TraceRecord to a vector sized at start for the whole run (no allocation while it lasts; records
// past that size are counted and reported as dropped).
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <type_traits>

#include "middleware/node_app.hpp"
#include "middleware/startup_barrier.hpp"
#include "trace/latency_trace.hpp"

namespace {

using namespace hov;

trace::Stamp to_stamp(const msg::InputStamp& s) {
  return {static_cast<trace::Topic>(s.topic()), s.source_sequence(), s.publish_time_ns(), s.received_ns()};
}

/// One traced topic: a queue reader and the sample it takes into.
template <class PubSubType>
class TracedTopic {
 public:
  TracedTopic(mw::NodeApp& app, mw::Participant& participant, mw::Wakeup& wakeup, const mw::TopicSpec<PubSubType>& topic)
      : reader_(participant, topic, mw::queue(topic.monitor_profile)), topic_(static_cast<trace::Topic>(topic.trace_code)) {
    reader_.accept_only_vehicle(app.vehicle_id());
    reader_.set_wakeup(&wakeup);
  }
  /// Appends every sample received since the last call; counts those that do not fit. Returns the
  /// latest publish time seen (ns).
  std::int64_t drain(std::vector<trace::TraceRecord>& records, std::uint64_t& dropped) {
    while (reader_.take_next(sample_)) {
      if (records.size() == records.capacity()) {
        ++dropped;
        continue;
      }
      const msg::MessageHeader& h = sample_.header();
      trace::TraceRecord& r = records.emplace_back();
      r.topic = topic_;
      r.sequence = h.source_sequence();
      r.publish_ns = h.publish_time_ns();
      r.step_start_ns = h.step_start_ns();
      for (std::size_t i = 0; i < r.inputs.size(); ++i) r.inputs[i] = to_stamp(h.inputs()[i]);
      latest_publish_ = std::max(latest_publish_, r.publish_ns);
    }
    return latest_publish_;
  }
  bool matched() const { return reader_.matched() > 0; }
  std::uint64_t received() const { return reader_.received(); }

 private:
  mw::Reader<PubSubType> reader_;
  trace::Topic topic_;
  typename PubSubType::type sample_{};
  std::int64_t latest_publish_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  mw::NodeApp app("latency_probe",
                  "Latency probe: records the latency trace of every control message of a run (for hov_latency).");
  std::string output_path, components_path;
  double drain_seconds = 1.0;
  bool state_only = false;
  app.cli().add_option("--output", output_path, "Trace file to write (CSV, one record per message)")->required();
  app.cli().add_option("--components", components_path, "Write the last ComponentStatus of every component here (CSV)");
  app.cli()
      .add_option("--drain", drain_seconds, "After the vehicle's final status, keep recording this long (s)")
      ->check(CLI::Range(0.0, 60.0));
  app.cli().add_flag("--state-only", state_only,
                     "Read hov/state only: the end-to-end latency and the vehicle's figures, with one reader's load");
  if (const int rc = app.init(argc, argv); rc >= 0) return rc;
  int exit_code = 0;
  const int rc = app.run([&](mw::Participant& participant, mw::NodeStatus& status) {
    std::ofstream out(output_path);
    if (!out) throw std::runtime_error("cannot write " + output_path);
    mw::Wakeup wakeup;
    TracedTopic states(app, participant, wakeup, mw::topic::state);
    // --state-only: the end-to-end latency (state k + 1 carries command k) at the cost of one reader.
    auto traced = [&](const auto& topic) {
      using PubSub = typename std::decay_t<decltype(topic)>::PubSubType;
      return state_only ? nullptr : std::make_unique<TracedTopic<PubSub>>(app, participant, wakeup, topic);
    };
    auto references = traced(mw::topic::reference);
    auto estimates = traced(mw::topic::current_estimate);
    auto speeds = traced(mw::topic::speed_command);
    auto wrenches = traced(mw::topic::wrench);
    auto commands = traced(mw::topic::thruster_command);
    mw::Reader component_status(participant, mw::topic::component_status, mw::queue());
    component_status.accept_only_vehicle(app.vehicle_id());
    component_status.set_wakeup(&wakeup);

    std::vector<trace::TraceRecord> records;
    records.reserve(static_cast<std::size_t>(app.scenario().total_steps() + 100) * 8);
    std::vector<msg::ComponentStatus> statuses;
    statuses.reserve(16384);
    std::int64_t last_state_ns = 0;
    msg::ComponentStatus component;
    std::optional<std::chrono::steady_clock::time_point> vehicle_done;
    std::uint64_t dropped = 0, seen = wakeup.generation();
    // Every step's six messages, plus the repetitions and zero commands of a disturbed run.
    bool announced_ready = false;
    mw::ReadySettle ready_settle(std::chrono::seconds(1));  // the writers' side of the match
    auto drain = [&](auto& topic) {
      if (topic) topic->drain(records, dropped);
    };
    auto matched = [](const auto& topic) { return !topic || topic->matched(); };
    while (!mw::stop_requested() && !(vehicle_done && std::chrono::steady_clock::now() >
                                                          *vehicle_done + std::chrono::duration<double>(drain_seconds))) {
      last_state_ns = states.drain(records, dropped);
      drain(references);
      drain(estimates);
      drain(speeds);
      drain(wrenches);
      drain(commands);
      while (component_status.take_next(component)) {
        statuses.push_back(component);  // about one a second per component
        if (component.component_name() == "vehicle" && component.lifecycle_state() == msg::LIFECYCLE_FINALIZED && !vehicle_done) {
          vehicle_done = std::chrono::steady_clock::now();
        }
      }
      if (!announced_ready && ready_settle.ready(states.matched() && matched(references) && matched(estimates) &&
                                                 matched(speeds) && matched(wrenches) && matched(commands))) {
        announced_ready = true;  // the vehicle waits for this before its first state
        status.ready();
      }
      status.publish_if_due();
      wakeup.wait_until(seen, std::chrono::steady_clock::now() + mw::kStopCheck);
    }
    out << trace::csv_header() << '\n';
    for (const trace::TraceRecord& r : records) out << trace::to_csv(r) << '\n';
    out.close();
    if (!out) throw std::runtime_error("cannot write " + output_path);
    spdlog::info("{} trace records written to {}{}", records.size(), output_path,
                 dropped ? " (" + std::to_string(dropped) + " did not fit and were dropped)" : "");
    // Each component's last status published before the last state (the vehicle's final one too):
    // once the vehicle has stopped, the others miss their deadlines, as they should, and that is not
    // part of the run.
    std::map<std::string, msg::ComponentStatus> last_status;
    for (const auto& c : statuses) {
      const bool vehicle_final = c.component_name() == "vehicle" && c.lifecycle_state() == msg::LIFECYCLE_FINALIZED;
      if (c.header().publish_time_ns() <= last_state_ns || vehicle_final) last_status[c.component_name().to_string()] = c;
    }
    if (!components_path.empty()) {
      std::ofstream c(components_path);
      c << "component,state,samples_in,samples_out,rejected,superseded,deadline_misses,overruns,step_time_mean_s,"
           "step_time_max_s,inputs_matched,inputs_data_sharing\n";
      for (const auto& [name, s] : last_status) {
        c << name << ',' << mw::to_string(s.lifecycle_state()) << ',' << s.samples_in() << ',' << s.samples_out() << ','
          << s.samples_rejected() << ',' << s.samples_superseded() << ',' << s.deadline_misses() << ',' << s.overruns()
          << ',' << s.step_time_mean() << ',' << s.step_time_max() << ',' << s.inputs_matched() << ','
          << s.inputs_data_sharing() << '\n';
      }
      if (!c) throw std::runtime_error("cannot write " + components_path);
    }
    if (!vehicle_done) {
      spdlog::warn("stopped before the vehicle's final status");
      exit_code = mw::stop_requested() ? 0 : 3;
    }
    if (dropped > 0) {
      spdlog::error("the trace is incomplete: {} records did not fit (was --duration the vehicle's?)", dropped);
      exit_code = 3;
    }
  });
  return rc != 0 ? rc : exit_code;
}
