// The distributed stack in real time (deploy/stacks/paper_a_realtime.yaml, 10 Hz): SIGKILL the
// allocator, or the dynamics controller, mid-run. Within two deadline periods the vehicle applies
// zero thrust, the kill shows in the logs and in the status counters, the launcher restarts the
// component (restart: on-failure) and tracking resumes without restarting anything else.
// Deadlines are counted in control periods of the vehicle's own clock (state sequence numbers), not
// in wall-clock time, so a loaded machine does not break the test; the wall-clock figures are
// printed for docs/BENCHMARKS.md. The same with every process on hov_participant_shm (Fast DDS
// data sharing for the control topics, issue 19): a data-sharing path must survive a killed peer
// as the UDP path does. Own DDS domain ids (61, 62; with data sharing 229, 230).
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "hov_msgsPubSubTypes.h"
#include "middleware/dds.hpp"
#include "middleware/lifecycle.hpp"
#include "stack_observer.hpp"

namespace {

using namespace std::chrono_literals;
const std::string kSource = HOV_SOURCE_DIR;
const std::string kLaunch = std::string(HOV_BIN_DIR) + "/hov_launch";
const std::string kStack = kSource + "/deploy/stacks/paper_a_realtime.yaml";
constexpr double kDeadlinePeriods = 2.5;  // deploy/config/*.yaml

/// Every component's last status in one line each (for failure messages).
std::string describe(const std::map<std::string, hov::msg::ComponentStatus>& statuses) {
  std::string out;
  for (const auto& [name, s] : statuses) {
    out += name + ": " + std::string(hov::mw::to_string(s.lifecycle_state())) + ", in " + std::to_string(s.samples_in()) + ", out " +
           std::to_string(s.samples_out()) + ", rejected " + std::to_string(s.samples_rejected()) + ", misses " +
           std::to_string(s.deadline_misses()) + "\n";
  }
  return out;
}

const char* const kComponents[] = {"vehicle", "observer", "reference", "kinematics", "dynamics", "allocator", "monitor"};

/// Kills `victim` with SIGKILL once the stack tracks, and checks the safety and recovery. With
/// `profile`, every process of the stack uses that participant profile (the observer stays on UDP).
/// `recovers` false: only the safety is asserted (zero thrust, the restart); whether thrust and
/// tracking came back is printed.
void kill_and_recover(int domain, const std::string& victim, const std::string& counting_component,
                      const std::string& profile = "", bool recovers = true) {
  const auto dir = hov::test::temp_dir("kill_" + victim + profile);
  const std::string duration = "40";
  hov::test::StackObserver observer(domain);
  std::vector<std::string> args = {kStack, "--domain", std::to_string(domain), "--log-level", "info", "--arg",
                                   "vehicle=--duration=" + duration, "--arg", "monitor=--duration=" + duration};
  for (const char* component : kComponents) {
    if (!profile.empty()) args.insert(args.end(), {"--arg", std::string(component) + "=--participant-profile=" + profile});
  }
  hov::test::ChildProcess launch(kLaunch, args, dir / "stdout.txt", dir / "stderr.txt");
  ASSERT_TRUE(launch.running());
  // Tracking: 10 s of the scenario with thrust applied.
  ASSERT_TRUE(observer.wait_for_state(100, 120s))
      << launch.err();
  const auto pids = hov::test::started_pids(launch.err(), victim);
  ASSERT_EQ(pids.size(), 1u) << launch.err();
  observer.drain();
  const std::uint64_t kill_sequence = observer.latest_sequence();
  const std::int64_t kill_time_ns = hov::mw::wall_time_ns();
  ASSERT_EQ(kill(pids[0], SIGKILL), 0);

  // Zero thrust, then the restart and thrust again.
  std::uint64_t zero_sequence = 0, resumed_sequence = 0;
  ASSERT_TRUE(hov::test::eventually(
      [&] {
        observer.drain();
        for (const auto& [k, o] : observer.observed()) {
          if (k > kill_sequence && o.zero_thrust && zero_sequence == 0) zero_sequence = k;
          if (zero_sequence != 0 && k > zero_sequence && !o.zero_thrust) {
            resumed_sequence = k;
            return true;
          }
        }
        return !recovers && zero_sequence != 0;
      },
      60s))
      << "kill at sequence " << kill_sequence << ", zero thrust at " << zero_sequence << "\n"
      << describe(observer.statuses()) << launch.err();
  const int status = launch.wait_exit(120s);
  observer.drain();
  for (const auto& [k, o] : observer.observed()) {
    if (resumed_sequence == 0 && k > zero_sequence && !o.zero_thrust) resumed_sequence = k;
  }
  const std::string log = launch.err();
  EXPECT_EQ(status, 0) << log;

  // Within two deadline periods of the kill the vehicle applied zero thrust (the state published
  // at kill_sequence was already out; each later state reports the thrust of the period before it).
  const auto periods_to_zero = static_cast<double>(zero_sequence - kill_sequence);
  EXPECT_LE(periods_to_zero, 2.0 * kDeadlinePeriods + 1.0);
  const double wall_ms = 1e-6 * static_cast<double>(observer.observed().at(zero_sequence).publish_time_ns - kill_time_ns);
  std::printf("%s killed at state %llu: zero thrust in state %llu (%.0f periods, %.0f ms wall clock), ", victim.c_str(),
              static_cast<unsigned long long>(kill_sequence), static_cast<unsigned long long>(zero_sequence),
              periods_to_zero, wall_ms);
  if (resumed_sequence != 0) {
    std::printf("thrust again in state %llu (%.1f s after the kill)\n", static_cast<unsigned long long>(resumed_sequence),
                0.1 * static_cast<double>(resumed_sequence - kill_sequence));
  } else {
    std::printf("no thrust again for the rest of the run\n");
  }

  // The launcher saw the kill and restarted only the victim.
  EXPECT_NE(log.find(victim + " killed by signal"), std::string::npos) << log;
  EXPECT_NE(log.find("restarting " + victim), std::string::npos) << log;
  EXPECT_EQ(hov::test::started_pids(log, victim).size(), 2u);
  for (const char* other : kComponents) {
    if (other != victim) {
      EXPECT_EQ(hov::test::started_pids(log, other).size(), 1u) << other;
    }
  }
  // The status counters show the missed deadlines.
  ASSERT_TRUE(observer.statuses().count(counting_component));
  EXPECT_GE(observer.statuses().at(counting_component).deadline_misses(), 1u);
  std::printf("%s status: %llu deadline misses\n", counting_component.c_str(),
              static_cast<unsigned long long>(observer.statuses().at(counting_component).deadline_misses()));

  // Tracking resumed: over the last 5 s the position error is back near the undisturbed level.
  double worst_recent = 0.0;
  int joined = 0;
  const std::uint64_t last = observer.latest_sequence();
  for (const auto& [k, o] : observer.observed()) {
    if (k + 50 > last && o.position_error >= 0.0) {
      worst_recent = std::max(worst_recent, o.position_error);
      ++joined;
    }
  }
  std::printf("max position error over the last 5 s: %.3f m (%d states)\n", worst_recent, joined);
  EXPECT_GT(joined, 25);
  if (recovers) {
    EXPECT_LT(worst_recent, 0.5);
  }
  if (!profile.empty()) {
    // After the restart, the restarted component and the one that counted the misses: how many of
    // their input writers go by data sharing (with recovery, all: kind ON cannot fall back).
    for (const std::string& name : {victim, counting_component}) {
      ASSERT_TRUE(observer.statuses().count(name)) << name;
      const auto& s = observer.statuses().at(name);
      if (recovers) {
        EXPECT_GT(s.inputs_matched(), 0u) << name;
        EXPECT_EQ(s.inputs_data_sharing(), s.inputs_matched()) << name;
      }
      std::printf("%s after the restart: %u of %u input writers by data sharing\n", name.c_str(), s.inputs_data_sharing(),
                  s.inputs_matched());
    }
  }
  std::filesystem::remove_all(dir);
}

TEST(StackRealtime, KilledAllocatorGivesZeroThrustAndTrackingResumesAfterItsRestart) {
  // The vehicle's thruster-command deadline passes: it applies zero thrust and counts the misses.
  kill_and_recover(61, "allocator", "vehicle");
}

TEST(StackRealtime, KilledDynamicsControllerGivesZeroThrustAndTrackingResumesAfterItsRestart) {
  // The allocator's wrench deadline passes: it commands zero thrust and counts the misses.
  kill_and_recover(62, "dynamics", "allocator");
}

// Fast DDS 2.9.1's data sharing does not reliably survive a SIGKILLed peer, so data sharing is on
// only in hov_participant_shm (latency work), never in the stacks' profile. What holds, and is
// asserted for both victims: zero thrust within two deadlines, the kill seen, the victim restarted.
TEST(StackRealtime, WithDataSharingAKilledAllocatorGivesZeroThrustAndIsRestarted) {
  // 3 of 3 runs (also with data sharing over a UDP-only participant): thrust comes back about 2 s
  // after the kill, then within about 3 s the restarted allocator's wrench reader has no matched
  // writer and the vehicle gets only commands older than its freshness window: zero thrust for the
  // rest of the run.
  kill_and_recover(229, "allocator", "vehicle", "hov_participant_shm", false);
}

TEST(StackRealtime, WithDataSharingAKilledDynamicsControllerGivesZeroThrustAndIsRestarted) {
  // Recovered fully in every run on the development machine; on CI once (2026-12-22) the restarted
  // dynamics controller received no input sample at all (in 0, out 0) and thrust never came back.
  kill_and_recover(230, "dynamics", "allocator", "hov_participant_shm", false);
}

}  // namespace
