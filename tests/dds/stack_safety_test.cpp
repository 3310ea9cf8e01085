// Issue 12: no stale, stray or restarted input can steer the vehicle. Each test runs the real-time
// stack of deploy/stacks/paper_a_realtime_resilient.yaml (scenario (a), 10 Hz, every stage
// restarted on failure, the vehicle included) and does to it one row of the issue's table after
// another, measuring on the vehicle's own clock (state sequences):
//   - stray samples from another participant (a state, a wrench, thruster commands before the first
//     state and with the live incarnation): nothing the vehicle applies changes;
//   - SIGSTOP for 3 s and SIGKILL (restarted by the launcher) of the reference, the observer, the
//     kinematics and dynamics controllers, the allocator and the vehicle: zero thrust within two
//     deadlines (5 periods, + 1 for the state already out), with the stage and input at fault in
//     hov/state.thrust_stop, and tracking within kRecoverySeconds of thrust coming back;
//   - two stacks with one vehicle id on one domain: both report it, and neither vehicle applies a
//     command of the other's incarnation.
//   - a 3 kHz flood of another vehicle's states: every zero thrust a reported stop, tracking after.
//   - the NMPC stack: a frozen reference and a killed NMPC, the same rules.
//   - a stage frozen for good (SIGSTOP, standing in for a deadlock in the middleware): its
//     `watchdog:` (5 s) aborts and restarts it; a stage starved of an input by a frozen stage
//     (--starved-exit) exits with status 3 and is restarted; the same rules once it is back.
//   - the recommended controller (issue 31, the resilient stack with --scenario recommended_a.yaml),
//     whose kinematics and reference stages also read the allocation status and the reference the
//     current estimate: the kinematics and reference killed and the allocator frozen after the
//     fault, the same rules.
// The figures are printed for docs/ARCHITECTURE.md. Own DDS domain ids 71, 73-76, 86, 157, 189.
#include <gtest/gtest.h>

#include <regex>

#include <cmath>
#include <thread>

#include "stack_disruption.hpp"

