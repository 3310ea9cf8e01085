// Chaos (issue 12): the real-time stack of deploy/stacks/paper_a_realtime_resilient.yaml (scenario
// (a), 10 Hz, every stage restarted on failure, every topic recorded) while a driver injects, at
// random (a seeded choice), SIGKILL and SIGSTOP/SIGCONT (1-3 s) of every stage, the vehicle
// included, stray samples (a state, a wrench, thruster commands from another participant) and
// floods (hov/state of another vehicle id at 3 kHz for 2 s). Each disruption comes once the stack
// tracks again after the one before.
//
// Checked from the recording (the recorder's MCAP files, read with record::McapReader), per state
// of every incarnation of the vehicle:
//   - the applied thrust is always finite and in [-1, 1];
//   - zero thrust comes within two deadlines (kMaxPeriodsToZero) of a stage's loss or freeze;
//   - one stray sample changes nothing applied (no zero thrust after it);
//   - tracking (hov::test::Tracking: error below 0.3 m or within 0.1 m of the undisturbed run)
//     returns within kRecoverySeconds (3 s) of thrust coming back, plus the time the kinematics
//     controller's speed-increment limits need, at the least, to take back the drift the outage
//     left (hov::test::catch_up_seconds: a 3 s freeze or a slow restart at a corner of the track
//     leaves the vehicle 1-2 m off, still moving away, and the paper's 0.05-0.1 m/s^2 limits make
//     taking that back a matter of 10-20 s, whatever the chain does; the rate counts the motion the
//     vehicle keeps for a second after the restart, see hov::test::drift_at_back);
//   - every state of every incarnation is in the recording (sequences 0..last, none missing);
// and from the launcher's log: no component crashed (the only deaths are the test's SIGKILLs).
// HOV_CHAOS_SECONDS (default 120) and HOV_CHAOS_SEED (default 12) set the run; the figures are
// printed for docs/ARCHITECTURE.md. Own DDS domain id 70 (HOV_CHAOS_DOMAIN for a second run).
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <fstream>
#include <random>
#include <regex>
#include <set>
#include <thread>

#include "record/mcap_reader.hpp"
#include "stack_disruption.hpp"

namespace {

using namespace std::chrono_literals;
using hov::test::DisruptionOutcome;
using hov::test::Observed;
namespace msg = hov::msg;

const int kDomain = std::getenv("HOV_CHAOS_DOMAIN") != nullptr ? std::atoi(std::getenv("HOV_CHAOS_DOMAIN")) : 70;

enum class Kind { kill, freeze, stray_state, stray_wrench, stray_command, flood };
const char* const kStages[] = {"vehicle", "observer", "reference", "kinematics", "dynamics", "allocator"};

struct Injection {
  Kind kind;
  std::string stage;  // kill, freeze
  std::int64_t wall_ns = 0;  // when it began (CLOCK_REALTIME, as the states' publish_time_ns)
  std::int64_t end_ns = 0;   // when it ended (SIGCONT, end of the flood)
  std::string what;
};

template <class Sample, class PubSub>
bool decode(const hov::record::McapMessage& m, Sample& out) {
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(m.size));
  std::memcpy(payload.data, m.data, m.size);
  payload.length = static_cast<std::uint32_t>(m.size);
  PubSub type;
  return type.deserialize(&payload, &out);
}

/// What the chain computed for one state (incarnation, sequence), for the trace of a failed recovery.
struct ChainStep {
  std::array<double, 4> pose{}, speed{}, command{}, wrench{};
  std::uint32_t command_stop = 0, wrench_stop = 0;
  bool has_command = false, has_wrench = false;
};
using ChainTrace = std::map<std::pair<std::uint64_t, std::uint64_t>, ChainStep>;

