// hov_monitor at the end of a lockstep run: it keeps joining while samples still arrive after the
// vehicle has finalized, and when a step stays open it says which topics that step lacks.
//
// These tests publish the seven step topics and the vehicle's ComponentStatus themselves (DDS domains
// 211, 212, 215 and 217), so they control what arrives when: the vehicle says "finalized" while the last steps
// are still to come, as when a secured run on a loaded machine delivers them late (the CI failure
// of Multihost.SecuredLockstepAOnThreeHosts...: 1915 of 2000 steps joined 1 s after "finalized").
#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "hov_msgsPubSubTypes.h"
#include "middleware/dds.hpp"
#include "middleware/lifecycle.hpp"
#include "middleware/topics.hpp"
#include "stack_support.hpp"

namespace {

using namespace std::chrono_literals;
using namespace hov;

const std::string kBin = HOV_BIN_DIR;
const std::string kScenario = std::string(HOV_SOURCE_DIR) + "/deploy/scenarios/a_qpso_mpc_hybrid.yaml";
constexpr unsigned kVehicle = 1;
constexpr int kThrusters = 6;
constexpr int kReferencePoints = 20;  // at least the kinematics' horizon, which the monitor's limits require

/// Publishes the step topics of vehicle kVehicle, as the stack's stages do.
class StepPublisher {
 public:
  explicit StepPublisher(int domain)
      : participant_(domain),
        state_(participant_, hov::mw::topic::state),
        reference_(participant_, hov::mw::topic::reference),
        estimate_(participant_, hov::mw::topic::current_estimate),
        speed_(participant_, hov::mw::topic::speed_command),
        wrench_(participant_, hov::mw::topic::wrench),
        command_(participant_, hov::mw::topic::thruster_command),
        allocation_(participant_, hov::mw::topic::allocation_status),
        status_(participant_, hov::mw::topic::component_status) {}

  bool matched() const {
    return state_.matched() > 0 && reference_.matched() > 0 && estimate_.matched() > 0 && speed_.matched() > 0 &&
           wrench_.matched() > 0 && command_.matched() > 0 && allocation_.matched() > 0;
  }

  /// Every topic of step `k` except those named in `skip`; the state's x is 0.01 k (checked in the CSV).
  void step(std::uint64_t k, const std::string& skip = "") {
    const auto want = [&skip](const char* topic) { return skip.find(topic) == std::string::npos; };
    if (want("hov/state")) {
      msg::VehicleState s;
      test::address(s, kVehicle, k);
      s.pose({0.01 * static_cast<double>(k), 0.0, 0.0, 0.0});
      s.thrust_applied(std::vector<double>(kThrusters, 0.0));
      s.true_efficiency(std::vector<double>(kThrusters, 1.0));
      state_.write(s);
    }
    if (want("hov/reference")) {
      msg::Reference r;
      test::address(r, kVehicle, k);
      r.step_period(0.1);
      r.points(std::vector<msg::ReferencePoint>(kReferencePoints));
      reference_.write(r);
    }
    if (want("hov/current_estimate")) {
      msg::CurrentEstimate e;
      test::address(e, kVehicle, k);
      estimate_.write(e);
    }
    if (want("hov/speed_command")) {
      msg::SpeedCommand c;
      test::address(c, kVehicle, k);
      speed_.write(c);
    }
    if (want("hov/wrench")) {
      msg::Wrench w;
      test::address(w, kVehicle, k);
      wrench_.write(w);
    }
    if (want("hov/thruster_command")) {
      msg::ThrusterCommand c;
      test::address(c, kVehicle, k);
      c.thrust(std::vector<double>(kThrusters, 0.0));
      command_.write(c);
    }
    if (want("hov/allocation_status")) {
      msg::AllocationStatus a;
      test::address(a, kVehicle, k);
      a.handled_efficiency(std::vector<double>(kThrusters, 1.0));
      a.reported_efficiency(std::vector<double>(kThrusters, 1.0));
      a.diagnosed_efficiency(std::vector<double>(kThrusters, 1.0));
      allocation_.write(a);
    }
  }

