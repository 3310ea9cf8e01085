// The generated topic types and the QoS profiles of deploy/qos work with Fast DDS 2.9: a sample
// written is read back equal, a reader that stops receiving gets a requested-deadline-missed event,
// and a late-joining reader receives the current thruster health (transient-local durability).
// Each test uses its own DDS domain id so that tests running in parallel cannot cross-talk.
#include <gtest/gtest.h>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/rtps/transport/test_UDPv4TransportDescriptor.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>

#include <atomic>
#include <chrono>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <thread>

#include "hov_msgsPubSubTypes.h"
#include "middleware/dds.hpp"

namespace {

using namespace eprosima::fastdds::dds;
using namespace std::chrono_literals;

const std::string kProfiles = std::string(HOV_SOURCE_DIR) + "/deploy/qos/hov_profiles.xml";

class Participant {
 public:
  /// The nodes' participant profile; `transport`, if given, replaces its UDPv4 transport.
  explicit Participant(DomainId_t domain,
                       std::shared_ptr<eprosima::fastdds::rtps::TransportDescriptorInterface> transport = nullptr) {
    auto* factory = DomainParticipantFactory::get_instance();
    loaded_ = factory->load_XML_profiles_file(kProfiles) == ReturnCode_t::RETCODE_OK;
    DomainParticipantQos qos;
    loaded_ = loaded_ && factory->get_participant_qos_from_profile("hov_participant", qos) == ReturnCode_t::RETCODE_OK;
    if (transport != nullptr) {
      qos.transport().user_transports = {transport};
      qos.transport().use_builtin_transports = false;
    }
    participant_ = factory->create_participant(domain, qos);
    if (participant_ != nullptr) {
      publisher_ = participant_->create_publisher(PUBLISHER_QOS_DEFAULT);
      subscriber_ = participant_->create_subscriber(SUBSCRIBER_QOS_DEFAULT);
    }
  }
  ~Participant() {
    if (participant_ != nullptr) {
      participant_->delete_contained_entities();
      DomainParticipantFactory::get_instance()->delete_participant(participant_);
    }
  }
  bool ok() const { return loaded_ && participant_ && publisher_ && subscriber_; }
  template <class PubSubType>
  Topic* topic(const std::string& name) {
    auto* data_type = new PubSubType();
    data_type->auto_fill_type_object(false);  // see common/middleware/dds.hpp: a Fast DDS 2.9.1 crash
    data_type->auto_fill_type_information(false);
    TypeSupport type(data_type);
    type.register_type(participant_);
    return participant_->create_topic(name, type.get_type_name(), TOPIC_QOS_DEFAULT);
  }
  DataWriter* writer(Topic* t, const std::string& profile) { return publisher_->create_datawriter_with_profile(t, profile); }
  DataReader* reader(Topic* t, const std::string& profile, DataReaderListener* l = nullptr) {
    return subscriber_->create_datareader_with_profile(t, profile, l, l ? StatusMask::all() : StatusMask::none());
  }

