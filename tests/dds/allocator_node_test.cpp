// The allocator as a process (components/allocator): its thruster commands equal the library's
// allocation of the same wrench, garbage never reaches a thruster, a missed wrench deadline gives
// zero thrust, and allocation resumes when wrenches return. Own DDS domain id per test.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <cmath>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include "allocation/allocator.hpp"
#include "allocation/thruster_geometry.hpp"
#include "hov_msgsPubSubTypes.h"
#include "middleware/dds.hpp"
#include "middleware/topics.hpp"
#include "sim/scenario.hpp"
#include "stack_support.hpp"

extern char** environ;

namespace {

using namespace std::chrono_literals;
using hov::mw::Participant;
using hov::mw::Reader;
using hov::mw::Writer;

const std::string kConfig = std::string(HOV_SOURCE_DIR) + "/deploy/config/allocator.yaml";
const std::string kScenario = std::string(HOV_SOURCE_DIR) + "/deploy/scenarios/a_qpso_mpc_hybrid.yaml";

class NodeProcess {
 public:
  NodeProcess(const std::string& binary, std::vector<std::string> args) {
    args.insert(args.begin(), binary);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    if (posix_spawn(&pid_, binary.c_str(), nullptr, nullptr, argv.data(), environ) != 0) pid_ = -1;
  }
  ~NodeProcess() { stop(); }
  bool running() const { return pid_ > 0; }
  /// SIGTERM and wait; returns the exit status (or -1).
  int stop() {
    if (pid_ <= 0) return exit_status_;
    kill(pid_, SIGTERM);
    int status = 0;
    waitpid(pid_, &status, 0);
    exit_status_ = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    if (WIFSIGNALED(status)) std::fprintf(stderr, "node %d ended by signal %d\n", static_cast<int>(pid_), WTERMSIG(status));
    pid_ = -1;
    return exit_status_;
  }

