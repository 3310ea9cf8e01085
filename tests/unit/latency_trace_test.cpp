// The latency figures computed from the header trace (common/trace/latency_trace.hpp).
#include "trace/latency_trace.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

namespace {

using namespace hov::trace;

constexpr std::int64_t kPeriodNs = 10'000'000;  // 100 Hz

Stamp stamp(Topic topic, std::uint64_t k, std::int64_t publish_ns, std::int64_t received_ns) {
  return {topic, k, publish_ns, received_ns};
}

/// Step k of a synthetic run: state published at k T; every stage receives its inputs 100 us after
/// they are published, waits 10 us, computes 50 us (kinematics 200 us). State k + 1 carries command k.
std::vector<TraceRecord> synthetic_run(std::uint64_t steps) {
  std::vector<TraceRecord> records;
  for (std::uint64_t k = 0; k < steps; ++k) {
    const std::int64_t t0 = static_cast<std::int64_t>(k) * kPeriodNs;
    auto stage = [&](Topic topic, std::int64_t last_received, std::vector<Stamp> inputs, std::int64_t compute) {
      TraceRecord r;
      r.topic = topic;
      r.sequence = k;
      r.step_start_ns = last_received + 10'000;
      r.publish_ns = r.step_start_ns + compute;
      for (std::size_t i = 0; i < inputs.size(); ++i) r.inputs[i] = inputs[i];
      records.push_back(r);
      return r.publish_ns;
    };
    const std::int64_t ref = stage(Topic::reference, t0 + 100'000, {stamp(Topic::state, k, t0, t0 + 100'000)}, 50'000);
    const std::int64_t est =
        stage(Topic::current_estimate, t0 + 100'000, {stamp(Topic::state, k, t0, t0 + 100'000)}, 50'000);
    const std::int64_t kin = stage(Topic::speed_command, est + 100'000,
                                   {stamp(Topic::state, k, t0, t0 + 100'000), stamp(Topic::reference, k, ref, ref + 100'000),
                                    stamp(Topic::current_estimate, k, est, est + 100'000)},
                                   200'000);
    const std::int64_t dyn = stage(Topic::wrench, kin + 100'000,
                                   {stamp(Topic::speed_command, k, kin, kin + 100'000), stamp(Topic::state, k, t0, t0 + 100'000)},
                                   50'000);
    const std::int64_t cmd = stage(Topic::thruster_command, dyn + 100'000, {stamp(Topic::wrench, k, dyn, dyn + 100'000)}, 50'000);
    // State k (the vehicle's record); state k + 1 will carry command k.
    TraceRecord state;
    state.topic = Topic::state;
    state.sequence = k;
    state.publish_ns = t0;
    if (k > 0) {
      const TraceRecord& previous_command = records[records.size() - 7];  // thruster command k - 1 (then state k - 1, and step k's five)
      state.inputs[0] = stamp(Topic::thruster_command, k - 1, previous_command.publish_ns, previous_command.publish_ns + 100'000);
      state.step_start_ns = previous_command.publish_ns + 100'000 + 1'000;
    }
    records.push_back(state);
    (void)cmd;
  }
  return records;
}

const Figure* find(const std::vector<Figure>& figures, FigureKind kind, const std::string& name) {
  for (const auto& f : figures) {
    if (f.kind == kind && f.name == name) return &f;
  }
  return nullptr;
}

TEST(LatencyTrace, FiguresOfASyntheticRunHaveTheirConstructedValues) {
  AnalysisOptions options;
  options.loop_period = 0.01;
  const auto figures = analyse(synthetic_run(20), options);
  // End-to-end: state -> (100 + 10 + 50 observer) -> (100 + 10 + 200) -> (100 + 10 + 50) -> (100 + 10 + 50) -> 100.
  const Figure* e2e = find(figures, FigureKind::end_to_end, "end-to-end");
  ASSERT_NE(e2e, nullptr);
  EXPECT_EQ(e2e->summary.count, 19u);  // command 19 is carried by state 20, which the run does not have
  EXPECT_DOUBLE_EQ(e2e->summary.p50, 160.0 + 310.0 + 160.0 + 160.0 + 100.0);
  EXPECT_DOUBLE_EQ(e2e->summary.max, e2e->summary.p50);
  for (const char* hop : {"state -> reference", "state -> observer", "state -> kinematics", "reference -> kinematics",
                          "current_estimate -> kinematics", "speed_command -> dynamics", "state -> dynamics",
                          "wrench -> allocator", "thruster_command -> vehicle"}) {
    const Figure* f = find(figures, FigureKind::hop, hop);
    ASSERT_NE(f, nullptr) << hop;
    EXPECT_DOUBLE_EQ(f->summary.p50, 100.0) << hop;
  }
  EXPECT_DOUBLE_EQ(find(figures, FigureKind::compute, "kinematics")->summary.p50, 200.0);
  EXPECT_DOUBLE_EQ(find(figures, FigureKind::compute, "allocator")->summary.p50, 50.0);
  EXPECT_DOUBLE_EQ(find(figures, FigureKind::wait, "dynamics")->summary.p50, 10.0);
  EXPECT_EQ(find(figures, FigureKind::wait, "vehicle"), nullptr);  // its steps start on its clock
  // Every stage publishes exactly one period apart: no jitter.
  EXPECT_DOUBLE_EQ(find(figures, FigureKind::jitter, "vehicle")->summary.max, 0.0);
  EXPECT_NEAR(find(figures, FigureKind::jitter, "kinematics")->summary.max, 0.0, 1e-6);
  // Pipeline order: end-to-end first, then the hops of the reference generator.
  EXPECT_EQ(figures.front().kind, FigureKind::end_to_end);
  EXPECT_EQ(figures[1].name, "state -> reference");
}

TEST(LatencyTrace, WarmupStepsAndRepeatedDeliveriesAreLeftOut) {
  auto records = synthetic_run(20);
  // A duplicate of speed command 5 (a repeated sample) and a kinematics step that reused
  // reference 5 for step 6 (real time: reference 6 came late) count once each.
  for (const auto& r : std::vector<TraceRecord>(records)) {
    if (r.topic == Topic::speed_command && r.sequence == 15) records.push_back(r);
  }
  for (auto& r : records) {
    if (r.topic == Topic::speed_command && r.sequence == 16) r.inputs[1].sequence = 15;
  }
  AnalysisOptions options;
  options.loop_period = 0.01;
  options.warmup_steps = 10;
  const auto figures = analyse(records, options);
  EXPECT_EQ(find(figures, FigureKind::hop, "state -> kinematics")->summary.count, 10u);
  EXPECT_EQ(find(figures, FigureKind::hop, "reference -> kinematics")->summary.count, 9u);  // 10..19 without 16 (reused 15)
  EXPECT_EQ(find(figures, FigureKind::compute, "kinematics")->summary.count, 10u);
  EXPECT_EQ(find(figures, FigureKind::end_to_end, "end-to-end")->summary.count, 9u);  // commands 10..18
  EXPECT_EQ(find(figures, FigureKind::jitter, "vehicle")->summary.count, 9u);
}

TEST(LatencyTrace, DeadlineGapsCountStallsAcrossMissingOutputs) {
  auto records = synthetic_run(20);
  // The allocator's commands 8 and 9 are lost: one interval of 3 periods (30 ms); the kinematics
  // controller's command 12 comes 20 ms late: one interval of 30 ms, then one of 0 ms.
  std::vector<TraceRecord> kept;
  for (auto r : records) {
    if (r.topic == Topic::thruster_command && (r.sequence == 8 || r.sequence == 9)) continue;
    if (r.topic == Topic::speed_command && r.sequence == 12) r.publish_ns += 20'000'000;
    kept.push_back(r);
  }
  AnalysisOptions options;
  options.loop_period = 0.01;
  EXPECT_EQ(deadline_gaps(kept, options, 0.025), 2u);
  EXPECT_EQ(deadline_gaps(kept, options, 0.035), 0u);
  EXPECT_EQ(deadline_gaps(records, options, 0.025), 0u);
  options.warmup_steps = 10;  // the lost commands are in the warm-up
  EXPECT_EQ(deadline_gaps(kept, options, 0.025), 1u);
}

TEST(LatencyTrace, JitterIsTheDeviationFromTheLoopPeriod) {
  std::vector<TraceRecord> records;
  const std::int64_t publish[] = {0, 10'000'000, 20'300'000, 29'900'000, 50'000'000};  // step 4 after a gap
  for (std::uint64_t k = 0; k < 5; ++k) {
    TraceRecord r;
    r.topic = Topic::state;
    r.sequence = k == 4 ? 5 : k;  // step 4 missing: no interval across the gap
    r.publish_ns = publish[k];
    records.push_back(r);
  }
  AnalysisOptions options;
  options.loop_period = 0.01;
  const auto figures = analyse(records, options);
  const Figure* jitter = find(figures, FigureKind::jitter, "vehicle");
  ASSERT_NE(jitter, nullptr);
  ASSERT_EQ(jitter->summary.count, 3u);
  EXPECT_NEAR(jitter->summary.max, 400.0, 1e-9);  // 10.3 ms then 9.6 ms: 300 and 400 us
  EXPECT_NEAR(jitter->summary.p50, 300.0, 1e-9);
}

TEST(LatencyTrace, CsvRoundTripAndErrorsNameTheFileAndLine) {
  const auto records = synthetic_run(3);
  const std::string path = testing::TempDir() + "/trace_roundtrip.csv";
  {
    std::ofstream out(path);
    out << csv_header() << '\n';
    for (const auto& r : records) out << to_csv(r) << '\n';
  }
  const auto back = read_trace_csv(path);
  ASSERT_EQ(back.size(), records.size());
  for (std::size_t i = 0; i < back.size(); ++i) {
    EXPECT_EQ(back[i].topic, records[i].topic);
    EXPECT_EQ(back[i].sequence, records[i].sequence);
    EXPECT_EQ(back[i].publish_ns, records[i].publish_ns);
    EXPECT_EQ(back[i].step_start_ns, records[i].step_start_ns);
    for (std::size_t j = 0; j < 3; ++j) {
      EXPECT_EQ(back[i].inputs[j].topic, records[i].inputs[j].topic);
      EXPECT_EQ(back[i].inputs[j].received_ns, records[i].inputs[j].received_ns);
    }
  }
  {
    std::ofstream out(path);
    out << csv_header() << '\n' << to_csv(records[0]) << '\n' << "wrench,1,2,x" << '\n';
  }
  try {
    read_trace_csv(path);
    FAIL() << "a short line was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path + ": line 3: expected 16 fields, found 4"), std::string::npos) << e.what();
  }
  {
    std::ofstream out(path);
    std::string line = to_csv(records[0]);
    line.replace(0, line.find(','), "thrust");
    out << csv_header() << '\n' << line << '\n';
  }
  try {
    read_trace_csv(path);
    FAIL() << "an unknown topic was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("line 2: unknown topic 'thrust'"), std::string::npos) << e.what();
  }
  {
    std::ofstream out(path);
    out << "sequence,forward_ns\n";
  }
  EXPECT_THROW(read_trace_csv(path), std::runtime_error);
  std::remove(path.c_str());
}

TEST(LatencyTrace, TopicCodesMatchTheIdl) {
  // idl/hov_msgs.idl: TRACE_STATE = 1 ... TRACE_ALLOCATION_STATUS = 7.
  EXPECT_EQ(static_cast<int>(Topic::state), 1);
  EXPECT_EQ(static_cast<int>(Topic::allocation_status), 7);
  EXPECT_STREQ(stage_of(Topic::speed_command), "kinematics");
  EXPECT_EQ(topic_from_name("current_estimate"), Topic::current_estimate);
  EXPECT_EQ(topic_from_name("bogus"), Topic::none);
}

}  // namespace
