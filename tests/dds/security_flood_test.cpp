// Issue 21's flood on a secured real-time stack: copies of one captured participant announcement,
// each with a new GUID and its locators pointed at a third address of this machine, 200 per
// second for 10 s to every participant port (tests/support/spdp_flood.cpp). Before, the stack sent
// 760 MB to the third address for 1.6 MB of announcements, filled its handshake history, crashed
// on a Fast DDS assertion and lost hov/state for the rest of the run. Now each participant keeps at
// most --max-participants others (sized by hov_launch from the stack file) and ignores locators
// outside the subnets it binds, and the test asserts the bounds that docs/DEPLOYMENT.md states:
//   - amplification: what reaches the third address is at most kAmplificationBound times the
//     bytes of the flood (inside the stack's subnet), and nothing (outside it);
//   - no process crashes or is restarted, and the run ends normally;
//   - no state is without thrust later than kRecoveryBound after the flood, and a legitimate
//     participant that joins when the flood ends reads hov/state within kRecoveryBound.
// And the limit itself, in effect: a participant allowed 3 participants knows 2 of its 3 peers; and
// a participant refused while the receiver was full is discovered once there is room.
// Own DDS domain ids (72, 79, 92, 101).
#include <gtest/gtest.h>

#include <csignal>
#include <mutex>
#include <regex>
#include <set>

#include "hov_msgsPubSubTypes.h"
#include "middleware/dds.hpp"
#include "middleware/topics.hpp"
#include "security_support.hpp"
#include "stack_observer.hpp"

namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;
const std::string kSource = HOV_SOURCE_DIR;
const std::string kBin = HOV_BIN_DIR;

/// The stated bounds (docs/DEPLOYMENT.md, "Announcement floods").
constexpr double kAmplificationBound = 2.0;  // bytes to the third address / bytes of the flood
constexpr auto kRecoveryBound = 30s;         // the lease of an announcement (20 s) and a handshake

using hov::test::make_pki;
using hov::test::secured;

/// The participants a participant was told of (DISCOVERED), by GUID prefix.
class DiscoveryCount : public eprosima::fastdds::dds::DomainParticipantListener {
 public:
  void on_participant_discovery(eprosima::fastdds::dds::DomainParticipant*,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    if (info.status != eprosima::fastrtps::rtps::ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT) return;
    std::lock_guard<std::mutex> lock(mutex_);
    std::ostringstream prefix;
    prefix << info.info.m_guid.guidPrefix;
    seen_.insert(prefix.str());
  }
  std::size_t count() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return seen_.size();
  }

 private:
  mutable std::mutex mutex_;
  std::set<std::string> seen_;
};

TEST(SecurityFlood, AParticipantAllowedThreeParticipantsKnowsTwoOfItsThreePeers) {
  const int domain = 72;
  const auto dir = hov::test::temp_dir("flood_limit");
  const fs::path identity = make_pki(dir / "pki") / "identities" / "topic_tool";
  DiscoveryCount limited_seen, open_seen;
  hov::mw::Participant limited(secured(domain, identity, 3), &limited_seen);
  hov::mw::Participant open(secured(domain, identity), &open_seen);  // the default with security: 32
  hov::mw::Participant second(secured(domain, identity));
  hov::mw::Participant third(secured(domain, identity));
  ASSERT_TRUE(hov::test::eventually([&] { return open_seen.count() == 3; }, 30s)) << open_seen.count();
  std::this_thread::sleep_for(4s);  // more than an announcement period: the third peer was heard
  EXPECT_EQ(limited_seen.count(), 2u);
  EXPECT_EQ(open_seen.count(), 3u);
  fs::remove_all(dir);
}

// Fast DDS 2.9 reads an announcement once per sequence number: a participant dropped while the
// receiver was full was never discovered by it afterwards, its repeats ignored as duplicates (the
// joiner of the flood test read nothing for 90 s). Now every bounded participant announces itself
// as a new sample every kReannouncePeriodSeconds.
TEST(SecurityFlood, AParticipantRefusedWhileTheReceiverWasFullIsDiscoveredOnceThereIsRoom) {
  const int domain = 92;
  const auto dir = hov::test::temp_dir("flood_room");
  const fs::path identity = make_pki(dir / "pki") / "identities" / "topic_tool";
  DiscoveryCount receiver_seen;
  hov::mw::Participant receiver(secured(domain, identity, 2), &receiver_seen);  // itself and one other
  auto first = std::make_unique<hov::mw::Participant>(secured(domain, identity));
  ASSERT_TRUE(hov::test::eventually([&] { return receiver_seen.count() == 1; }, 30s));
  hov::mw::Participant late(secured(domain, identity));  // refused: the receiver is full
  std::this_thread::sleep_for(4s);
  ASSERT_EQ(receiver_seen.count(), 1u);
  first.reset();  // leaves cleanly: its place is free at once
  const auto freed = std::chrono::steady_clock::now();
  ASSERT_TRUE(hov::test::eventually([&] { return receiver_seen.count() == 2; }, 30s))
      << "the late participant was never discovered";
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - freed).count();
  std::printf("discovered %.1f s after a place was freed\n", took);
  HOV_EXPECT_REAL_TIME(took < hov::mw::kReannouncePeriodSeconds + 5);
  fs::remove_all(dir);
}

