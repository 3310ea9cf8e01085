// hov_fault: thruster faults on a running stack, at run time.
//
//   hov_fault set THRUSTERS EFFICIENCY [--silent]   partial loss, efficiency 0..1 (1 = healthy)
//   hov_fault fail THRUSTERS [--silent]             complete loss (efficiency 0)
//   hov_fault stuck THRUSTER VALUE [--silent]       the thruster gives VALUE (normalised) whatever it is told
//   hov_fault clear (THRUSTERS | --all)             healthy again
//   hov_fault list                                  the fault state the vehicle applies and the allocator handles
//   hov_fault schedule FILE                         timed events on the vehicle's clock (deploy/faults/*.yaml)
//
// THRUSTERS are 1-based, as in the paper ("1,2" or "1 2"). The tool learns the vehicle's thrusters
// from the allocator's hov/allocation_status, publishes hov/thruster_health (reliable, transient
// local, one instance per thruster), and waits for the acknowledgement: an AllocationStatus whose
// reported_efficiency shows the new state (a stuck thruster is handled as 0), or, for a silent fault
// (applied by the vehicle only, not reported to the allocator), a VehicleState whose
// true_efficiency shows it. Exit 0 when acknowledged; 1 on a bad command line or schedule file, an
// unknown thruster or a value out of range (nothing is published); 3 when no allocator answers or
// the acknowledgement does not come within --timeout.
//
// Topics: writes hov/thruster_health (health_writer); reads hov/allocation_status (control_reader)
// and hov/state (monitor_reader).
#include <CLI/CLI.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <thread>

#include "core/config.hpp"
#include "hov_msgsPubSubTypes.h"
#include "middleware/convert.hpp"
#include "middleware/dds.hpp"
#include "middleware/participant_cli.hpp"
#include "middleware/topics.hpp"

namespace {

using namespace hov;
using Clock = std::chrono::steady_clock;

/// One change of the fault state of some thrusters.
struct FaultCommand {
  std::vector<int> thrusters;  // 0-based
  double efficiency = 1.0;
  bool stuck = false;
  double stuck_value = 0.0;
  bool silent = false;
  std::string what;  // for messages
};

struct FaultEventSpec {
  double time = 0.0;  // s of the vehicle's simulation time
  FaultCommand command;
};

class FaultClient {
 public:
  /// `publishes` false (list): no health writer, so that a read-only identity (topic_tool, monitor)
  /// may list under DDS Security, whose permissions refuse the writer to all but the fault tool.
  FaultClient(const mw::ParticipantOptions& network, unsigned vehicle_id, bool publishes)
      : participant_(network),
        allocation_in_(participant_, mw::topic::allocation_status, mw::queue(mw::topic::allocation_status.monitor_profile)),
        state_in_(participant_, mw::topic::state, mw::queue(mw::topic::state.monitor_profile)),
        health_in_(participant_, mw::topic::thruster_health, mw::queue()),
        vehicle_id_(vehicle_id) {
    allocation_in_.accept_only_vehicle(vehicle_id);
    state_in_.accept_only_vehicle(vehicle_id);
    health_in_.accept_only_vehicle(vehicle_id);
    if (publishes) health_out_.emplace(participant_, mw::topic::thruster_health);
  }

