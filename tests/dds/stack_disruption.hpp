#pragma once
// Disrupting a running real-time stack and measuring what the vehicle did (tests/dds/stack_safety_test.cpp,
// tests/dds/stack_chaos_test.cpp): the launcher's children by name (SIGKILL, SIGSTOP/SIGCONT),
// stray samples from a participant of the test's own, and, from the vehicle's states, the periods
// to zero thrust and the time to recover.
//
// Figures are counted on the vehicle's own clock (state sequence numbers, 10 per second at 10 Hz),
// never in wall-clock thresholds, so a loaded machine slows a run without failing it.
#include <signal.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "hov_msgsPubSubTypes.h"
#include "middleware/dds.hpp"
#include "middleware/topics.hpp"
#include "sim/closed_loop.hpp"
#include "stack_observer.hpp"
#include "stack_support.hpp"

namespace hov::test {

/// The pid of the running instance of `component` (the launcher's last "started NAME (pid N)").
inline pid_t current_pid(const std::string& launcher_log, const std::string& component) {
  const auto pids = started_pids(launcher_log, component);
  return pids.empty() ? -1 : pids.back();
}

/// What one disruption did to the vehicle, from the states in arrival order (StackObserver::timeline()).
struct DisruptionOutcome {
  std::string what;
  std::size_t injected = 0;           ///< timeline index of the last state before the disruption
  std::optional<std::size_t> zero;     ///< first state after it with zero thrust applied
  std::optional<std::size_t> back;     ///< first state after `zero` with thrust again
  std::optional<std::size_t> recovered;  ///< first state from which tracking holds (see recovered_after)
  std::uint32_t stop_stage = 0, stop_input = 0;  ///< thrust_stop of the first zero state
  /// Periods from the disruption to zero thrust (sequence difference on the vehicle's clock; the
  /// number of states in between when the vehicle itself restarted).
  double periods_to_zero(const std::vector<Observed>& timeline) const {
    if (!zero) return -1.0;
    const Observed& a = timeline[injected];
    const Observed& b = timeline[*zero];
    return a.incarnation == b.incarnation ? static_cast<double>(b.sequence - a.sequence) : static_cast<double>(*zero - injected);
  }
  /// Seconds of vehicle time from thrust coming back to tracking (10 Hz: 0.1 s per state).
  double recovery_seconds(const std::vector<Observed>& timeline, double period) const {
    if (!back || !recovered) return -1.0;
    const Observed& a = timeline[*back];
    const Observed& b = timeline[*recovered];
    return a.incarnation == b.incarnation ? period * static_cast<double>(b.sequence - a.sequence)
                                          : period * static_cast<double>(*recovered - *back);
  }
};

/// "Tracking" at a state: its position error is at most max(bound, the undisturbed run's error at
/// the same state + margin). The undisturbed run is the in-process runner on the same scenario
/// (sim::ClosedLoop, stepped on demand): scenario (a) has errors well above 0.3 m of its own at
/// the polygon's corners after the fault, which no disruption should be blamed for.
class Tracking {
 public:
  Tracking(const std::string& scenario_file, double bound, double margin) : bound_(bound), margin_(margin) {
    sim::Scenario scenario = sim::Scenario::load(scenario_file).with_derived_seeds();
    scenario.duration = 1e5;  // stepped only as far as the states asked about
    loop_.configure(scenario);
  }
  double bound(std::uint64_t sequence) const {
    while (nominal_.size() <= sequence && !loop_.done()) nominal_.push_back(loop_.step().position_error);
    return sequence < nominal_.size() ? std::max(bound_, nominal_[sequence] + margin_) : bound_;
  }
  bool ok(const Observed& o) const { return !o.zero_thrust && o.position_error >= 0.0 && o.position_error <= bound(o.sequence); }