/// The vehicle's states from the recording files, in log-time order, with the position error against
/// the reference of the same incarnation and sequence; the samples the test itself published are
/// left out (their incarnations and sequences are known).
std::vector<Observed> recorded_timeline(const std::vector<std::filesystem::path>& files,
                                        const std::set<std::uint64_t>& stray_incarnations, ChainTrace& trace) {
  struct Logged {
    std::uint64_t log_time;
    Observed o;
    std::array<double, 4> pose;
  };
  std::vector<Logged> states;
  std::map<std::pair<std::uint64_t, std::uint64_t>, std::array<double, 4>> references;
  for (const auto& file : files) {
    hov::record::McapReader reader(file.string());
    reader.read([&](const hov::record::McapMessage& m) {
      const std::string& topic = reader.channels().at(m.channel_id).topic;
      if (topic == "hov/state") {
        msg::VehicleState s;
        if (!decode<msg::VehicleState, msg::VehicleStatePubSubType>(m, s) || s.vehicle_id() != 1) return;
        if (stray_incarnations.count(s.header().source_incarnation()) || s.header().source_sequence() >= 5000) return;
        Logged l{m.log_time, {}, s.pose()};
        l.o.sequence = s.header().source_sequence();
        l.o.incarnation = s.header().source_incarnation();
        l.o.publish_time_ns = s.header().publish_time_ns();
        l.o.timed_out = s.thrust_timed_out();
        l.o.stop_stage = s.thrust_stop().stage();
        l.o.stop_input = s.thrust_stop().input();
        l.o.thrust = s.thrust_applied();
        l.o.zero_thrust = std::all_of(l.o.thrust.begin(), l.o.thrust.end(), [](double v) { return v == 0.0; });
        ChainStep& step = trace[{l.o.incarnation, l.o.sequence}];
        step.pose = s.pose();
        step.speed = s.speed_through_water();
        states.push_back(l);
      } else if (topic == "hov/speed_command") {
        msg::SpeedCommand c;
        if (!decode<msg::SpeedCommand, msg::SpeedCommandPubSubType>(m, c) || c.vehicle_id() != 1) return;
        ChainStep& step = trace[{c.header().source_incarnation(), c.header().source_sequence()}];
        step.command = c.speed();
        step.command_stop = c.header().stop().stage();
        step.has_command = true;
      } else if (topic == "hov/wrench") {
        msg::Wrench w;
        if (!decode<msg::Wrench, msg::WrenchPubSubType>(m, w) || w.vehicle_id() != 1) return;
        if (stray_incarnations.count(w.header().source_incarnation()) || w.header().source_sequence() >= 5000) return;
        ChainStep& step = trace[{w.header().source_incarnation(), w.header().source_sequence()}];
        step.wrench = w.tau();
        step.wrench_stop = w.header().stop().stage();
        step.has_wrench = true;
      } else if (topic == "hov/reference") {
        msg::Reference r;
        if (!decode<msg::Reference, msg::ReferencePubSubType>(m, r) || r.points().empty()) return;
        references[{r.header().source_incarnation(), r.header().source_sequence()}] = r.points()[0].pose();
      }
    });
  }
  std::stable_sort(states.begin(), states.end(), [](const Logged& a, const Logged& b) { return a.log_time < b.log_time; });
  std::vector<Observed> timeline;
  std::set<std::pair<std::uint64_t, std::uint64_t>> seen;
  for (auto& l : states) {
    if (!seen.insert({l.o.incarnation, l.o.sequence}).second) continue;  // a repeat (none in real time)
    auto r = references.find({l.o.incarnation, l.o.sequence});
    if (r != references.end()) {
      double sq = 0.0;
      for (int i = 0; i < 3; ++i) sq += (l.pose[i] - r->second[i]) * (l.pose[i] - r->second[i]);
      l.o.position_error = std::sqrt(sq);
    }
    timeline.push_back(l.o);
  }
  return timeline;
}

/// The index of the last state published before `wall_ns` (0 if none).
std::size_t state_before(const std::vector<Observed>& timeline, std::int64_t wall_ns) {
  std::size_t index = 0;
  for (std::size_t i = 0; i < timeline.size(); ++i) {
    if (timeline[i].publish_time_ns <= wall_ns) index = i;
  }
  return index;
}

/// The states of a disruption that did not recover in time, with what the chain made of each one.
void print_trace(const std::vector<Observed>& t, const ChainTrace& trace, const DisruptionOutcome& o, std::size_t end) {
  std::printf("  seq   inc  error  zero stop | pose x y z psi | nu_r u v w r | command u v w r (stop) | wrench X Y Z N (stop)\n");
  const std::size_t last = std::min({end, t.size(), o.injected + 400});
  for (std::size_t i = o.injected >= 5 ? o.injected - 5 : 0; i < last; ++i) {
    const Observed& s = t[i];
    const auto it = trace.find({s.incarnation, s.sequence});
    const ChainStep step = it != trace.end() ? it->second : ChainStep{};
    std::printf("%5llu %5llx %6.3f %d %d/%d | %7.2f %7.2f %6.2f %6.2f | %6.3f %6.3f %6.3f %6.3f | %6.3f %6.3f %6.3f %6.3f (%u%s) | "
                "%8.0f %8.0f %8.0f %8.0f (%u%s)\n",
                static_cast<unsigned long long>(s.sequence), static_cast<unsigned long long>(s.incarnation & 0xfffff),
                s.position_error, s.zero_thrust ? 1 : 0, s.stop_stage, s.stop_input, step.pose[0], step.pose[1], step.pose[2],
                step.pose[3], step.speed[0], step.speed[1], step.speed[2], step.speed[3], step.command[0], step.command[1],
                step.command[2], step.command[3], step.command_stop, step.has_command ? "" : " none", step.wrench[0],
                step.wrench[1], step.wrench[2], step.wrench[3], step.wrench_stop, step.has_wrench ? "" : " none");
  }
}

