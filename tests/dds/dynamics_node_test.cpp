// The dynamics controller as a process (components/dynamics), in lockstep against the library: while
// the vehicle's state says it applied a safety zero (thrust_timed_out or thrust_stop: a stage
// downstream lost), the node's wrenches are those of a controller that learns nothing from those
// steps (integral and adaptation frozen, resumed at every step), so nothing winds up over an
// outage it could not act in; once thrust is applied again it integrates and adapts as before.
// Own DDS domain id 193.
#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <vector>

#include "dynamics/adaptive_controller.hpp"
#include "hov_msgsPubSubTypes.h"
#include "middleware/convert.hpp"
#include "middleware/dds.hpp"
#include "middleware/topics.hpp"
#include "sim/scenario.hpp"
#include "stack_support.hpp"

namespace {

using namespace std::chrono_literals;
namespace msg = hov::msg;

const std::string kScenario = std::string(HOV_SOURCE_DIR) + "/deploy/scenarios/a_qpso_mpc_hybrid.yaml";
const std::string kConfig = std::string(HOV_SOURCE_DIR) + "/deploy/config/dynamics.yaml";
constexpr std::uint64_t kIncarnation = 0x5eed;

template <class Sample>
void address(Sample& sample, std::uint64_t sequence) {
  sample.vehicle_id(1);
  sample.header().source_sequence(sequence);
  sample.header().source_incarnation(kIncarnation);
  sample.header().source_time(0.1 * static_cast<double>(sequence));
}

TEST(DynamicsNode, NothingWindsUpWhileTheVehicleAppliesASafetyZero) {
  const int domain = 193;
  const auto dir = hov::test::temp_dir("dynamics_node");
  hov::test::ChildProcess node(std::string(HOV_BIN_DIR) + "/hov_dynamics",
                               {"--scenario", kScenario, "--config", kConfig, "--domain", std::to_string(domain), "--mode",
                                "lockstep", "--log-level", "warn"},
                               dir / "stdout.txt", dir / "stderr.txt");
  ASSERT_TRUE(node.running());
  hov::mw::Participant participant(domain);
  hov::mw::Writer<msg::VehicleStatePubSubType> state_out(participant, hov::mw::topic::state);
  hov::mw::Writer<msg::AllocationStatusPubSubType> allocation_out(participant, hov::mw::topic::allocation_status);
  hov::mw::Writer<msg::SpeedCommandPubSubType> command_out(participant, hov::mw::topic::speed_command);
  hov::mw::Reader<msg::WrenchPubSubType> wrenches(participant, hov::mw::topic::wrench, hov::mw::queue());

  // The same controller in-process, stepped as the node must step it.
  const hov::sim::Scenario scenario = hov::sim::Scenario::load(kScenario).with_derived_seeds();
  hov::vehicle::HydrodynamicModel nominal;
  nominal.configure(scenario.nominal_vehicle());
  hov::dyn::AdaptiveDynamicsController library;
  library.configure(scenario.dynamics, nominal, scenario.control_period);

  // The vehicle is at rest and asked for 0.3 m/s of surge; it applies a safety zero over states
  // 5..24 (timed out over 5..14, a stop from the allocator over 15..24), thrust again from 25.
  const hov::BodySpeed command_speed(0.3, 0.0, 0.0, 0.05);
  const hov::BodySpeed command_rate(0.01, -0.005, 0.0, 0.002);  // the node uses the command's own v_c'
  const hov::BodySpeed at_rest = hov::BodySpeed::Zero();
  auto withheld_by_timeout = [](std::uint64_t k) { return k >= 5 && k < 15; };
  auto withheld_by_stop = [](std::uint64_t k) { return k >= 15 && k < 25; };
  bool running = false;
  std::vector<double> surge;  // the node's X, per state
  for (std::uint64_t k = 0; k < 35; ++k) {
    msg::VehicleState state;
    address(state, k);
    state.thrust_applied(std::vector<double>(6, 0.0));
    state.true_efficiency(std::vector<double>(6, 1.0));
    state.thrust_timed_out(withheld_by_timeout(k));
    if (withheld_by_stop(k)) {
      state.thrust_stop().stage(msg::STAGE_ALLOCATOR);
      state.thrust_stop().input(msg::TRACE_WRENCH);
    }
    msg::AllocationStatus allocation;
    if (k > 0) {
      address(allocation, k - 1);
      allocation.handled_efficiency(std::vector<double>(6, 1.0));
      allocation.reported_efficiency(std::vector<double>(6, 1.0));
      allocation.diagnosed_efficiency(std::vector<double>(6, 1.0));
      allocation.method("pinv");
    }
    msg::SpeedCommand command;
    address(command, k);
    hov::mw::to_array(command_speed, command.speed());
    hov::mw::to_array(command_rate, command.acceleration());
    command.solver_ok(true);

    msg::Wrench wrench;
    bool answered = false;
    // Step 0 is sent until discovery is done (a repeated command is answered from the node's cache).
    for (int attempt = 0; attempt < (k == 0 ? 100 : 1) && !answered; ++attempt) {
      state_out.write(state);
      if (k > 0) allocation_out.write(allocation);
      command_out.write(command);
      answered = hov::test::take_for_sequence(wrenches, k, wrench, k == 0 ? 200ms : 5000ms);
    }
    ASSERT_TRUE(answered) << "no wrench for state " << k << "\n" << hov::test::read_file(dir / "stderr.txt");
    ASSERT_EQ(wrench.header().stop().stage(), msg::STAGE_NONE) << "state " << k;

    const bool withheld = withheld_by_timeout(k) || withheld_by_stop(k);
    if (!running || withheld) {
      library.resume();
      running = !withheld;
    }
    const hov::dyn::DynamicsOutput& expected = library.step(command_speed, command_rate, at_rest, withheld);
    for (int i = 0; i < 4; ++i) {
      EXPECT_DOUBLE_EQ(wrench.tau()[static_cast<std::size_t>(i)], expected.wrench(i)) << "state " << k << ", axis " << i;
    }
    surge.push_back(wrench.tau()[0]);
  }
  // While thrust was withheld the wrench stood still (nothing integrated, nothing adapted) ...
  for (std::uint64_t k = 6; k < 25; ++k) EXPECT_DOUBLE_EQ(surge[k], surge[5]) << "state " << k;
  // ... and it had grown before (the integral acts) and grows again once thrust is applied.
  EXPECT_GT(std::abs(surge[4]), std::abs(surge[1]));
  EXPECT_GT(std::abs(surge[34]), std::abs(surge[25]));
  std::filesystem::remove_all(dir);
}

}  // namespace