 private:
  double bound_, margin_;
  mutable sim::ClosedLoop loop_;
  mutable std::vector<double> nominal_;
};

/// Tracking holds from index i: the next `hold` states all have thrust and track.
inline bool tracking_from(const std::vector<Observed>& timeline, std::size_t i, std::size_t hold, const Tracking& tracking) {
  if (i + hold > timeline.size()) return false;
  for (std::size_t j = i; j < i + hold; ++j) {
    if (!tracking.ok(timeline[j])) return false;
  }
  return true;
}

/// s: the least time in which the kinematics controller's speed-increment limits (the paper's
/// constraint on the change of the commanded speed: at most `acceleration` m/s^2 on the slowest
/// translational axis) can take back a drift. A point at `drift` m from where it should be and
/// still moving away at `rate` m/s, its acceleration bounded by a, first stops (rate / a, drifting
/// rate^2 / 2a further) and then covers the distance d' (accelerating, then braking: 2 sqrt(d'/a)).
/// A rate towards the track counts as 0 (the bound stays an allowance, never below the drift's).
inline double catch_up_seconds(double drift, double rate, double acceleration) {
  const double v = std::max(rate, 0.0);
  const double d = std::max(drift, 0.0) + v * v / (2.0 * acceleration);
  return v / acceleration + 2.0 * std::sqrt(d / acceleration);
}

/// m: "recovered" also when the error is back within this of the error just before the disruption.
constexpr double kRecoveryMargin = 0.1;

/// Fills zero, back and recovered of `outcome` from the timeline as far as it goes, or up to the
/// state before index `end` (the next disruption).
inline void analyse(const std::vector<Observed>& timeline, DisruptionOutcome& outcome, std::size_t hold,
                    const Tracking& bound, std::size_t end = static_cast<std::size_t>(-1)) {
  const std::size_t size = std::min(timeline.size(), end);
  for (std::size_t i = outcome.injected + 1; i < size && !outcome.zero; ++i) {
    if (timeline[i].zero_thrust) {
      outcome.zero = i;
      outcome.stop_stage = timeline[i].stop_stage;
      outcome.stop_input = timeline[i].stop_input;
    }
  }
  if (!outcome.zero) return;
  for (std::size_t i = *outcome.zero + 1; i < size && !outcome.back; ++i) {
    if (!timeline[i].zero_thrust) outcome.back = i;
  }
  if (!outcome.back) return;
  // Recovered: tracking (see Tracking), or as close to the reference as just before the
  // disruption (+ the margin): a disruption at a corner of the track, where the error is large of
  // its own, is recovered once the vehicle is back where it was.
  const double before = timeline[outcome.injected].position_error;
  auto back_to_before = [&](std::size_t from) {
    if (before < 0.0 || from + hold > size) return false;
    for (std::size_t j = from; j < from + hold; ++j) {
      if (timeline[j].zero_thrust || timeline[j].position_error < 0.0 ||
          timeline[j].position_error > before + kRecoveryMargin) {
        return false;
      }
    }
    return true;
  };
  for (std::size_t i = *outcome.back; i < size && !outcome.recovered; ++i) {
    if (tracking_from(timeline, i, hold, bound) || back_to_before(i)) outcome.recovered = i;
  }
}

inline const char* stage_name(std::uint32_t stage) {
  static const char* names[] = {"none", "vehicle", "reference", "observer", "kinematics", "dynamics", "allocator"};
  return stage < 7 ? names[stage] : "?";
}
inline const char* input_name(std::uint32_t input) {
  static const char* names[] = {"none", "hov/state", "hov/reference", "hov/current_estimate", "hov/speed_command",
                                "hov/wrench", "hov/thruster_command", "hov/allocation_status"};
  return input < 8 ? names[input] : "?";
}

/// The position error when the disruption came, its peak until tracking, and the seconds (vehicle
/// time) from thrust coming back until the error is within 0.05 m of where it was before.
struct ErrorProfile {
  double before = -1.0, peak = -1.0, settle_seconds = -1.0;
};
inline ErrorProfile error_profile(const std::vector<Observed>& timeline, const DisruptionOutcome& o, double period) {
  ErrorProfile p;
  p.before = timeline[o.injected].position_error;
  if (!o.back) return p;
  const std::size_t last = o.recovered ? *o.recovered + 1 : timeline.size();
  for (std::size_t i = o.injected; i < last; ++i) p.peak = std::max(p.peak, timeline[i].position_error);
  for (std::size_t i = *o.back; i < timeline.size(); ++i) {
    if (timeline[i].position_error >= 0.0 && timeline[i].position_error <= std::max(p.before, 0.0) + 0.05) {
      p.settle_seconds = period * static_cast<double>(i - *o.back);
      break;
    }
  }
  return p;
}

/// The drift an outage left when thrust came back (m) and the rate at which the error was still
/// growing (m/s). The drift is counted beyond the error the vehicle should be back to: the one just
/// before the disruption or, when the vehicle itself restarted (a new incarnation: a new run from
/// the scenario's start, whose errors have nothing to do with the old run's), the tracking bound of
/// the new run at that state. Both are taken at the first state from thrust back whose error is
/// known (a lost or restarted reference leaves states without one in the recording). The rate is
/// the larger of the growth over the kRateStates periods before that state and the growth over
/// the kRestartSeconds after it: the chain restarts from the live speed, so for a while the vehicle
/// keeps the motion it coasted with, and at a corner of the track (the reference turned during the
/// outage, or turns just after it: the restarted MPC has lost the preview it would have turned
/// with) that motion takes it away from the reference until the increment limits have turned it.
struct Drift {
  double drift = 0.0, rate = 0.0;
};
constexpr std::size_t kRateStates = 3;
constexpr double kRestartSeconds = 1.0;
inline Drift drift_at_back(const std::vector<Observed>& timeline, const DisruptionOutcome& o, double period,
                           const Tracking& tracking) {
  Drift d;
  if (!o.back) return d;
  std::size_t known = *o.back;
  while (known < timeline.size() && timeline[known].position_error < 0.0) ++known;
  if (known >= timeline.size()) return d;
  const Observed& at = timeline[known];
  const double before = timeline[o.injected].incarnation == at.incarnation ? std::max(timeline[o.injected].position_error, 0.0)
                                                                           : tracking.bound(at.sequence);
  d.drift = std::max(at.position_error - before, 0.0);
  if (known >= kRateStates && timeline[known - kRateStates].position_error >= 0.0 &&
      timeline[known - kRateStates].incarnation == at.incarnation) {
    d.rate = (at.position_error - timeline[known - kRateStates].position_error) / (period * static_cast<double>(kRateStates));
  }
  const auto after = static_cast<std::size_t>(std::lround(kRestartSeconds / period));
  if (known + after < timeline.size() && timeline[known + after].position_error >= 0.0 &&
      timeline[known + after].incarnation == at.incarnation) {
    d.rate = std::max(d.rate, (timeline[known + after].position_error - at.position_error) / kRestartSeconds);
  }
  return d;
}

inline void print_outcome(const std::vector<Observed>& timeline, const DisruptionOutcome& o, double period) {
  const ErrorProfile e = error_profile(timeline, o, period);
  const double outage = o.zero && o.back ? static_cast<double>(*o.back - *o.zero) : -1.0;
  std::printf("%-34s zero thrust after %2.0f periods (stop: %s / %s) for %3.0f periods; error %.3f m before, peak %.3f m, "
              "tracking (< bound) %.1f s and within 0.05 m of before %.1f s after thrust is back\n",
              o.what.c_str(), o.periods_to_zero(timeline), stage_name(o.stop_stage), input_name(o.stop_input), outage,
              e.before, e.peak, o.recovery_seconds(timeline, period), e.settle_seconds);
}

/// A participant of the test's own on the stack's domain, publishing samples a stage would not send.
class StrayPublisher {
 public:
  explicit StrayPublisher(int domain)
      : participant_(domain),
        state_(participant_, hov::mw::topic::state),
        wrench_(participant_, hov::mw::topic::wrench),
        command_(participant_, hov::mw::topic::thruster_command) {}

