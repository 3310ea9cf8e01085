// hov_allocator: the fault-tolerant thrust allocator as a process (paper section 3, eq. 33-38).
//
// Topics (QoS profiles of deploy/qos/hov_profiles.xml):
//   reads   hov/wrench            Wrench           [X Y Z N] in N, N m    control_reader (deadline 0.25 s)
//   reads   hov/thruster_health   ThrusterHealth   efficiency 0..1        health_reader (reliable, transient local)
//   writes  hov/thruster_command  ThrusterCommand  normalised [-1, 1]     control_writer, one per wrench
//   writes  hov/allocation_status AllocationStatus normalised wrench      control_writer, one per wrench
//   writes  hov/component_status  ComponentStatus  counters, step times   control_writer, every status_period
// Rate: driven by hov/wrench (10 Hz in the paper's stack).
// Safety: a wrench that is non-finite, larger than max_wrench, or older than the last one is
// dropped, counted and logged (rate limited): it never reaches a thruster. Samples for another
// vehicle never enter the node's mailbox (counted as samples_other_vehicle). No wrench
// for input_timeout (a missed deadline): zero thrust is published every input_timeout until wrenches
// arrive again, then allocation resumes. Health samples with an unknown thruster or an efficiency
// outside [0, 1] are rejected; silent faults are the vehicle's alone and are ignored here.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>

#include "allocation/allocator.hpp"
#include "allocation/thruster_geometry.hpp"
#include "core/config.hpp"
#include "hov_msgsPubSubTypes.h"
#include "middleware/dds.hpp"
#include "middleware/node.hpp"