 private:
  pid_t pid_ = -1;
  int exit_status_ = -1;
};

hov::msg::Wrench make_wrench(unsigned vehicle, std::uint64_t sequence, const hov::Wrench& tau) {
  hov::msg::Wrench w;
  w.vehicle_id(vehicle);
  w.header().source_sequence(sequence);
  w.header().source_time(0.1 * static_cast<double>(sequence));
  w.tau({tau(0), tau(1), tau(2), tau(3)});
  return w;
}

/// Waits for the command answering `sequence` (other commands, e.g. zero-thrust ones, are skipped).
bool command_for(Reader<hov::msg::ThrusterCommandPubSubType>& reader, std::uint64_t sequence,
                 hov::msg::ThrusterCommand& out, std::chrono::milliseconds timeout) {
  return hov::test::take_for_sequence(reader, sequence, out, timeout);
}

TEST(AllocatorNode, CommandsEqualTheLibraryGarbageIsDroppedAndSilenceGivesZeroThrust) {
  const int domain = 191;
  // Real-time mode: the wrench deadline (2.5 control periods) applies; in lockstep the vehicle sets the pace.
  NodeProcess node(HOV_ALLOCATOR_BIN, {"--scenario", kScenario, "--config", kConfig, "--domain", std::to_string(domain),
                                       "--mode", "realtime", "--log-level", "warn"});
  ASSERT_TRUE(node.running());
  Participant participant(domain);
  Writer<hov::msg::WrenchPubSubType> wrench_out(participant, hov::mw::topic::wrench);
  Reader<hov::msg::ThrusterCommandPubSubType> commands(participant, hov::mw::topic::thruster_command, hov::mw::queue());
  Reader<hov::msg::ComponentStatusPubSubType> statuses(participant, hov::mw::topic::component_status, hov::mw::mailbox());
  // The same allocation in-process, for comparison.
  const hov::sim::Scenario scenario = hov::sim::Scenario::load(kScenario).with_derived_seeds();
  const auto& thrusters = scenario.thrusters;
  hov::alloc::Allocator reference;
  reference.configure(thrusters.normalised, scenario.allocator);

  // Wait for discovery: send the first wrench until it is answered.
  hov::msg::ThrusterCommand command;
  std::uint64_t sequence = 1;
  bool answered = false;
  for (int i = 0; i < 100 && !answered; ++i) {
    auto w = make_wrench(1, sequence, hov::Wrench(100, 200, 300, 400));
    wrench_out.write(w);
    answered = command_for(commands, sequence, command, 100ms);
  }
  ASSERT_TRUE(answered) << "the node never answered";

  // Valid wrenches, including saturating ones: the node's thrust equals the library's, bit for bit.
  const hov::Wrench demands[] = {hov::Wrench(1000, -500, 2000, 3000), hov::Wrench(9000, 4000, -9000, 60000),
                                 hov::Wrench(-3000, 15000, 1000, -20000)};
  for (const auto& tau : demands) {
    ++sequence;
    auto w = make_wrench(1, sequence, tau);
    wrench_out.write(w);
    ASSERT_TRUE(command_for(commands, sequence, command, 2000ms)) << "sequence " << sequence;
    const hov::alloc::AllocationResult expected = reference.allocate(thrusters.normalise(tau));
    ASSERT_EQ(command.thrust().size(), 6u);
    for (int i = 0; i < 6; ++i) EXPECT_EQ(command.thrust()[static_cast<std::size_t>(i)], expected.thrust(i));
  }

  // Garbage: NaN, infinity, huge, wrong vehicle, a sequence from the past. None is answered.
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  std::vector<hov::msg::Wrench> garbage = {make_wrench(1, sequence + 1, hov::Wrench(nan, 0, 0, 0)),
                                           make_wrench(1, sequence + 2, hov::Wrench(0, inf, 0, 0)),
                                           make_wrench(1, sequence + 3, hov::Wrench(0, 0, 1e30, 0)),
                                           make_wrench(2, sequence + 4, hov::Wrench(1, 1, 1, 1)),
                                           make_wrench(1, 0, hov::Wrench(1, 1, 1, 1))};
  for (auto& g : garbage) {  // spaced so that the node takes each one (a burst keeps only the newest)
    wrench_out.write(g);
    std::this_thread::sleep_for(50ms);
  }
  // Then a valid one: it is answered, and every command seen meanwhile is finite and in [-1, 1].
  const std::uint64_t valid_after_garbage = sequence + 10;
  auto w = make_wrench(1, valid_after_garbage, hov::Wrench(500, 0, 0, 0));
  wrench_out.write(w);
  const auto end = std::chrono::steady_clock::now() + 2s;
  bool seen_valid = false;
  while (!seen_valid && std::chrono::steady_clock::now() < end) {
    if (!commands.take_next(command)) {
      std::this_thread::sleep_for(1ms);
      continue;
    }
    for (double t : command.thrust()) {
      ASSERT_TRUE(std::isfinite(t));
      ASSERT_LE(std::abs(t), 1.0);
    }
    const auto s = command.header().source_sequence();
    EXPECT_TRUE(s == valid_after_garbage || s <= sequence) << "garbage sequence " << s << " was answered";
    seen_valid = s == valid_after_garbage;
  }
  EXPECT_TRUE(seen_valid);

  // Silence: the node publishes zero thrust once the wrench deadline (0.25 s) is missed. (How fast,
  // in wall-clock terms, belongs in the latency benchmarks, not in a test on a loaded machine.)
  const auto silence_start = std::chrono::steady_clock::now();
  bool zero = false;
  while (!zero && std::chrono::steady_clock::now() - silence_start < 2s) {
    if (commands.take_next(command)) {
      zero = true;
      for (double t : command.thrust()) zero = zero && t == 0.0;
    } else {
      std::this_thread::sleep_for(1ms);
    }
  }
  EXPECT_TRUE(zero);

  // Wrenches return: allocation resumes without restarting anything.
  const std::uint64_t resumed = valid_after_garbage + 1;
  w = make_wrench(1, resumed, hov::Wrench(1000, -500, 2000, 3000));
  wrench_out.write(w);
  ASSERT_TRUE(command_for(commands, resumed, command, 2000ms));
  EXPECT_NE(command.thrust()[0], 0.0);

  // ComponentStatus (once a second) counts what happened: 4 rejected wrenches (NaN, infinite, huge,
  // from the past), the other vehicle's one, missed deadlines.
  hov::msg::ComponentStatus status;
  bool counted = false;
  const auto status_end = std::chrono::steady_clock::now() + 5s;
  while (!counted && std::chrono::steady_clock::now() < status_end) {
    if (statuses.wait_take(status, 200ms)) {
      counted = status.samples_rejected() >= 4 && status.deadline_misses() >= 1 && status.samples_other_vehicle() >= 1;
    }
  }
  ASSERT_TRUE(counted) << "rejected " << status.samples_rejected() << ", deadline misses " << status.deadline_misses();
  EXPECT_EQ(status.component_name(), "allocator");
  EXPECT_EQ(status.vehicle_id(), 1u);
  EXPECT_EQ(status.samples_rejected(), 4u);
  EXPECT_EQ(status.samples_other_vehicle(), 1u);
  EXPECT_GT(status.samples_out(), 5u);
  EXPECT_GT(status.step_time_max(), 0.0);
  EXPECT_EQ(node.stop(), 0);
}

}  // namespace