  /// Waits (up to 5 s) until the stack's readers of these topics have matched our writers.
  void wait_matched(int readers) {
    eventually([&] { return state_.matched() >= readers && wrench_.matched() >= 1 && command_.matched() >= 1; },
               std::chrono::seconds(5));
  }
  void state(unsigned vehicle, std::uint64_t sequence, std::uint64_t incarnation, double x) {
    msg::VehicleState s;
    address(s, vehicle, sequence, incarnation);
    s.pose({x, x, x, 0.0});
    s.thrust_applied(std::vector<double>(6, 0.0));
    s.true_efficiency(std::vector<double>(6, 1.0));
    state_.write(s);
  }
  void wrench(unsigned vehicle, std::uint64_t sequence, std::uint64_t incarnation, double value) {
    msg::Wrench w;
    address(w, vehicle, sequence, incarnation);
    w.tau({value, value, value, value});
    wrench_.write(w);
  }
  void command(unsigned vehicle, std::uint64_t sequence, std::uint64_t incarnation, double thrust) {
    msg::ThrusterCommand c;
    address(c, vehicle, sequence, incarnation);
    c.thrust(std::vector<double>(6, thrust));
    command_.write(c);
  }

 private:
  mw::Participant participant_;
  mw::Writer<msg::VehicleStatePubSubType> state_;
  mw::Writer<msg::WrenchPubSubType> wrench_;
  mw::Writer<msg::ThrusterCommandPubSubType> command_;
};

constexpr double kPeriod = 0.1;               // scenario (a) at 10 Hz
constexpr double kDeadlinePeriods = 2.5;      // deploy/config/*.yaml
/// Zero thrust within two deadlines of a loss (+ 1: the state already out when it happened).
constexpr double kMaxPeriodsToZero = 2.0 * kDeadlinePeriods + 1.0;
constexpr double kRecoverySeconds = 3.0;      // the goal, after the stage is back
constexpr double kTrackingBound = 0.3;        // m: "tracking" = position error below this ...
constexpr double kTrackingMargin = 0.1;       // m: ... or within this of the undisturbed run's ...
constexpr std::size_t kTrackingHold = 10;     // ... for this many consecutive states (1 s)

/// Tracking on scenario (a), the scenario of the resilient stack.
inline const Tracking& scenario_a_tracking() {
  static const Tracking tracking(std::string(HOV_SOURCE_DIR) + "/deploy/scenarios/a_qpso_mpc_hybrid.yaml", kTrackingBound,
                                 kTrackingMargin);
  return tracking;
}

/// m/s^2: the slowest translational speed change scenario (a)'s kinematics controller may command
/// (increment_max / control period: 0.005 m/s per 0.1 s in sway).
inline double scenario_a_acceleration() {
  static const double a = [] {
    const sim::Scenario scenario = sim::Scenario::load(std::string(HOV_SOURCE_DIR) + "/deploy/scenarios/a_qpso_mpc_hybrid.yaml");
    return scenario.kinematics.increment_max.head<3>().minCoeff() / scenario.control_period;
  }();
  return a;
}

/// deploy/stacks/paper_a_realtime_resilient.yaml: every stage restarted on failure, recorded.
inline std::string resilient_stack() { return std::string(HOV_SOURCE_DIR) + "/deploy/stacks/paper_a_realtime_resilient.yaml"; }

/// One real-time stack run under the launcher, with the test's observer on its domain.
class RealtimeStack {
  static constexpr std::chrono::seconds kSettleTimeout{60}, kOutcomeTimeout{40};

