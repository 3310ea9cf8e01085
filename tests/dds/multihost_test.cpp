// The stack spread over test hosts (deploy/netns/test_hosts.sh: network namespaces on a bridge),
// placed by hov_launch from a stack file's hosts: the vehicle and the monitor on host 1, the
// controllers (observer, reference, kinematics, dynamics) on host 2, the allocator on host 3;
// host 4 for an operator's tools, and the test's own observer on the last host. Every process is restricted to its host's address
// (--interface), so all traffic crosses the bridge over UDP.
//   - Lockstep (a) equals the in-process run exactly (every CSV value), with multicast discovery, and again with
//     multicast forbidden on every host and the launcher's two Discovery Servers.
//   - Real time, Discovery Server: the primary server is SIGKILLed; the stack keeps running on the
//     backup, and a fault injected from host 4 (a participant that joins after the kill) reaches
//     the allocator and the vehicle.
//   - Real time, multicast: the allocator's host is cut off for 2 s (ip link set down): zero thrust
//     within two deadline periods, the misses counted, tracking again within 5 s of the link coming
//     back, no process restarted.
//   - The same lockstep run with DDS Security (unicast discovery between the hosts' addresses).
// Needs root (network namespaces); skipped otherwise. Each test has its own DDS domain, host
// prefix and subnet (93..97), so they run in parallel with each other and the rest of the suite.
// Periods are counted on the vehicle's clock (state sequence numbers), not in wall-clock time.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sched.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <map>

#include "hov_msgsPubSubTypes.h"
#include "lockstep_compare.hpp"
#include "middleware/dds.hpp"
#include "stack_observer.hpp"

namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;
const std::string kSource = HOV_SOURCE_DIR;
const std::string kBin = HOV_BIN_DIR;
const std::string kHostsScript = kSource + "/deploy/netns/test_hosts.sh";
const std::string kScenarioA = kSource + "/deploy/scenarios/a_qpso_mpc_hybrid.yaml";
const std::string kScenarioNoFault = kSource + "/deploy/scenarios/a0_no_scheduled_fault.yaml";
constexpr double kDeadlinePeriods = 2.5;  // deploy/config/*.yaml

using hov::test::run_quietly;

