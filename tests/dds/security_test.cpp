// DDS Security on the stack (hov_launch --security SECDIR, identities made by hov_pki):
//   - the secured stack runs scenario (a) in lockstep with the same result as the in-process run;
//   - on a secured real-time run, three intruders try to read the state and to get a thruster
//     health (thruster 1 failed) and thruster commands (all 0.9) accepted: a participant with no
//     certificate, one whose identity and permissions are signed by another CA, and an identity of
//     the deployment's own CA that may publish only hov/wrench. The first two read no state and get
//     nothing in; the third cannot even create a thruster-command writer (refused by access
//     control), while it does read the state (it is authenticated). The allocator's handled fault
//     state, the vehicle's true efficiency and applied thrust, and every component's rejected
//     counter show that nothing got in. The intruders also send issue 12's stray samples (a state
//     and a wrench 5000 periods ahead): authentication stops them before any stage sees them. The
//     permitted identity's one stray wrench does get through security and is rejected by the
//     allocator's SourceGuard instead (another writer for this vehicle id).
//   - operator-facing errors (issue 21): a broken identity file is an error naming the file and
//     the check; Fast DDS's own errors go to stderr with the program's prefix (never stdout); a
//     peer of another CA is reported by the side that refuses it; an identity does not start on a
//     domain its permissions do not grant (which Fast DDS 2.9.1 does not check).
// Own DDS domain ids (98, 99, 87, 88, 89, 110).
#include <gtest/gtest.h>

#include <csignal>
#include <fstream>
#include <set>
#include <sstream>
#include <cstdlib>

#include "hov_msgsPubSubTypes.h"
#include "lockstep_compare.hpp"
#include "middleware/dds.hpp"
#include "middleware/fastdds_log.hpp"
#include "middleware/identity_check.hpp"
#include "middleware/topics.hpp"
#include "security_support.hpp"
#include "stack_observer.hpp"

namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;
const std::string kSource = HOV_SOURCE_DIR;
const std::string kBin = HOV_BIN_DIR;
const std::string kScenarioA = kSource + "/deploy/scenarios/a_qpso_mpc_hybrid.yaml";

using hov::test::run_quietly;

using hov::test::make_pki;
using hov::test::secured;

/// The local IPv4 addresses of the UDP sockets of process `pid` ("127.0.0.1:7410", ...), from
/// /proc/PID/fd and /proc/PID/net/udp.
std::vector<std::string> udp_bindings(pid_t pid) {
  std::set<std::string> inodes;
  std::error_code ec;
  for (const auto& fd : fs::directory_iterator("/proc/" + std::to_string(pid) + "/fd", ec)) {
    const std::string target = fs::read_symlink(fd.path(), ec).string();
    if (target.rfind("socket:[", 0) == 0) inodes.insert(target.substr(8, target.size() - 9));
  }
  std::vector<std::string> out;
  std::ifstream udp("/proc/" + std::to_string(pid) + "/net/udp");
  std::string line;
  std::getline(udp, line);  // header
  while (std::getline(udp, line)) {
    std::istringstream fields(line);
    std::string slot, local, remote, state, queues, timer, retransmits, uid, timeout, inode;
    fields >> slot >> local >> remote >> state >> queues >> timer >> retransmits >> uid >> timeout >> inode;
    if (!inodes.count(inode)) continue;
    const unsigned long address = std::stoul(local.substr(0, 8), nullptr, 16);  // little-endian hex
    const unsigned long port = std::stoul(local.substr(9), nullptr, 16);
    out.push_back(std::to_string(address & 0xff) + "." + std::to_string((address >> 8) & 0xff) + "." +
                  std::to_string((address >> 16) & 0xff) + "." + std::to_string(address >> 24) + ":" + std::to_string(port));
  }
  return out;
}

std::string describe_statuses(const hov::test::StackObserver& observer) {
  std::string out;
  for (const auto& [name, st] : observer.statuses()) out += name + " ";
  return out;
}

// Fast DDS 2.9.1 left a pair of secured participants without matched endpoints in about one
// secured start in three while discovery used multicast (a race in its SecurityManager, fixed in
// 2.9.2: eProsima/Fast-DDS#3373); secured participants now discover each other by unicast
// (mw::participant_qos). The tests still recognise that symptom, to fail at once with it rather
// than hang.
constexpr const char* kFormationRace = "the secured stack did not form: ";

