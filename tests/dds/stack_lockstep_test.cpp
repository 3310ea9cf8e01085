// The distributed stack in lockstep (deploy/stacks/paper_a_lockstep.yaml, six processes plus the
// monitor, started by hov_launch): the same trajectory as the in-process runner, every CSV value
// equal at every step, and the same metrics table. And two vehicles' stacks on one DDS domain: a
// fault injected on one changes nothing on the other. The NMPC stack (deploy/stacks/nmpc_i_lockstep.yaml)
// likewise, the stack with the fault detector (deploy/stacks/detector_lockstep.yaml), and the
// recommended controller's (deploy/stacks/recommended_a_lockstep.yaml: fault-aware limits, path
// governor, per-axis anti-windup; also with both main thrusters lost). Own DDS domain ids (60, 64,
// 153, 154, 188, 219).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "hov_msgsPubSubTypes.h"
#include "middleware/dds.hpp"
#include "middleware/topics.hpp"
#include "lockstep_compare.hpp"

namespace {

using namespace std::chrono_literals;
const std::string kSource = HOV_SOURCE_DIR;
const std::string kLaunch = std::string(HOV_BIN_DIR) + "/hov_launch";
const std::string kScenario = kSource + "/deploy/scenarios/a_qpso_mpc_hybrid.yaml";
const std::string kStack = kSource + "/deploy/stacks/paper_a_lockstep.yaml";

/// hov_launch `stack` in lockstep on `domain`: the monitor's CSV equals the in-process run of
/// `scenario` exactly at every step, and the launcher prints the in-process metrics table.
/// `more_args`: further launcher arguments (e.g. "--scenario", scenario_file for a stack file of another scenario).
void expect_stack_equals_in_process(const std::string& stack, const std::string& scenario_file, const std::string& domain,
                                    const std::string& name, const std::vector<std::string>& more_args = {}) {
  const auto dir = hov::test::temp_dir(name);
  const auto csv = dir / "distributed.csv";
  std::vector<std::string> args = {stack, "--domain", domain, "--log-level", "warn", "--arg", "monitor=--csv=" + csv.string()};
  args.insert(args.end(), more_args.begin(), more_args.end());
  hov::test::ChildProcess launch(kLaunch, args, dir / "stdout.txt", dir / "stderr.txt");
  ASSERT_TRUE(launch.running());
  const int status = launch.wait_exit(600s);
  ASSERT_EQ(status, 0) << launch.err();
  // Every fault was acknowledged by the stage that handles it before the vehicle's ack timeout
  // (the NMPC stage served the health only at its next state, which the vehicle held back for the
  // acknowledgement: 2 of 3 runs waited out the timeout, and one then differed at the fault's step).
  EXPECT_EQ(launch.err().find("did not acknowledge the fault state in time"), std::string::npos) << launch.err();

  const hov::sim::Scenario scenario = hov::sim::Scenario::load(scenario_file);
  const std::string table = hov::test::in_process(scenario, dir / "in_process.csv");
  hov::test::expect_identical_trajectory(hov::test::read_csv(csv), hov::test::read_csv(dir / "in_process.csv"));
  // The same metrics table on the launcher's stdout (the monitor's output, passed through).
  const std::string out = launch.out();
  EXPECT_NE(out.find(hov::test::without_timing(table)), std::string::npos) << "distributed:\n" << out << "\nin-process:\n" << table;
  std::filesystem::remove_all(dir);
}

TEST(StackLockstep, PaperScenarioAOverDdsEqualsTheInProcessRun) {
  expect_stack_equals_in_process(kStack, kScenario, "60", "lockstep_a");
}

// The NMPC baseline (hov_nmpc in the place of kinematics, dynamics and allocator; issue 14).
TEST(StackLockstep, NmpcScenarioIOverDdsEqualsTheInProcessRun) {
  expect_stack_equals_in_process(kSource + "/deploy/stacks/nmpc_i_lockstep.yaml", kSource + "/deploy/scenarios/i_nmpc.yaml",
                                 "188", "lockstep_nmpc");
}

// The fault detector in the loop (issue 17; deploy/stacks/detector_lockstep.yaml): the paper's
// fault silent, found by hov_fdi, whose diagnosis of state k the allocator joins before wrench k:
// the in-process order, so the diagnosis metrics of the table are equal too.
TEST(StackLockstep, DetectorScenarioKOverDdsEqualsTheInProcessRun) {
  expect_stack_equals_in_process(kSource + "/deploy/stacks/detector_lockstep.yaml",
                                 kSource + "/deploy/scenarios/k_silent_fault_detected.yaml", "219", "lockstep_detector");
}

// The recommended controller (issue 31; deploy/stacks/recommended_a_lockstep.yaml): the kinematics
// and reference stages keep fault-aware limits fed by the allocation status of step k-1, the
// reference stage runs the path governor on the current estimate of step k-1, and the dynamics
// stage freezes per axis, all as ClosedLoop::step_cascade. The paper's fault (40 % of both mains)
// narrows the limits at the step after the fault.
TEST(StackLockstep, RecommendedScenarioAOverDdsEqualsTheInProcessRun) {
  expect_stack_equals_in_process(kSource + "/deploy/stacks/recommended_a_lockstep.yaml",
                                 kSource + "/deploy/scenarios/recommended_a.yaml", "153", "lockstep_recommended");
}

// The same stack with both main thrusters lost at 50 s (deploy/scenarios/recommended_mains_lost.yaml,
// given with --scenario): surge is lost, so the governor's governed heading and re-timing and the
// MPC's lost-axis branch (the measured speed through the water) run, and the allocator's demand is
// beyond capacity (per-axis saturation).
TEST(StackLockstep, RecommendedWithBothMainThrustersLostOverDdsEqualsTheInProcessRun) {
  const std::string scenario = kSource + "/deploy/scenarios/recommended_mains_lost.yaml";
  expect_stack_equals_in_process(kSource + "/deploy/stacks/recommended_a_lockstep.yaml", scenario, "154",
                                 "lockstep_recommended_mains_lost", {"--scenario", scenario});
}

TEST(StackLockstep, TwoVehiclesOnOneDomainAFaultOnOneChangesNothingOnTheOther) {
  const auto dir = hov::test::temp_dir("two_vehicles");
  const std::string domain = "64";
  // Vehicle 1 loses its tunnel thruster 5 completely, before its stack starts (transient local:
  // its nodes learn it when they join). Vehicle 2 is told nothing.
  hov::mw::Participant participant(64);
  hov::mw::Writer<hov::msg::ThrusterHealthPubSubType> health(participant, hov::mw::topic::thruster_health);
  hov::msg::ThrusterHealth fault;
  fault.vehicle_id(1);
  fault.thruster(4);
  fault.efficiency(0.0);
  ASSERT_TRUE(health.write(fault));

  const std::string duration = "60";  // includes the scenario's own fault at 50 s
  auto start = [&](int vehicle) {
    const std::string v = std::to_string(vehicle);
    return std::make_unique<hov::test::ChildProcess>(
        kLaunch,
        std::vector<std::string>{kStack, "--domain", domain, "--vehicle-id", v, "--log-level", "warn", "--arg",
                                 "monitor=--csv=" + (dir / ("vehicle" + v + ".csv")).string(), "--arg",
                                 "monitor=--duration=" + duration, "--arg", "vehicle=--duration=" + duration},
        dir / ("stdout" + v + ".txt"), dir / ("stderr" + v + ".txt"));
  };
  auto stack1 = start(1);
  auto stack2 = start(2);
  ASSERT_EQ(stack1->wait_exit(600s), 0) << stack1->err();
  ASSERT_EQ(stack2->wait_exit(600s), 0) << stack2->err();

  hov::sim::Scenario scenario = hov::sim::Scenario::load(kScenario);
  scenario.duration = std::stod(duration);
  hov::test::in_process(scenario, dir / "in_process.csv");
  const auto reference = hov::test::read_csv(dir / "in_process.csv");
  // Vehicle 2 is exactly the in-process run.
  hov::test::expect_identical_trajectory(hov::test::read_csv(dir / "vehicle2.csv"), reference);
  // Vehicle 1 flew without thruster 5: its commands for thruster 5 are zero and its track differs.
  const auto one = hov::test::read_csv(dir / "vehicle1.csv");
  ASSERT_EQ(one.rows.size(), reference.rows.size());
  // (When its nodes learn the fault depends on discovery; from then on thruster 5 is never used.)
  const int t5 = one.column("T5"), x = one.column("x");
  std::size_t first_unused = one.rows.size();
  for (std::size_t k = one.rows.size(); k-- > 0 && one.rows[k][static_cast<std::size_t>(t5)] == 0.0;) first_unused = k;
  EXPECT_LT(first_unused, one.rows.size() / 2) << "thruster 5 of vehicle 1 was still used at step " << first_unused;
  double max_dx = 0.0;
  for (std::size_t k = 0; k < one.rows.size(); ++k) {
    max_dx = std::max(max_dx, std::abs(one.rows[k][static_cast<std::size_t>(x)] - reference.rows[k][static_cast<std::size_t>(x)]));
  }
  EXPECT_GT(max_dx, 1e-6);
  std::filesystem::remove_all(dir);
}

}  // namespace

