// Issue 6: the latency trace on the middleware's hot path, and the latency harness end to end.
// DDS domains 120, 121 and 122 (the harness's stack, its ping-pong baseline and ddsperf's) and 123.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <thread>

#include "alloc_counter.hpp"
#include "middleware/node_app.hpp"
#include "stack_support.hpp"
#include "trace/latency_trace.hpp"

namespace {

using namespace hov;
using Clock = std::chrono::steady_clock;

/// Stands in for an Input: the stamp of one received sample.
struct FakeInput {
  msg::InputStamp s;
  msg::InputStamp stamp() const { return s; }
};

bool wait_until(const std::function<bool()>& done, std::chrono::seconds timeout = std::chrono::seconds(10)) {
  const auto until = Clock::now() + timeout;
  while (!done() && Clock::now() < until) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  return done();
}

// One hop as a node does it: stamp the header, write, and take the sample from the mailbox on the
// other side (a swap, with the listener's receive time). After a warm-up the stamp and the take
// allocate nothing on the node's thread, and the sample and its trace arrive intact. (Before the
// IDL was generated without -typeobject, every generated constructor registered the type objects:
// 28 allocations per InputStamp, 112 per take.) Fast DDS's own write() is counted and printed.
TEST(LatencyHotPath, TraceWriteAndTakeDoNotAllocateAndKeepTheTrace) {
  mw::ParticipantOptions options;
  options.domain = 123;
  options.profile = "hov_participant_shm";
  mw::Participant participant(options);
  mw::Writer<msg::VehicleStatePubSubType> writer(participant, hov::mw::topic::state, 1.0);
  mw::Reader<msg::VehicleStatePubSubType> reader(participant, "hov/state", hov::mw::mailbox("control_reader", 1.0));
  ASSERT_TRUE(wait_until([&] { return writer.matched() > 0 && reader.matched() > 0; }));

  msg::VehicleState sent, got;
  sent.vehicle_id(1);
  sent.thrust_applied(std::vector<double>(8, 0.25));
  sent.true_efficiency(std::vector<double>(8, 1.0));
  msg::MessageHeader source;
  FakeInput command, health;
  command.s.topic(msg::TRACE_THRUSTER_COMMAND);
  health.s.topic(msg::TRACE_WRENCH);
  std::size_t allocations = 0, write_allocations = 0;
  for (int k = 0; k < 300; ++k) {
    const bool counting = k >= 100;  // the first samples size the buffers
    hov::test::AllocationScope scope;
    source.source_sequence(static_cast<std::uint64_t>(k));
    source.source_time(0.1 * k);
    command.s.source_sequence(static_cast<std::uint64_t>(k) + 1000);
    command.s.received_ns(k);
    const mw::StepStart start;
    mw::trace_header(sent.header(), source, start.wall_ns, command, health);
    sent.pose()[0] = k;
    const std::size_t before_write = scope.count();
    const bool written = writer.write(sent);
    const std::size_t in_write = scope.count() - before_write;
    std::int64_t received_ns = 0;
    const bool taken = reader.wait_take_until(got, Clock::now() + std::chrono::seconds(5), &received_ns);
    if (counting) {
      allocations += scope.count() - in_write;
      write_allocations += in_write;
    }
    ASSERT_TRUE(written);
    ASSERT_TRUE(taken) << k;

    ASSERT_EQ(got.header().source_sequence(), static_cast<std::uint64_t>(k));
    EXPECT_EQ(got.pose()[0], k);
    EXPECT_EQ(got.thrust_applied(), sent.thrust_applied());
    EXPECT_EQ(got.header().step_start_ns(), start.wall_ns);
    EXPECT_EQ(got.header().inputs()[0].topic(), msg::TRACE_THRUSTER_COMMAND);
    EXPECT_EQ(got.header().inputs()[0].source_sequence(), static_cast<std::uint64_t>(k) + 1000);
    EXPECT_EQ(got.header().inputs()[1].topic(), msg::TRACE_WRENCH);
    EXPECT_EQ(got.header().inputs()[2].topic(), msg::TRACE_NONE);
    // The listener's receive time lies between the write and the take.
    EXPECT_GE(received_ns, got.header().publish_time_ns());
    EXPECT_LE(received_ns, mw::wall_time_ns());
  }
  if (hov::test::counts_malloc()) {
    EXPECT_EQ(allocations, 0u) << "allocations on the node's thread over 200 stamps and takes";
    std::printf("Fast DDS DataWriter::write: %zu allocations over 200 writes\n", write_allocations);
  }
}

TEST(LatencyHotPath, TraceCodesOfTheControlTopics) {
  EXPECT_EQ(mw::trace_topic_code("hov/state"), msg::TRACE_STATE);
  EXPECT_EQ(mw::trace_topic_code("hov/allocation_status"), msg::TRACE_ALLOCATION_STATUS);
  EXPECT_EQ(mw::trace_topic_code("hov/component_status"), msg::TRACE_NONE);
  EXPECT_EQ(static_cast<std::uint32_t>(trace::topic_from_name("wrench")), msg::TRACE_WRENCH);
}

const trace::TraceRecord* find(const std::map<std::pair<trace::Topic, std::uint64_t>, const trace::TraceRecord*>& index,
                               trace::Topic topic, std::uint64_t k) {
  auto it = index.find({topic, k});
  return it == index.end() ? nullptr : it->second;
}

const trace::Stamp* input(const trace::TraceRecord& r, trace::Topic topic) {
  for (const auto& s : r.inputs) {
    if (s.topic == topic) return &s;
  }
  return nullptr;
}

// The harness on a short real-time run over UDP: it finishes, the trace of every step is causal
// (each stage receives after the upstream publication and publishes after it started), the files
// are written, and the counts in the summary are those of the run.
TEST(LatencyTool, ShortRunGivesACausalTraceAndTheReport) {
  const auto out = hov::test::temp_dir("latency_tool");
  // A scenario of 2 s (20 steps) run for 200 steps: the probe must size its buffer from the run
  // (it once used the scenario's duration and dropped what did not fit).
  std::string scenario = hov::test::read_file(std::string(HOV_SOURCE_DIR) + "/deploy/scenarios/f_qp_mpc_exact.yaml");
  const auto at = scenario.find("\nduration:");
  ASSERT_NE(at, std::string::npos);
  scenario.replace(at, scenario.find('\n', at + 1) - at, "\nduration: 2.0");
  for (auto p = scenario.find("../vehicles/"); p != std::string::npos; p = scenario.find("../vehicles/", p)) {
    scenario.replace(p, 3, std::string(HOV_SOURCE_DIR) + "/deploy/");
  }
  {
    std::ofstream file(out / "short.yaml");
    file << scenario;
  }
  const std::string command = std::string(HOV_BIN_DIR) + "/hov_latency --rate 50 --duration 3 --warmup 1 --transport udp"
                              " --baseline-duration 2 --domain 120 --scenario " + (out / "short.yaml").string() +
                              " --out " + out.string() + " > " + (out / "report.txt").string() + " 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << hov::test::read_file(out / "report.txt") << hov::test::read_file(out / "launch.log");

  const auto records = trace::read_trace_csv((out / "trace.csv").string());
  std::map<std::pair<trace::Topic, std::uint64_t>, const trace::TraceRecord*> index;
  for (const auto& r : records) index.emplace(std::make_pair(r.topic, r.sequence), &r);
  int complete = 0;
  const std::uint64_t steps = 200;  // (1 s warm-up + 3 s) x 50 Hz
  for (std::uint64_t k = 0; k + 1 < steps; ++k) {
    const auto* state = find(index, trace::Topic::state, k);
    const auto* reference = find(index, trace::Topic::reference, k);
    const auto* estimate = find(index, trace::Topic::current_estimate, k);
    const auto* speed = find(index, trace::Topic::speed_command, k);
    const auto* wrench = find(index, trace::Topic::wrench, k);
    const auto* command = find(index, trace::Topic::thruster_command, k);
    const auto* next_state = find(index, trace::Topic::state, k + 1);
    if (!state || !reference || !estimate || !speed || !wrench || !command || !next_state) continue;
    // State k + 1 carries the stamp of the command the vehicle integrated over period k; none when
    // no command was fresh at the period's end (zero thrust): a real-time miss, an incomplete step.
    const trace::Stamp* back = input(*next_state, trace::Topic::thruster_command);
    if (back == nullptr) continue;
    ++complete;
    // Each consumer: received >= the producer's publication, step start >= received, publish >= step start.
    auto check = [&](const trace::TraceRecord& consumer, trace::Topic from, const trace::TraceRecord& producer) {
      const trace::Stamp* s = input(consumer, from);
      ASSERT_NE(s, nullptr) << trace::topic_name(consumer.topic) << " " << k << " has no stamp of " << trace::topic_name(from);
      if (s->sequence != producer.sequence) return;  // real time may reuse an older input
      EXPECT_EQ(s->publish_ns, producer.publish_ns) << k;
      EXPECT_GE(s->received_ns, producer.publish_ns) << k;
      EXPECT_GE(consumer.step_start_ns, s->received_ns) << k;
      EXPECT_GE(consumer.publish_ns, consumer.step_start_ns) << k;
    };
    check(*reference, trace::Topic::state, *state);
    check(*estimate, trace::Topic::state, *state);
    check(*speed, trace::Topic::state, *state);
    check(*speed, trace::Topic::reference, *reference);
    check(*speed, trace::Topic::current_estimate, *estimate);
    check(*wrench, trace::Topic::speed_command, *speed);
    check(*wrench, trace::Topic::state, *state);
    check(*command, trace::Topic::wrench, *wrench);
    if (back->sequence == k) {
      EXPECT_EQ(back->publish_ns, command->publish_ns);
      EXPECT_GT(back->received_ns, state->publish_ns);
    }
  }
  // Real time on a shared machine may skip a step; nearly all are complete.
  std::printf("%d complete steps of 199\n", complete);
  HOV_EXPECT_REAL_TIME(complete >= 180);

  const std::string summary = hov::test::read_file(out / "summary.json");
  EXPECT_NE(summary.find("\"states\": 150"), std::string::npos) << summary;  // after the 50 warm-up steps
  for (const char* figure : {"\"end-to-end\"", "\"ping-pong one-way\"", "\"state -> kinematics\"", "\"reference -> kinematics\"",
                             "\"wrench -> allocator\"", "\"thruster_command -> vehicle\"", "\"compute\", \"name\": \"kinematics\"",
                             "\"jitter\", \"name\": \"vehicle\""}) {
    EXPECT_NE(summary.find(figure), std::string::npos) << figure;
  }
  // The baseline: 2 s at 50 Hz.
  const std::string pingpong = hov::test::read_file(out / "pingpong.csv");
  EXPECT_GE(std::count(pingpong.begin(), pingpong.end(), '\n'), 96) << "header + 100 pings (a few may be lost)";
  // samples.csv holds every sample of every figure: one line each, plus the header.
  const std::string samples = hov::test::read_file(out / "samples.csv");
  EXPECT_GT(std::count(samples.begin(), samples.end(), '\n'), 150 * 20);
  const std::string png = hov::test::read_file(out / "histogram.png");
  ASSERT_GE(png.size(), 8u) << "no histogram (gnuplot-nox missing?)";
  EXPECT_EQ(png.substr(1, 3), "PNG");
  const std::string report = hov::test::read_file(out / "report.txt");
  EXPECT_NE(report.find("end-to-end"), std::string::npos);
  EXPECT_NE(report.find("p50 / ping-pong one-way p50"), std::string::npos);
  // The raw-DDS baseline (Cyclone DDS's ddsperf, tools/setup.sh installs it): its round trip over
  // the same seconds, with the message's size, and every hop's ratio to its one-way p50.
  EXPECT_NE(report.find("raw DDS (Cyclone DDS ddsperf ping-pong, "), std::string::npos) << report;
  EXPECT_NE(report.find("p50 / ddsperf one-way p50"), std::string::npos) << report;
  EXPECT_NE(report.find("hov_pingpong round trip p50 "), std::string::npos) << report;
  EXPECT_NE(summary.find("\"ddsperf\": {\"payload_bytes\": "), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"p50_over_ddsperf_one_way\": "), std::string::npos) << summary;
  const auto pings_at = summary.find("\"pings\": ");
  ASSERT_NE(pings_at, std::string::npos) << summary;
  const long pings = std::stol(summary.substr(pings_at + 9));
  EXPECT_GE(pings, 90) << "about 2 s at 50 Hz after the warm-up";
  EXPECT_LE(pings, 160) << summary;
  std::filesystem::remove_all(out);
}

TEST(LatencyTool, BadPlacementIsAClearError) {
  const auto out = hov::test::temp_dir("latency_bad");
  const std::string command = std::string(HOV_BIN_DIR) + "/hov_latency --placement kinematic=1 --out " + out.string() +
                              " > " + (out / "err.txt").string() + " 2>&1";
  const int status = std::system(command.c_str());
  EXPECT_EQ(WEXITSTATUS(status), 1);
  EXPECT_NE(hov::test::read_file(out / "err.txt").find("--placement: 'kinematic=1' is not NAME=CPU"), std::string::npos)
      << hov::test::read_file(out / "err.txt");
  std::filesystem::remove_all(out);
}

}  // namespace