// Where discovery servers are used, a client reads announcements only from its servers (Fast DDS's
// client PDP reader is a StatefulReader matched to the servers' writers): copies with unknown GUID
// prefixes sent straight to it are dropped before they cost a proxy. (The servers take any client:
// their port is for the firewall, deploy/firewall/hov_nft.sh --port.)
TEST(SecurityFlood, ADiscoveryServerClientIgnoresAnnouncementsOfUnknownGuidPrefixes) {
  const int domain = 101;
  const int server_port = 40000 + domain;
  const auto dir = hov::test::temp_dir("flood_ds");
  hov::test::ChildProcess server("/usr/bin/fast-discovery-server",
                                 {"-i", "0", "-l", "127.0.0.1", "-p", std::to_string(server_port)}, dir / "server.out",
                                 dir / "server.err");
  ASSERT_TRUE(server.running());
  // An announcement to copy: a participant with unicast discovery announces itself to the ports of
  // participant ids 0..31 of its peers, the capture's among them.
  hov::test::ChildProcess capture(kBin + "/hov_spdp_flood",
                                  {"capture", "--domain", std::to_string(domain), "--address", "127.0.0.1", "--timeout",
                                   "30", "--out", (dir / "announcement.bin").string()},
                                  dir / "capture.out", dir / "capture.err");
  {
    hov::mw::ParticipantOptions announcer;
    announcer.domain = domain;
    announcer.peers = {"127.0.0.1"};
    hov::mw::Participant p(announcer);
    ASSERT_EQ(capture.wait_exit(30s), 0) << capture.err();
  }
  hov::mw::ParticipantOptions client_options;
  client_options.domain = domain;
  client_options.discovery_servers = {"127.0.0.1:" + std::to_string(server_port)};
  DiscoveryCount client_seen;
  hov::mw::Participant client(client_options, &client_seen);
  hov::mw::Participant other_client(client_options);
  // (a client learns of the participants whose endpoints match its own)
  hov::mw::Reader<hov::msg::VehicleStatePubSubType> states(client, "hov/state", hov::mw::queue("monitor_reader"));
  hov::mw::Writer<hov::msg::VehicleStatePubSubType> writer(other_client, hov::mw::topic::state);
  ASSERT_TRUE(hov::test::eventually([&] { return client_seen.count() >= 2; }, 30s)) << client_seen.count();
  // The control: a participant of simple discovery (unicast to this host, no bound) on the domain.
  hov::mw::ParticipantOptions simple_options;
  simple_options.domain = domain;
  simple_options.peers = {"127.0.0.1"};
  DiscoveryCount simple_seen;
  hov::mw::Participant simple(simple_options, &simple_seen);
  std::this_thread::sleep_for(2s);
  const std::size_t before = client_seen.count();  // the server and the other client
  const std::size_t simple_before = simple_seen.count();
  const auto flood = hov::test::run_tool(kBin + "/hov_spdp_flood", dir,
                                         {"flood", "--in", (dir / "announcement.bin").string(), "--domain",
                                          std::to_string(domain), "--target", "127.0.0.1", "--ports", "bound", "--victim",
                                          "127.0.0.2:" + std::to_string(41000 + domain), "--rate", "500", "--count",
                                          "1000", "--listen", "3"});
  ASSERT_EQ(flood.status, 0) << flood.err;
  std::printf("%s", flood.out.c_str());
  EXPECT_NE(flood.out.find("flood 1000 copies"), std::string::npos);
  EXPECT_EQ(client_seen.count(), before);
  // (it takes what it can read: 1000 on an idle machine, 734 under AddressSanitizer)
  EXPECT_GE(simple_seen.count(), simple_before + 100) << "the control took " << simple_seen.count() - simple_before;
  std::printf("copies taken: discovery server client %zu, simple discovery %zu\n", client_seen.count() - before,
              simple_seen.count() - simple_before);
  fs::remove_all(dir);
}