namespace {

TEST(StackLockstep, SigtermToTheLauncherStopsEveryComponentCleanly) {
  const auto dir = hov::test::temp_dir("sigterm");
  hov::test::ChildProcess launch(kLaunch, {kStack, "--domain", "66", "--log-level", "info"}, dir / "stdout.txt",
                                 dir / "stderr.txt");
  ASSERT_TRUE(launch.running());
  // Mid-run: the vehicle has announced the scenario's fault handling or at least started stepping.
  ASSERT_TRUE(hov::test::eventually([&] { return hov::test::started_pids(launch.err(), "vehicle").size() == 1; }, 60s));
  std::this_thread::sleep_for(2s);
  ASSERT_EQ(kill(launch.pid(), SIGTERM), 0);
  EXPECT_EQ(launch.wait_exit(60s), 143);
  const std::string log = launch.err();
  // Every component ended on the SIGTERM with status 0 (none needed SIGKILL), and said so.
  for (const char* component : {"vehicle", "observer", "reference", "kinematics", "dynamics", "allocator", "monitor"}) {
    EXPECT_NE(log.find(std::string(component) + " exited with status 0"), std::string::npos) << component << "\n" << log;
  }
  EXPECT_EQ(log.find("SIGKILL"), std::string::npos) << log;
  // The monitor still printed the table of the steps it had joined.
  EXPECT_NE(launch.out().find("tracking error"), std::string::npos);
  std::filesystem::remove_all(dir);
}

}  // namespace