namespace {

TEST(AllocatorNode, TwoVehiclesOnOneDomainDoNotAffectEachOther) {
  const int domain = 192;
  NodeProcess vehicle1(HOV_ALLOCATOR_BIN, {"--scenario", kScenario, "--config", kConfig, "--domain", std::to_string(domain), "--vehicle-id",
                                           "1", "--log-level", "error"});
  NodeProcess vehicle2(HOV_ALLOCATOR_BIN, {"--scenario", kScenario, "--config", kConfig, "--domain", std::to_string(domain), "--vehicle-id",
                                           "2", "--log-level", "error"});
  ASSERT_TRUE(vehicle1.running());
  ASSERT_TRUE(vehicle2.running());
  Participant participant(domain);
  Writer<hov::msg::WrenchPubSubType> wrench_out(participant, hov::mw::topic::wrench);
  Writer<hov::msg::ThrusterHealthPubSubType> health_out(participant, hov::mw::topic::thruster_health);
  Reader<hov::msg::ThrusterCommandPubSubType> commands(participant, hov::mw::topic::thruster_command, hov::mw::queue());
  // Vehicle 1 loses thruster 5 completely; vehicle 2 is healthy.
  hov::msg::ThrusterHealth fault;
  fault.vehicle_id(1);
  fault.thruster(4);
  fault.efficiency(0.0);
  health_out.write(fault);

  // The same wrench to both vehicles, until both have answered sequence k.
  const hov::Wrench tau(500, 2000, 0, 3000);
  hov::msg::ThrusterCommand command;
  double thrust5[3] = {std::nan(""), std::nan(""), std::nan("")};
  std::uint64_t k = 1;
  const auto end = std::chrono::steady_clock::now() + 20s;
  while ((std::isnan(thrust5[1]) || std::isnan(thrust5[2]) || thrust5[1] != 0.0) &&
         std::chrono::steady_clock::now() < end) {
    ++k;
    for (unsigned vehicle : {1u, 2u}) {
      auto w = make_wrench(vehicle, k, tau);
      wrench_out.write(w);
    }
    const auto until = std::chrono::steady_clock::now() + 100ms;
    while (std::chrono::steady_clock::now() < until) {
      if (!commands.take_next(command)) {
        std::this_thread::sleep_for(1ms);
        continue;
      }
      if (command.header().source_sequence() != k || command.thrust().size() != 6) continue;
      thrust5[command.vehicle_id() == 1 ? 1 : 2] = command.thrust()[4];
    }
  }
  // Vehicle 1 allocates around its failed tunnel thruster; vehicle 2 uses it.
  EXPECT_EQ(thrust5[1], 0.0);
  EXPECT_FALSE(std::isnan(thrust5[2]));
  EXPECT_NE(thrust5[2], 0.0);
  EXPECT_EQ(vehicle1.stop(), 0);
  EXPECT_EQ(vehicle2.stop(), 0);
}

}  // namespace