namespace {

using namespace std::chrono_literals;
using hov::test::DisruptionOutcome;
namespace msg = hov::msg;

using hov::test::kDeadlinePeriods;
using hov::test::kMaxPeriodsToZero;
using hov::test::kPeriod;
using hov::test::kRecoverySeconds;
using hov::test::kTrackingBound;
using hov::test::RealtimeStack;
const std::string kSource = HOV_SOURCE_DIR;

/// The safety goals of one disruption of a stage: zero thrust within two deadlines, told by whom,
/// and tracking within kRecoverySeconds of thrust coming back.
void expect_safe_and_recovered(RealtimeStack& stack, const DisruptionOutcome& o, std::uint32_t stage, std::uint32_t input) {
  const auto& t = stack.timeline();
  hov::test::print_outcome(t, o, kPeriod);
  if (std::getenv("HOV_TEST_DUMP") != nullptr) {  // the states around the disruption, for debugging
    for (std::size_t i = o.injected; i < t.size() && i < o.injected + 120; ++i) {
      std::printf("  %llu zero=%d stop=%u/%u err=%.3f\n", static_cast<unsigned long long>(t[i].sequence), t[i].zero_thrust,
                  t[i].stop_stage, t[i].stop_input, t[i].position_error);
    }
  }
  ASSERT_TRUE(o.zero.has_value()) << o.what << ": never zero thrust\n" << stack.log();
  EXPECT_LE(o.periods_to_zero(t), kMaxPeriodsToZero) << o.what;
  // Who reports the stop first, and the return of thrust and tracking, depend on the stack keeping
  // its rate (under ThreadSanitizer the vehicle's own deadline can expire before a stage's stop
  // arrives): real-time checks (kRealTimeAsserted).
  HOV_EXPECT_REAL_TIME(o.stop_stage == stage);
  HOV_EXPECT_REAL_TIME(o.stop_input == input);
  if (!hov::test::kRealTimeAsserted && !(o.back && o.recovered)) {
    std::printf("ThreadSanitizer build, real-time check not asserted: %s: thrust back and tracking again\n",
                o.what.c_str());
    return;
  }
  ASSERT_TRUE(o.back.has_value()) << o.what << ": thrust never came back\n" << stack.log();
  ASSERT_TRUE(o.recovered.has_value()) << o.what << ": never tracking again\n" << stack.log();
  HOV_EXPECT_REAL_TIME(o.recovery_seconds(t, kPeriod) <= kRecoverySeconds);
}

/// Every thrust the vehicle applied is finite and within [-1, 1].
void expect_thrust_bounded(const std::vector<hov::test::Observed>& timeline) {
  for (const auto& o : timeline) {
    for (double v : o.thrust) {
      ASSERT_TRUE(std::isfinite(v) && std::abs(v) <= 1.0) << "state " << o.sequence << ": thrust " << v;
    }
  }
}

TEST(StackSafety, StraySamplesChangeNothingTheVehicleApplies) {
  constexpr int kDomain = 75;
  constexpr double kStrayThrust = 0.9;  // no real command of scenario (a) has all six at 0.9
  hov::test::StrayPublisher stray(kDomain);
  RealtimeStack stack(kDomain, "stray", 30.0);
  // Thruster commands with sequence 5000 from before the first state (the vehicle's ceiling and
  // incarnation exist before step 0), until the stack runs.
  const std::uint64_t no_incarnation = 0x5eed;
  ASSERT_TRUE(hov::test::eventually(
      [&] {
        stray.command(1, 5000, no_incarnation, kStrayThrust);
        stack.observer().drain();
        return stack.timeline().size() > 30;
      },
      120s))
      << stack.log();
  ASSERT_TRUE(stack.wait_tracking(60s)) << stack.log();
  const std::size_t settled = stack.timeline().size();
  const std::uint64_t live = stack.timeline().back().incarnation;

  // One state 5000 periods ahead, far from the vehicle, of another incarnation and of the live one.
  stray.state(1, 5000, 0xbad, 50.0);
  std::this_thread::sleep_for(1s);
  stray.state(1, stack.timeline().back().sequence + 5000, live, 50.0);
  std::this_thread::sleep_for(1s);
  // One wrench with sequence 5000 (the allocator followed it and rejected every real one before).
  stray.wrench(1, 5000, live, 1e5);
  std::this_thread::sleep_for(1s);
  // Thruster commands with the live incarnation and the next sequence: from another writer.
  // (The sequence of the state the vehicle waits for, and the next: below and above its ceiling.)
  for (int i = 0; i < 10; ++i) {
    stack.observer().drain();
    stray.command(1, stack.timeline().back().sequence + (i % 2), live, kStrayThrust);
    std::this_thread::sleep_for(100ms);
  }
  // 5 s more of the run.
  const std::size_t last_stray = stack.timeline().size();
  ASSERT_TRUE(hov::test::eventually(
      [&] {
        stack.observer().drain();
        return stack.timeline().size() >= last_stray + 50;
      },
      60s))
      << stack.log();

  // The vehicle's states (the test's observer also reads the stray states it published itself).
  const auto& t = stack.timeline();
  expect_thrust_bounded(t);
  std::size_t zero_after = 0, stray_applied = 0, states = 0;
  double worst = 0.0;
  for (std::size_t i = settled; i < t.size(); ++i) {
    if (t[i].incarnation != live || t[i].sequence >= 5000) continue;
    ++states;
    if (t[i].zero_thrust) ++zero_after;
    if (!t[i].thrust.empty() && std::all_of(t[i].thrust.begin(), t[i].thrust.end(), [&](double v) { return v == kStrayThrust; })) {
      ++stray_applied;
    }
    worst = std::max(worst, t[i].position_error);
  }
  std::printf("stray samples: %zu states after settling, %zu at zero thrust, %zu with the stray command applied, "
              "max position error %.3f m\n",
              states, zero_after, stray_applied, worst);
  EXPECT_GE(states, 50u);
  EXPECT_EQ(stray_applied, 0u);
  HOV_EXPECT_REAL_TIME(zero_after == 0u);
  HOV_EXPECT_REAL_TIME(worst < kTrackingBound);
  // Every stage saw and rejected what was aimed at it.
  const auto& statuses = stack.observer().statuses();
  for (const char* name : {"observer", "reference", "kinematics", "dynamics", "allocator", "vehicle"}) {
    ASSERT_TRUE(statuses.count(name)) << name;
    EXPECT_GE(statuses.at(name).samples_rejected(), 1u) << name;
  }
  for (const char* name : {"observer", "reference", "kinematics", "dynamics", "allocator"}) {
    std::printf("%s: %llu rejected, %llu from a second writer\n", name,
                static_cast<unsigned long long>(statuses.at(name).samples_rejected()),
                static_cast<unsigned long long>(statuses.at(name).source_conflicts()));
    EXPECT_GE(statuses.at(name).source_conflicts(), 1u) << name << " did not see a second writer\n" << stack.log();
  }
}

TEST(StackSafety, AFloodOfAnotherVehiclesStatesLeavesTheVehicleSafe) {
  // Before: in 2 of 6 runs a 3 kHz hov/state flood of another vehicle id gave 8 periods of zero
  // thrust and one state 850 ms through the chain. A flood is not one stray sample: it costs every
  // process it reaches CPU (each sample is received and deserialised before the vehicle-id filter),
  // so the goal here is safety, not immunity: every applied thrust bounded, any zero thrust a
  // reported safety stop, tracking again within kRecoverySeconds after the flood.
  constexpr int kDomain = 71;
  hov::test::StrayPublisher stray(kDomain);
  RealtimeStack stack(kDomain, "flood", 40.0);
  ASSERT_TRUE(stack.wait_tracking(120s)) << stack.log();
  const std::size_t before = stack.timeline().size() - 1;
  const auto flood_end = std::chrono::steady_clock::now() + 3s;
  auto next = std::chrono::steady_clock::now();
  std::uint64_t sent = 0;
  while (std::chrono::steady_clock::now() < flood_end) {
    stray.state(7, sent++, 0xf100d, 1.0);
    next += std::chrono::microseconds(333);
    std::this_thread::sleep_until(next);
  }
  const std::size_t after = stack.timeline().size();
  ASSERT_TRUE(hov::test::eventually(
      [&] {
        stack.observer().drain();
        return stack.timeline().size() > after + 60;
      },
      60s));
  const auto& t = stack.timeline();
  expect_thrust_bounded(t);
  std::size_t zero = 0, unreported = 0;
  std::int64_t worst_gap_ns = 0;
  for (std::size_t i = before + 1; i < t.size(); ++i) {
    if (t[i].zero_thrust) ++zero;
    if (t[i].zero_thrust && t[i].stop_stage == msg::STAGE_NONE) ++unreported;
    worst_gap_ns = std::max(worst_gap_ns, t[i].publish_time_ns - t[i - 1].publish_time_ns);
  }
  DisruptionOutcome o;
  o.what = "hov/state flood, vehicle 7, 3 kHz, 3 s";
  o.injected = before;
  hov::test::analyse(t, o, hov::test::kTrackingHold, hov::test::scenario_a_tracking());
  std::printf("flood: %llu samples sent in 3 s; %zu of %zu states at zero thrust (%zu without a reported stop), "
              "longest gap between states %.0f ms\n",
              static_cast<unsigned long long>(sent), zero, t.size() - before - 1, unreported, 1e-6 * static_cast<double>(worst_gap_ns));
  EXPECT_EQ(unreported, 0u);
  // Tracking at the end (whether or not the flood forced a stop).
  HOV_EXPECT_REAL_TIME(hov::test::tracking_from(t, t.size() - hov::test::kTrackingHold - 1, hov::test::kTrackingHold,
                                                hov::test::scenario_a_tracking()));
  if (o.zero) {
    hov::test::print_outcome(t, o, kPeriod);
    HOV_EXPECT_REAL_TIME(o.recovered.has_value());
    if (o.recovered) HOV_EXPECT_REAL_TIME(o.recovery_seconds(t, kPeriod) <= kRecoverySeconds);
  }
  const auto& statuses = stack.observer().statuses();
  ASSERT_TRUE(statuses.count("observer"));
  EXPECT_GE(statuses.at("observer").samples_other_vehicle(), sent / 2) << "the flood did not reach the stack";
}

TEST(StackSafety, ReferenceAndObserverLossesStopTheVehicleAndTrackingReturns) {
  RealtimeStack stack(73, "ref_obs", 120.0);
  ASSERT_TRUE(stack.wait_tracking(120s)) << stack.log();
  const auto freeze_reference = stack.freeze_and_measure("reference", 3.0);
  expect_safe_and_recovered(stack, freeze_reference, msg::STAGE_KINEMATICS, msg::TRACE_REFERENCE);
  const auto kill_reference = stack.kill_and_measure("reference");
  expect_safe_and_recovered(stack, kill_reference, msg::STAGE_KINEMATICS, msg::TRACE_REFERENCE);
  const auto freeze_observer = stack.freeze_and_measure("observer", 3.0);
  expect_safe_and_recovered(stack, freeze_observer, msg::STAGE_KINEMATICS, msg::TRACE_CURRENT_ESTIMATE);
  const auto kill_observer = stack.kill_and_measure("observer");
  expect_safe_and_recovered(stack, kill_observer, msg::STAGE_KINEMATICS, msg::TRACE_CURRENT_ESTIMATE);
  expect_thrust_bounded(stack.timeline());
}

/// s of vehicle time from zero thrust to thrust again after a freeze for good: the watchdog (5 s),
/// the restart delay (0.5 s) and a restarted node's start (participant, discovery: 1-3 s).
constexpr double kWatchdogOutageSeconds = 15.0;

TEST(StackSafety, FrozenStagesAreRestartedByTheirWatchdogAndStarvedOnesByThemselves) {
  // The kinematics controller exits when starved 2.5 s (ten input deadlines): by the observer's
  // freeze below. The resilient stack's watchdog is 5 s.
  RealtimeStack stack(86, "watchdog", 150.0, hov::test::resilient_stack(), {"--arg", "kinematics=--starved-exit=2.5"});
  ASSERT_TRUE(stack.wait_tracking(120s)) << stack.log();
  const auto& t = stack.timeline();
  const auto outage = [&](const DisruptionOutcome& o) {
    return o.zero && o.back ? kPeriod * static_cast<double>(t[*o.back].sequence - t[*o.zero].sequence) : -1.0;
  };

  // The allocator frozen for good: the vehicle's deadline gives zero thrust, the watchdog restarts it.
  const auto frozen_allocator = stack.freeze_until_restarted("allocator");
  expect_safe_and_recovered(stack, frozen_allocator, msg::STAGE_VEHICLE, msg::TRACE_THRUSTER_COMMAND);
  std::string log = stack.log();
  EXPECT_NE(log.find("allocator: no keep-alive for 5.0 s (watchdog): frozen or stuck; SIGABRT, SIGKILL after stop_timeout"),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("allocator killed by signal SIGABRT"), std::string::npos) << log;
  EXPECT_EQ(hov::test::started_pids(log, "allocator").size(), 2u);
  std::printf("frozen allocator: thrust back %.1f s after zero thrust\n", outage(frozen_allocator));
  HOV_EXPECT_REAL_TIME(outage(frozen_allocator) <= kWatchdogOutageSeconds);

  // The observer frozen for good: the kinematics controller stops (its estimate is stale) and,
  // starved, exits with status 3; the observer's watchdog restarts it; both come back.
  const auto frozen_observer = stack.freeze_until_restarted("observer");
  expect_safe_and_recovered(stack, frozen_observer, msg::STAGE_KINEMATICS, msg::TRACE_CURRENT_ESTIMATE);
  log = stack.log();
  // It exits once starved for --starved-exit (2.5 s), never before; the log gives the time measured.
  std::smatch starved;
  ASSERT_TRUE(std::regex_search(log, starved, std::regex(R"(starved of its inputs for ([0-9.]+) s)"))) << log;
  EXPECT_GE(std::stod(starved[1]), 2.5) << starved[0];
  EXPECT_NE(log.find("(first: hov/current_estimate): exiting with status 3 to be restarted (--starved-exit)"), std::string::npos)
      << log;
  EXPECT_NE(log.find("kinematics exited with status 3"), std::string::npos) << log;
  EXPECT_GE(hov::test::started_pids(log, "kinematics").size(), 2u);
  EXPECT_NE(log.find("observer: no keep-alive for 5.0 s (watchdog)"), std::string::npos) << log;
  std::printf("frozen observer: thrust back %.1f s after zero thrust (kinematics started %zu times)\n",
              outage(frozen_observer), hov::test::started_pids(log, "kinematics").size());
  HOV_EXPECT_REAL_TIME(outage(frozen_observer) <= kWatchdogOutageSeconds);
  // Nothing else was restarted.
  for (const char* other : {"reference", "dynamics", "vehicle", "recorder"}) {
    EXPECT_EQ(hov::test::started_pids(log, other).size(), 1u) << other;
  }
  expect_thrust_bounded(t);
}

TEST(StackSafety, ControllerAllocatorAndVehicleRestartsStopTheVehicleAndTrackingReturns) {
  RealtimeStack stack(76, "ctl_veh", 120.0);
  ASSERT_TRUE(stack.wait_tracking(120s)) << stack.log();
  const auto kill_kinematics = stack.kill_and_measure("kinematics");
  expect_safe_and_recovered(stack, kill_kinematics, msg::STAGE_DYNAMICS, msg::TRACE_SPEED_COMMAND);
  const auto kill_dynamics = stack.kill_and_measure("dynamics");
  expect_safe_and_recovered(stack, kill_dynamics, msg::STAGE_ALLOCATOR, msg::TRACE_WRENCH);
  const auto kill_allocator = stack.kill_and_measure("allocator");
  expect_safe_and_recovered(stack, kill_allocator, msg::STAGE_VEHICLE, msg::TRACE_THRUSTER_COMMAND);
  // The vehicle: its new incarnation numbers states from 0 again; every consumer follows it.
  const auto kill_vehicle = stack.kill_and_measure("vehicle");
  const auto& t = stack.timeline();
  hov::test::print_outcome(t, kill_vehicle, kPeriod);
  if (!hov::test::kRealTimeAsserted && !(kill_vehicle.back && kill_vehicle.recovered)) {
    std::printf("ThreadSanitizer build, real-time check not asserted: the restarted vehicle tracking again\n");
    return;
  }
  ASSERT_TRUE(kill_vehicle.back.has_value()) << stack.log();
  ASSERT_TRUE(kill_vehicle.recovered.has_value()) << stack.log();
  EXPECT_NE(t[*kill_vehicle.back].incarnation, t[kill_vehicle.injected].incarnation);
  HOV_EXPECT_REAL_TIME(kill_vehicle.recovery_seconds(t, kPeriod) <= kRecoverySeconds);
  // Thrust came back within a few periods of the new vehicle's first state (no outage as long as
  // the old vehicle's uptime, as before the fix).
  std::size_t first_new = kill_vehicle.injected + 1;
  while (first_new < t.size() && t[first_new].incarnation == t[kill_vehicle.injected].incarnation) ++first_new;
  ASSERT_LT(first_new, t.size());
  std::printf("restarted vehicle: thrust from its state %llu on\n",
              static_cast<unsigned long long>(t[*kill_vehicle.back].sequence));
  EXPECT_LE(t[*kill_vehicle.back].sequence, 2.0 * kDeadlinePeriods + 1.0);
  expect_thrust_bounded(t);
}

}  // namespace