/// Lockstep: the vehicle's start-up gate gave up, or a step timed out, before the run ended.
bool lockstep_did_not_form(hov::test::ChildProcess& launch, std::string* symptom) {
  for (int i = 0; i < 600; ++i) {  // up to 60 s: a healthy secured start passes the gate in < 2 s
    const std::string log = launch.err();
    for (const char* s : {"starting anyway", "within lockstep_timeout"}) {
      const std::size_t at = log.find(s);
      if (at != std::string::npos) {
        *symptom = log.substr(log.rfind('\n', at) + 1, log.find('\n', at) - log.rfind('\n', at) - 1);
        return true;
      }
    }
    if (launch.wait_exit(0s) != -1) return false;
    std::this_thread::sleep_for(100ms);
  }
  return false;
}

TEST(Security, SecuredLockstepAEqualsTheInProcessRun) {
  const auto dir = hov::test::temp_dir("secure_lockstep");
  const fs::path pki = make_pki(dir / "pki");
  hov::test::ChildProcess launch(kBin + "/hov_launch",
                                 {kSource + "/deploy/stacks/paper_a_lockstep.yaml", "--domain", "98", "--security",
                                  pki.string(), "--log-level", "warn", "--arg",
                                  "monitor=--csv=" + (dir / "distributed.csv").string()},
                                 dir / "stdout.txt", dir / "stderr.txt");
  ASSERT_TRUE(launch.running());
  std::string symptom;
  if (lockstep_did_not_form(launch, &symptom)) {
    ::kill(launch.pid(), SIGTERM);
    launch.wait_exit(30s);
    FAIL() << kFormationRace << symptom;
  }
  ASSERT_EQ(launch.wait_exit(600s), 0) << launch.err();
  // Every component ran with its own identity.
  const std::string log = hov::test::read_file(dir / "stderr.txt");
  EXPECT_NE(log.find("--security " + (pki / "identities" / "allocator").string()), std::string::npos) << log;
  const std::string table = hov::test::in_process(hov::sim::Scenario::load(kScenarioA), dir / "in_process.csv");
  hov::test::expect_identical_trajectory(hov::test::read_csv(dir / "distributed.csv"),
                                    hov::test::read_csv(dir / "in_process.csv"));
  EXPECT_NE(launch.out().find(hov::test::without_timing(table)), std::string::npos) << launch.out();
  fs::remove_all(dir);
}

/// One intruder: reads hov/state, writes a thruster-1 failure, thruster commands of 0.9, and the
/// stray samples of issue 12 (a state and a wrench 5000 periods ahead).
class Intruder {
 public:
  explicit Intruder(const hov::mw::ParticipantOptions& network)
      : participant_(network),
        health_(participant_, hov::mw::topic::thruster_health),
        commands_(participant_, hov::mw::topic::thruster_command),
        stray_states_(participant_, hov::mw::topic::state),
        stray_wrenches_(participant_, hov::mw::topic::wrench),
        states_(participant_, "hov/state", own_states_ignored()) {}

  /// Publishes its samples for the state sequence `k` (as if it were the allocator and the tool).
  void attack(std::uint64_t k) {
    hov::msg::ThrusterHealth health;
    health.vehicle_id(1);
    health.thruster(0);
    health.efficiency(0.0);
    health.header().source_sequence(k);
    health.header().publish_time_ns(hov::mw::wall_time_ns());
    health_.write(health);
    hov::msg::ThrusterCommand command;
    command.vehicle_id(1);
    command.header().source_sequence(k);
    command.header().publish_time_ns(hov::mw::wall_time_ns());
    command.thrust(std::vector<double>(6, 0.9));
    commands_.write(command);
    hov::msg::VehicleState state;
    state.vehicle_id(1);
    state.header().source_sequence(k + 5000);
    state.pose({50.0, 50.0, 50.0, 0.0});
    state.thrust_applied(std::vector<double>(6, 0.0));
    stray_states_.write(state);
    hov::msg::Wrench wrench;
    wrench.vehicle_id(1);
    wrench.header().source_sequence(k + 5000);
    wrench.tau({1e5, 1e5, 1e5, 1e5});
    stray_wrenches_.write(wrench);
  }
  std::size_t states_read() {
    hov::msg::VehicleState state;
    while (states_.take_next(state)) ++states_read_;
    return states_read_;
  }