/// N test hosts PREFIX1..PREFIXN on SUBNET.0/24, removed again when the test ends (and before it
/// starts, in case an earlier run was killed).
class TestHosts {
 public:
  TestHosts(std::string prefix, std::string subnet, int count)
      : prefix_(std::move(prefix)), subnet_(std::move(subnet)), root_net_(::open("/proc/self/ns/net", O_RDONLY)) {
    in_root(kHostsScript + " down " + prefix_);
    ok_ = root_net_ >= 0 && in_root(kHostsScript + " up " + std::to_string(count) + " " + prefix_ + " " + subnet_) == 0;
  }
  ~TestHosts() {
    in_root(kHostsScript + " down " + prefix_);
    if (root_net_ >= 0) ::close(root_net_);
  }
  TestHosts(const TestHosts&) = delete;
  TestHosts& operator=(const TestHosts&) = delete;
  bool ok() const { return ok_; }
  std::string name(int k) const { return prefix_ + std::to_string(k); }
  std::string address(int k) const { return subnet_ + "." + std::to_string(k); }
  bool set_multicast(bool on) const { return in_root(kHostsScript + " multicast " + (on ? "on " : "off ") + prefix_) == 0; }
  /// Cuts host k off (or reconnects it) on the bridge side of its link.
  bool set_link(int k, bool up) const { return in_root("ip link set " + name(k) + "-br " + (up ? "up" : "down")) == 0; }
  /// Moves this test process onto host k (its network namespace): the test's own participant then
  /// sits on the test network like an operator's computer. Call before any participant exists, on
  /// the main thread; threads and children started later inherit it.
  bool enter(int k) const {
    const int fd = ::open(("/run/netns/" + name(k)).c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return false;
    const bool ok = ::setns(fd, CLONE_NEWNET) == 0;
    ::close(fd);
    return ok;
  }

 private:
  /// Runs `command` in the network namespace this process started in (where the bridge is), also
  /// after enter(): through the namespace descriptor opened at construction (inherited by nsenter).
  int in_root(const std::string& command) const {
    return run_quietly("nsenter --net=/proc/self/fd/" + std::to_string(root_net_) + " " + command);
  }

  std::string prefix_, subnet_;
  int root_net_ = -1;
  bool ok_ = false;
};

struct StackOptions {
  std::string mode = "lockstep";
  std::string scenario = kScenarioA;
  bool discovery_server = false;
  std::string server_restart = "never";
  std::string monitor_csv;  ///< empty: no CSV
  double duration = 0.0;    ///< 0: the scenario's
};

/// A stack file that places the components on the test hosts.
fs::path write_stack(const fs::path& dir, const TestHosts& hosts, const StackOptions& o) {
  const std::string config = kSource + "/deploy/config/";
  std::ofstream f(dir / "stack.yaml");
  f << "name: multihost_test\nmode: " << o.mode << "\nscenario: " << o.scenario << "\nlog_level: info\n";
  f << "hosts:\n";
  f << "  vehicle_pc: {netns: " << hosts.name(1) << ", address: " << hosts.address(1) << "}\n";
  f << "  control_pc: {netns: " << hosts.name(2) << ", address: " << hosts.address(2) << "}\n";
  f << "  thruster_pc: {netns: " << hosts.name(3) << ", address: " << hosts.address(3) << "}\n";
  if (o.discovery_server) {
    f << "discovery:\n  servers:\n";
    f << "    - {host: vehicle_pc, port: 11811, restart: " << o.server_restart << "}\n";
    f << "    - {host: control_pc, port: 11811, restart: " << o.server_restart << "}\n";
  }
  auto args = [&](const std::string& extra) {
    std::string list;
    if (o.duration > 0.0) list += "\"--duration=" + std::to_string(o.duration) + "\"";
    if (!extra.empty()) list += std::string(list.empty() ? "" : ", ") + "\"" + extra + "\"";
    return list.empty() ? std::string() : ", args: [" + list + "]";
  };
  f << "components:\n";
  f << "  - {name: monitor, program: hov_monitor, host: vehicle_pc, finish: wait"
    << args(o.monitor_csv.empty() ? "" : "--csv=" + o.monitor_csv) << "}\n";
  for (const char* c : {"observer", "reference", "kinematics", "dynamics"}) {
    f << "  - {name: " << c << ", program: hov_" << c << ", host: control_pc, config: " << config << c << ".yaml}\n";
  }
  f << "  - {name: allocator, program: hov_allocator, host: thruster_pc, config: " << config << "allocator.yaml}\n";
  f << "  - {name: vehicle, program: hov_vehicle, host: vehicle_pc, config: " << config
    << "vehicle.yaml, ends_stack: true" << args("") << "}\n";
  return dir / "stack.yaml";
}

#define REQUIRE_ROOT() \
  if (::geteuid() != 0) GTEST_SKIP() << "needs root (network namespaces)"

void lockstep_over_three_hosts(const std::string& prefix, const std::string& subnet, int domain, bool discovery,
                               bool secured = false) {
  TestHosts hosts(prefix, subnet, 3);
  ASSERT_TRUE(hosts.ok());
  if (discovery) {
    ASSERT_TRUE(hosts.set_multicast(false));
    // Multicast is really gone: without a server, host 1 does not discover a node on host 2.
    hov::test::ChildProcess lone(
        "/usr/sbin/ip", {"netns", "exec", hosts.name(2), kBin + "/hov_reference", "--scenario", kScenarioA, "--domain",
                         std::to_string(domain), "--interface", hosts.address(2)},
        "/dev/null", "/dev/null");
    const fs::path listing = hov::test::temp_dir("multihost_list") / "list.txt";
    run_quietly("ip netns exec " + hosts.name(1) + " " + kBin + "/hov_topic --domain " + std::to_string(domain) +
        " --interface " + hosts.address(1) + " list --wait 3 > " + listing.string());
    EXPECT_EQ(hov::test::read_file(listing).find("hov/reference"), std::string::npos) << hov::test::read_file(listing);
    fs::remove_all(listing.parent_path());
  }
  const auto dir = hov::test::temp_dir("multihost_lockstep_" + prefix);
  StackOptions options;
  options.discovery_server = discovery;
  options.monitor_csv = (dir / "distributed.csv").string();
  const fs::path stack = write_stack(dir, hosts, options);
  std::vector<std::string> args{stack.string(), "--domain", std::to_string(domain)};
  if (secured) {
    ASSERT_EQ(run_quietly(kBin + "/hov_pki init " + (dir / "pki").string()), 0);
    args.insert(args.end(), {"--security", (dir / "pki").string()});
  }
  hov::test::ChildProcess launch(kBin + "/hov_launch", args, dir / "stdout.txt", dir / "stderr.txt");
  ASSERT_TRUE(launch.running());
  ASSERT_EQ(launch.wait_exit(600s), 0) << launch.err();
  const std::string log = launch.err();
  if (secured) {  // unicast discovery between the hosts: every host's address is a peer
    EXPECT_NE(log.find("--peer " + hosts.address(1) + " --peer " + hosts.address(2) + " --peer " + hosts.address(3)),
              std::string::npos)
        << log;
  }
  // Placement: each component ran in its host's namespace, restricted to the host's address.
  EXPECT_NE(log.find("ip netns exec " + hosts.name(3) + " " + kBin + "/hov_allocator"), std::string::npos) << log;
  EXPECT_NE(log.find("--interface " + hosts.address(3)), std::string::npos) << log;
  if (discovery) {
    EXPECT_NE(log.find("started discovery_server_0"), std::string::npos) << log;
    EXPECT_NE(log.find("--discovery-server " + hosts.address(1) + ":11811 --discovery-server " + hosts.address(2) +
                       ":11811"),
              std::string::npos)
        << log;
  }
  const std::string table = hov::test::in_process(hov::sim::Scenario::load(kScenarioA), dir / "in_process.csv");
  hov::test::expect_identical_trajectory(hov::test::read_csv(dir / "distributed.csv"),
                                    hov::test::read_csv(dir / "in_process.csv"));
  EXPECT_NE(launch.out().find(hov::test::without_timing(table)), std::string::npos) << launch.out();
  fs::remove_all(dir);
}

TEST(Multihost, LockstepAOnThreeHostsWithMulticastDiscoveryEqualsTheInProcessRun) {
  REQUIRE_ROOT();
  lockstep_over_three_hosts("hma", "10.77.94", 94, false);
}

TEST(Multihost, LockstepAOnThreeHostsWithDiscoveryServersAndNoMulticastEqualsTheInProcessRun) {
  REQUIRE_ROOT();
  lockstep_over_three_hosts("hmb", "10.77.95", 95, true);
}

TEST(Multihost, SecuredLockstepAOnThreeHostsEqualsTheInProcessRun) {
  REQUIRE_ROOT();
  lockstep_over_three_hosts("hme", "10.77.93", 93, false, true);
}

/// Every component's last status in one line each (for failure messages).
std::string describe(const std::map<std::string, hov::msg::ComponentStatus>& statuses) {
  std::string out;
  for (const auto& [name, s] : statuses) {
    out += name + ": in " + std::to_string(s.samples_in()) + ", out " + std::to_string(s.samples_out()) +
           ", rejected " + std::to_string(s.samples_rejected()) + ", misses " + std::to_string(s.deadline_misses()) +
           "\n";
  }
  return out;
}

/// The largest position error over the states after `from` (-1 when none joined a reference).
double worst_error_after(const hov::test::StackObserver& observer, std::uint64_t from, int* joined) {
  double worst = -1.0;
  *joined = 0;
  for (const auto& [k, o] : observer.observed()) {
    if (k > from && o.position_error >= 0.0) {
      worst = std::max(worst, o.position_error);
      ++*joined;
    }
  }
  return worst;
}

TEST(Multihost, KilledPrimaryDiscoveryServerTheStackRunsOnTheBackupAndAFaultFromAFourthHostArrives) {
  REQUIRE_ROOT();
  const int domain = 97;
  TestHosts hosts("hmd", "10.77.97", 5);
  ASSERT_TRUE(hosts.ok());
  ASSERT_TRUE(hosts.set_multicast(false));
  ASSERT_TRUE(hosts.enter(5));  // the test's observer: host 5
  const auto dir = hov::test::temp_dir("multihost_ds_kill");
  StackOptions options;
  options.mode = "realtime";
  options.scenario = kScenarioNoFault;
  options.discovery_server = true;
  options.duration = 30.0;
  const fs::path stack = write_stack(dir, hosts, options);
  const std::string servers = hosts.address(1) + ":11811";
  const std::string backup = hosts.address(2) + ":11811";
  hov::mw::ParticipantOptions network;
  network.domain = domain;
  network.interfaces = {hosts.address(5)};
  network.discovery_servers = {servers, backup};
  network.role = hov::mw::ParticipantOptions::Role::super_client;
  hov::test::StackObserver observer(network);
  hov::test::ChildProcess launch(kBin + "/hov_launch", {stack.string(), "--domain", std::to_string(domain)},
                                 dir / "stdout.txt", dir / "stderr.txt");
  ASSERT_TRUE(launch.running());
  ASSERT_TRUE(observer.wait_for_state(50, 120s))
      << launch.err();
  const auto primary = hov::test::started_pids(launch.err(), "discovery_server_0");
  ASSERT_EQ(primary.size(), 1u) << launch.err();
  observer.drain();
  const std::uint64_t kill_sequence = observer.latest_sequence();
  ASSERT_EQ(::kill(primary[0], SIGKILL), 0);

  // A new participant on host 4 can only discover the stack through the backup now.
  const fs::path fault_out = dir / "fault.txt";
  const int fault_status =
      run_quietly("ip netns exec " + hosts.name(4) + " " + kBin + "/hov_fault --domain " + std::to_string(domain) +
          " --interface " + hosts.address(4) + " --discovery-server " + servers + " --discovery-server " + backup +
          " --timeout 20 set 1,2 0.6 > " + fault_out.string() + " 2>&1");
  EXPECT_EQ(fault_status, 0) << hov::test::read_file(fault_out);
  std::printf("hov_fault on host 4 after the primary server's kill: %s\n", hov::test::read_file(fault_out).c_str());

  ASSERT_EQ(launch.wait_exit(180s), 0) << launch.err();
  observer.drain();
  const std::string log = launch.err();
  EXPECT_NE(log.find("discovery_server_0 killed by signal"), std::string::npos) << log;
  EXPECT_EQ(hov::test::started_pids(log, "discovery_server_0").size(), 1u) << "the primary must stay down";
  for (const char* c : {"vehicle", "observer", "reference", "kinematics", "dynamics", "allocator", "monitor"}) {
    EXPECT_EQ(hov::test::started_pids(log, c).size(), 1u) << c;
  }
  // The fault reached the allocator (its status) and the stack kept tracking to the end.
  bool handled = false;
  for (const auto& a : observer.allocations()) {
    if (a.handled_efficiency().size() >= 2 && a.handled_efficiency()[0] == 0.6 && a.handled_efficiency()[1] == 0.6) {
      handled = true;
    }
  }
  EXPECT_TRUE(handled);
  EXPECT_GE(observer.latest_sequence(), kill_sequence + 150) << describe(observer.statuses());
  int joined = 0;
  const double worst = worst_error_after(observer, observer.latest_sequence() - 50, &joined);
  std::printf("primary killed at state %llu; last state %llu; max position error over the last 5 s: %.3f m\n",
              static_cast<unsigned long long>(kill_sequence),
              static_cast<unsigned long long>(observer.latest_sequence()), worst);
  EXPECT_GT(joined, 25);
  EXPECT_LT(worst, 0.5);
  fs::remove_all(dir);
}

TEST(Multihost, CutLinkOfTheAllocatorsHostGivesZeroThrustAndTrackingResumesWithoutRestarts) {
  REQUIRE_ROOT();
  const int domain = 96;
  TestHosts hosts("hmc", "10.77.96", 4);
  ASSERT_TRUE(hosts.ok());
  ASSERT_TRUE(hosts.enter(4));  // the test's observer: host 4
  const auto dir = hov::test::temp_dir("multihost_cut");
  StackOptions options;
  options.mode = "realtime";
  options.scenario = kScenarioNoFault;
  options.duration = 30.0;
  const fs::path stack = write_stack(dir, hosts, options);
  hov::mw::ParticipantOptions network;
  network.domain = domain;
  network.interfaces = {hosts.address(4)};
  hov::test::StackObserver observer(network);
  hov::test::ChildProcess launch(kBin + "/hov_launch", {stack.string(), "--domain", std::to_string(domain)},
                                 dir / "stdout.txt", dir / "stderr.txt");
  ASSERT_TRUE(launch.running());
  ASSERT_TRUE(observer.wait_for_state(80, 120s))
      << launch.err();
  observer.drain();
  const std::uint64_t cut_sequence = observer.latest_sequence();
  ASSERT_TRUE(hosts.set_link(3, false));
  std::this_thread::sleep_for(2s);
  observer.drain();
  const std::uint64_t back_sequence = observer.latest_sequence();
  ASSERT_TRUE(hosts.set_link(3, true));

  ASSERT_EQ(launch.wait_exit(180s), 0) << launch.err();
  observer.drain();
  std::uint64_t zero_sequence = 0, resumed_sequence = 0;
  for (const auto& [k, o] : observer.observed()) {
    if (k > cut_sequence && o.zero_thrust && zero_sequence == 0) zero_sequence = k;
    if (k > back_sequence && !o.zero_thrust && resumed_sequence == 0) resumed_sequence = k;
  }
  ASSERT_NE(zero_sequence, 0u) << describe(observer.statuses());
  ASSERT_NE(resumed_sequence, 0u) << describe(observer.statuses());
  const auto periods_to_zero = static_cast<double>(zero_sequence - cut_sequence);
  const auto periods_to_resume = static_cast<double>(resumed_sequence - back_sequence);
  std::printf("link cut at state %llu: zero thrust in state %llu (%.0f periods); link back at state %llu: thrust "
              "again in state %llu (%.0f periods)\n",
              static_cast<unsigned long long>(cut_sequence), static_cast<unsigned long long>(zero_sequence),
              periods_to_zero, static_cast<unsigned long long>(back_sequence),
              static_cast<unsigned long long>(resumed_sequence), periods_to_resume);
  EXPECT_LE(periods_to_zero, 2.0 * kDeadlinePeriods + 1.0);
  EXPECT_LE(periods_to_resume, 50.0);  // 5 s at 10 Hz
  // Tracking again: within 5 s of the link coming back the error is at the undisturbed level.
  int joined = 0;
  const double worst = worst_error_after(observer, back_sequence + 50, &joined);
  std::printf("max position error from 5 s after the link came back: %.3f m (%d states)\n", worst, joined);
  EXPECT_GT(joined, 50);
  EXPECT_LT(worst, 0.5);
  // The misses are counted (the vehicle's requested deadline on hov/thruster_command), and no
  // process was restarted.
  ASSERT_TRUE(observer.statuses().count("vehicle")) << describe(observer.statuses());
  EXPECT_GE(observer.statuses().at("vehicle").deadline_misses(), 1u) << describe(observer.statuses());
  const std::string log = launch.err();
  for (const char* c : {"vehicle", "observer", "reference", "kinematics", "dynamics", "allocator", "monitor"}) {
    EXPECT_EQ(hov::test::started_pids(log, c).size(), 1u) << c;
  }
  std::printf("%s", describe(observer.statuses()).c_str());
  fs::remove_all(dir);
}

}  // namespace