struct FloodResult {
  long copies = 0, datagrams = 0, bytes = 0, ports = 0, victim_packets = 0, victim_bytes = 0;
};

FloodResult parse_flood(const std::string& out) {
  FloodResult r;
  std::smatch m;
  if (std::regex_search(out, m, std::regex(R"(flood (\d+) copies (\d+) datagrams (\d+) bytes to (\d+) ports)"))) {
    r.copies = std::stol(m[1]), r.datagrams = std::stol(m[2]), r.bytes = std::stol(m[3]), r.ports = std::stol(m[4]);
  }
  if (std::regex_search(out, m, std::regex(R"(victim (\d+) packets (\d+) bytes)"))) {
    r.victim_packets = std::stol(m[1]), r.victim_bytes = std::stol(m[2]);
  }
  return r;
}

TEST(SecurityFlood, ReplayedAnnouncementsWithNewGuidsCostABoundedOutage) {
  const int domain = 79;
  const auto dir = hov::test::temp_dir("flood_stack");
  const fs::path pki = make_pki(dir / "pki");
  const fs::path announcement = dir / "announcement.bin";
  // The capture binds the port of participant id 31, to which every participant announces itself.
  hov::test::ChildProcess capture(kBin + "/hov_spdp_flood",
                                  {"capture", "--domain", std::to_string(domain), "--address", "127.0.0.1", "--timeout",
                                   "120", "--out", announcement.string()},
                                  dir / "capture.out", dir / "capture.err");
  const std::vector<std::string> stack = {
      kSource + "/deploy/stacks/paper_a_realtime.yaml", "--domain", std::to_string(domain), "--security", pki.string(),
      "--scenario", kSource + "/deploy/scenarios/a0_no_scheduled_fault.yaml", "--arg", "vehicle=--duration=100", "--only",
      "vehicle,observer,reference,kinematics,dynamics,allocator"};
  // The test's participants are the stack's tools, with the bound hov_launch gives its components.
  std::vector<std::string> dry_run = stack;
  dry_run.push_back("--dry-run");
  const auto plan = hov::test::run_tool(kBin + "/hov_launch", dir, dry_run);
  std::smatch bound;
  ASSERT_TRUE(std::regex_search(plan.out, bound, std::regex(R"(--max-participants (\d+))"))) << plan.out << plan.err;
  const int max_participants = std::stoi(bound[1]);
  EXPECT_EQ(max_participants, 7 + 4);  // the stack file's seven components and the default spare_participants
  hov::test::StackObserver observer(secured(domain, pki / "identities" / "topic_tool", max_participants));
  hov::test::ChildProcess launch(kBin + "/hov_launch", stack, dir / "stdout.txt", dir / "stderr.txt");
  ASSERT_TRUE(launch.running());
  ASSERT_EQ(capture.wait_exit(120s), 0) << capture.err();
  auto thrust_seen = [&] {
    for (const auto& [k, o] : observer.observed()) {
      if (!o.zero_thrust) return true;
    }
    return false;
  };
  if (!observer.wait_for_state(40, 120s) || !thrust_seen()) {
    ::kill(launch.pid(), SIGTERM);
    launch.wait_exit(30s);
    FAIL() << "the secured stack did not form: no thrust in the first 40 states\n" << launch.err();
  }

  // A flood and its result, the observer drained while it runs; `on_end` runs when its last copy
  // has gone out (at `flood_end`), `tick` at every poll after that.
  std::chrono::steady_clock::time_point flood_end;
  std::vector<std::pair<std::chrono::steady_clock::time_point, std::chrono::steady_clock::time_point>> floods;
  auto flood = [&](const std::string& name, const std::string& victim, int listen_s, const std::function<void()>& on_end,
                   const std::function<void()>& tick) {
    const auto start = std::chrono::steady_clock::now();
    hov::test::ChildProcess f(kBin + "/hov_spdp_flood",
                              {"flood", "--in", announcement.string(), "--domain", std::to_string(domain), "--target",
                               "127.0.0.1", "--ports", "bound", "--victim", victim, "--rate", "200", "--count", "2000",
                               "--listen", std::to_string(listen_s), "--seed", name == "inside" ? "1" : "2"},
                              dir / (name + ".out"), dir / (name + ".err"));
    bool ended = false;
    while (f.wait_exit(0s) == -1) {
      observer.drain();
      if (!ended && f.out().find("flood ") != std::string::npos) {
        ended = true;
        flood_end = std::chrono::steady_clock::now();
        if (on_end) on_end();
      }
      if (ended && tick) tick();
      std::this_thread::sleep_for(20ms);
    }
    EXPECT_EQ(f.wait_exit(0s), 0) << f.err();
    floods.emplace_back(start, flood_end);
    std::printf("%s: %s", name.c_str(), f.out().c_str());
    return parse_flood(f.out());
  };

  // 1. The third address inside the stack's subnet (127.0.0.2: loopback's /24), whose locators
  // every participant keeps: what reaches it is bounded by the participants each process keeps.
  // A legitimate participant joins as the flood ends.
  std::optional<std::chrono::steady_clock::duration> join_time;
  std::unique_ptr<hov::mw::Participant> joiner;
  std::unique_ptr<hov::mw::Reader<hov::msg::VehicleStatePubSubType>> joiner_states;
  hov::msg::VehicleState state;
  const FloodResult inside = flood(
      "inside", "127.0.0.2:" + std::to_string(40000 + domain), 25,
      [&] {
        joiner = std::make_unique<hov::mw::Participant>(secured(domain, pki / "identities" / "topic_tool", max_participants));
        joiner_states = std::make_unique<hov::mw::Reader<hov::msg::VehicleStatePubSubType>>(
            *joiner, "hov/state", hov::mw::queue("monitor_reader"));
      },
      [&] {
        if (!join_time && joiner_states->take_next(state)) join_time = std::chrono::steady_clock::now() - flood_end;
      });
  // (if it has not yet, up to 60 s more: the time is printed either way)
  hov::test::eventually(
      [&] {
        observer.drain();
        if (!join_time && joiner_states->take_next(state)) join_time = std::chrono::steady_clock::now() - flood_end;
        return join_time.has_value();
      },
      60s);
  ASSERT_EQ(inside.copies, 2000);
  ASSERT_GT(inside.ports, 6);  // the six processes, the observer, the joiner at least
  const double amplification = static_cast<double>(inside.victim_bytes) / static_cast<double>(inside.bytes);
  std::printf("amplification %.3f (%ld bytes to the third address for %ld bytes of announcements)\n", amplification,
              inside.victim_bytes, inside.bytes);
  EXPECT_LE(amplification, kAmplificationBound);
  ASSERT_TRUE(join_time) << "a legitimate participant read no state within 90 s of the flood's end";
  std::printf("a legitimate participant joined %.1f s after the flood\n", std::chrono::duration<double>(*join_time).count());

  // 2. The third address outside every subnet the stack binds (127.0.1.2): its locators are
  // ignored as the announcement is read, so nothing is sent there.
  const FloodResult outside = flood("outside", "127.0.1.2:" + std::to_string(40000 + domain), 5, {}, {});
  EXPECT_EQ(outside.copies, 2000);
  EXPECT_EQ(outside.victim_packets, 0);

  ASSERT_EQ(launch.wait_exit(180s), 0) << launch.err();
  observer.drain();
  const std::string log = launch.err();
  for (const char* component : {"vehicle", "observer", "reference", "kinematics", "dynamics", "allocator"}) {
    EXPECT_EQ(hov::test::started_pids(log, component).size(), 1u) << component << " was restarted:\n" << log;
  }
  EXPECT_EQ(log.find("SecurityManager.cpp"), std::string::npos) << log;  // the assertion of Fast-DDS#2168

  // Deadlines: every state without thrust for lack of a command came during a flood or within
  // kRecoveryBound of its end.
  const auto to_steady = [&](std::int64_t wall_ns) {
    return std::chrono::steady_clock::now() - std::chrono::nanoseconds(hov::mw::wall_time_ns() - wall_ns);
  };
  std::size_t timed_out = 0, late = 0;
  double latest_after_end = 0;
  for (const auto& o : observer.timeline()) {
    if (!o.timed_out) continue;
    ++timed_out;
    const auto t = to_steady(o.received_ns);
    bool covered = false;
    for (const auto& [start, end] : floods) {
      if (t >= start && t <= end + kRecoveryBound) covered = true;
      if (t > end && t <= end + kRecoveryBound) latest_after_end = std::max(latest_after_end, std::chrono::duration<double>(t - end).count());
    }
    if (!covered) ++late;
  }
  std::printf("states: %llu, %zu without thrust for a missed deadline (the last %.1f s after a flood's end, %zu outside "
              "the floods); a joiner's first state %.1f s after the flood\n",
              static_cast<unsigned long long>(observer.latest_sequence()), timed_out, latest_after_end, late,
              std::chrono::duration<double>(*join_time).count());
  HOV_EXPECT_REAL_TIME(late == 0);
  HOV_EXPECT_REAL_TIME(*join_time < kRecoveryBound);
  EXPECT_GE(observer.latest_sequence(), 950u);  // 100 s at 10 Hz: the run went on to its end
  fs::remove_all(dir);
}

}  // namespace