  /// Drains until `quiet` has passed since the health reader last matched a writer (or `until`).
  void settle_health(Clock::duration quiet, Clock::time_point until) {
    int matched = health_in_.matched();
    Clock::time_point since = Clock::now();
    while (Clock::now() < until && Clock::now() - since < quiet) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      drain();
      if (health_in_.matched() != matched) {
        matched = health_in_.matched();
        since = Clock::now();
      }
    }
  }
  /// Waits for a vehicle state (or until `until`) when there is a vehicle: a state writer is
  /// matched, or the allocator's status derives from a vehicle's state (its header's incarnation).
  /// A list printed before the vehicle's first state arrives would say "-" for what it applies.
  void wait_for_state(Clock::time_point until) {
    auto vehicle_known = [&] { return state_in_.matched() > 0 || (allocation_ && allocation_->header().source_incarnation() != 0); };
    while (Clock::now() < until && !state_ && vehicle_known()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      drain();
    }
  }
  /// Takes what arrived on the status topics; keeps the latest of each.
  void drain() {
    msg::AllocationStatus a;
    while (allocation_in_.take_next(a)) allocation_ = a;
    msg::VehicleState s;
    while (state_in_.take_next(s)) state_ = s;
    msg::ThrusterHealth h;
    while (health_in_.take_next(h)) last_told_[{h.thruster(), static_cast<int>(h.source())}] = h;
  }
  /// Waits for the allocator to be heard (its status tells the thruster count).
  bool wait_for_allocator(Clock::time_point until) {
    while (Clock::now() < until) {
      drain();
      if (allocation_) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
  }
  int thrusters() const { return allocation_ ? static_cast<int>(allocation_->handled_efficiency().size()) : 0; }
  const std::optional<msg::AllocationStatus>& allocation() const { return allocation_; }
  const std::optional<msg::VehicleState>& state() const { return state_; }
  /// What each source last told of `thruster` ("operator 0.600 (silent), detector 0.672"; "-" if
  /// nothing): one sample per source, since samples of different writers (the vehicle's fault state
  /// of record, a fault tool, the detector) arrive in no defined order.
  std::string told(int thruster) const {
    std::string out;
    for (const auto& [key, h] : last_told_) {
      if (key.first != static_cast<unsigned>(thruster)) continue;
      char text[64];
      std::snprintf(text, sizeof text, "%s%s %.3f%s%s", out.empty() ? "" : ", ", mw::to_string(h.source()), h.efficiency(),
                    h.stuck() ? " stuck" : "", h.silent() ? " (silent)" : "");
      out += text;
    }
    return out.empty() ? "-" : out;
  }

  void publish(const FaultCommand& c) {
    msg::ThrusterHealth h;
    h.vehicle_id(vehicle_id_);
    if (state_) h.header(state_->header());
    h.efficiency(c.efficiency);
    h.stuck(c.stuck);
    h.stuck_value(c.stuck_value);
    h.silent(c.silent);
    h.source(msg::HEALTH_OPERATOR);
    for (int t : c.thrusters) {
      h.thruster(static_cast<unsigned>(t));
      health_out_->write(h);
    }
  }

  /// True once the stack shows `c`: the vehicle's true efficiency, and for a reported fault the
  /// allocator's handled efficiency too.
  bool acknowledged(const FaultCommand& c) const {
    for (int t : c.thrusters) {
      const auto i = static_cast<std::size_t>(t);
      // The vehicle applies every fault (silent or not) ...
      if (!state_ || i >= state_->true_efficiency().size() || state_->true_efficiency()[i] != c.efficiency) return false;
      // ... and the allocator handles the reported ones (a stuck thruster as 0).
      if (c.silent) continue;
      const double handled = c.stuck ? 0.0 : c.efficiency;
      // (what it was told: a diagnosis of the detector may hold it lower)
      if (!allocation_ || i >= allocation_->reported_efficiency().size() || allocation_->reported_efficiency()[i] != handled) {
        return false;
      }
    }
    return true;
  }
  bool wait_acknowledged(const FaultCommand& c, Clock::time_point until) {
    while (Clock::now() < until) {
      drain();
      if (acknowledged(c)) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    drain();
    return acknowledged(c);
  }

 private:
  mw::Participant participant_;
  mw::Reader<msg::AllocationStatusPubSubType> allocation_in_;
  mw::Reader<msg::VehicleStatePubSubType> state_in_;
  mw::Reader<msg::ThrusterHealthPubSubType> health_in_;
  std::map<std::pair<unsigned, int>, msg::ThrusterHealth> last_told_;  // (thruster, source)
  std::optional<mw::Writer<msg::ThrusterHealthPubSubType>> health_out_;  // none for list
  unsigned vehicle_id_;
  std::optional<msg::AllocationStatus> allocation_;
  std::optional<msg::VehicleState> state_;
};

/// "1,2" or {"1", "2"} -> 0-based indices; throws std::invalid_argument naming the bad one.
std::vector<int> parse_thrusters(const std::vector<std::string>& words) {
  std::vector<int> out;
  for (const auto& word : words) {
    std::stringstream s(word);
    std::string item;
    while (std::getline(s, item, ',')) {
      if (item.empty()) continue;
      std::size_t used = 0;
      int value = 0;
      try {
        value = std::stoi(item, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != item.size() || value < 1) throw std::invalid_argument("bad thruster '" + item + "' (1-based numbers)");
      out.push_back(value - 1);
    }
  }
  if (out.empty()) throw std::invalid_argument("no thruster given");
  return out;
}

/// Nothing is published unless every thruster exists and every value is in range.
void check(const FaultCommand& c, int thrusters) {
  if (c.stuck && c.thrusters.size() != 1) throw std::invalid_argument("stuck: one thruster at a time");
  for (int t : c.thrusters) {
    if (t >= thrusters) {
      throw std::invalid_argument("unknown thruster " + std::to_string(t + 1) + ": the vehicle has " +
                                  std::to_string(thrusters));
    }
  }
  if (!std::isfinite(c.efficiency) || c.efficiency < 0.0 || c.efficiency > 1.0) {
    throw std::invalid_argument("efficiency " + std::to_string(c.efficiency) + " out of range [0, 1]");
  }
  if (c.stuck && (!std::isfinite(c.stuck_value) || std::abs(c.stuck_value) > 1.0)) {
    throw std::invalid_argument("stuck value " + std::to_string(c.stuck_value) + " out of range [-1, 1]");
  }
}

std::string describe(const FaultCommand& c) {
  std::string names;
  for (int t : c.thrusters) names += (names.empty() ? "" : ",") + std::to_string(t + 1);
  char text[160];
  if (c.stuck) {
    std::snprintf(text, sizeof text, "thruster %s stuck at %.3f%s", names.c_str(), c.stuck_value, c.silent ? " (silent)" : "");
  } else {
    std::snprintf(text, sizeof text, "thruster%s %s efficiency %.3f%s", c.thrusters.size() > 1 ? "s" : "", names.c_str(),
                  c.efficiency, c.silent ? " (silent)" : "");
  }
  return text;
}

std::vector<FaultEventSpec> load_schedule(const std::string& path) {
  const ConfigNode root = ConfigNode::load_file(path);
  const ConfigNode events = root.child("events");
  if (!events.is_sequence()) events.fail("", "expected a list of events");
  std::vector<FaultEventSpec> out;
  for (std::size_t i = 0; i < events.size(); ++i) {
    const ConfigNode e = events.at(i);
    FaultEventSpec spec;
    spec.time = e.get_double_in("time", 0.0, 1e9);
    const std::string action = e.get_choice("action", "set", {"set", "fail", "stuck", "clear"});
    std::vector<double> numbers = e.get_doubles("thrusters");
    for (double n : numbers) {
      if (n < 1 || n != std::floor(n)) e.fail("thrusters", "1-based thruster numbers");
      spec.command.thrusters.push_back(static_cast<int>(n) - 1);
    }
    if (action == "set") spec.command.efficiency = e.get_double_in("efficiency", 0.0, 1.0);
    if (action == "fail") spec.command.efficiency = 0.0;
    if (action == "stuck") {
      spec.command.stuck = true;
      spec.command.stuck_value = e.get_double_in("value", -1.0, 1.0);
    }
    spec.command.silent = e.get_bool("silent", false);
    e.finish();
    out.push_back(spec);
  }
  root.finish();
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.time < b.time; });
  return out;
}

void print_list(const FaultClient& client) {
  const int n = client.thrusters();
  std::printf("%-9s %18s %20s   %s\n", "thruster", "handled (allocator)", "applied (vehicle)", "told by (each source's last)");
  for (int i = 0; i < n; ++i) {
    const auto u = static_cast<std::size_t>(i);
    const double handled = client.allocation()->handled_efficiency()[u];
    char applied[32] = "-";
    if (client.state() && u < client.state()->true_efficiency().size()) {
      std::snprintf(applied, sizeof applied, "%.3f", client.state()->true_efficiency()[u]);
    }
    const std::string told = client.told(i);
    const bool fault = !(handled == 1.0 && (std::string(applied) == "1.000" || std::string(applied) == "-"));
    std::printf("%-9d %18.3f %20s   %s%s\n", i + 1, handled, applied, told.c_str(), fault ? "   fault" : "");
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Thruster faults on a running HOV stack: set, fail, stuck, clear, list, schedule.", "hov_fault"};
  int domain = 0, vehicle_id = 1;
  double timeout = 5.0;
  mw::ParticipantOptions network;
  bool no_wait = false;
  app.add_option("--domain", domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--vehicle-id", vehicle_id, "Vehicle id")->check(CLI::Range(0, 1 << 30));
  app.add_option("--timeout", timeout, "s to wait for the allocator and for each acknowledgement")->check(CLI::Range(0.01, 3600.0));
  mw::add_participant_options(app, network);
  app.add_flag("--no-wait", no_wait, "Publish and exit without waiting for the acknowledgement");
  app.require_subcommand(1);
  app.fallthrough();  // the common options may also follow the subcommand

  std::vector<std::string> thrusters_words;
  std::string thrusters_word;
  double efficiency = 1.0, stuck_value = 0.0;
  bool silent = false, all = false;
  std::string schedule_path;
  auto* set = app.add_subcommand("set", "Partial loss: THRUSTERS work at EFFICIENCY (0..1)");
  set->add_option("thrusters", thrusters_word, "1-based thruster numbers, e.g. 1,2")->required();
  set->add_option("efficiency", efficiency, "0 (failed) .. 1 (healthy)")->required();
  set->add_flag("--silent", silent, "Applied by the vehicle only, not reported to the allocator");
  auto* fail = app.add_subcommand("fail", "Complete loss of THRUSTERS");
  fail->add_option("thrusters", thrusters_words, "1-based thruster numbers")->required();
  fail->add_flag("--silent", silent, "Applied by the vehicle only");
  auto* stuck = app.add_subcommand("stuck", "THRUSTER gives VALUE (normalised, -1..1) whatever it is told");
  stuck->add_option("thruster", thrusters_word, "1-based thruster number")->required();
  stuck->add_option("value", stuck_value, "normalised thrust")->required();
  stuck->add_flag("--silent", silent, "Applied by the vehicle only");
  auto* clear = app.add_subcommand("clear", "THRUSTERS (or --all) healthy again");
  clear->add_option("thrusters", thrusters_words, "1-based thruster numbers");
  clear->add_flag("--all", all, "Every thruster");
  auto* list = app.add_subcommand("list", "The fault state the allocator handles and the vehicle applies");
  auto* schedule = app.add_subcommand("schedule", "Run timed events from FILE on the vehicle's clock");
  schedule->add_option("file", schedule_path, "Schedule (YAML), e.g. deploy/faults/paper_fault.yaml")
      ->required()
      ->check(CLI::ExistingFile);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 1;
  }
  if (!thrusters_word.empty()) thrusters_words.push_back(thrusters_word);

  try {
    std::vector<FaultEventSpec> events;
    if (*schedule) events = load_schedule(schedule_path);
    FaultCommand command;
    command.silent = silent;
    if (*set || *fail || *stuck || (*clear && !all)) command.thrusters = parse_thrusters(thrusters_words);
    if (*set) command.efficiency = efficiency;
    if (*fail) command.efficiency = 0.0;
    if (*stuck) {
      command.stuck = true;
      command.stuck_value = stuck_value;
    }
    if (*clear && all && !thrusters_words.empty()) throw std::invalid_argument("clear: thrusters or --all, not both");

    network.domain = domain;
    FaultClient client(network, static_cast<unsigned>(vehicle_id), !*list);
    const auto wait = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout));
    if (!client.wait_for_allocator(Clock::now() + wait)) {
      std::fprintf(stderr, "error: no allocator status for vehicle %d on domain %d within %.1f s\n", vehicle_id, domain,
                   timeout);
      return 3;
    }
    const int n = client.thrusters();
    if (*list) {
      // Wait for the vehicle's state, then give the health writers' history (transient local,
      // delivered once the writer's side of each match completes, which trails the reader's by up
      // to a second on a loaded machine) 1.5 s after the last health writer matched, within the
      // timeout.
      client.wait_for_state(Clock::now() + wait);
      client.settle_health(std::chrono::milliseconds(1500), Clock::now() + wait);
      print_list(client);
      return 0;
    }
    if (*clear && all) {
      for (int i = 0; i < n; ++i) command.thrusters.push_back(i);
    }
    if (!*schedule) events.push_back({0.0, command});
    for (const auto& e : events) check(e.command, n);  // nothing is published unless all are valid

    for (const auto& e : events) {
      if (*schedule) {
        // Wait for the vehicle's clock (source_time of hov/state).
        while (!client.state() || client.state()->header().source_time() < e.time - 1e-9) {
          std::this_thread::sleep_for(std::chrono::milliseconds(2));
          client.drain();
        }
      }
      const auto start = Clock::now();
      client.publish(e.command);
      if (no_wait) {
        std::printf("sent: %s\n", describe(e.command).c_str());
        continue;
      }
      if (!client.wait_acknowledged(e.command, Clock::now() + wait)) {
        std::fprintf(stderr, "error: %s: no acknowledgement from the %s within %.1f s\n", describe(e.command).c_str(),
                     e.command.silent ? "vehicle" : "allocator", timeout);
        return 3;
      }
      const double ms = 1e3 * std::chrono::duration<double>(Clock::now() - start).count();
      std::printf("acknowledged in %.1f ms: %s%s\n", ms, describe(e.command).c_str(),
                  client.state() ? (" (vehicle t = " + std::to_string(client.state()->header().source_time()) + " s)").c_str()
                                 : "");
      std::fflush(stdout);
    }
    // The transient-local samples live as long as this writer: hand them over to the vehicle,
    // which republishes the fault state of record (see components/vehicle), before leaving.
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
  return 0;
}
