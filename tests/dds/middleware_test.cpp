// The middleware layer: typed writers and readers from named profiles, non-blocking takes of the
// latest sample, publish time stamping, counters, and missed deadlines reaching the node.
// Each test has its own DDS domain id.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <chrono>
#include <thread>

#include "hov_msgsPubSubTypes.h"
#include "middleware/dds.hpp"
#include "middleware/topics.hpp"

namespace hov::mw {
namespace {

using namespace std::chrono_literals;

template <class R>
bool eventually_rejected(R& reader, std::uint64_t count) {
  for (int i = 0; i < 200 && reader.rejected() < count; ++i) std::this_thread::sleep_for(10ms);
  return reader.rejected() >= count;
}

TEST(Middleware, TypedWriterAndReaderExchangeTheLatestSample) {
  Participant participant(181);
  Writer<msg::WrenchPubSubType> writer(participant, hov::mw::topic::wrench);
  Reader<msg::WrenchPubSubType> reader(participant, hov::mw::topic::wrench, mailbox());
  msg::Wrench sample;
  sample.vehicle_id(3);
  msg::Wrench got;
  // Until discovery has matched the endpoints.
  for (int i = 0; i < 50 && !reader.wait_take(got, 50ms); ++i) writer.write(sample);
  ASSERT_GT(reader.received(), 0u);
  EXPECT_EQ(got.vehicle_id(), 3u);
  EXPECT_FALSE(reader.try_take_latest(got));  // nothing new since
  // A burst: the reader's mailbox holds the newest.
  for (unsigned k = 1; k <= 5; ++k) {
    sample.header().source_sequence(k);
    sample.tau({1.0 * k, 0, 0, 0});
    ASSERT_TRUE(writer.write(sample));
  }
  std::this_thread::sleep_for(200ms);
  ASSERT_TRUE(reader.try_take_latest(got));
  EXPECT_EQ(got.header().source_sequence(), 5u);
  EXPECT_EQ(got.tau()[0], 5.0);
  const std::int64_t now = wall_time_ns();
  EXPECT_GT(got.header().publish_time_ns(), now - 5'000'000'000LL);
  EXPECT_LE(got.header().publish_time_ns(), now);
  EXPECT_GE(writer.written(), 6u);
}

TEST(Middleware, MissedDeadlinesReachTheNode) {
  Participant participant(182);
  std::atomic<std::uint64_t> reported{0};
  Writer<msg::ThrusterCommandPubSubType> writer(participant, hov::mw::topic::thruster_command);
  Reader<msg::ThrusterCommandPubSubType>::Options options;
  options.on_deadline_missed = [&](std::uint64_t total) { reported = total; };
  Reader<msg::ThrusterCommandPubSubType> reader(participant, "hov/thruster_command", options);
  msg::ThrusterCommand command;
  command.thrust({0.1, 0.2, 0.3, 0.4, 0.5, 0.6});
  msg::ThrusterCommand got;
  for (int i = 0; i < 50 && !reader.wait_take(got, 50ms); ++i) writer.write(command);
  ASSERT_EQ(got.thrust().size(), 6u);
  EXPECT_EQ(got.thrust()[5], 0.6);
  // Writer goes quiet: the 0.25 s deadline is missed on both sides within a second.
  std::this_thread::sleep_for(1s);
  EXPECT_GE(reader.deadline_misses(), 2u);
  EXPECT_EQ(reported.load(), reader.deadline_misses());
  EXPECT_GE(writer.deadline_misses(), 2u);
  // And data flowing again is taken normally.
  command.header().source_sequence(99);
  writer.write(command);
  ASSERT_TRUE(reader.wait_take(got, 2s));
  EXPECT_EQ(got.header().source_sequence(), 99u);
}

TEST(Middleware, ABadProfilesFileIsAClearError) {
  try {
    Participant participant(183, "/nonexistent/profiles.xml");
    FAIL();
  } catch (const MiddlewareError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/profiles.xml"), std::string::npos) << e.what();
  }
  Participant participant(183);
  EXPECT_THROW((Writer<msg::WrenchPubSubType>(participant, "hov/wrench", "no_such_profile")), MiddlewareError);
}

TEST(Middleware, AnInvalidSampleNeverPushesAValidOneOutOfTheMailbox) {
  // Bug: the listener put every sample of the vehicle into the one-sample mailbox and the node
  // validated only what it took, so a burst of garbage after a valid command replaced it (the
  // vehicle then timed out and applied zero thrust).
  Participant participant(184);
  Writer<msg::ThrusterCommandPubSubType> writer(participant, hov::mw::topic::thruster_command);
  Reader<msg::ThrusterCommandPubSubType>::Options options;
  options.vehicle_id = 1;
  options.admission = [](const msg::ThrusterCommand& c, const SampleOrigin&) -> const char* {
    for (double t : c.thrust()) {
      if (!std::isfinite(t)) return "not finite";
    }
    return nullptr;
  };
  Reader<msg::ThrusterCommandPubSubType> reader(participant, "hov/thruster_command", options);
  msg::ThrusterCommand valid;
  valid.vehicle_id(1);
  valid.header().source_sequence(7);
  valid.thrust({0.5, -0.5});
  msg::ThrusterCommand got;
  for (int i = 0; i < 50 && !reader.wait_take(got, 50ms); ++i) writer.write(valid);
  ASSERT_EQ(got.thrust()[0], 0.5);
  valid.header().source_sequence(8);
  writer.write(valid);
  msg::ThrusterCommand garbage = valid;
  garbage.thrust()[1] = std::nan("");
  for (int i = 0; i < 20; ++i) writer.write(garbage);
  ASSERT_TRUE(eventually_rejected(reader, 20));
  ASSERT_TRUE(reader.try_take_latest(got));
  EXPECT_EQ(got.header().source_sequence(), 8u);
  EXPECT_EQ(got.thrust()[1], -0.5);
  EXPECT_STREQ(reader.last_reject_reason(), "not finite");
}

TEST(Middleware, HealthOfManyOtherKeysDoesNotCrowdOutARealFault) {
  // Bug: the profiles set no resource limits, so Fast DDS kept at most 10 instances per reader:
  // after 10 other (vehicle, thruster) keys, a real fault for this vehicle was silently dropped.
  Participant participant(185);
  Writer<msg::ThrusterHealthPubSubType> writer(participant, hov::mw::topic::thruster_health);
  Reader<msg::ThrusterHealthPubSubType> reader(participant, hov::mw::topic::thruster_health, hov::mw::queue());
  reader.accept_only_vehicle(1);
  for (int i = 0; i < 100 && (writer.matched() == 0 || reader.matched() == 0); ++i) std::this_thread::sleep_for(20ms);
  msg::ThrusterHealth health;
  for (unsigned vehicle = 2; vehicle < 30; ++vehicle) {
    health.vehicle_id(vehicle);
    health.thruster(vehicle % 6);
    health.efficiency(1.0);
    ASSERT_TRUE(writer.write(health)) << "vehicle " << vehicle;
  }
  for (int i = 0; i < 100 && reader.other_vehicle() < 28; ++i) {
    while (reader.take_next(health)) {
    }
    std::this_thread::sleep_for(20ms);
  }
  EXPECT_EQ(reader.other_vehicle(), 28u);
  health.vehicle_id(1);
  health.thruster(0);
  health.efficiency(0.0);
  ASSERT_TRUE(writer.write(health));
  bool got = false;
  for (int i = 0; i < 100 && !got; ++i) {
    got = reader.take_next(health);
    if (!got) std::this_thread::sleep_for(20ms);
  }
  ASSERT_TRUE(got);
  EXPECT_EQ(health.vehicle_id(), 1u);
  EXPECT_EQ(health.efficiency(), 0.0);
}

}  // namespace
}  // namespace hov::mw