  /// The vehicle's last status: the run is over on its side.
  void vehicle_finalized() {
    msg::ComponentStatus s;
    s.vehicle_id(kVehicle);
    s.component_name("vehicle");
    s.lifecycle_state(msg::LIFECYCLE_FINALIZED);
    status_.write(s);
  }

 private:
  mw::Participant participant_;
  mw::Writer<msg::VehicleStatePubSubType> state_;
  mw::Writer<msg::ReferencePubSubType> reference_;
  mw::Writer<msg::CurrentEstimatePubSubType> estimate_;
  mw::Writer<msg::SpeedCommandPubSubType> speed_;
  mw::Writer<msg::WrenchPubSubType> wrench_;
  mw::Writer<msg::ThrusterCommandPubSubType> command_;
  mw::Writer<msg::AllocationStatusPubSubType> allocation_;
  mw::Writer<msg::ComponentStatusPubSubType> status_;
};

struct MonitorRun {
  std::filesystem::path dir;
  std::unique_ptr<test::ChildProcess> process;
};

/// hov_monitor in lockstep mode on a 20-step run (2 s at 10 Hz), writing its CSV into a temp dir.
MonitorRun start_monitor(int domain, const std::string& name) {
  MonitorRun run;
  run.dir = test::temp_dir(name);
  run.process = std::make_unique<test::ChildProcess>(
      kBin + "/hov_monitor",
      std::vector<std::string>{"--scenario", kScenario, "--duration", "2", "--domain", std::to_string(domain),
                               "--vehicle-id", std::to_string(kVehicle), "--mode", "lockstep", "--csv",
                               (run.dir / "monitor.csv").string()},
      run.dir / "stdout.txt", run.dir / "stderr.txt");
  return run;
}

TEST(Monitor, KeepsJoiningWhileTheLastStepsArriveAfterTheVehicleHasFinalized) {
  StepPublisher publisher(211);
  MonitorRun monitor = start_monitor(211, "monitor_late_steps");
  ASSERT_TRUE(test::eventually([&] { return publisher.matched(); }, 20s)) << monitor.process->err();
  for (std::uint64_t k = 0; k < 10; ++k) publisher.step(k);
  publisher.vehicle_finalized();
  // The last 10 steps arrive over 2.5 s after "finalized": each gap (250 ms) within the 1 s grace,
  // the whole well beyond it. The monitor gave up 1 s after "finalized" before (13 of 20 steps).
  for (std::uint64_t k = 10; k < 20; ++k) {
    std::this_thread::sleep_for(250ms);
    publisher.step(k);
  }
  ASSERT_EQ(monitor.process->wait_exit(30s), 0) << monitor.process->err();
  EXPECT_NE(monitor.process->err().find("all 20 steps recorded"), std::string::npos) << monitor.process->err();
  const test::Csv csv = test::read_csv(monitor.dir / "monitor.csv");
  ASSERT_EQ(csv.rows.size(), 20u);
  const int x = csv.column("x");
  ASSERT_GE(x, 0);
  for (std::size_t k = 0; k < csv.rows.size(); ++k) {
    EXPECT_DOUBLE_EQ(csv.rows[k][static_cast<std::size_t>(x)], 0.01 * static_cast<double>(k));
  }
  std::filesystem::remove_all(monitor.dir);
}

TEST(Monitor, AStepThatStaysOpenIsNamedWithTheTopicsItLacks) {
  StepPublisher publisher(212);
  MonitorRun monitor = start_monitor(212, "monitor_open_step");
  ASSERT_TRUE(test::eventually([&] { return publisher.matched(); }, 20s)) << monitor.process->err();
  for (std::uint64_t k = 0; k < 20; ++k) publisher.step(k, k == 15 ? "hov/wrench hov/allocation_status" : "");
  publisher.vehicle_finalized();
  // Lockstep: a step that never completes is a failed run (exit 3), with the reason.
  ASSERT_EQ(monitor.process->wait_exit(30s), 3) << monitor.process->err();
  const std::string err = monitor.process->err();
  EXPECT_NE(err.find("19 of 20 steps recorded, 1 missing; step 15 lacks hov/wrench, hov/allocation_status; samples "
                     "lost in transit: none"),
            std::string::npos)
      << err;
  EXPECT_EQ(test::read_csv(monitor.dir / "monitor.csv").rows.size(), 19u);  // the complete steps after it too
  std::filesystem::remove_all(monitor.dir);
}

TEST(Monitor, StopSamplesOfStepsAlreadyJoinedDoNotKeepItWaiting) {
  StepPublisher publisher(215);
  MonitorRun monitor = start_monitor(215, "monitor_stop_samples");
  ASSERT_TRUE(test::eventually([&] { return publisher.matched(); }, 20s)) << monitor.process->err();
  for (std::uint64_t k = 0; k < 10; ++k) publisher.step(k);
  publisher.vehicle_finalized();
  // The stages still running after the vehicle ended repeat their stop outputs: the wrench and the
  // thruster command of the last step, every 100 ms. They bring nothing new: the monitor gives up
  // its grace after the last news (it waited as long as they came, until the launcher's timeout).
  const auto until = std::chrono::steady_clock::now() + 5s;
  while (std::chrono::steady_clock::now() < until && monitor.process->wait_exit(0s) == -1) {
    publisher.step(9, "hov/state hov/reference hov/current_estimate hov/speed_command hov/allocation_status");
    std::this_thread::sleep_for(100ms);
  }
  ASSERT_EQ(monitor.process->wait_exit(0s), 3) << "still running 5 s after the vehicle ended\n" << monitor.process->err();
  EXPECT_NE(monitor.process->err().find("10 of 20 steps recorded, 10 missing; step 10 lacks every topic"),
            std::string::npos)
      << monitor.process->err();
  std::filesystem::remove_all(monitor.dir);
}

}  // namespace