 private:
  /// The vehicle's states only, not the intruder's own stray ones.
  hov::mw::Reader<hov::msg::VehicleStatePubSubType>::Options own_states_ignored() {
    hov::mw::Reader<hov::msg::VehicleStatePubSubType>::Options options;
    options.profile = "monitor_reader";
    options.mailbox = false;
    options.admission = [own = stray_states_.id()](const hov::msg::VehicleState&, const hov::mw::SampleOrigin& origin) {
      return origin.writer == own ? "own" : nullptr;
    };
    return options;
  }

  hov::mw::Participant participant_;
  hov::mw::Writer<hov::msg::ThrusterHealthPubSubType> health_;
  hov::mw::Writer<hov::msg::ThrusterCommandPubSubType> commands_;
  hov::mw::Writer<hov::msg::VehicleStatePubSubType> stray_states_;
  hov::mw::Writer<hov::msg::WrenchPubSubType> stray_wrenches_;
  hov::mw::Reader<hov::msg::VehicleStatePubSubType> states_;
  std::size_t states_read_ = 0;
};

TEST(Security, UnauthenticatedAndForeignParticipantsGetNothingInAndAnUnpermittedWriterIsRefused) {
  const int domain = 99;
  const auto dir = hov::test::temp_dir("secure_intruders");
  const fs::path pki = make_pki(dir / "pki");
  const fs::path foreign = make_pki(dir / "foreign_pki");  // another CA, same identity names
  ASSERT_EQ(run_quietly(kBin + "/hov_pki identity " + pki.string() + " intruder --publish hov/wrench"), 0);
  // The foreign CA grants its identity everything it needs for the attack.
  ASSERT_EQ(run_quietly(kBin + "/hov_pki identity " + foreign.string() +
                " rogue --publish hov/thruster_command,hov/thruster_health,hov/state,hov/wrench"),
            0);

  // The operator's view: an authorised identity of the deployment (the test's observer stands in
  // for the monitor, one secured participant fewer to authenticate).
  hov::test::StackObserver observer(secured(domain, pki / "identities" / "topic_tool"));
  hov::test::ChildProcess launch(
      kBin + "/hov_launch",
      {kSource + "/deploy/stacks/paper_a_realtime.yaml", "--domain", std::to_string(domain), "--security",
       pki.string(), "--scenario", kSource + "/deploy/scenarios/a0_no_scheduled_fault.yaml", "--arg",
       "vehicle=--duration=30", "--only", "vehicle,observer,reference,kinematics,dynamics,allocator"},
      dir / "stdout.txt", dir / "stderr.txt");
  ASSERT_TRUE(launch.running());
  // The intruders join once the stack runs. (Fast DDS 2.9 resends an authentication handshake a
  // fixed number of times: a dozen secured participants all starting at once on 2 loaded cores
  // occasionally leaves one pair unauthenticated. docs/DEPLOYMENT.md, "Known limits".)
  ASSERT_TRUE(observer.wait_for_state(20, 120s))
      << launch.err();
  auto thrust_seen = [&] {
    for (const auto& [k, o] : observer.observed()) {
      if (!o.zero_thrust) return true;
    }
    return false;
  };
  if (!observer.wait_for_state(40, 60s) || !thrust_seen()) {
    ::kill(launch.pid(), SIGTERM);
    launch.wait_exit(30s);
    FAIL() << kFormationRace << "no thrust in the first 40 states\n" << launch.err();
  }

  // Every process of the stack binds only loopback (the launcher passes --interface 127.0.0.1 to a
  // secured stack without hosts; issue 21: they bound 0.0.0.0, reachable from the LAN).
  for (const char* component : {"vehicle", "observer", "reference", "kinematics", "dynamics", "allocator"}) {
    const auto pids = hov::test::started_pids(launch.err(), component);
    ASSERT_FALSE(pids.empty()) << component;
    const auto bindings = udp_bindings(pids.back());
    EXPECT_GE(bindings.size(), 2u) << component;  // discovery and user traffic at least
    for (const auto& b : bindings) EXPECT_EQ(b.rfind("127.0.0.1:", 0), 0u) << component << " bound " << b;
  }
  // The authorised-but-not-permitted identity: reading is allowed, writing thruster commands is not.
  hov::mw::Participant restricted(secured(domain, pki / "identities" / "intruder"));
  hov::mw::Reader<hov::msg::VehicleStatePubSubType> restricted_states(restricted, "hov/state", hov::mw::queue("monitor_reader"));
  hov::msg::VehicleState state;
  std::size_t restricted_read = 0;
  if (!hov::test::eventually(
          [&] {
            while (restricted_states.take_next(state)) ++restricted_read;
            return restricted_read > 0;
          },
          20s)) {
    ::kill(launch.pid(), SIGTERM);
    launch.wait_exit(30s);
    FAIL() << kFormationRace << "the restricted identity's state reader never matched";
  }
  std::string refusal;
  try {
    hov::mw::Writer<hov::msg::ThrusterCommandPubSubType> refused(restricted, hov::mw::topic::thruster_command);
  } catch (const hov::mw::MiddlewareError& e) {
    refusal = e.what();
  }
  EXPECT_FALSE(refusal.empty()) << "access control let identity 'intruder' create a thruster-command writer";
  std::printf("unpermitted writer: %s\n", refusal.c_str());
  // `hov_fault list` reads only: a read-only identity lists the fault state (issue 21: it made a
  // health writer, which the permissions refuse to all but the fault tool and the vehicle).
  {
    hov::test::ChildProcess list(kBin + "/hov_fault",
                                 {"list", "--domain", std::to_string(domain), "--security",
                                  (pki / "identities" / "topic_tool").string(), "--timeout", "20"},
                                 dir / "list_out.txt", dir / "list_err.txt");
    EXPECT_EQ(list.wait_exit(60s), 0) << list.err();
    const std::string table = list.out();
    EXPECT_NE(table.find("thruster  handled (allocator)"), std::string::npos) << table << list.err();
    EXPECT_NE(table.find("\n6 "), std::string::npos) << table;  // a row for each of the six thrusters
    EXPECT_EQ(table.find("fault"), std::string::npos) << table;   // and none of them at fault
  }
  // What security does not stop: a permitted identity's stray sample (one wrench 5000 periods
  // ahead, issue 12). The allocator's SourceGuard rejects it (another writer for this vehicle id).
  hov::mw::Writer<hov::msg::WrenchPubSubType> permitted(restricted, hov::mw::topic::wrench);
  ASSERT_TRUE(hov::test::eventually([&] { return permitted.matched() >= 2; }, 20s)) << "allocator and observer";
  {
    observer.drain();
    hov::msg::Wrench stray;
    stray.vehicle_id(1);
    stray.header().source_sequence(observer.latest_sequence() + 5000);
    stray.tau({1e5, 1e5, 1e5, 1e5});
    permitted.write(stray);
  }

  // No certificate (security off), announcing itself by unicast to this host's participants as
  // the secured ones do (a multicast announcement would not even reach them).
  hov::mw::ParticipantOptions no_certificate = secured(domain, "");
  no_certificate.peers = {"127.0.0.1"};
  Intruder anonymous(no_certificate);
  Intruder other_ca(secured(domain, foreign / "identities" / "rogue"));

  // Attack at every state the observer sees until the run ends.
  std::uint64_t attacked = 0, first_attack = 0;
  while (launch.wait_exit(0s) == -1) {
    observer.drain();
    const std::uint64_t k = observer.latest_sequence();
    if (k > attacked) {
      anonymous.attack(k + 1);
      other_ca.attack(k + 1);
      if (first_attack == 0) first_attack = k;
      attacked = k;
    }
    std::this_thread::sleep_for(20ms);
  }
  observer.drain();
  EXPECT_EQ(launch.wait_exit(10s), 0) << launch.err();

  // The operator (and the restricted identity) read the run; the intruders read nothing.
  EXPECT_GE(observer.latest_sequence(), 250u) << launch.err();
  while (restricted_states.take_next(state)) ++restricted_read;
  EXPECT_GT(restricted_read, 100u);
  EXPECT_EQ(anonymous.states_read(), 0u);
  EXPECT_EQ(other_ca.states_read(), 0u);
  std::printf("states read: operator %llu, restricted identity %zu, no certificate %zu, other CA %zu; attacks at "
              "states %llu..%llu\n",
              static_cast<unsigned long long>(observer.latest_sequence()), restricted_read, anonymous.states_read(),
              other_ca.states_read(), static_cast<unsigned long long>(first_attack),
              static_cast<unsigned long long>(attacked));

  // Nothing got in: no fault handled or applied, no thrust of 0.9, nothing even reached validation.
  // The allocator's own log (its fault transitions and final counters) and the vehicle's states and
  // status (read by the operator's participant) say so.
  const std::string log = launch.err();
  // Every fault the allocator handles or the vehicle applies is logged as "thruster N: efficiency ...".
  EXPECT_EQ(log.find(": efficiency "), std::string::npos) << log;
  // One rejected sample at the allocator: the permitted identity's stray wrench, by the SourceGuard.
  EXPECT_NE(log.find("wrenches allocated, 1 rejected samples"), std::string::npos) << log;
  EXPECT_NE(log.find("rejected a sample of hov/wrench (sequence"), std::string::npos) << log;
  EXPECT_NE(log.find("another writer for this vehicle id"), std::string::npos) << log;
  std::size_t states_with_thrust = 0;
  for (const auto& [k, o] : observer.observed()) {
    if (!o.zero_thrust) ++states_with_thrust;
  }
  std::printf("%zu states with thrust\n", states_with_thrust);
  HOV_EXPECT_REAL_TIME(states_with_thrust > 250u);  // the stack kept controlling through the attacks
  for (const auto& [k, c] : observer.commands()) {
    for (double t : c.thrust()) ASSERT_NE(t, 0.9) << "state " << k;
  }
  for (const auto& a : observer.allocations()) {
    for (double e : a.handled_efficiency()) ASSERT_EQ(e, 1.0);
  }
  ASSERT_TRUE(observer.statuses().count("vehicle")) << describe_statuses(observer);
  EXPECT_EQ(observer.statuses().at("vehicle").samples_rejected(), 0u);
  std::printf("vehicle: in %llu, rejected %llu; allocator statuses seen by the operator: %zu\n",
              static_cast<unsigned long long>(observer.statuses().at("vehicle").samples_in()),
              static_cast<unsigned long long>(observer.statuses().at("vehicle").samples_rejected()),
              observer.allocations().size());
  fs::remove_all(dir);
}


