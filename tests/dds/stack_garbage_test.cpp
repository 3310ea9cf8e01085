// The real-time stack (deploy/stacks/paper_a_realtime.yaml, scenario (a), 10 Hz, 30 s, vehicle 1,
// started by hov_launch) while a second participant publishes garbage on every input topic of the
// stack for about 10 s: NaN, +/-infinity, 1e30, a wrong vehicle id, a thruster index / number of
// thrusters out of range, efficiencies outside [0, 1], a stuck value of 5, a sequence from the past,
// a sequence of 2^60, a negative or NaN source time. Only one field of each sample is bad; the
// others are those of the live run (sequence and time of the latest vehicle state), so the node
// must reject it for that field. No *valid* sample with a current sequence is ever published (an
// authenticated-looking valid sample is a DDS Security question, not garbage).
//
// Asserted: nothing garbage reaches a thruster (every vehicle state's thrust_applied and every
// allocator command: 6 entries, finite, in [-1, 1]; the physical fault state stays healthy), every
// node counts rejected samples and samples for another vehicle, and the stack keeps tracking: the
// launcher exits 0 at the end of the run, the monitor's "whole run" RMS position error stays below
// 0.5 m and the vehicle hardly ever runs without a thruster command (thrust_timed_out).
// Own DDS domain id 63.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "hov_msgsPubSubTypes.h"
#include "middleware/dds.hpp"
#include "middleware/topics.hpp"
#include "middleware/lifecycle.hpp"
#include "stack_support.hpp"