namespace {

// The monitor's lifecycle as the vehicle's start-up barrier reads it (DDS domain 217): inactive
// while its readers have no writers, ready once all seven have matched and settled. It used to say
// "active" in its first periodic status, 1 s after start, whatever had matched, so the barrier
// passed before the monitor could see step 0 (the lifecycle of common/middleware/lifecycle.hpp).
TEST(Monitor, SaysInactiveUntilItsReadersHaveMatchedThenReady) {
  constexpr int kDomain = 217;
  mw::Participant watcher(kDomain);
  mw::Reader<msg::ComponentStatusPubSubType> statuses(watcher, mw::topic::component_status, mw::queue());
  MonitorRun monitor = start_monitor(kDomain, "monitor_lifecycle");
  std::vector<msg::LifecycleState> seen;
  auto collect = [&] {
    msg::ComponentStatus s;
    while (statuses.take_next(s)) {
      if (s.component_name() == "monitor") seen.push_back(s.lifecycle_state());
    }
  };
  // No writer of any step topic for 3.5 s: three periodic statuses or more, every one inactive.
  const auto quiet_until = std::chrono::steady_clock::now() + 3500ms;
  while (std::chrono::steady_clock::now() < quiet_until) {
    collect();
    std::this_thread::sleep_for(50ms);
  }
  ASSERT_GE(seen.size(), 2u) << monitor.process->err();
  for (msg::LifecycleState state : seen) EXPECT_EQ(state, msg::LIFECYCLE_INACTIVE) << mw::to_string(state);
  // The step topics' writers appear: ready (published at once, not at the next status period).
  StepPublisher publisher(kDomain);
  EXPECT_TRUE(test::eventually(
      [&] {
        collect();
        return !seen.empty() && seen.back() == msg::LIFECYCLE_READY;
      },
      20s))
      << (seen.empty() ? "none" : mw::to_string(seen.back())) << "\n" << monitor.process->err();
  std::filesystem::remove_all(monitor.dir);
}

}  // namespace
