// hov_fault on a real-time stack (scenario (a) without its scheduled fault, 10 Hz): the paper's
// fault injected at run time is acknowledged by the allocator and tracking stays within bounds;
// clearing it returns the allocator to the fault-free allocation; bad requests are refused with a
// clear message and nothing published; a schedule runs on the vehicle's clock. Own DDS domain 67
// (68: nobody there) and 225 (a slow vehicle for the list).
#include <gtest/gtest.h>

#include <memory>
#include <regex>
#include <thread>

#include "allocation/allocator.hpp"
#include "middleware/convert.hpp"
#include "middleware/topics.hpp"
#include "sim/scenario.hpp"
#include "stack_observer.hpp"

namespace {

using namespace std::chrono_literals;
const std::string kSource = HOV_SOURCE_DIR;
const std::string kBin = HOV_BIN_DIR;
const std::string kScenario = kSource + "/deploy/scenarios/a0_no_scheduled_fault.yaml";

hov::test::ToolRun fault_tool(const std::filesystem::path& dir, std::vector<std::string> args) {
  return hov::test::run_tool(kBin + "/hov_fault", dir, std::move(args));
}

/// The position errors of the states in [from, to).
double max_error(const hov::test::StackObserver& observer, std::uint64_t from, std::uint64_t to, int& joined) {
  double worst = 0.0;
  joined = 0;
  for (const auto& [k, o] : observer.observed()) {
    if (k >= from && k < to && o.position_error >= 0.0) {
      worst = std::max(worst, o.position_error);
      ++joined;
    }
  }
  return worst;
}

TEST(FaultTool, PaperFaultAtRunTimeIsAcknowledgedTrackedAndCleared) {
  const int domain = 67;
  const std::string d = std::to_string(domain);
  const auto dir = hov::test::temp_dir("fault_tool");
  hov::test::StackObserver observer(domain);
  hov::test::ChildProcess launch(kBin + "/hov_launch",
                                 {kSource + "/deploy/stacks/paper_a_realtime.yaml", "--scenario", kScenario, "--domain", d,
                                  "--log-level", "info", "--arg", "vehicle=--duration=45", "--arg", "monitor=--duration=45"},
                                 dir / "stdout.txt", dir / "stderr.txt");
  ASSERT_TRUE(launch.running());
  auto wait_state = [&](std::uint64_t k) {
    return hov::test::eventually(
        [&] {
          observer.drain();
          return observer.latest_sequence() >= k;
        },
        120s);
  };
  ASSERT_TRUE(wait_state(50)) << launch.err();

  // Refusals: nothing is published, exit 1 and a message naming the problem; no allocator: exit 3.
  hov::test::ToolRun bad = fault_tool(dir, {"--domain", d, "set", "9", "0.5"});
  EXPECT_EQ(bad.status, 1);
  EXPECT_NE(bad.err.find("unknown thruster 9: the vehicle has 6"), std::string::npos) << bad.err;
  bad = fault_tool(dir, {"--domain", d, "set", "1", "1.5"});
  EXPECT_EQ(bad.status, 1);
  EXPECT_NE(bad.err.find("efficiency 1.5"), std::string::npos) << bad.err;
  bad = fault_tool(dir, {"--domain", "68", "--timeout", "1", "fail", "1"});
  EXPECT_EQ(bad.status, 3);
  EXPECT_NE(bad.err.find("no allocator status for vehicle 1 on domain 68"), std::string::npos) << bad.err;

  // The paper's fault: thrusters 1 and 2 lose 40 %.
  observer.drain();
  const std::uint64_t fault_sequence = observer.latest_sequence();
  hov::test::ToolRun set = fault_tool(dir, {"--domain", d, "--timeout", "5", "set", "1,2", "0.6"});
  ASSERT_EQ(set.status, 0) << set.err;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(set.out, m, std::regex("acknowledged in ([0-9.]+) ms"))) << set.out;
  std::printf("paper fault acknowledged in %s ms\n", m[1].str().c_str());
  // The allocator's status shows the fault state it handles.
  observer.drain();
  bool handled = false;
  for (const auto& a : observer.allocations()) {
    const auto& w = a.handled_efficiency();
    handled = handled || (w.size() == 6 && w[0] == 0.6 && w[1] == 0.6 && w[2] == 1.0 && w[5] == 1.0);
  }
  EXPECT_TRUE(handled);
  // 15 s with the fault: the last 5 s track within 0.1 m (the paper's settled legs are within a few cm).
  ASSERT_TRUE(wait_state(fault_sequence + 150));
  int joined = 0;
  const double faulted_error = max_error(observer, fault_sequence + 100, fault_sequence + 150, joined);
  std::printf("with the fault: max position error %.3f m over 5 s (%d states)\n", faulted_error, joined);
  EXPECT_GT(joined, 25);
  EXPECT_LT(faulted_error, 0.1);