 private:
  bool loaded_ = false;
  DomainParticipant* participant_ = nullptr;
  Publisher* publisher_ = nullptr;
  Subscriber* subscriber_ = nullptr;
};

template <class Sample>
bool take_within(DataReader* reader, Sample& out, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  SampleInfo info;
  while (std::chrono::steady_clock::now() < end) {
    if (reader->take_next_sample(&out, &info) == ReturnCode_t::RETCODE_OK && info.valid_data) return true;
    std::this_thread::sleep_for(5ms);
  }
  return false;
}

struct DeadlineListener : DataReaderListener {
  std::atomic<int> missed{0};
  void on_requested_deadline_missed(DataReader*, const RequestedDeadlineMissedStatus& status) override {
    missed = status.total_count;
  }
};

TEST(DdsTypes, VehicleStateRoundTripAndDeadlineMiss) {
  Participant p(171);
  ASSERT_TRUE(p.ok()) << "profiles " << kProfiles;
  Topic* topic = p.topic<hov::msg::VehicleStatePubSubType>("hov/state");
  ASSERT_NE(topic, nullptr);
  DeadlineListener listener;
  DataReader* reader = p.reader(topic, "control_reader", &listener);
  DataWriter* writer = p.writer(topic, "control_writer");
  ASSERT_NE(reader, nullptr);
  ASSERT_NE(writer, nullptr);
  EXPECT_EQ(reader->get_qos().deadline().period.nanosec, 250000000u);

  hov::msg::VehicleState sent;
  sent.vehicle_id(7);
  sent.header().source_sequence(42);
  sent.header().source_time(4.2);
  sent.header().publish_time_ns(hov::mw::wall_time_ns());
  sent.pose({1.0, 2.0, 3.0, 0.5});
  sent.speed_through_water({0.1, -0.2, 0.3, 0.01});
  hov::msg::VehicleState received;
  bool got = false;
  for (int attempt = 0; attempt < 40 && !got; ++attempt) {  // until discovery has matched
    writer->write(&sent);
    got = take_within(reader, received, 100ms);
  }
  ASSERT_TRUE(got);
  EXPECT_EQ(received.vehicle_id(), 7u);
  EXPECT_EQ(received.header().source_sequence(), 42u);
  EXPECT_EQ(received.header().publish_time_ns(), sent.header().publish_time_ns());
  EXPECT_EQ(received.pose(), sent.pose());
  EXPECT_EQ(received.speed_through_water(), sent.speed_through_water());
  // Stop writing: within a few deadline periods the reader reports the miss.
  const int before = listener.missed;
  std::this_thread::sleep_for(800ms);
  EXPECT_GE(listener.missed - before, 2);
}

TEST(DdsTypes, LateJoinerReceivesTheCurrentThrusterHealth) {
  Participant p(172);
  ASSERT_TRUE(p.ok());
  Topic* topic = p.topic<hov::msg::ThrusterHealthPubSubType>("hov/thruster_health");
  DataWriter* writer = p.writer(topic, "health_writer");
  ASSERT_NE(writer, nullptr);
  for (unsigned thruster = 0; thruster < 6; ++thruster) {
    hov::msg::ThrusterHealth health;
    health.vehicle_id(1);
    health.thruster(thruster);
    health.efficiency(thruster < 2 ? 0.6 : 1.0);
    writer->write(&health);
  }
  // A reader created afterwards gets the last sample of every thruster.
  Participant late(172);
  ASSERT_TRUE(late.ok());
  Topic* late_topic = late.topic<hov::msg::ThrusterHealthPubSubType>("hov/thruster_health");
  DataReader* reader = late.reader(late_topic, "health_reader");
  ASSERT_NE(reader, nullptr);
  double efficiency[6] = {-1, -1, -1, -1, -1, -1};
  hov::msg::ThrusterHealth h;
  int received = 0;
  const auto end = std::chrono::steady_clock::now() + 5s;
  while (received < 6 && std::chrono::steady_clock::now() < end) {
    if (take_within(reader, h, 100ms) && h.thruster() < 6) {
      if (efficiency[h.thruster()] < 0) ++received;
      efficiency[h.thruster()] = h.efficiency();
    }
  }
  ASSERT_EQ(received, 6);
  EXPECT_EQ(efficiency[0], 0.6);
  EXPECT_EQ(efficiency[1], 0.6);
  EXPECT_EQ(efficiency[5], 1.0);
}

/// A test transport (Fast DDS's UDPv4 shim) that drops, once each, the DATA submessages of a user
/// writer's samples numbered in `sequences` (RTPS sequence numbers count from 1): datagrams lost
/// on the wire or in a full socket buffer, their repairs let through.
std::shared_ptr<eprosima::fastdds::rtps::test_UDPv4TransportDescriptor> dropping_once(
    std::set<std::uint32_t> sequences, std::shared_ptr<std::atomic<int>> dropped) {
  auto shim = std::make_shared<eprosima::fastdds::rtps::test_UDPv4TransportDescriptor>();
  auto pending = std::make_shared<std::set<std::uint32_t>>(std::move(sequences));  // the transport's thread only
  shim->drop_data_messages_filter_ = [pending, dropped](eprosima::fastrtps::rtps::CDRMessage_t& msg) {
    // At the submessage body: extra flags (2), octets to inline QoS (2), reader id (4), writer id
    // (4, its last octet the entity kind: 0x02 a user writer with a key, 0x03 one without: the
    // control topics are not keyed since issue 19), sequence number (high int32, low uint32, in
    // the submessage's byte order).
    if (msg.length < msg.pos + 20 || (msg.buffer[msg.pos + 11] != 0x02 && msg.buffer[msg.pos + 11] != 0x03)) return false;
    const unsigned char* at = msg.buffer + msg.pos + 16;
    const std::uint32_t low = msg.msg_endian == eprosima::fastrtps::rtps::LITTLEEND
                                  ? at[0] | at[1] << 8 | at[2] << 16 | static_cast<std::uint32_t>(at[3]) << 24
                                  : at[3] | at[2] << 8 | at[1] << 16 | static_cast<std::uint32_t>(at[0]) << 24;
    if (pending->erase(low) == 0) return false;
    ++*dropped;
    return true;
  };
  return shim;
}

// A control sample lost in transit (on the wire, or in a socket buffer overflowing under a flood)
// is repaired within a few control periods: the control writers' heartbeat comes every 50 ms, not
// every 3 s (Fast DDS's default). A reliable reader holds back every later sample until the lost
// one is repaired, so with the default a lost datagram stalled a stage for up to 3 s (a late
// command, zero thrust, after the chaos test's floods), and a repair later than the writer's
// history of 10 samples (1 s at 10 Hz) lost the sample for good (a state missing from the
// chaos test's recording).
TEST(DdsTypes, AControlSampleLostInTransitIsRepairedWithinAFewPeriods) {
  // Both participants are in this process: through the transport, not Fast DDS's intraprocess path.
  eprosima::fastrtps::LibrarySettingsAttributes library;
  library.intraprocess_delivery = eprosima::fastrtps::INTRAPROCESS_OFF;
  eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings(library);
  // Three losses 0.7 s apart: at most one of them can fall just before a 3 s heartbeat.
  const std::set<std::uint32_t> lost = {5, 12, 19};
  auto dropped = std::make_shared<std::atomic<int>>(0);
  Participant sender(174, dropping_once(lost, dropped));
  Participant receiver(174);
  ASSERT_TRUE(sender.ok() && receiver.ok());
  DataWriter* writer = sender.writer(sender.topic<hov::msg::VehicleStatePubSubType>("hov/state"), "control_writer");
  DataReader* reader = receiver.reader(receiver.topic<hov::msg::VehicleStatePubSubType>("hov/state"), "monitor_reader");
  ASSERT_NE(writer, nullptr);
  ASSERT_NE(reader, nullptr);
  // The profile's heartbeat is in effect.
  const auto& heartbeat = writer->get_qos().reliable_writer_qos().times.heartbeatPeriod;
  EXPECT_EQ(heartbeat.seconds, 0);
  EXPECT_LE(heartbeat.nanosec, 50000000u);
  const auto matched_by = std::chrono::steady_clock::now() + 10s;
  PublicationMatchedStatus matched;
  while ((writer->get_publication_matched_status(matched), matched.current_count) == 0 &&
         std::chrono::steady_clock::now() < matched_by) {
    std::this_thread::sleep_for(10ms);
  }
  ASSERT_GT(matched.current_count, 0);

  // 30 samples at 10 Hz; for each, the number of samples written by the time it was taken.
  std::map<std::uint64_t, std::uint64_t> taken_after;
  hov::msg::VehicleState sample;
  SampleInfo info;
  auto take_all = [&](std::uint64_t written) {
    while (reader->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) taken_after.emplace(sample.header().source_sequence(), written);
    }
  };
  constexpr std::uint64_t kSamples = 30;
  for (std::uint64_t k = 1; k <= kSamples; ++k) {
    sample.vehicle_id(1);
    sample.header().source_sequence(k);
    writer->write(&sample);
    std::this_thread::sleep_for(100ms);
    take_all(k);
  }
  for (int wait = 0; wait < 500 && taken_after.size() < kSamples; ++wait) {
    std::this_thread::sleep_for(10ms);
    take_all(kSamples + 1);
  }
  ASSERT_EQ(dropped->load(), 3) << "the shim dropped fewer samples: the test measured nothing";
  EXPECT_EQ(taken_after.size(), kSamples) << "a lost sample was never repaired";
  // Every sample, the lost ones and those held back behind them, taken within 5 periods of its
  // writing (a repair takes about one heartbeat, 50 ms; the margin is for a loaded machine).
  for (const auto& [k, written] : taken_after) EXPECT_LE(written - k, 5u) << "sample " << k;
}

}  // namespace
