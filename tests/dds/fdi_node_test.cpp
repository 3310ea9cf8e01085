// The fault detector as a process (components/fdi, issue 17): fed the states of the in-process
// run of scenario k (the paper's fault at 50 s, silent), with garbage among them, its hov/diagnosis
// of every state equals the in-process detector's, value for value, and it finds thrusters 1 and 2;
// the garbage states (non-finite speed, absurd or non-finite thrust, the wrong number of thrusters)
// are rejected and counted, and never reach the diagnosis. Own DDS domain id 221.
#include <gtest/gtest.h>

#include <signal.h>

#include <cmath>
#include <optional>
#include <limits>
#include <string>
#include <vector>

#include "hov_msgsPubSubTypes.h"
#include "middleware/convert.hpp"
#include "middleware/dds.hpp"
#include "middleware/step_samples.hpp"
#include "middleware/topics.hpp"
#include "sim/closed_loop.hpp"
#include "stack_support.hpp"

namespace {

using namespace std::chrono_literals;
namespace msg = hov::msg;
const std::string kSource = HOV_SOURCE_DIR;
const std::string kScenario = kSource + "/deploy/scenarios/k_silent_fault_detected.yaml";

/// What the in-process detector says after one period, per thruster.
struct Snapshot {
  std::vector<double> efficiency, std, diagnosed;
  std::vector<msg::ThrusterVerdict> verdict;
};

Snapshot snapshot(const hov::fdi::ThrusterDiagnoser& d) {
  Snapshot s;
  for (int i = 0; i < d.num_thrusters(); ++i) {
    const hov::fdi::ThrusterDiagnosis& t = d.thruster(i);
    const bool faulty = t.verdict == hov::fdi::ThrusterVerdict::faulty;
    s.efficiency.push_back(t.efficiency);
    s.std.push_back(t.std);
    s.diagnosed.push_back(faulty ? t.reported : 1.0);
    s.verdict.push_back(hov::mw::to_message(t.verdict));
  }
  return s;
}

/// The k-th kind of garbage, made from a valid state.
msg::VehicleState garbage(msg::VehicleState state, int kind) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  switch (kind % 4) {
    case 0: state.speed_through_water()[0] = nan; break;
    case 1: state.thrust_applied()[2] = 1.0e6; break;
    case 2: state.thrust_applied().resize(3); break;
    default: state.thrust_applied()[0] = nan; break;
  }
  return state;
}

TEST(FdiNode, ItsDiagnosisEqualsTheInProcessDetectorAndGarbageNeverReachesIt) {
  const int domain = 221;
  const auto dir = hov::test::temp_dir("fdi_node");
  hov::test::ChildProcess node(std::string(HOV_BIN_DIR) + "/hov_fdi",
                               {"--scenario", kScenario, "--config", kSource + "/deploy/config/fdi.yaml", "--domain",
                                std::to_string(domain), "--mode", "lockstep", "--log-level", "info"},
                               dir / "stdout.txt", dir / "stderr.txt");
  ASSERT_TRUE(node.running());
  hov::mw::Participant participant(domain);
  hov::mw::Writer state_out(participant, hov::mw::topic::state);
  hov::mw::Reader diagnoses(participant, hov::mw::topic::diagnosis, hov::mw::queue());
  hov::mw::Reader statuses(participant, hov::mw::topic::component_status, hov::mw::queue());

  const hov::sim::Scenario scenario = hov::sim::Scenario::load(kScenario).with_derived_seeds();
  hov::sim::ClosedLoop loop;
  loop.configure(scenario);
  const int steps = 700;  // through 70 s: the fault at 50 s and its diagnosis
  int garbage_sent = 0, compared = 0;
  std::optional<Snapshot> expected;  // the in-process detector after the period that ends in state k
  hov::ThrusterVector thrust_before = hov::ThrusterVector::Zero(scenario.thrusters.size());
  std::uint64_t first_faulty = 0;
  for (int k = 0; k < steps; ++k) {
    const hov::sim::StepRecord record = loop.step();
    hov::mw::StepSamples::RecordContext context;
    context.control_period = scenario.control_period;
    context.preview = &loop.preview();
    context.handled_efficiency = loop.handled_efficiency();
    context.reported_efficiency = loop.reported_efficiency();
    context.thrust_applied = thrust_before;
    msg::VehicleState state = *hov::mw::StepSamples::from_record(record, context).state;
    thrust_before = record.thrust;
    if (k > 0 && k % 25 == 0) {  // garbage first, for the same state, from the same writer
      msg::VehicleState bad = garbage(state, garbage_sent);
      state_out.write(bad);
      ++garbage_sent;
    }
    msg::FaultDiagnosis diagnosis;
    bool answered = false;
    // State 0 is sent until discovery is done (a repeated state is answered from the node's cache).
    for (int attempt = 0; attempt < (k == 0 ? 100 : 1) && !answered; ++attempt) {
      state_out.write(state);
      answered = hov::test::take_for_sequence(diagnoses, static_cast<std::uint64_t>(k), diagnosis, k == 0 ? 200ms : 5000ms);
    }
    ASSERT_TRUE(answered) << "no diagnosis of state " << k << "\n" << hov::test::read_file(dir / "stderr.txt");
    if (expected) {
      EXPECT_EQ(diagnosis.estimated_efficiency(), expected->efficiency) << "state " << k;
      EXPECT_EQ(diagnosis.standard_error(), expected->std) << "state " << k;
      EXPECT_EQ(diagnosis.diagnosed_efficiency(), expected->diagnosed) << "state " << k;
      EXPECT_EQ(diagnosis.verdict(), expected->verdict) << "state " << k;
      ++compared;
    }
    if (first_faulty == 0 && diagnosis.verdict()[0] == msg::VERDICT_FAULTY) first_faulty = static_cast<std::uint64_t>(k);
    expected = snapshot(loop.diagnoser());
  }
  std::printf("%d diagnoses equal the in-process detector's; thruster 1 faulty from state %llu; %d garbage states sent\n",
              compared, static_cast<unsigned long long>(first_faulty), garbage_sent);
  EXPECT_EQ(compared, steps - 1);
  EXPECT_GT(first_faulty, 500u) << "a diagnosis before the fault";
  EXPECT_LT(first_faulty, 560u) << "the fault at 50 s not found within 6 s";
  for (std::size_t i = 2; i < 6; ++i) EXPECT_EQ(expected->verdict[i] == msg::VERDICT_FAULTY, false) << "thruster " << i + 1;

  // Every garbage state rejected and counted (the status of once a second).
  std::uint64_t rejected = 0;
  EXPECT_TRUE(hov::test::eventually(
      [&] {
        msg::ComponentStatus status;
        while (statuses.take_next(status)) {
          if (status.component_name().to_string() == "fdi") rejected = status.samples_rejected();
        }
        return rejected >= static_cast<std::uint64_t>(garbage_sent);
      },
      10s));
  EXPECT_EQ(rejected, static_cast<std::uint64_t>(garbage_sent));
  kill(node.pid(), SIGTERM);
  EXPECT_EQ(node.wait_exit(20s), 0);
  std::filesystem::remove_all(dir);
}

}  // namespace