  // A schedule on the vehicle's clock: thruster 5 fails 0.5 s from now and is cleared 1 s later.
  observer.drain();
  const double now = 0.1 * static_cast<double>(observer.latest_sequence());
  const auto schedule = dir / "schedule.yaml";
  {
    std::ofstream f(schedule);
    f << "events:\n  - {time: " << now + 0.5 << ", action: fail, thrusters: [5]}\n  - {time: " << now + 1.5
      << ", action: clear, thrusters: [5]}\n";
  }
  hov::test::ToolRun scheduled = fault_tool(dir, {"--domain", d, "schedule", schedule.string()});
  ASSERT_EQ(scheduled.status, 0) << scheduled.err;
  EXPECT_NE(scheduled.out.find("thruster 5 efficiency 0.000"), std::string::npos) << scheduled.out;
  EXPECT_NE(scheduled.out.find("thruster 5 efficiency 1.000"), std::string::npos) << scheduled.out;

  // A silent fault: the vehicle applies it, the allocator is not told (its handled state stays 1).
  hov::test::ToolRun silent = fault_tool(dir, {"--domain", d, "fail", "6", "--silent"});
  ASSERT_EQ(silent.status, 0) << silent.err;
  EXPECT_NE(silent.out.find("thruster 6 efficiency 0.000 (silent)"), std::string::npos) << silent.out;
  observer.drain();
  ASSERT_FALSE(observer.allocations().empty());
  EXPECT_EQ(observer.allocations().back().handled_efficiency()[5], 1.0);

  // A detector's diagnosis (source detector, thruster 3 at 0.5): the allocator handles it, the
  // vehicle does not apply it (a diagnosis is what the motion suggests, not physics: before the
  // source field the vehicle applied every health sample), and hov_fault list says who told it.
  {
    hov::mw::Participant detector(domain);
    hov::mw::Writer<hov::msg::ThrusterHealthPubSubType> diagnosis(detector, hov::mw::topic::thruster_health);
    ASSERT_TRUE(hov::test::eventually([&] { return diagnosis.matched() >= 2; }, 20s));  // the vehicle, the allocator
    hov::msg::ThrusterHealth h;
    h.vehicle_id(1);
    h.thruster(2);
    h.efficiency(0.5);
    h.source(hov::msg::HEALTH_DETECTOR);
    diagnosis.write(h);
    ASSERT_TRUE(hov::test::eventually(
        [&] {
          observer.drain();
          return !observer.allocations().empty() && observer.allocations().back().handled_efficiency()[2] == 0.5;
        },
        20s));
    hov::test::ToolRun list = fault_tool(dir, {"--domain", d, "list"});
    ASSERT_EQ(list.status, 0) << list.err;
    EXPECT_TRUE(std::regex_search(list.out, std::regex("\\n3 +0\\.500 +1\\.000 +[^\\n]*detector 0\\.500[^\\n]*   fault\\n"))) << list.out;
    EXPECT_EQ(launch.err().find("thruster 3: efficiency 0.5"), std::string::npos) << "the vehicle applied a diagnosis";
  }

