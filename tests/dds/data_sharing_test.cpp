// Fast DDS data sharing for the control topics (common/middleware/dds.hpp, "Delivery on one host"):
// it is on where the participant profile says so, and proven on, not assumed. Fast DDS 2.9 turns it
// off silently for keyed types, and its default (AUTOMATIC) turns it on silently for non-keyed
// ones, so each test asserts which path the samples took, from the pools the reading process mapped.
// Own DDS domain ids, one per test that makes a participant, so that ctest -j runs them without
// crosstalk (226: ping-pong, data sharing; 227: ping-pong, UDP; 228: the stack under hov_latency;
// 200: the UDP reader of a data-sharing writer; 201-203: in-process checks; the error tests make none).
#include <gtest/gtest.h>

#include <fstream>
#include <numeric>
#include <regex>

#include "hov_msgsPubSubTypes.h"
#include "middleware/dds.hpp"
#include "middleware/topics.hpp"
#include "stack_support.hpp"

namespace {

using namespace std::chrono_literals;
using hov::msg::VehicleStatePubSubType;
namespace mw = hov::mw;
const std::string kBin = HOV_BIN_DIR;

TEST(DataSharing, EveryControlTopicOfTheLoopCanUseItAndHealthAndStatusCannot) {
  // Re-keying a control topic in the IDL would switch its data sharing off: this fails first.
  // hov/diagnosis is not keyed but fastddsgen 2.x declares it unbounded (is_bounded() false: it
  // holds a sequence of an enum), so it goes by the transport; the fault detector is optional and
  // off the loop's critical path (docs/ARCHITECTURE.md).
  mw::for_each_topic([](const auto& spec) {
    using PubSub = typename std::decay_t<decltype(spec)>::PubSubType;
    const std::string name = spec.name;
    const bool by_transport = name == "hov/thruster_health" || name == "hov/component_status" || name == "hov/diagnosis";
    EXPECT_EQ(mw::data_sharing_eligible<PubSub>(), !by_transport) << name;
  });
}

mw::ParticipantOptions options(int domain, const std::string& profile) {
  mw::ParticipantOptions o;
  o.domain = domain;
  o.profile = profile;
  return o;
}

/// Pings through hov_pingpong pong until one is answered; returns the reader that got the answer.
struct PingPong {
  PingPong(int domain, const std::string& profile, const std::filesystem::path& dir)
      : participant(options(domain, profile)),
        pong(kBin + "/hov_pingpong", {"pong", "--domain", std::to_string(domain), "--participant-profile", profile, "--rate", "10"},
             dir / "pong_out.txt", dir / "pong_err.txt"),
        ping_out(participant, "bench/ping", "control_writer", 0.25),
        pong_in(participant, "bench/pong", mw::mailbox("control_reader", 0.25)) {}

  /// True once pong answered ping `k` (written every 100 ms until then).
  bool exchange(std::uint64_t k) {
    hov::msg::VehicleState ping, answer;
    ping.thrust_applied(std::vector<double>(6, 0.5));
    ping.true_efficiency(std::vector<double>(6, 1.0));
    ping.header().source_sequence(k);
    for (int attempt = 0; attempt < 200; ++attempt) {
      ping_out.write(ping);
      if (pong_in.wait_take(answer, 100ms) && answer.header().source_sequence() == k) return true;
    }
    return false;
  }

