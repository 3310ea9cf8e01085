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

#include <atomic>
#include <chrono>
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
  explicit Participant(DomainId_t domain) {
    auto* factory = DomainParticipantFactory::get_instance();
    loaded_ = factory->load_XML_profiles_file(kProfiles) == ReturnCode_t::RETCODE_OK;
    participant_ = factory->create_participant_with_profile(domain, "hov_participant");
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

}  // namespace