namespace {

struct NodeConfig {
  unsigned vehicle_id = 1;
  hov::alloc::ThrusterConfiguration thrusters;
  hov::alloc::AllocatorParams allocator;
  double input_timeout = 0.25;
  double status_period = 1.0;
  double max_wrench = 1e7;
  double control_period = 0.1;
};

NodeConfig load_config(const std::string& path) {
  const hov::ConfigNode node = hov::ConfigNode::load_file(path);
  NodeConfig c;
  c.vehicle_id = static_cast<unsigned>(node.get_int("vehicle_id", 1, 0, 1 << 30));
  c.thrusters = hov::alloc::ThrusterConfiguration::load(node.get_path("thrusters"));
  if (c.thrusters.dofs != hov::alloc::dofs_4dof()) node.fail("thrusters", "the allocator needs dofs X Y Z N");
  if (auto a = node.optional_child("allocator")) c.allocator = hov::alloc::AllocatorParams::from_yaml(*a);
  c.input_timeout = node.get_double("input_timeout", c.input_timeout, 1e-3, 60.0);
  c.status_period = node.get_double("status_period", c.status_period, 0.01, 3600.0);
  c.max_wrench = node.get_double("max_wrench", c.max_wrench, 1.0, 1e12);
  c.control_period = node.get_double("control_period", c.control_period, 1e-4, 10.0);
  node.finish();
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Fault-tolerant thrust allocator node: hov/wrench + hov/thruster_health -> hov/thruster_command."};
  std::string config_path, profiles = hov::mw::default_profiles_file(), log_level = "info";
  int domain = 0;
  int vehicle_id = -1;
  app.add_option("--config", config_path, "Node parameters (YAML), e.g. deploy/config/allocator.yaml")->required();
  app.add_option("--domain", domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--vehicle-id", vehicle_id, "Override the vehicle id of the config");
  app.add_option("--profiles", profiles, "Fast DDS XML QoS profiles");
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}));
  CLI11_PARSE(app, argc, argv);
  spdlog::set_level(spdlog::level::from_str(log_level));
  spdlog::set_pattern("[%H:%M:%S.%e] [allocator] [%l] %v");

  NodeConfig config;
  try {
    config = load_config(config_path);
    if (vehicle_id >= 0) config.vehicle_id = static_cast<unsigned>(vehicle_id);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
  const int n = config.thrusters.size();
  hov::alloc::Allocator allocator;
  allocator.configure(config.thrusters.normalised, config.allocator);

  hov::mw::install_stop_handlers();
  hov::mw::install_crash_reporter();
  try {
    hov::mw::Participant participant(domain, profiles);
    hov::mw::Reader<hov::msg::WrenchPubSubType> wrench_in(participant, "hov/wrench", "control_reader");
    hov::mw::Reader<hov::msg::ThrusterHealthPubSubType> health_in(participant, "hov/thruster_health",
                                                                 "health_reader", {}, false);
    hov::mw::Writer<hov::msg::ThrusterCommandPubSubType> command_out(participant, "hov/thruster_command",
                                                                    "control_writer");
    hov::mw::Writer<hov::msg::AllocationStatusPubSubType> status_out(participant, "hov/allocation_status",
                                                                    "control_writer");
    hov::mw::NodeStatus node_status(participant, "allocator", config.vehicle_id, config.status_period,
                                    config.control_period);
    wrench_in.accept_only_vehicle(config.vehicle_id);
    health_in.accept_only_vehicle(config.vehicle_id);
    spdlog::info("vehicle {}, domain {}, {} thrusters, method {}", config.vehicle_id, domain, n,
                 hov::alloc::to_string(config.allocator.method));

    hov::ThrusterVector efficiency = hov::ThrusterVector::Ones(n);
    hov::msg::Wrench wrench;
    hov::msg::ThrusterHealth health;
    hov::msg::ThrusterCommand command;
    command.vehicle_id(config.vehicle_id);
    command.thrust(std::vector<double>(static_cast<std::size_t>(n), 0.0));
    hov::msg::AllocationStatus status;
    status.vehicle_id(config.vehicle_id);
    std::uint64_t last_sequence = 0, steps = 0;
    bool have_sequence = false, in_safe_state = false;
    const auto timeout = std::chrono::duration_cast<std::chrono::nanoseconds>(
        std::chrono::duration<double>(config.input_timeout));

    while (!hov::mw::stop_requested()) {
      // Fault state told to the allocator.
      while (health_in.take_next(health)) {
        node_status.sample_in();
        if (health.thruster() >= static_cast<unsigned>(n) || !std::isfinite(health.efficiency()) ||
            health.efficiency() < 0.0 || health.efficiency() > 1.0) {
          node_status.rejected("thruster health: thruster " + std::to_string(health.thruster()) + " efficiency " +
                               std::to_string(health.efficiency()));
          continue;
        }
        if (health.silent()) continue;
        const double w = health.stuck() ? 0.0 : health.efficiency();  // a stuck thruster is not allocated
        if (efficiency(health.thruster()) != w) {
          spdlog::info("thruster {} efficiency {} -> {}", health.thruster() + 1, efficiency(health.thruster()), w);
          efficiency(health.thruster()) = w;
          allocator.set_efficiency(efficiency);
        }
      }

      if (wrench_in.wait_take(wrench, timeout)) {
        node_status.sample_in();
        const auto& tau = wrench.wrench();
        bool valid = !have_sequence || wrench.header().source_sequence() >= last_sequence;
        for (double v : tau) valid = valid && std::isfinite(v) && std::abs(v) <= config.max_wrench;
        if (!valid) {
          node_status.rejected("wrench (vehicle " + std::to_string(wrench.vehicle_id()) + ", sequence " +
                               std::to_string(wrench.header().source_sequence()) + ")");
          continue;
        }
        if (in_safe_state) spdlog::info("wrench input back: allocation resumes");
        in_safe_state = false;
        have_sequence = true;
        last_sequence = wrench.header().source_sequence();
        const auto start = std::chrono::steady_clock::now();
        const hov::Wrench demand(tau[0], tau[1], tau[2], tau[3]);
        const hov::alloc::AllocationResult result = allocator.allocate(config.thrusters.normalise(demand));
        node_status.step_time(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
        node_status.set_source(wrench.header());
        ++steps;
        for (int i = 0; i < n; ++i) command.thrust()[static_cast<std::size_t>(i)] = result.thrust(i);
        command.header(wrench.header());
        command_out.write(command);
        status.header(wrench.header());
        for (int j = 0; j < 4; ++j) {
          status.achieved()[static_cast<std::size_t>(j)] = result.achieved(j);
          status.unallocated()[static_cast<std::size_t>(j)] = result.unallocated(j);
        }
        status.thrust_inf_norm(result.thrust_inf_norm);
        status.pinv_inf_norm(result.pinv_inf_norm);
        status.delivered_fraction(result.delivered_fraction);
        status.reallocated(result.reallocated);
        status.method(hov::alloc::to_string(result.method_used));
        status.handled_efficiency(std::vector<double>(efficiency.data(), efficiency.data() + n));
        status_out.write(status);
        node_status.sample_out(2);
        node_status.set_state("active");
      } else {
        // Missed deadline of hov/wrench: zero thrust until it returns.
        node_status.deadline_missed();
        node_status.set_state("inactive");
        if (!in_safe_state) spdlog::warn("hov/wrench missed its deadline ({:.3f} s): zero thrust", config.input_timeout);
        in_safe_state = true;
        for (auto& t : command.thrust()) t = 0.0;
        command.header().source_sequence(last_sequence);
        command_out.write(command);
        node_status.sample_out();
      }
      node_status.set_input_totals(wrench_in.superseded(), wrench_in.other_vehicle() + health_in.other_vehicle());
      node_status.publish_if_due();
    }
    node_status.publish_now();
    spdlog::info("stopping: {} wrenches allocated, {} rejected, {} deadline misses", steps, node_status.rejected_count(),
                 node_status.deadline_misses());
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 2;
  }
  return 0;
}