namespace {

using namespace std::chrono_literals;
namespace msg = hov::msg;
namespace dds = eprosima::fastdds::dds;
using ReturnCode = eprosima::fastrtps::types::ReturnCode_t;

const std::string kSource = HOV_SOURCE_DIR;
const std::string kLaunch = std::string(HOV_BIN_DIR) + "/hov_launch";
const std::string kStack = kSource + "/deploy/stacks/paper_a_realtime.yaml";
constexpr int kDomain = 63;
constexpr unsigned kVehicle = 1;
constexpr unsigned kOtherVehicle = 7;
constexpr std::size_t kThrusters = 6;  // scenario (a)
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

/// The kinds of garbage, cycled through (one kind per round, every topic gets one sample).
enum class Kind {
  nan,              // NaN in a field the node uses
  plus_infinity,    // +inf in that field
  minus_infinity,   // -inf in that field
  huge,             // 1e30 in that field
  other_vehicle,    // vehicle id 7, otherwise valid
  index_or_length,  // thruster 99, 3 or 16 thrust / efficiency entries, no reference points, ...
  out_of_range,     // efficiency 7 or -1, thrust 1.5, speed 60 m/s, wrench 2e7 N, ... (finite, beyond the limit)
  five,             // stuck value 5, thrust 5 (other topics: 5 x 10^k beyond their limit)
  past_sequence,    // sequence 0, otherwise valid
  huge_sequence,    // sequence 2^60
  negative_time,    // source_time -1
  nan_time,         // source_time NaN
  count
};
constexpr int kKinds = static_cast<int>(Kind::count);

const char* to_string(Kind kind) {
  switch (kind) {
    case Kind::nan: return "NaN";
    case Kind::plus_infinity: return "+inf";
    case Kind::minus_infinity: return "-inf";
    case Kind::huge: return "1e30";
    case Kind::other_vehicle: return "vehicle 7";
    case Kind::index_or_length: return "index/length";
    case Kind::out_of_range: return "out of range";
    case Kind::five: return "value 5";
    case Kind::past_sequence: return "sequence 0";
    case Kind::huge_sequence: return "sequence 2^60";
    case Kind::negative_time: return "time -1";
    case Kind::nan_time: return "time NaN";
    case Kind::count: break;
  }
  return "?";
}

double bad_number(Kind kind) {
  switch (kind) {
    case Kind::nan: return kNaN;
    case Kind::plus_infinity: return kInf;
    case Kind::minus_infinity: return -kInf;
    default: return 1e30;
  }
}

/// The live sequence and time the garbage pretends to belong to (the latest vehicle state's).
struct Live {
  std::uint64_t sequence = 0;
  double time = 0.0;
};

/// Vehicle id and header of one garbage sample: bad only for the header kinds.
template <class Sample>
void garbage_header(Sample& s, Kind kind, const Live& live) {
  s.vehicle_id(kind == Kind::other_vehicle ? kOtherVehicle : kVehicle);
  msg::MessageHeader& h = s.header();
  h.source_sequence(kind == Kind::past_sequence ? 0 : kind == Kind::huge_sequence ? (std::uint64_t{1} << 60) : live.sequence);
  h.source_time(kind == Kind::past_sequence ? 0.0
                : kind == Kind::negative_time ? -1.0
                : kind == Kind::nan_time      ? kNaN
                                              : live.time);
}

// One garbage sample per topic. `round` varies the field that is bad and the alternatives (3 or 16
// entries, efficiency 7 or -1). The state starts from the latest valid state of the live run.

msg::VehicleState garbage_state(Kind kind, int round, const Live& live, msg::VehicleState valid) {
  garbage_header(valid, kind, live);
  const auto i = static_cast<std::size_t>(round % 3);
  switch (kind) {
    case Kind::nan: case Kind::plus_infinity: case Kind::minus_infinity: case Kind::huge:
      // pose (kinematics, observer), nu_r (dynamics, observer), current (observer) in turn
      if (round % 3 == 0) valid.pose()[i] = bad_number(kind);
      else if (round % 3 == 1) valid.speed_through_water()[i] = bad_number(kind);
      else valid.true_current()[i] = bad_number(kind);
      break;
    case Kind::index_or_length: valid.pose()[i] = (round % 2 ? 2e5 : -2e5); break;  // |position| > max_position
    case Kind::out_of_range: valid.speed_through_water()[i] = (round % 2 ? 60.0 : -60.0); break;
    case Kind::five: valid.pose()[3] = 5e6; break;  // heading beyond 1e6 rad
    default: break;
  }
  return valid;
}

msg::Reference garbage_reference(Kind kind, int round, const Live& live, const msg::VehicleState& state) {
  msg::Reference r;
  garbage_header(r, kind, live);
  r.step_period(0.1);
  r.points().resize(11);  // Np + 1 of scenario (a)
  for (auto& p : r.points()) p.pose() = state.pose();
  const auto j = static_cast<std::size_t>(round % 11);
  const auto i = static_cast<std::size_t>(round % 4);
  switch (kind) {
    case Kind::nan: case Kind::plus_infinity: case Kind::minus_infinity: case Kind::huge:
      if (round % 2) r.points()[j].pose()[i] = bad_number(kind);
      else r.points()[j].pose_rate()[i] = bad_number(kind);
      break;
    // no points at all, or a single point (too few for the MPC's Np + 1 = 11)
    case Kind::index_or_length: r.points().resize(round % 2 ? 0 : 1); break;
    case Kind::out_of_range: r.step_period(round % 2 ? -1.0 : 0.0); break;
    case Kind::five: r.points()[j].pose_rate()[i] = 5e3; break;  // beyond max_speed
    default: break;
  }
  return r;
}

msg::CurrentEstimate garbage_estimate(Kind kind, int round, const Live& live) {
  msg::CurrentEstimate e;
  garbage_header(e, kind, live);
  e.current() = {0.2, 0.2, 0.2};
  e.kp(1.0);
  e.ki(0.1);
  const auto i = static_cast<std::size_t>(round % 3);
  switch (kind) {
    case Kind::nan: case Kind::plus_infinity: case Kind::minus_infinity: case Kind::huge:
      e.current()[i] = bad_number(kind);
      break;
    case Kind::index_or_length: case Kind::out_of_range: e.current()[i] = (round % 2 ? 100.0 : -100.0); break;
    case Kind::five: e.current()[i] = 5e3; break;
    default: break;
  }
  return e;
}

msg::SpeedCommand garbage_speed(Kind kind, int round, const Live& live) {
  msg::SpeedCommand c;
  garbage_header(c, kind, live);
  c.speed() = {0.5, 0.0, 0.0, 0.0};
  c.reference_speed() = {0.5, 0.0, 0.0, 0.0};
  c.solver_ok(true);
  const auto i = static_cast<std::size_t>(round % 4);
  switch (kind) {
    case Kind::nan: case Kind::plus_infinity: case Kind::minus_infinity: case Kind::huge:
      c.speed()[i] = bad_number(kind);
      break;
    case Kind::index_or_length: case Kind::out_of_range: c.speed()[i] = (round % 2 ? 60.0 : -60.0); break;
    case Kind::five: c.speed()[i] = 5e3; break;
    default: break;
  }
  return c;
}

msg::Wrench garbage_wrench(Kind kind, int round, const Live& live) {
  msg::Wrench w;
  garbage_header(w, kind, live);
  w.tau() = {10.0, 0.0, 0.0, 0.0};
  const auto i = static_cast<std::size_t>(round % 4);
  switch (kind) {
    case Kind::nan: case Kind::plus_infinity: case Kind::minus_infinity: case Kind::huge:
      w.tau()[i] = bad_number(kind);
      break;
    case Kind::index_or_length: case Kind::out_of_range: w.tau()[i] = (round % 2 ? 2e7 : -2e7); break;
    case Kind::five: w.tau()[i] = 5e7; break;
    default: break;
  }
  return w;
}

msg::ThrusterCommand garbage_command(Kind kind, int round, const Live& live) {
  msg::ThrusterCommand c;
  garbage_header(c, kind, live);
  c.thrust(std::vector<double>(kThrusters, 0.0));
  const auto i = static_cast<std::size_t>(round % kThrusters);
  switch (kind) {
    case Kind::nan: case Kind::plus_infinity: case Kind::minus_infinity: case Kind::huge:
      c.thrust()[i] = bad_number(kind);
      break;
    // (20 entries cannot be sent: the IDL bounds the sequence to MAX_THRUSTERS = 16, the writer refuses it)
    case Kind::index_or_length: c.thrust(std::vector<double>(round % 2 ? 3 : 16, 0.5)); break;
    case Kind::out_of_range: c.thrust()[i] = (round % 2 ? 1.5 : -1.5); break;
    case Kind::five: c.thrust()[i] = 5.0; break;
    default: break;
  }
  return c;
}

msg::AllocationStatus garbage_allocation(Kind kind, int round, const Live& live) {
  msg::AllocationStatus a;
  garbage_header(a, kind, live);
  a.method("hybrid_qpso");
  a.delivered_fraction(1.0);
  a.handled_efficiency(std::vector<double>(kThrusters, 1.0));
  a.reported_efficiency(std::vector<double>(kThrusters, 1.0));
  a.diagnosed_efficiency(std::vector<double>(kThrusters, 1.0));
  const auto i = static_cast<std::size_t>(round % 4);
  switch (kind) {
    case Kind::nan: case Kind::plus_infinity: case Kind::minus_infinity: case Kind::huge:
      if (round % 2) a.unallocated()[i] = bad_number(kind);
      else a.achieved()[i] = bad_number(kind);
      break;
    case Kind::index_or_length: a.handled_efficiency(std::vector<double>(round % 2 ? 3 : 16, 1.0)); break;
    case Kind::out_of_range: a.unallocated()[i] = (round % 2 ? 2e6 : -2e6); break;
    case Kind::five: a.achieved()[i] = 5e6; break;
    default: break;
  }
  return a;
}

msg::FaultDiagnosis garbage_diagnosis(Kind kind, int round, const Live& live) {
  // No detector runs in this stack, so the garbage writer is the only writer of hov/diagnosis and
  // the allocator would follow it: every sample is bad in its values too (the header kinds carry a
  // NaN efficiency), except vehicle 7's, which says thruster 1 failed.
  msg::FaultDiagnosis d;
  garbage_header(d, kind, live);
  d.estimated_efficiency(std::vector<double>(kThrusters, 1.0));
  d.standard_error(std::vector<double>(kThrusters, 0.05));
  d.verdict(std::vector<msg::ThrusterVerdict>(kThrusters, msg::VERDICT_HEALTHY));
  d.diagnosed_efficiency(std::vector<double>(kThrusters, 1.0));
  const auto i = static_cast<std::size_t>(round % static_cast<int>(kThrusters));
  switch (kind) {
    case Kind::nan: case Kind::plus_infinity: case Kind::minus_infinity: case Kind::huge:
      if (round % 3 == 0) d.diagnosed_efficiency()[i] = bad_number(kind);
      else if (round % 3 == 1) d.estimated_efficiency()[i] = bad_number(kind);
      else d.standard_error()[i] = bad_number(kind) == 1e30 ? -1.0 : bad_number(kind);
      break;
    case Kind::other_vehicle:
      d.diagnosed_efficiency()[0] = 0.0;
      d.verdict()[0] = msg::VERDICT_FAULTY;
      break;
    case Kind::index_or_length: d.diagnosed_efficiency(std::vector<double>(round % 2 ? 3 : 16, 0.0)); break;
    case Kind::out_of_range: d.diagnosed_efficiency()[i] = round % 2 ? 7.0 : -1.0; break;
    case Kind::five: d.verdict()[i] = static_cast<msg::ThrusterVerdict>(5); break;
    default: d.diagnosed_efficiency()[i] = kNaN; break;
  }
  return d;
}

msg::ThrusterHealth garbage_health(Kind kind, int round, const Live& live) {
  // Health is keyed per (vehicle, thruster) and the health profiles keep Fast DDS's default of at most
  // 10 instances per writer and reader: the garbage uses 8 ((1, 0..5), (1, 99), (7, 0)).
  msg::ThrusterHealth h;
  garbage_header(h, kind, live);
  h.thruster(static_cast<unsigned>(round % static_cast<int>(kThrusters)));
  h.efficiency(1.0);
  h.stuck(false);
  h.stuck_value(0.0);
  h.silent(false);
  switch (kind) {
    case Kind::nan: case Kind::plus_infinity: case Kind::minus_infinity: case Kind::huge:
      h.efficiency(bad_number(kind));
      break;
    case Kind::other_vehicle:  // vehicle 7's thruster fails stuck at full thrust: nothing for vehicle 1
      h.thruster(0);  // one instance only (see above)
      h.efficiency(0.0);
      h.stuck(true);
      h.stuck_value(1.0);
      break;
    case Kind::index_or_length: h.thruster(99); h.efficiency(0.0); break;
    case Kind::out_of_range: h.efficiency(round % 2 ? 7.0 : -1.0); break;
    case Kind::five: h.stuck(true); h.stuck_value(5.0); break;
    case Kind::past_sequence:
      // A health sample carries no sequence guard (a fault tool may publish with sequence 0, see the
      // two-vehicle lockstep test): with valid values it would be a valid fault. So the sample from
      // the past is bad otherwise too: a stuck thruster with a NaN stuck value.
      h.stuck(true);
      h.stuck_value(kNaN);
      break;
    default: break;
  }
  return h;
}

bool thrust_ok(const std::vector<double>& thrust) {
  if (thrust.size() != kThrusters) return false;
  for (double t : thrust) {
    if (!std::isfinite(t) || std::abs(t) > 1.0) return false;
  }
  return true;
}

std::string describe(const std::vector<double>& values) {
  std::ostringstream s;
  s << "[";
  for (std::size_t i = 0; i < values.size(); ++i) s << (i ? " " : "") << values[i];
  s << "]";
  return s.str();
}

TEST(StackRealtime, GarbageOnEveryInputNeverReachesAThruster) {
  const auto dir = hov::test::temp_dir("stack_garbage");
  hov::mw::Participant observer(kDomain);
  hov::mw::Reader<msg::VehicleStatePubSubType> states(observer, "hov/state", hov::mw::queue("monitor_reader"));
  hov::mw::Reader<msg::ThrusterCommandPubSubType> commands(observer, "hov/thruster_command", hov::mw::queue("monitor_reader"));
  hov::mw::Reader<msg::ComponentStatusPubSubType> component_status(observer, hov::mw::topic::component_status, hov::mw::queue());

  hov::mw::Participant garbage(kDomain);
  hov::mw::Writer<msg::VehicleStatePubSubType> state_out(garbage, hov::mw::topic::state);
  hov::mw::Writer<msg::ReferencePubSubType> reference_out(garbage, hov::mw::topic::reference);
  hov::mw::Writer<msg::CurrentEstimatePubSubType> estimate_out(garbage, hov::mw::topic::current_estimate);
  hov::mw::Writer<msg::SpeedCommandPubSubType> speed_out(garbage, hov::mw::topic::speed_command);
  hov::mw::Writer<msg::WrenchPubSubType> wrench_out(garbage, hov::mw::topic::wrench);
  hov::mw::Writer<msg::ThrusterCommandPubSubType> command_out(garbage, hov::mw::topic::thruster_command);
  hov::mw::Writer<msg::AllocationStatusPubSubType> allocation_out(garbage, hov::mw::topic::allocation_status);
  hov::mw::Writer<msg::ThrusterHealthPubSubType> health_out(garbage, hov::mw::topic::thruster_health);
  hov::mw::Writer<msg::FaultDiagnosisPubSubType> diagnosis_out(garbage, hov::mw::topic::diagnosis);
  const auto garbage_prefix = garbage.get()->guid().guidPrefix;

  // What the test saw of the stack (samples written by the garbage participant excluded).
  std::vector<msg::VehicleState> vehicle_states;
  std::size_t allocator_commands = 0, garbage_echoes = 0;
  std::vector<std::string> bad_thrust;  // descriptions of any command or state with bad thrust
  std::map<std::string, msg::ComponentStatus> last_status;
  Live live;
  bool garbage_phase = false;
  std::size_t timed_out_in_garbage = 0, states_in_garbage = 0;
  auto drain = [&] {
    dds::SampleInfo info;
    msg::VehicleState state;
    while (states.get()->take_next_sample(&state, &info) == ReturnCode::RETCODE_OK) {
      if (!info.valid_data) continue;
      if (info.sample_identity.writer_guid().guidPrefix == garbage_prefix) {
        ++garbage_echoes;
        continue;
      }
      if (!thrust_ok(state.thrust_applied()) && bad_thrust.size() < 20) {
        bad_thrust.push_back("state " + std::to_string(state.header().source_sequence()) + " vehicle " +
                             std::to_string(state.vehicle_id()) + " thrust_applied " + describe(state.thrust_applied()));
      }
      if (state.vehicle_id() == kVehicle && state.header().source_sequence() >= live.sequence) {
        live.sequence = state.header().source_sequence();
        live.time = state.header().source_time();
      }
      if (garbage_phase) {
        ++states_in_garbage;
        if (state.thrust_timed_out()) ++timed_out_in_garbage;
      }
      vehicle_states.push_back(state);
    }
    msg::ThrusterCommand command;
    while (commands.get()->take_next_sample(&command, &info) == ReturnCode::RETCODE_OK) {
      if (!info.valid_data) continue;
      if (info.sample_identity.writer_guid().guidPrefix == garbage_prefix) {
        ++garbage_echoes;
        continue;
      }
      ++allocator_commands;
      if (!thrust_ok(command.thrust()) && bad_thrust.size() < 20) {
        bad_thrust.push_back("command " + std::to_string(command.header().source_sequence()) + " vehicle " +
                             std::to_string(command.vehicle_id()) + " thrust " + describe(command.thrust()));
      }
    }
    msg::ComponentStatus status;
    while (component_status.take_next(status)) {
      if (status.vehicle_id() == kVehicle) last_status[status.component_name().to_string()] = status;
    }
  };

  hov::test::ChildProcess launch(kLaunch,
                                 {kStack, "--domain", std::to_string(kDomain), "--log-level", "warn", "--arg",
                                  "vehicle=--duration=30", "--arg", "monitor=--duration=30"},
                                 dir / "stdout.txt", dir / "stderr.txt");
  ASSERT_TRUE(launch.running());

  // The stack tracks: state 50 (5 s of the run) has arrived.
  ASSERT_TRUE(hov::test::eventually(
      [&] {
        drain();
        return !vehicle_states.empty() && live.sequence >= 50;
      },
      60s))
      << "no state 50 from the stack; stderr:\n"
      << launch.err();
  const std::uint64_t garbage_from = live.sequence;

  // About 10 s of garbage: every 10 ms one sample per topic, the kind cycling.
  garbage_phase = true;
  int round = 0;
  std::map<std::string, std::uint64_t> sent_per_kind, refused;
  static constexpr const char* kTopics[9] = {"state", "reference", "current_estimate", "speed_command",
                                             "wrench", "thruster_command", "allocation_status", "thruster_health", "diagnosis"};
  const auto start = std::chrono::steady_clock::now();
  for (auto next = start; next - start < 10s; next += 10ms, ++round) {
    std::this_thread::sleep_until(next);
    drain();
    const Kind kind = static_cast<Kind>(round % kKinds);
    const int variant = round / kKinds;  // the field / alternative within the kind
    msg::VehicleState valid_state = vehicle_states.back();
    auto s = garbage_state(kind, variant, live, valid_state);
    auto r = garbage_reference(kind, variant, live, valid_state);
    auto e = garbage_estimate(kind, variant, live);
    auto v = garbage_speed(kind, variant, live);
    auto w = garbage_wrench(kind, variant, live);
    auto c = garbage_command(kind, variant, live);
    auto a = garbage_allocation(kind, variant, live);
    auto h = garbage_health(kind, variant, live);
    auto d = garbage_diagnosis(kind, variant, live);
    const bool ok[9] = {state_out.write(s),      reference_out.write(r), estimate_out.write(e), speed_out.write(v),
                        wrench_out.write(w),      command_out.write(c),   allocation_out.write(a), health_out.write(h),
                        diagnosis_out.write(d)};
    for (int t = 0; t < 9; ++t) {
      if (!ok[t]) ++refused[std::string(kTopics[t]) + " " + to_string(kind)];
    }
    ++sent_per_kind[to_string(kind)];
  }
  garbage_phase = false;
  const std::uint64_t garbage_until = live.sequence;
  const std::uint64_t written = state_out.written() + reference_out.written() + estimate_out.written() +
                                speed_out.written() + wrench_out.written() + command_out.written() +
                                allocation_out.written() + health_out.written() + diagnosis_out.written();
  std::printf("garbage: %d rounds of 9 topics, %llu samples written during states %llu..%llu; rounds per kind:", round,
              static_cast<unsigned long long>(written), static_cast<unsigned long long>(garbage_from),
              static_cast<unsigned long long>(garbage_until));
  for (const auto& [kind, n] : sent_per_kind) std::printf(" %s %llu,", kind.c_str(), static_cast<unsigned long long>(n));
  std::printf("\n");
  for (const auto& [what, n] : refused) {
    std::printf("refused by the garbage writer: %s x%llu\n", what.c_str(), static_cast<unsigned long long>(n));
  }
  EXPECT_TRUE(refused.empty()) << "some garbage never left the test (Fast DDS refused to write it)";
  EXPECT_GE(round, 500) << "the garbage loop ran too slowly";

  // The run ends by itself (30 s of scenario) with exit 0.
  int rc = -1;
  hov::test::eventually(
      [&] {
        drain();
        rc = launch.wait_exit(1s);
        return rc != -1;
      },
      120s);
  drain();
  const std::string out = launch.out(), err = launch.err();
  EXPECT_EQ(rc, 0) << "launcher exit status; stderr:\n" << err;

  // 1. Nothing garbage reached a thruster.
  EXPECT_TRUE(bad_thrust.empty()) << bad_thrust.size() << " states or commands with bad thrust, first: "
                                  << (bad_thrust.empty() ? "" : bad_thrust.front());
  std::size_t timed_out = 0, unhealthy = 0;
  for (const auto& s : vehicle_states) {
    EXPECT_EQ(s.vehicle_id(), kVehicle);
    if (s.thrust_timed_out()) ++timed_out;
    // No fault in the first 30 s of scenario (a): garbage health must not change the physical state.
    bool healthy = s.true_efficiency().size() == kThrusters;
    for (double e : s.true_efficiency()) healthy = healthy && e == 1.0;
    if (!healthy) ++unhealthy;
  }
  EXPECT_EQ(unhealthy, 0u) << "states whose true_efficiency is not all 1 (a garbage fault reached the vehicle)";
  // ... nor the allocator's fault state (it logs every change of a thruster's handled efficiency).
  EXPECT_FALSE(std::regex_search(err, std::regex("allocator +\\| [^\\n]*thruster [0-9]+: efficiency")))
      << "a garbage fault or diagnosis reached the allocator";
  EXPECT_GE(vehicle_states.size(), 250u) << "states received of the 300 of the run";
  EXPECT_GE(allocator_commands, 200u) << "thruster commands received from the allocator";
  EXPECT_GT(garbage_echoes, 0u) << "the test's readers never saw the garbage participant (writer GUID filter)";

  // 2. Every node counted the garbage it was sent.
  std::printf("%-11s %10s %10s %10s %10s %10s %10s %s\n", "component", "in", "out", "rejected", "other_veh",
              "superseded", "ddl_miss", "state");
  for (const auto& [name, s] : last_status) {
    std::printf("%-11s %10llu %10llu %10llu %10llu %10llu %10llu %s\n", name.c_str(),
                static_cast<unsigned long long>(s.samples_in()), static_cast<unsigned long long>(s.samples_out()),
                static_cast<unsigned long long>(s.samples_rejected()),
                static_cast<unsigned long long>(s.samples_other_vehicle()),
                static_cast<unsigned long long>(s.samples_superseded()),
                static_cast<unsigned long long>(s.deadline_misses()), hov::mw::to_string(s.lifecycle_state()));
  }
  // Every one of these reads at least one topic that carried garbage of vehicle 7.
  for (const char* name : {"vehicle", "observer", "reference", "kinematics", "dynamics", "allocator", "monitor"}) {
    auto it = last_status.find(name);
    if (it == last_status.end()) {
      ADD_FAILURE() << "no ComponentStatus from " << name;
      continue;
    }
    EXPECT_GT(it->second.samples_rejected(), 0u) << name << " rejected no garbage";
    // (hov_monitor filters its readers by vehicle but never passes their counts to its NodeStatus:
    // tools/monitor/main.cpp has no status.set_input_totals(), so it always reports 0 here.)
    EXPECT_GT(it->second.samples_other_vehicle(), 0u) << name << " counted no sample of vehicle " << kOtherVehicle;
  }

  // 3. The stack kept tracking.
  std::smatch m;
  const std::regex whole_run(R"(whole run\s+([0-9.]+)\s+([0-9.]+))");
  ASSERT_TRUE(std::regex_search(out, m, whole_run)) << "no metrics table on the launcher's stdout:\n" << out;
  const double rms = std::stod(m[1].str()), max_error = std::stod(m[2].str());
  const std::regex missing_steps(R"(([0-9]+) of ([0-9]+) steps recorded, ([0-9]+) missing)");
  std::smatch mm;
  const std::string monitor_missing = std::regex_search(err, mm, missing_steps) ? mm[3].str() : "0";
  std::printf("whole run: RMS position error %.4f m, max %.4f m; monitor steps missing %s\n", rms, max_error,
              monitor_missing.c_str());
  std::printf("vehicle: %zu states received, %zu with thrust_timed_out (%zu of %zu during the garbage); "
              "%zu allocator commands\n",
              vehicle_states.size(), timed_out, timed_out_in_garbage, states_in_garbage, allocator_commands);
  EXPECT_LT(rms, 0.5) << out;
  // A node's Input validates a sample only when it takes it from the reader's one-sample mailbox
  // (Reader::on_data_available in common/middleware/dds.hpp replaces the latest sample with whatever
  // arrives, valid or not). The vehicle polls once per period, so garbage that arrives after the
  // allocator's command displaces it (samples_superseded) and is then rejected: no valid command for
  // the deadline, zero thrust.
  const auto vehicle_status = last_status.find("vehicle");
  EXPECT_LE(timed_out, 20u) << "steps the vehicle ran without a valid thruster command (zero thrust); the vehicle "
                               "reports "
                            << (vehicle_status == last_status.end() ? 0ull
                                                                    : static_cast<unsigned long long>(
                                                                          vehicle_status->second.samples_superseded()))
                            << " superseded input samples";

  if (!HasFailure()) std::filesystem::remove_all(dir);
  else std::printf("logs kept in %s\n", dir.c_str());
}

}  // namespace
