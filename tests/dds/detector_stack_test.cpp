// The fault detector in a real-time stack (deploy/stacks/detector_realtime.yaml: scenario (a)
// without its scheduled fault, with hov_fdi; own DDS domain 218): the paper's fault injected at
// run time and silent (`hov_fault set 1,2 0.6 --silent`: the vehicle applies it and tells nobody)
// is found from the motion, and the allocator's handled efficiency follows, on the right thrusters
// only; the vehicle never applies the diagnosis, and `hov_fault list` says who told what. And a
// detector frozen, then killed and restarted by the launcher (domain 220): the allocator keeps
// the diagnosis throughout, and the restarted detector resumes it from the allocator's status.
#include <gtest/gtest.h>

#include <cstdio>
#include <regex>

#include <signal.h>

#include "stack_disruption.hpp"
#include "stack_observer.hpp"

namespace {

using namespace std::chrono_literals;
const std::string kSource = HOV_SOURCE_DIR;
const std::string kBin = HOV_BIN_DIR;

hov::test::ToolRun fault_tool(const std::filesystem::path& dir, std::vector<std::string> args) {
  return hov::test::run_tool(kBin + "/hov_fault", dir, std::move(args));
}

/// deploy/stacks/detector_realtime.yaml on `domain` for `seconds` of vehicle time, watched.
struct DetectorStackRun {
  DetectorStackRun(int domain, const std::filesystem::path& dir, const std::string& seconds)
      : observer(domain),
        launch(kBin + "/hov_launch",
               {kSource + "/deploy/stacks/detector_realtime.yaml", "--domain", std::to_string(domain), "--log-level", "info",
                "--arg", "vehicle=--duration=" + seconds, "--arg", "monitor=--duration=" + seconds},
               dir / "stdout.txt", dir / "stderr.txt") {}
  /// Until `condition` holds on what the observer has seen (false after `timeout`: a safety net).
  bool wait_for(const std::function<bool()>& condition, std::chrono::seconds timeout) {
    return hov::test::eventually(
        [&] {
          observer.drain();
          return condition();
        },
        timeout);
  }
  /// The allocator's latest handled efficiency of thruster i (0-based).
  double handled(std::size_t i) const { return observer.allocations().back().handled_efficiency()[i]; }