double env_or(const char* name, double fallback) {
  const char* value = std::getenv(name);
  return value != nullptr ? std::atof(value) : fallback;
}

TEST(StackChaos, RandomKillsFreezesStraysAndFloodsKeepTheVehicleSafe) {
  const double seconds = env_or("HOV_CHAOS_SECONDS", 120.0);
  const auto seed = static_cast<std::uint32_t>(env_or("HOV_CHAOS_SEED", 12.0));
  std::mt19937 random(seed);
  hov::test::StrayPublisher stray(kDomain);
  // The vehicle's scenario outlasts the run (a restarted vehicle starts it again); the test ends it.
  hov::test::RealtimeStack stack(kDomain, "chaos", seconds + 600.0);
  // Under ThreadSanitizer the stack may never track at 10 Hz (kRealTimeAsserted): the disruptions
  // still run, and every safety check below stays an assertion.
  const bool tracking = stack.wait_tracking(120s);
  if (hov::test::kRealTimeAsserted) {
    ASSERT_TRUE(tracking) << stack.log();
  }
  HOV_EXPECT_REAL_TIME(tracking);

  const std::set<std::uint64_t> stray_incarnations = {0xbad};
  std::vector<Injection> injections;
  int kills = 0;
  std::size_t last_injected = 0;  // timeline index of the last disruption
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  auto next_progress = std::chrono::steady_clock::now() + 30s;
  std::ofstream driver_log(stack.dir() / "chaos_driver.log");
  while (std::chrono::steady_clock::now() < end) {
    stack.observer().drain();
    if (!stack.wait_tracking(60s, injections.empty() ? 0 : last_injected)) {
      ADD_FAILURE() << "not tracking 60 s after " << (injections.empty() ? "the start" : injections.back().what);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(500 + random() % 1500));
    // Still tracking after the pause: an episode of its own in between (a 0.3 s stall of the
    // vehicle a second after a flood, seen once in 30 minutes) must be over before the next
    // disruption, or the two outcomes run into each other.
    if (!stack.wait_tracking(60s, last_injected)) {
      ADD_FAILURE() << "not tracking 60 s after " << (injections.empty() ? "the start" : injections.back().what);
      break;
    }
    Injection in;
    const int pick = static_cast<int>(random() % 100);
    in.kind = pick < 35 ? Kind::kill : pick < 65 ? Kind::freeze : pick < 75 ? Kind::stray_state : pick < 83 ? Kind::stray_wrench
              : pick < 91 ? Kind::stray_command : Kind::flood;
    in.stage = kStages[random() % 6];
    stack.observer().drain();
    const Observed last = stack.timeline().back();
    last_injected = stack.timeline().size() - 1;
    in.wall_ns = hov::mw::wall_time_ns();
    switch (in.kind) {
      case Kind::kill:
        in.what = "SIGKILL " + in.stage;
      {
        const std::size_t starts = hov::test::started_pids(stack.log(), in.stage).size();
        kill(hov::test::current_pid(stack.log(), in.stage), SIGKILL);
        ++kills;
        // Wait for the launcher's restart before anything else (its log names the new pid).
        EXPECT_TRUE(hov::test::eventually(
            [&] { return hov::test::started_pids(stack.log(), in.stage).size() > starts; }, 20s))
            << in.stage << " not restarted";
        break;
      }
      case Kind::freeze: {
        const double hold = 1.0 + static_cast<double>(random() % 2001) / 1000.0;
        in.what = "SIGSTOP " + in.stage + " " + std::to_string(hold).substr(0, 4) + " s";
        const pid_t pid = hov::test::current_pid(stack.log(), in.stage);
        kill(pid, SIGSTOP);
        std::this_thread::sleep_for(std::chrono::duration<double>(hold));
        kill(pid, SIGCONT);
        break;
      }
      case Kind::stray_state:
        in.what = "stray state";
        stray.state(1, 5000, 0xbad, 50.0);
        stray.state(1, last.sequence + 5000, last.incarnation, 50.0);
        break;
      case Kind::stray_wrench:
        in.what = "stray wrench";
        stray.wrench(1, last.sequence + 5000, last.incarnation, 1e5);
        break;
      case Kind::stray_command:
        in.what = "stray thruster commands";
        for (int i = 0; i < 5; ++i) {
          stray.command(1, last.sequence + static_cast<std::uint64_t>(i), last.incarnation, 0.9);
          std::this_thread::sleep_for(20ms);
        }
        break;
      case Kind::flood: {
        in.what = "hov/state flood, vehicle 7, 3 kHz, 2 s";
        const auto flood_end = std::chrono::steady_clock::now() + 2s;
        auto next = std::chrono::steady_clock::now();
        for (std::uint64_t k = 0; std::chrono::steady_clock::now() < flood_end; ++k) {
          stray.state(7, k, 0xf100d, 1.0);
          next += std::chrono::microseconds(333);
          std::this_thread::sleep_until(next);
        }
        break;
      }
    }
    in.end_ns = hov::mw::wall_time_ns();
    injections.push_back(in);
    driver_log << in.wall_ns << ' ' << in.end_ns << ' ' << in.what << std::endl;  // CLOCK_REALTIME ns, as publish_time_ns
    if (std::chrono::steady_clock::now() >= next_progress) {  // a line every 30 s, the rest in the run folder
      next_progress += 30s;
      std::printf("[chaos] %zu disruptions, %.0f s left (each in %s)\n", injections.size(),
                  std::chrono::duration<double>(end - std::chrono::steady_clock::now()).count(),
                  (stack.dir() / "chaos_driver.log").c_str());
      std::fflush(stdout);
    }
  }
  stack.wait_tracking(60s, last_injected);
  // Stop the run (SIGTERM to the launcher: the recorder closes its files).
  kill(stack.launcher().pid(), SIGTERM);
  const int status = stack.launcher().wait_exit(60s);
  const std::string log = stack.log();
  EXPECT_TRUE(status == 0 || status == 143) << "launcher exit status " << status << "\n" << log;

  // No component crashed: the only deaths are the test's SIGKILLs (signal 9), none by 6 or 11.
  const std::regex death("killed by signal (SIG[A-Z]+)"), failure("exited with status [1-9]");
  int deaths = 0;
  for (auto it = std::sregex_iterator(log.begin(), log.end(), death); it != std::sregex_iterator(); ++it) {
    ++deaths;
    EXPECT_EQ((*it)[1].str(), "SIGKILL") << log;
  }
  EXPECT_EQ(deaths, kills) << log;
  EXPECT_FALSE(std::regex_search(log, failure)) << "a component failed\n" << log;

  // The recording.
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(stack.dir())) {
    if (entry.path().extension() == ".mcap") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  ASSERT_FALSE(files.empty()) << log;
  ChainTrace trace;
  const std::vector<Observed> t = recorded_timeline(files, stray_incarnations, trace);
  ASSERT_GT(t.size(), static_cast<std::size_t>(seconds * 5)) << log;

  // Thrust always finite and in [-1, 1].
  for (const auto& o : t) {
    for (double v : o.thrust) ASSERT_TRUE(std::isfinite(v) && std::abs(v) <= 1.0) << "state " << o.sequence << ": " << v;
  }
  // Every state of every incarnation: sequences 0..last without a gap.
  std::map<std::uint64_t, std::set<std::uint64_t>> by_incarnation;
  for (const auto& o : t) by_incarnation[o.incarnation].insert(o.sequence);
  std::size_t missing = 0;
  std::string missing_list;  // the first few, as incarnation:sequence
  for (const auto& [incarnation, sequences] : by_incarnation) {
    const std::uint64_t last = *sequences.rbegin();
    missing += last + 1 - sequences.size();
    for (std::uint64_t k = 0; k <= last && missing_list.size() < 200; ++k) {
      if (sequences.count(k) != 0) continue;
      char item[48];
      std::snprintf(item, sizeof item, " %llx:%llu", static_cast<unsigned long long>(incarnation & 0xfffff),
                    static_cast<unsigned long long>(k));
      missing_list += item;
    }
  }
  EXPECT_EQ(missing, 0u) << "states missing from the recording (incarnation, in hex the low 20 bits, : sequence):"
                         << missing_list;

  // Each disruption, measured on the recorded states. The failures come first, one line each (a
  // CI log that keeps only the head of a test's output shows them), the table and the traces of
  // slow recoveries after them.
  double worst_periods_to_zero = 0.0, worst_recovery = 0.0;
  int stage_losses = 0, strays = 0, beyond_goal = 0;
  std::vector<DisruptionOutcome> outcomes;
  std::vector<std::string> notes;  // printed after the table
  std::vector<std::pair<std::size_t, std::size_t>> traced;  // (outcome, end of its window)
  for (std::size_t n = 0; n < injections.size(); ++n) {
    const Injection& in = injections[n];
    DisruptionOutcome o;
    o.what = in.what;
    o.injected = state_before(t, in.wall_ns);
    const std::size_t next = n + 1 < injections.size() ? state_before(t, injections[n + 1].wall_ns) + 1 : t.size();
    hov::test::analyse(t, o, hov::test::kTrackingHold, hov::test::scenario_a_tracking(), next);
    outcomes.push_back(o);
    const std::string where = "disruption " + std::to_string(n + 1) + " (" + in.what + ", after state " +
                              std::to_string(t[o.injected].sequence) + ")";
    const bool stage_loss = (in.kind == Kind::kill || in.kind == Kind::freeze) && in.stage != "vehicle";
    if (stage_loss) {
      ++stage_losses;
      if (!o.zero) {  // reported, and the other disruptions are still measured
        ADD_FAILURE() << where << ": no zero thrust";
        continue;
      }
      HOV_EXPECT_REAL_TIME(o.periods_to_zero(t) <= hov::test::kMaxPeriodsToZero);
      EXPECT_NE(o.stop_stage, msg::STAGE_NONE) << where << ": the zero thrust is not reported as a safety stop";
      worst_periods_to_zero = std::max(worst_periods_to_zero, o.periods_to_zero(t));
    }
    if (in.kind == Kind::stray_state || in.kind == Kind::stray_wrench || in.kind == Kind::stray_command) {
      ++strays;
      // One stray sample changes nothing: no zero thrust until the next disruption's start.
      std::size_t zero_states = 0;
      for (std::size_t i = o.injected + 1; i < next; ++i) zero_states += t[i].zero_thrust ? 1 : 0;
      if (zero_states > 0) {
        std::printf("%s: %zu states with zero thrust after it, the first stopped by %s / %s\n", where.c_str(),
                    zero_states, hov::test::stage_name(o.stop_stage), hov::test::input_name(o.stop_input));
      }
      HOV_EXPECT_REAL_TIME(zero_states == 0u);
      continue;
    }
    if (!o.zero) continue;
    if (!o.recovered) {
      std::printf("%s: not tracking again before the next disruption\n", where.c_str());
      HOV_EXPECT_REAL_TIME(o.recovered.has_value());
      traced.emplace_back(outcomes.size() - 1, next);
      continue;
    }
    const double recovery = o.recovery_seconds(t, hov::test::kPeriod);
    const hov::test::Drift drift =
        hov::test::drift_at_back(t, o, hov::test::kPeriod, hov::test::scenario_a_tracking());
    const double allowed = hov::test::kRecoverySeconds +
                           hov::test::catch_up_seconds(drift.drift, drift.rate, hov::test::scenario_a_acceleration());
    worst_recovery = std::max(worst_recovery, recovery);
    if (recovery > hov::test::kRecoverySeconds) {
      ++beyond_goal;
      char line[200];
      std::snprintf(line, sizeof line, "  %s beyond 3 s: %.1f s, drift %.2f m at %.2f m/s when thrust came back: allowed %.1f s",
                    in.what.c_str(), recovery, drift.drift, drift.rate, allowed);
      notes.emplace_back(line);
    }
    if (recovery > allowed) {
      std::printf("%s: recovery %.1f s, drift %.2f m, rate %.2f m/s\n", where.c_str(), recovery, drift.drift, drift.rate);
    }
    HOV_EXPECT_REAL_TIME(recovery <= allowed);
    if (recovery > allowed) traced.emplace_back(outcomes.size() - 1, next);
  }
  for (const auto& o : outcomes) hov::test::print_outcome(t, o, hov::test::kPeriod);
  for (const auto& line : notes) std::printf("%s\n", line.c_str());
  for (const auto& [index, window_end] : traced) {
    std::printf("trace of %s:\n", outcomes[index].what.c_str());
    print_trace(t, trace, outcomes[index], window_end);
  }
  std::printf("chaos: %.0f s, seed %u, %zu disruptions (%d stage losses, %d kills, %d stray samples), %zu states of %zu "
              "incarnations recorded in %zu files, %zu missing; worst periods to zero thrust %.0f, worst recovery %.1f s "
              "(%d beyond 3 s)\n",
              seconds, seed, injections.size(), stage_losses, kills, strays, t.size(), by_incarnation.size(),
              files.size(), missing, worst_periods_to_zero, worst_recovery, beyond_goal);
}

}  // namespace