namespace {

// The NMPC stack (deploy/stacks/nmpc_i_realtime_resilient.yaml, issue 14): the NMPC stage obeys the
// same rules. A frozen reference is a stale input (stop: kinematics, whose place the NMPC takes /
// hov/reference); a killed NMPC leaves the vehicle without commands (stop: vehicle /
// hov/thruster_command); after each, tracking returns.
TEST(StackSafety, NmpcStackReferenceFreezeAndNmpcRestartStopTheVehicleAndTrackingReturns) {
  RealtimeStack stack(189, "nmpc_safety", 120.0, kSource + "/deploy/stacks/nmpc_i_realtime_resilient.yaml");
  ASSERT_TRUE(stack.wait_tracking(120s)) << stack.log();
  const auto freeze_reference = stack.freeze_and_measure("reference", 3.0);
  expect_safe_and_recovered(stack, freeze_reference, msg::STAGE_KINEMATICS, msg::TRACE_REFERENCE);
  const auto kill_nmpc = stack.kill_and_measure("nmpc");
  expect_safe_and_recovered(stack, kill_nmpc, msg::STAGE_VEHICLE, msg::TRACE_THRUSTER_COMMAND);
  expect_thrust_bounded(stack.timeline());
}

TEST(StackSafety, TwoVehiclesWithOneIdAreReportedAndNeitherSteersTheOther) {
  constexpr int kDomain = 74;
  RealtimeStack first(kDomain, "twin_a", 40.0);
  ASSERT_TRUE(first.wait_tracking(120s)) << first.log();
  const std::uint64_t incarnation_a = first.timeline().back().incarnation;
  // The same stack again, vehicle id 1 on the same domain.
  RealtimeStack second(kDomain, "twin_b", 40.0);
  std::uint64_t incarnation_b = 0;
  ASSERT_TRUE(hov::test::eventually(
      [&] {
        first.observer().drain();
        for (const auto& o : first.timeline()) {
          if (o.incarnation != incarnation_a) incarnation_b = o.incarnation;
        }
        return incarnation_b != 0;
      },
      60s))
      << second.log();
  // 10 s of both vehicles.
  const std::size_t both_from = first.timeline().size();
  ASSERT_TRUE(hov::test::eventually(
      [&] {
        first.observer().drain();
        return first.timeline().size() > both_from + 200;
      },
      60s));
  const auto& t = first.timeline();
  std::size_t states_a = 0, states_b = 0, thrust_b = 0, b_timed_out = 0;
  double worst_a = 0.0;
  for (std::size_t i = both_from; i < t.size(); ++i) {
    if (t[i].incarnation == incarnation_a) {
      ++states_a;
      worst_a = std::max(worst_a, t[i].position_error);
    } else if (t[i].incarnation == incarnation_b) {
      ++states_b;
      if (!t[i].zero_thrust) ++thrust_b;
      if (t[i].stop_stage == msg::STAGE_VEHICLE) ++b_timed_out;
    }
  }
  std::printf("two vehicles with id 1: first %zu states (max position error %.3f m), second %zu states, %zu of them "
              "with thrust applied, %zu stopped by the vehicle itself (no command of its own incarnation)\n",
              states_a, worst_a, states_b, thrust_b, b_timed_out);
  EXPECT_GE(states_a, 80u);
  EXPECT_GE(states_b, 80u);
  // The second vehicle never applies the first stack's commands (all of them derive from the first
  // vehicle's states: the stages followed the vehicle that spoke first); the first keeps tracking.
  // (Real time: under ThreadSanitizer the first vehicle's states can pause beyond the source
  // timeout, and the stages then follow the second one for a while: its own commands, never the
  // first's, as the vehicle refuses commands of another incarnation.)
  HOV_EXPECT_REAL_TIME(thrust_b == 0u);
  HOV_EXPECT_REAL_TIME(b_timed_out + 2 >= states_b);
  HOV_EXPECT_REAL_TIME(worst_a < kTrackingBound);
  // Both stacks say so, loudly.
  const std::string needle = "a second writer keeps publishing";
  EXPECT_NE(first.log().find(needle), std::string::npos) << first.log();
  EXPECT_NE(second.log().find(needle), std::string::npos) << second.log();
}

}  // namespace