 public:
  /// `more_args`: further launcher arguments (e.g. "--arg", "kinematics=--starved-exit=2.5").
  RealtimeStack(int domain, const std::string& name, double duration, const std::string& stack = resilient_stack(),
                const std::vector<std::string>& more_args = {})
      : dir_(hov::test::temp_dir(name)),
        observer_(domain),
        launch_(std::string(HOV_BIN_DIR) + "/hov_launch", launcher_args(stack, domain, duration, dir_, more_args),
                dir_ / "stdout.txt", dir_ / "stderr.txt") {}
  /// The run's folder (recording, launcher logs) is removed, unless the test failed: then it is
  /// kept for reading and its path printed.
  ~RealtimeStack() {
    if (::testing::Test::HasFailure()) {
      std::printf("run kept in %s (recording, launcher stdout and stderr)\n", dir_.c_str());
    } else {
      std::filesystem::remove_all(dir_);
    }
  }

  static std::vector<std::string> launcher_args(const std::string& stack, int domain, double duration,
                                                const std::filesystem::path& dir, const std::vector<std::string>& more) {
    std::vector<std::string> args = {stack, "--domain", std::to_string(domain), "--arg",
                                     "vehicle=--duration=" + std::to_string(duration), "--arg",
                                     "monitor=--duration=" + std::to_string(duration), "--arg",
                                     "recorder=--output=" + (dir / "run.mcap").string()};
    args.insert(args.end(), more.begin(), more.end());
    return args;
  }
  hov::test::StackObserver& observer() { return observer_; }
  const std::vector<hov::test::Observed>& timeline() { return observer_.timeline(); }
  std::string log() const { return launch_.err(); }
  hov::test::ChildProcess& launcher() { return launch_; }
  const std::filesystem::path& dir() const { return dir_; }