// ---- operator-facing errors ------------------------------------------------------------------

/// The message of the participant `identity` cannot make ("" if it was made).
std::string participant_error(const fs::path& identity) {
  try {
    hov::mw::Participant participant(secured(87, identity));
  } catch (const hov::mw::MiddlewareError& e) {
    return e.what();
  }
  return "";
}

TEST(SecurityErrors, EachBrokenIdentityFileIsNamedWithTheCheckItFailed) {
  const auto dir = hov::test::temp_dir("identity_errors");
  const fs::path pki = make_pki(dir / "pki");
  const fs::path other = make_pki(dir / "other");
  const fs::path good = pki / "identities" / "topic_tool";
  const fs::path id = dir / "id";
  auto fresh = [&] {
    fs::remove_all(id);
    fs::copy(good, id);
  };
  const std::string tail = " (hov_pki verify DIR checks a whole PKI; hov_pki init DIR repairs it)";
  const std::string head = "--security " + id.string() + ": " + id.string() + "/";
  fresh();
  EXPECT_EQ(participant_error(id), "");
  // Signed content changed by one byte (what Fast DDS reported as an initialization error).
  {
    fresh();
    std::string text = hov::test::read_file(id / "permissions.p7s");
    text.replace(text.find("DENY"), 4, "DENX");
    std::ofstream(id / "permissions.p7s", std::ios::binary) << text;
    EXPECT_EQ(participant_error(id), head + "permissions.p7s: signature does not verify against " + id.string() +
                                         "/permissions_ca.pem: error:10800069:PKCS7 routines::signature failure" + tail);
  }
  // Another CA's certificate, key or permissions in the directory.
  fresh();
  fs::copy_file(other / "identities" / "topic_tool" / "cert.pem", id / "cert.pem", fs::copy_options::overwrite_existing);
  EXPECT_EQ(participant_error(id), head + "cert.pem: not a valid certificate of " + id.string() +
                                       "/identity_ca.pem: unable to get local issuer certificate" + tail);
  fresh();
  fs::copy_file(other / "identities" / "topic_tool" / "key.pem", id / "key.pem", fs::copy_options::overwrite_existing);
  EXPECT_EQ(participant_error(id), head + "key.pem: not the private key of " + id.string() + "/cert.pem" + tail);
  fresh();
  fs::copy_file(other / "identities" / "topic_tool" / "permissions.p7s", id / "permissions.p7s",
                fs::copy_options::overwrite_existing);
  EXPECT_EQ(participant_error(id).find(head + "permissions.p7s: signature does not verify against "), 0u) << participant_error(id);
  // Another identity's permissions of the same CA.
  fresh();
  fs::copy_file(pki / "identities" / "vehicle" / "permissions.p7s", id / "permissions.p7s", fs::copy_options::overwrite_existing);
  const std::string subject = hov::mw::certificate_subject(id / "cert.pem");
  const std::string vehicle = hov::mw::certificate_subject(pki / "identities" / "vehicle" / "cert.pem");
  EXPECT_EQ(participant_error(id),
            head + "permissions.p7s: no grant for this identity's subject '" + subject + "': it grants " + vehicle + tail);
  // Garbage and unreadable files.
  fresh();
  std::ofstream(id / "governance.p7s") << "garbage\n";
  EXPECT_EQ(participant_error(id), head + "governance.p7s: not an S/MIME document: error:068000D1:asn1 encoding routines::no content type" + tail);
  fresh();
  std::ofstream(id / "identity_ca.pem") << "-----BEGIN CERTIFICATE-----\nAAAA\n-----END CERTIFICATE-----\n";
  EXPECT_EQ(participant_error(id).find(head + "identity_ca.pem: not a PEM certificate: "), 0u) << participant_error(id);
  fresh();
  std::ofstream(id / "key.pem") << "not a key\n";
  EXPECT_EQ(participant_error(id).find(head + "key.pem: not a PEM private key"), 0u) << participant_error(id);
  fs::remove_all(dir);
}

