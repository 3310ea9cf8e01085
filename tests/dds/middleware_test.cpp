// The middleware layer: typed writers and readers from named profiles, non-blocking takes of the
// latest sample, publish time stamping, counters, and missed deadlines reaching the node.
// Each test has its own DDS domain id.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "hov_msgsPubSubTypes.h"
#include "middleware/dds.hpp"

namespace hov::mw {
namespace {

using namespace std::chrono_literals;

TEST(Middleware, TypedWriterAndReaderExchangeTheLatestSample) {
  Participant participant(181);
  Writer<msg::WrenchPubSubType> writer(participant, "hov/wrench", "control_writer");
  Reader<msg::WrenchPubSubType> reader(participant, "hov/wrench", "control_reader");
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
    sample.wrench({1.0 * k, 0, 0, 0});
    ASSERT_TRUE(writer.write(sample));
  }
  std::this_thread::sleep_for(200ms);
  ASSERT_TRUE(reader.try_take_latest(got));
  EXPECT_EQ(got.header().source_sequence(), 5u);
  EXPECT_EQ(got.wrench()[0], 5.0);
  const std::int64_t now = wall_time_ns();
  EXPECT_GT(got.header().publish_time_ns(), now - 5'000'000'000LL);
  EXPECT_LE(got.header().publish_time_ns(), now);
  EXPECT_GE(writer.written(), 6u);
}

TEST(Middleware, MissedDeadlinesReachTheNode) {
  Participant participant(182);
  std::atomic<std::uint64_t> reported{0};
  Writer<msg::ThrusterCommandPubSubType> writer(participant, "hov/thruster_command", "control_writer");
  Reader<msg::ThrusterCommandPubSubType> reader(participant, "hov/thruster_command", "control_reader",
                                                [&](std::uint64_t total) { reported = total; });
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

}  // namespace
}  // namespace hov::mw