namespace {

// The recommended controller (issue 31) on the resilient stack: its kinematics stage keeps
// fault-aware limits from hov/allocation_status k-1, its reference stage the path governor (also on
// hov/current_estimate k-1), its dynamics stage the per-axis anti-windup. After the scenario's fault
// (50 s: the limits are the narrowed ones) the kinematics and the reference are killed (restarted
// by the launcher: the kinematics takes the latest handled fault state at once, the reference's
// governor starts again) and the allocator, whose status they read, is frozen for 3 s: each stops
// the vehicle as on the paper's stack, thrust and tracking return, nothing applied is NaN.
TEST(StackSafety, RecommendedStackKinematicsAndReferenceRestartsStopTheVehicleAndTrackingReturns) {
  const std::string scenario = kSource + "/deploy/scenarios/recommended_a.yaml";
  RealtimeStack stack(157, "recommended", 150.0, hov::test::resilient_stack(), {"--scenario", scenario});
  ASSERT_TRUE(stack.wait_tracking(120s)) << stack.log();
  constexpr std::uint64_t kAfterFault = 560;  // 56 s: the fault at 50 s handled, the limits narrowed
  ASSERT_TRUE(hov::test::eventually(
      [&] {
        if (!stack.alive()) return true;
        stack.observer().drain();
        return stack.timeline().back().sequence >= kAfterFault;
      },
      120s) && stack.alive())
      << stack.log();
  const auto kill_kinematics = stack.kill_and_measure("kinematics");
  expect_safe_and_recovered(stack, kill_kinematics, msg::STAGE_DYNAMICS, msg::TRACE_SPEED_COMMAND);
  const auto kill_reference = stack.kill_and_measure("reference");
  expect_safe_and_recovered(stack, kill_reference, msg::STAGE_KINEMATICS, msg::TRACE_REFERENCE);
  const auto freeze_allocator = stack.freeze_and_measure("allocator", 3.0);
  expect_safe_and_recovered(stack, freeze_allocator, msg::STAGE_VEHICLE, msg::TRACE_THRUSTER_COMMAND);
  const auto& t = stack.timeline();
  expect_thrust_bounded(t);
  for (const auto& o : t) {
    ASSERT_FALSE(std::isnan(o.position_error)) << "state " << o.sequence;
  }
  const std::string log = stack.log();
  EXPECT_EQ(hov::test::started_pids(log, "kinematics").size(), 2u) << log;
  EXPECT_EQ(hov::test::started_pids(log, "reference").size(), 2u) << log;
  for (const char* other : {"observer", "dynamics", "allocator", "vehicle"}) {
    EXPECT_EQ(hov::test::started_pids(log, other).size(), 1u) << other;
  }
}

}  // namespace