  hov::test::StackObserver observer;
  hov::test::ChildProcess launch;
};

TEST(DetectorStack, ASilentFaultAtRunTimeIsFoundAndTheAllocatorFollows) {
  const int domain = 218;
  const std::string d = std::to_string(domain);
  const auto dir = hov::test::temp_dir("detector_stack");
  DetectorStackRun run(domain, dir, "60");
  auto& [observer, launch] = run;
  ASSERT_TRUE(launch.running());
  ASSERT_TRUE(run.wait_for([&] { return observer.latest_sequence() >= 100; }, 120s)) << launch.err();
  // Fault-free so far: the detector told the allocator nothing.
  ASSERT_FALSE(observer.allocations().empty());
  for (double w : observer.allocations().back().handled_efficiency()) ASSERT_EQ(w, 1.0);

  hov::test::ToolRun silent = fault_tool(dir, {"--domain", d, "set", "1,2", "0.6", "--silent"});
  ASSERT_EQ(silent.status, 0) << silent.err;
  observer.drain();
  const std::uint64_t injected = observer.latest_sequence();

  // The allocator handles a diagnosis of thrusters 1 and 2 (and of no other).
  ASSERT_TRUE(run.wait_for(
      [&] {
        const auto& a = observer.allocations().back();
        return a.handled_efficiency()[0] < 1.0 && a.handled_efficiency()[1] < 1.0;
      },
      60s))
      << launch.err();
  const std::uint64_t diagnosed = observer.latest_sequence();
  std::printf("silent fault injected at state %llu, handled by the allocator at state %llu (%.1f s)\n",
              static_cast<unsigned long long>(injected), static_cast<unsigned long long>(diagnosed),
              0.1 * static_cast<double>(diagnosed - injected));
  EXPECT_LE(diagnosed - injected, 100u) << "more than 10 s";
  // 10 s after the diagnosis, against the truth (the batch's goal: within 0.05 10 s after the
  // fault; here the fault comes at an arbitrary point of the run, not at 50 s).
  ASSERT_TRUE(run.wait_for([&] { return observer.latest_sequence() >= std::max(injected, diagnosed) + 100; }, 60s));
  const auto& handled = observer.allocations().back().handled_efficiency();
  std::printf("10 s after the diagnosis: thrusters 1 and 2 handled at %.3f and %.3f (true 0.6)\n", handled[0], handled[1]);
  EXPECT_NEAR(handled[0], 0.6, 0.05);  // 0.612 and 0.605 when written
  EXPECT_NEAR(handled[1], 0.6, 0.05);
  for (std::size_t i = 2; i < handled.size(); ++i) EXPECT_EQ(handled[i], 1.0) << "thruster " << i + 1;

  hov::test::ToolRun list = fault_tool(dir, {"--domain", d, "list"});
  ASSERT_EQ(list.status, 0) << list.err;
  EXPECT_TRUE(std::regex_search(list.out, std::regex("\\n1 +0\\.[0-9]+ +\\S+ +[^\\n]*detector 0\\.[0-9]+[^\\n]*   fault\\n"))) << list.out;
  EXPECT_EQ(launch.wait_exit(120s), 0) << launch.err();
  const std::string log = launch.err();
  // The detector said so; the vehicle applied only the operator's fault.
  EXPECT_NE(log.find("fdi        | "), std::string::npos);
  EXPECT_NE(log.find("thruster 1 faulty"), std::string::npos) << log;
  EXPECT_EQ(log.find("thruster 3 faulty"), std::string::npos) << log;
  std::filesystem::remove_all(dir);
}

// Frozen (SIGSTOP 3 s), then killed (SIGKILL) after its diagnosis: the allocator never handles
// thrusters 1 and 2 as healthy again (the diagnosis stands while the detector is down), the
// restarted detector resumes both as faulty from the allocator's status, goes on diagnosing, and
// no other thruster is ever diagnosed.
TEST(DetectorStack, AFrozenOrKilledDetectorLeavesItsDiagnosisAndARestartedOneResumesIt) {
  const int domain = 220;
  const std::string d = std::to_string(domain);
  const auto dir = hov::test::temp_dir("detector_restart");
  DetectorStackRun run(domain, dir, "70");
  auto& [observer, launch] = run;
  ASSERT_TRUE(launch.running());
  ASSERT_TRUE(run.wait_for([&] { return observer.latest_sequence() >= 100; }, 120s)) << launch.err();
  hov::test::ToolRun silent = fault_tool(dir, {"--domain", d, "set", "1,2", "0.6", "--silent"});
  ASSERT_EQ(silent.status, 0) << silent.err;
  ASSERT_TRUE(run.wait_for([&] { return run.handled(0) < 1.0 && run.handled(1) < 1.0; }, 60s)) << launch.err();
  const std::size_t diagnosed_at = observer.allocations().size() - 1;
  const std::uint64_t diagnosed = observer.latest_sequence();

  const pid_t first = hov::test::current_pid(launch.err(), "fdi");
  ASSERT_GT(first, 0) << launch.err();
  ASSERT_EQ(kill(first, SIGSTOP), 0);
  ASSERT_TRUE(run.wait_for([&] { return observer.latest_sequence() >= diagnosed + 30; }, 60s));
  ASSERT_EQ(kill(first, SIGCONT), 0);
  ASSERT_TRUE(run.wait_for([&] { return observer.latest_sequence() >= diagnosed + 60; }, 60s));
  ASSERT_EQ(kill(first, SIGKILL), 0);
  ASSERT_TRUE(run.wait_for([&] { return hov::test::started_pids(launch.err(), "fdi").size() >= 2; }, 60s)) << launch.err();
  const std::uint64_t restarted = observer.latest_sequence();
  ASSERT_TRUE(run.wait_for([&] { return observer.latest_sequence() >= restarted + 100; }, 120s));

  std::size_t checked = 0;
  for (std::size_t k = diagnosed_at; k < observer.allocations().size(); ++k) {
    const auto& a = observer.allocations()[k];
    ASSERT_LT(a.handled_efficiency()[0], 1.0) << "status " << k << ", state " << a.header().source_sequence();
    ASSERT_LT(a.handled_efficiency()[1], 1.0) << "status " << k << ", state " << a.header().source_sequence();
    for (std::size_t i = 2; i < a.handled_efficiency().size(); ++i) ASSERT_EQ(a.handled_efficiency()[i], 1.0);
    ++checked;
  }
  std::printf("%zu allocation statuses from the diagnosis (state %llu) through the freeze and the restart (state %llu): "
              "thrusters 1 and 2 handled at %.3f and %.3f at the end\n",
              checked, static_cast<unsigned long long>(diagnosed), static_cast<unsigned long long>(restarted), run.handled(0), run.handled(1));
  EXPECT_GT(checked, 150u);
  EXPECT_NEAR(run.handled(0), 0.6, 0.15);
  EXPECT_NEAR(run.handled(1), 0.6, 0.15);
  EXPECT_EQ(launch.wait_exit(120s), 0) << launch.err();
  const std::string log = launch.err();
  EXPECT_NE(log.find("thruster 1 resumed as faulty"), std::string::npos) << log;
  EXPECT_NE(log.find("thruster 2 resumed as faulty"), std::string::npos) << log;
  EXPECT_EQ(log.find("thruster 3 resumed"), std::string::npos) << log;
  EXPECT_EQ(log.find("healthy again"), std::string::npos) << log;
  std::filesystem::remove_all(dir);
}

}  // namespace