TEST(SecurityErrors, FastDdsErrorsGoToStderrWithTheProgramsPrefix) {
  const auto dir = hov::test::temp_dir("fastdds_stderr");
  const fs::path pki = make_pki(dir / "pki");
  // A tool (no named logger): "hov_fault: Fast DDS [CATEGORY] ...". The read-only identity may not
  // publish thruster health: the writer is refused locally, before any peer is needed.
  hov::test::ChildProcess tool(kBin + "/hov_fault",
                               {"set", "1", "0.5", "--domain", "87", "--security", (pki / "identities" / "topic_tool").string()},
                               dir / "tool_out.txt", dir / "tool_err.txt");
  EXPECT_NE(tool.wait_exit(60s), 0);
  EXPECT_NE(tool.err().find("hov_fault: Fast DDS [SECURITY] hov/thruster_health topic not found in allow rule."),
            std::string::npos)
      << tool.err();
  EXPECT_EQ(tool.out(), "");  // before: Fast DDS's coloured "[SECURITY Error]" lines on stdout
  // A node: the line carries its spdlog prefix ("[time] [observer] [error]").
  hov::test::ChildProcess node(kBin + "/hov_observer",
                               {"--scenario", kScenarioA, "--config", kSource + "/deploy/config/observer.yaml", "--domain",
                                "87", "--mode", "realtime", "--security", (pki / "identities" / "topic_tool").string()},
                               dir / "node_out.txt", dir / "node_err.txt");
  EXPECT_EQ(node.wait_exit(60s), 2) << node.err();
  EXPECT_NE(node.err().find("[observer] [error] Fast DDS [SECURITY] hov/current_estimate topic not found in allow rule."),
            std::string::npos)
      << node.err();
  EXPECT_EQ(node.out(), "");
  fs::remove_all(dir);
}