  mw::Participant participant;
  hov::test::ChildProcess pong;
  mw::Writer<VehicleStatePubSubType> ping_out;
  mw::Reader<VehicleStatePubSubType> pong_in;
};

TEST(DataSharing, WithTheShmProfileBothDirectionsOfThePingPongGoByDataSharing) {
  const auto dir = hov::test::temp_dir("data_sharing_on");
  PingPong p(226, "hov_participant_shm", dir);
  ASSERT_TRUE(p.participant.data_sharing());
  ASSERT_TRUE(p.exchange(7)) << p.pong.err();
  EXPECT_EQ(p.pong_in.matched(), 1);
  // This process mapped the pong's pool: its answers came by data sharing ...
  EXPECT_EQ(p.pong_in.data_sharing_writers(), 1);
  // (read best effort, the control_reader_data_sharing twin; the writer stays reliable)
  EXPECT_EQ(p.pong_in.get()->get_qos().reliability().kind, eprosima::fastdds::dds::BEST_EFFORT_RELIABILITY_QOS);
  EXPECT_EQ(p.ping_out.get()->get_qos().reliability().kind, eprosima::fastdds::dds::RELIABLE_RELIABILITY_QOS);
  // ... and the pong mapped this writer's pool (what it says, from the same check).
  // (30 s: under the sanitizers' full suite the pong's first log line once took over 10 s)
  ASSERT_TRUE(hov::test::eventually([&] { return p.pong.err().find("bench/ping arrives") != std::string::npos; }, 30s))
      << p.pong.err();
  EXPECT_NE(p.pong.err().find("bench/ping arrives by data sharing (1 of 1 matched writers)"), std::string::npos) << p.pong.err();
  // The pong's pool is a segment in /dev/shm, mapped by this process.
  std::ifstream maps("/proc/self/maps");
  const std::string text((std::istreambuf_iterator<char>(maps)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("/dev/shm/fast_datasharing_"), std::string::npos);
}

TEST(DataSharing, WithTheUdpProfileNothingGoesByDataSharing) {
  // hov_participant (UDPv4 only): the transport the profile chose carries every sample, although the
  // type could use data sharing and both processes are on one host (AUTOMATIC would have used it).
  const auto dir = hov::test::temp_dir("data_sharing_off");
  PingPong p(227, "hov_participant", dir);
  ASSERT_FALSE(p.participant.data_sharing());
  ASSERT_TRUE(p.exchange(3)) << p.pong.err();
  EXPECT_EQ(p.pong_in.matched(), 1);
  EXPECT_EQ(p.pong_in.data_sharing_writers(), 0);
  EXPECT_EQ(p.pong_in.get()->get_qos().data_sharing().kind(), eprosima::fastdds::dds::OFF);
  EXPECT_EQ(p.pong_in.get()->get_qos().reliability().kind, eprosima::fastdds::dds::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(p.ping_out.get()->get_qos().data_sharing().kind(), eprosima::fastdds::dds::OFF);
  // (30 s: under the sanitizers' full suite the pong's first log line once took over 10 s)
  ASSERT_TRUE(hov::test::eventually([&] { return p.pong.err().find("bench/ping arrives") != std::string::npos; }, 30s))
      << p.pong.err();
  EXPECT_NE(p.pong.err().find("bench/ping arrives by the transport (data sharing off)"), std::string::npos) << p.pong.err();
}

TEST(DataSharing, AReliableReaderOverUdpStillGetsEverySampleOfADataSharingWriter) {
  // A tool over UDP (hov_participant, reliable reader) against a stack on hov_participant_shm: the
  // writers there stay reliable, so it matches, and their samples come by the transport. The
  // writer is the pong's, in another process (a writer of this process would come in-process).
  const auto dir = hov::test::temp_dir("data_sharing_mixed");
  mw::Participant udp(options(200, "hov_participant"));
  mw::Reader<VehicleStatePubSubType> answers(udp, "bench/pong", mw::queue("monitor_reader"));
  PingPong p(200, "hov_participant_shm", dir);
  ASSERT_TRUE(p.exchange(0)) << p.pong.err();
  ASSERT_TRUE(hov::test::eventually([&] { return answers.matched() == 1; }, 10s));
  // Discovery is matched on each side by itself: this reader may have matched the pong's writer
  // before that writer matched this reader, and a volatile writer sends nothing to a reader it has
  // not matched yet (the CI run of 43ab8c0 lost every answer so). So answer 0 is exchanged until
  // one reaches this reader; from then on the reliable writer owes it every sample.
  hov::msg::VehicleState answer;
  ASSERT_TRUE(hov::test::eventually([&] { return p.exchange(0) && answers.take_next(answer); }, 30s)) << p.pong.err();
  for (std::uint64_t k = 1; k <= 20; ++k) ASSERT_TRUE(p.exchange(k)) << k;
  // Every answer from 1 to 20, in order (some repeats of answer 0 before them).
  std::vector<std::uint64_t> got;
  const auto got_text = [&] {
    std::string text;
    for (const auto k : got) text += std::to_string(k) + " ";
    return text;
  };
  ASSERT_TRUE(hov::test::eventually(
      [&] {
        while (answers.take_next(answer)) {
          if (answer.header().source_sequence() > 0) got.push_back(answer.header().source_sequence());
        }
        return !got.empty() && got.back() == 20;
      },
      10s))
      << "answers taken: " << got_text();
  // A ping not answered within 100 ms is written again, so an answer may come twice in a row.
  got.erase(std::unique(got.begin(), got.end()), got.end());
  std::vector<std::uint64_t> expected(20);
  std::iota(expected.begin(), expected.end(), 1);
  EXPECT_EQ(got, expected);
  EXPECT_EQ(answers.data_sharing_writers(), 0);
  EXPECT_EQ(answers.get()->get_qos().reliability().kind, eprosima::fastdds::dds::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(p.pong_in.data_sharing_writers(), 1);  // while the shm side reads it by data sharing
}

TEST(DataSharing, AWriterOfTheSameProcessIsNotCountedAsDataSharing) {
  // Fast DDS delivers within a process by its intraprocess path, although the writer's pool is in
  // this process's maps.
  mw::Participant a(options(201, "hov_participant_shm")), b(options(201, "hov_participant_shm"));
  mw::Writer<VehicleStatePubSubType> writer(a, "bench/local", "control_writer", 0.25);
  mw::Reader<VehicleStatePubSubType> reader(b, "bench/local", mw::mailbox("control_reader", 0.25));
  ASSERT_TRUE(hov::test::eventually([&] { return reader.matched() == 1; }, 10s));
  EXPECT_EQ(reader.data_sharing_writers(), 0);
}

TEST(DataSharing, ToolsThatMustSeeEverySampleReadByTheTransportOnADataSharingParticipant) {
  // monitor_reader_data_sharing: reliable, data sharing off (a data-sharing reader's history is the
  // writer's 32-sample pool, and what is overwritten there is dropped without a sample-lost report).
  mw::Participant participant(options(202, "hov_participant_shm"));
  mw::Reader<VehicleStatePubSubType> monitor(participant, mw::topic::state, mw::queue("monitor_reader"));
  EXPECT_EQ(monitor.get()->get_qos().data_sharing().kind(), eprosima::fastdds::dds::OFF);
  EXPECT_EQ(monitor.get()->get_qos().reliability().kind, eprosima::fastdds::dds::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(monitor.get()->get_qos().history().depth, 1000);
}

TEST(DataSharing, KeyedTopicsStayOffOnADataSharingParticipant) {
  mw::Participant participant(options(203, "hov_participant_shm"));
  mw::Writer<hov::msg::ThrusterHealthPubSubType> health(participant, mw::topic::thruster_health);
  mw::Writer<hov::msg::WrenchPubSubType> wrench(participant, mw::topic::wrench);
  EXPECT_EQ(health.get()->get_qos().data_sharing().kind(), eprosima::fastdds::dds::OFF);
  EXPECT_EQ(wrench.get()->get_qos().data_sharing().kind(), eprosima::fastdds::dds::ON);
}

/// A profiles file: the project's, with `participant` added.
std::filesystem::path profiles_with(const std::filesystem::path& dir, const std::string& participant) {
  std::ifstream in(std::string(HOV_SOURCE_DIR) + "/deploy/qos/hov_profiles.xml");
  std::string xml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  xml.replace(xml.find("  <profiles>\n") + 13, 0, participant);
  const auto file = dir / "profiles.xml";
  std::ofstream(file) << xml;
  return file;
}

TEST(DataSharing, AWrongPropertyValueIsAnErrorNamingFileProfileAndProperty) {
  const auto dir = hov::test::temp_dir("data_sharing_bad");
  mw::ParticipantOptions o;
  o.domain = 226;
  o.profiles_file = profiles_with(dir,
                                  "<participant profile_name=\"typo\"><rtps><propertiesPolicy><properties><property>"
                                  "<name>hov.data_sharing</name><value>yes</value></property></properties>"
                                  "</propertiesPolicy></rtps></participant>\n")
                        .string();
  o.profile = "typo";
  try {
    mw::Participant participant(o);
    FAIL() << "a participant was made";
  } catch (const mw::MiddlewareError& e) {
    EXPECT_EQ(std::string(e.what()),
              o.profiles_file + ": participant profile 'typo': property hov.data_sharing is 'yes', expected on or off");
  }
}

TEST(DataSharing, WithDdsSecurityItIsRefusedAtStartNamingTheProfile) {
  // Fast DDS refuses data sharing kind ON with security: said before any participant exists.
  const auto dir = hov::test::temp_dir("data_sharing_security");
  mw::ParticipantOptions o = options(226, "hov_participant_shm");
  o.security_dir = dir.string();  // checked after the profile: its contents do not matter here
  try {
    mw::Participant participant(o);
    FAIL() << "a participant was made";
  } catch (const mw::MiddlewareError& e) {
    EXPECT_NE(std::string(e.what()).find("participant profile 'hov_participant_shm' has hov.data_sharing on, which Fast DDS "
                                         "refuses with DDS Security"),
              std::string::npos)
        << e.what();
  }
}

/// The "inputs_matched" and "inputs_data_sharing" of `component` in hov_latency's summary.json.
std::pair<int, int> inputs_of(const std::string& summary, const std::string& component) {
  const std::regex row("\\{\"name\": \"" + component + "\"[^}]*\"inputs_matched\": ([0-9]+), \"inputs_data_sharing\": ([0-9]+)\\}");
  std::smatch m;
  if (!std::regex_search(summary, m, row)) return {-1, -1};
  return {std::stoi(m[1]), std::stoi(m[2])};
}

TEST(DataSharing, InTheStackOverSharedMemoryEveryStageGetsEveryControlInputByDataSharing) {
  // The six-process stack as hov_latency runs it (hov_participant_shm): each stage's status says
  // how many writers its control inputs matched and how many of them deliver by data sharing.
  const auto out = hov::test::temp_dir("data_sharing_stack");
  const std::string command = kBin + "/hov_latency --rate 50 --duration 3 --warmup 1 --transport shm --baseline off"
                              " --ddsperf off --domain 228 --out " + out.string() + " > " + (out / "report.txt").string() + " 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << hov::test::read_file(out / "report.txt");
  const std::string summary = hov::test::read_file(out / "summary.json");
  // What each stage reads on the control topics (health and status are keyed: not counted).
  const std::map<std::string, int> inputs = {{"vehicle", 2},    {"reference", 1}, {"observer", 1},
                                             {"kinematics", 3}, {"dynamics", 3},  {"allocator", 1}};
  for (const auto& [stage, count] : inputs) {
    const auto [matched, sharing] = inputs_of(summary, stage);
    EXPECT_EQ(matched, count) << stage << "\n" << summary;
    EXPECT_EQ(sharing, count) << stage << " got an input by the transport\n" << summary;
  }
  EXPECT_NE(hov::test::read_file(out / "report.txt").find("data sharing"), std::string::npos);
  std::filesystem::remove_all(out);
}

}  // namespace
