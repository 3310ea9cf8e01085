// The fault detector in a real-time stack (deploy/stacks/detector_realtime.yaml: scenario (a)
// without its scheduled fault, with hov_fdi; own DDS domain 218): the paper's fault injected at
// run time and silent (`hov_fault set 1,2 0.6 --silent`: the vehicle applies it and tells nobody)
// is found from the motion, and the allocator's handled efficiency follows, on the right thrusters
// only; the vehicle never applies the diagnosis, and `hov_fault list` says who told what.
#include <gtest/gtest.h>

#include <cstdio>
#include <regex>

#include "stack_observer.hpp"

namespace {

using namespace std::chrono_literals;
const std::string kSource = HOV_SOURCE_DIR;
const std::string kBin = HOV_BIN_DIR;

hov::test::ToolRun fault_tool(const std::filesystem::path& dir, std::vector<std::string> args) {
  return hov::test::run_tool(kBin + "/hov_fault", dir, std::move(args));
}

TEST(DetectorStack, ASilentFaultAtRunTimeIsFoundAndTheAllocatorFollows) {
  const int domain = 218;
  const std::string d = std::to_string(domain);
  const auto dir = hov::test::temp_dir("detector_stack");
  hov::test::StackObserver observer(domain);
  hov::test::ChildProcess launch(kBin + "/hov_launch",
                                 {kSource + "/deploy/stacks/detector_realtime.yaml", "--domain", d, "--log-level", "info",
                                  "--arg", "vehicle=--duration=60", "--arg", "monitor=--duration=60"},
                                 dir / "stdout.txt", dir / "stderr.txt");
  ASSERT_TRUE(launch.running());
  auto wait_for = [&](const std::function<bool()>& condition, std::chrono::seconds timeout) {
    return hov::test::eventually(
        [&] {
          observer.drain();
          return condition();
        },
        timeout);
  };
  ASSERT_TRUE(wait_for([&] { return observer.latest_sequence() >= 100; }, 120s)) << launch.err();
  // Fault-free so far: the detector told the allocator nothing.
  ASSERT_FALSE(observer.allocations().empty());
  for (double w : observer.allocations().back().handled_efficiency()) ASSERT_EQ(w, 1.0);

  hov::test::ToolRun silent = fault_tool(dir, {"--domain", d, "set", "1,2", "0.6", "--silent"});
  ASSERT_EQ(silent.status, 0) << silent.err;
  observer.drain();
  const std::uint64_t injected = observer.latest_sequence();

  // The allocator handles a diagnosis of thrusters 1 and 2 (and of no other).
  ASSERT_TRUE(wait_for(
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
  // 10 s later, against the truth (0.71 and 0.72 when written: the estimate is still converging,
  // and it is re-reported only when it moves by report_step).
  ASSERT_TRUE(wait_for([&] { return observer.latest_sequence() >= diagnosed + 100; }, 60s));
  const auto& handled = observer.allocations().back().handled_efficiency();
  EXPECT_NEAR(handled[0], 0.6, 0.15);
  EXPECT_NEAR(handled[1], 0.6, 0.15);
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

}  // namespace