  // Clear: the allocator handles a healthy vehicle again ...
  hov::test::ToolRun clear = fault_tool(dir, {"--domain", d, "clear", "--all"});
  ASSERT_EQ(clear.status, 0) << clear.err;
  observer.drain();
  const std::uint64_t clear_sequence = observer.latest_sequence();
  ASSERT_TRUE(wait_state(clear_sequence + 30));
  // ... and every command that was not re-allocated is the fault-free pseudo-inverse of its wrench.
  const hov::sim::Scenario scenario = hov::sim::Scenario::load(kScenario).with_derived_seeds();
  hov::alloc::AllocatorParams pinv_only = scenario.allocator;
  pinv_only.method = hov::alloc::Method::kPseudoInverse;
  hov::alloc::Allocator fault_free;
  fault_free.configure(scenario.thrusters.normalised, pinv_only);
  int compared = 0;
  for (const auto& a : observer.allocations()) {
    const std::uint64_t k = a.header().source_sequence();
    if (k <= clear_sequence + 2 || a.reallocated()) continue;
    for (double w : a.handled_efficiency()) ASSERT_EQ(w, 1.0) << "sequence " << k;
    auto wrench = observer.wrenches().find(k);
    auto command = observer.commands().find(k);
    if (wrench == observer.wrenches().end() || command == observer.commands().end()) continue;
    const auto expected = fault_free.allocate(scenario.thrusters.normalise(hov::mw::to_eigen(wrench->second.tau())));
    for (int i = 0; i < 6; ++i) EXPECT_NEAR(command->second.thrust()[static_cast<std::size_t>(i)], expected.thrust(i), 1e-12);
    ++compared;
  }
  EXPECT_GT(compared, 10);
  std::printf("after the clear: %d commands equal the fault-free pseudo-inverse\n", compared);
  EXPECT_EQ(launch.wait_exit(120s), 0) << launch.err();
  // The allocator logged every transition.
  const std::string log = launch.err();
  EXPECT_NE(log.find("thruster 1: efficiency 1 -> 0.6"), std::string::npos);
  EXPECT_NE(log.find("thruster 5: efficiency 1 -> 0"), std::string::npos);
  EXPECT_NE(log.find("thruster 1: efficiency 0.6 -> 1"), std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(FaultTool, ListWaitsForTheVehiclesStateAndShowsWhatItApplies) {
  // Before: `list` printed once the allocator was heard and the health writers had settled
  // (1.5 s), whether or not the vehicle had been discovered: under AddressSanitizer's load the full
  // suite printed "-" for what the vehicle applies. Here the vehicle's state writer appears 4 s
  // after the list starts, while the allocator's status (at once) names the vehicle's incarnation,
  // as a real one does: the list must wait for the state and show thruster 2 at 0.700 applied (a
  // silent fault: handled 1.000, applied 0.700).
  const int domain = 225;
  const auto dir = hov::test::temp_dir("fault_list_slow_vehicle");
  hov::mw::Participant stand_in(domain);  // the allocator and the vehicle, as far as the list sees them
  hov::mw::Writer<hov::msg::AllocationStatusPubSubType> allocation(stand_in, hov::mw::topic::allocation_status);
  std::atomic<bool> done{false};
  std::thread vehicle([&] {
    hov::msg::AllocationStatus a;
    a.vehicle_id(1);
    a.header().source_incarnation(0x5eed);
    a.handled_efficiency(std::vector<double>(6, 1.0));
    a.reported_efficiency(std::vector<double>(6, 1.0));
    a.diagnosed_efficiency(std::vector<double>(6, 1.0));
    hov::msg::VehicleState st;
    st.vehicle_id(1);
    st.header().source_incarnation(0x5eed);
    st.thrust_applied(std::vector<double>(6, 0.0));
    st.true_efficiency({1.0, 0.7, 1.0, 1.0, 1.0, 1.0});
    std::unique_ptr<hov::mw::Writer<hov::msg::VehicleStatePubSubType>> state;
    const auto start = std::chrono::steady_clock::now();
    while (!done) {
      allocation.write(a);
      if (!state && std::chrono::steady_clock::now() - start > 4s) {
        state = std::make_unique<hov::mw::Writer<hov::msg::VehicleStatePubSubType>>(stand_in, hov::mw::topic::state);
      }
      if (state) state->write(st);
      std::this_thread::sleep_for(100ms);
    }
  });
  hov::test::ToolRun list = fault_tool(dir, {"--domain", std::to_string(domain), "--timeout", "20", "list"});
  done = true;
  vehicle.join();
  ASSERT_EQ(list.status, 0) << list.err;
  EXPECT_TRUE(std::regex_search(list.out, std::regex("\\n2 +1\\.000 +0\\.700 +- +fault\\n"))) << list.out;
  EXPECT_TRUE(std::regex_search(list.out, std::regex("\\n1 +1\\.000 +1\\.000 +-\\n"))) << list.out;
  std::filesystem::remove_all(dir);
}

}  // namespace