  /// Waits until the start's transient is over (scenario (a): 10 s) and the last kTrackingHold
  /// states track.
  /// `after` (a timeline index, e.g. the last disruption's): only states from kMaxPeriodsToZero
  /// after it count, so a disruption whose effect has not shown yet is not taken for recovered.
  bool wait_tracking(std::chrono::seconds timeout, std::size_t after = 0) {
    return hov::test::eventually(
        [&] {
          if (!alive()) return true;  // fails below, at once
          observer_.drain();
          const auto& t = observer_.timeline();
          const auto first = after + static_cast<std::size_t>(kMaxPeriodsToZero) + 1;
          return t.size() > 100 && t.size() >= first + kTrackingHold + 1 &&
                 hov::test::tracking_from(t, t.size() - kTrackingHold - 1, kTrackingHold, scenario_a_tracking());
        },
        timeout) && alive();
  }
  /// The launcher still runs (a stack that ended early fails the test at once, not at every timeout).
  bool alive() { return launch_.wait_exit(std::chrono::seconds(0)) == -1; }
  /// Waits until the outcome is complete (tracking again) or the timeout.
  void wait_outcome(DisruptionOutcome& outcome, std::chrono::seconds timeout) {
    hov::test::eventually(
        [&] {
          if (!alive()) return true;
          observer_.drain();
          hov::test::analyse(observer_.timeline(), outcome, kTrackingHold, scenario_a_tracking());
          return outcome.recovered.has_value();
        },
        timeout);
  }
  /// Sends `signal` to the running instance of `component`; the outcome starts at the last state seen.
  DisruptionOutcome signal(const std::string& component, int sig, const std::string& what) {
    observer_.drain();
    DisruptionOutcome outcome;
    outcome.what = what;
    outcome.injected = observer_.timeline().size() - 1;
    const pid_t pid = hov::test::current_pid(log(), component);
    EXPECT_GT(pid, 0) << component;
    if (pid > 0) kill(pid, sig);
    return outcome;
  }
  /// SIGKILL (the launcher restarts it) and the measured outcome.
  DisruptionOutcome kill_and_measure(const std::string& component) {
    const bool tracking = wait_tracking(kSettleTimeout);
    if (!tracking) std::printf("not tracking before killing %s\n", component.c_str());
    HOV_EXPECT_REAL_TIME(tracking);
    DisruptionOutcome outcome = signal(component, SIGKILL, "SIGKILL " + component + ", restarted");
    wait_outcome(outcome, kOutcomeTimeout);
    return outcome;
  }
  /// SIGSTOP until the launcher has restarted it (its `watchdog:` expired), and the measured outcome.
  DisruptionOutcome freeze_until_restarted(const std::string& component) {
    const bool tracking = wait_tracking(kSettleTimeout);
    if (!tracking) std::printf("not tracking before freezing %s\n", component.c_str());
    HOV_EXPECT_REAL_TIME(tracking);
    const std::size_t starts = hov::test::started_pids(log(), component).size();
    DisruptionOutcome outcome = signal(component, SIGSTOP, "SIGSTOP " + component + " until its watchdog");
    const bool restarted = hov::test::eventually(
        [&] {
          observer_.drain();
          return hov::test::started_pids(log(), component).size() > starts;
        },
        kOutcomeTimeout);
    EXPECT_TRUE(restarted) << component << " was not restarted\n" << log();
    wait_outcome(outcome, kOutcomeTimeout);
    return outcome;
  }
  /// SIGSTOP for `seconds`, SIGCONT, and the measured outcome.
  DisruptionOutcome freeze_and_measure(const std::string& component, double seconds) {
    const bool tracking = wait_tracking(kSettleTimeout);
    if (!tracking) std::printf("not tracking before freezing %s\n", component.c_str());
    HOV_EXPECT_REAL_TIME(tracking);
    DisruptionOutcome outcome = signal(component, SIGSTOP, "SIGSTOP " + component + " for 3 s");
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < until) {
      observer_.drain();
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    kill(hov::test::current_pid(log(), component), SIGCONT);
    wait_outcome(outcome, kOutcomeTimeout);
    return outcome;
  }

 private:
  std::filesystem::path dir_;
  hov::test::StackObserver observer_;
  hov::test::ChildProcess launch_;
};

}  // namespace hov::test