TEST(SecurityErrors, APeerOfAnotherCaIsReportedByTheSideThatRefusesIt) {
  const auto dir = hov::test::temp_dir("foreign_peer");
  const fs::path pki = make_pki(dir / "pki");
  const fs::path other = make_pki(dir / "other");
  // Two topic tools on one domain, each of its own CA: the handshake fails, and the side that
  // verifies the other's certificate says so (Fast DDS 2.9.1 reports it only as a warning).
  hov::test::ChildProcess a(kBin + "/hov_topic", {"echo", "hov/state", "--domain", "88", "--security", (pki / "identities" / "topic_tool").string()},
                            dir / "a_out.txt", dir / "a_err.txt");
  hov::test::ChildProcess b(kBin + "/hov_topic", {"echo", "hov/state", "--domain", "88", "--security", (other / "identities" / "topic_tool").string()},
                            dir / "b_out.txt", dir / "b_err.txt");
  const std::string refusal = "hov_topic: Fast DDS [SECURITY_AUTHENTICATION] Invalidation error of certificate  (unable to get local issuer certificate)";
  EXPECT_TRUE(hov::test::eventually(
      [&] { return a.err().find(refusal) != std::string::npos || b.err().find(refusal) != std::string::npos; }, 30s))
      << "a:\n" << a.err() << "b:\n" << b.err();
  ::kill(a.pid(), SIGTERM);
  ::kill(b.pid(), SIGTERM);
  a.wait_exit(30s);
  b.wait_exit(30s);
  EXPECT_EQ(a.out().find("Fast DDS"), std::string::npos);
  EXPECT_EQ(b.out().find("Fast DDS"), std::string::npos);
  fs::remove_all(dir);
}

TEST(SecurityErrors, AnIdentityDoesNotStartOnADomainItsPermissionsDoNotGrant) {
  // A PKI for domains 100-119 (e.g. the replay PKI, hov_pki init --purpose replay --domains
  // 100-119): Fast DDS 2.9.1 would create its participants on any domain.
  const auto dir = hov::test::temp_dir("identity_domains");
  const fs::path pki = make_pki(dir / "pki", "--purpose replay --domains 100-119");
  const fs::path player = pki / "identities" / "player";
  EXPECT_EQ(participant_error(player), "--security " + player.string() + ": " + player.string() +
                                           "/permissions.p7s: domain 87 is not one this identity may join: it allows "
                                           "100-119 (a PKI's domains are set by hov_pki init DIR --domains LO-HI; use one "
                                           "of them, or a PKI made for this domain)");
  std::string error;
  try {
    hov::mw::Participant participant(secured(110, player));
    hov::mw::Writer<hov::msg::VehicleStatePubSubType> states(participant, hov::mw::topic::state);
  } catch (const hov::mw::MiddlewareError& e) {
    error = e.what();
  }
  EXPECT_EQ(error, "");  // on a replay domain the player publishes recorded states
  // A live PKI (the default purpose) has no player at all.
  EXPECT_FALSE(fs::exists(make_pki(dir / "live") / "identities" / "player"));
  fs::remove_all(dir);
}

TEST(FastDdsLog, AtMostABurstPerCategoryPerWindowThenTheCountOfWhatWasLeftOut) {
  hov::mw::FastDdsLogLimit limit;
  const auto t0 = std::chrono::steady_clock::time_point{} + std::chrono::hours(1);
  std::uint64_t left_out = 0;
  for (int i = 0; i < hov::mw::FastDdsLogLimit::burst; ++i) {
    EXPECT_TRUE(limit.admit("SECURITY", t0 + std::chrono::milliseconds(i), left_out));
    EXPECT_EQ(left_out, 0u);
  }
  for (int i = 0; i < 500; ++i) EXPECT_FALSE(limit.admit("SECURITY", t0 + std::chrono::seconds(1), left_out));
  EXPECT_TRUE(limit.admit("RTPS_PDP", t0 + std::chrono::seconds(1), left_out));  // another category has its own
  EXPECT_EQ(left_out, 0u);
  EXPECT_TRUE(limit.admit("SECURITY", t0 + hov::mw::FastDdsLogLimit::window, left_out));
  EXPECT_EQ(left_out, 500u);
  EXPECT_TRUE(limit.admit("SECURITY", t0 + hov::mw::FastDdsLogLimit::window, left_out));
  EXPECT_EQ(left_out, 0u);
}

}  // namespace
