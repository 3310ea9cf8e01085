// The real-time clock's overruns reach ComponentStatus.overruns (DDS domain 214).
#include <gtest/gtest.h>

#include <thread>

#include "hov_msgsPubSubTypes.h"
#include "middleware/node.hpp"
#include "middleware/node_app.hpp"
#include "stack_support.hpp"

namespace {

using namespace std::chrono_literals;
using namespace hov;

TEST(PeriodicClock, CountsTheBoundariesALateLoopSkipped) {
  mw::PeriodicClock clock(0.01);
  EXPECT_EQ(clock.skipped(), 0u);
  // 35 ms of work in a 10 ms period: the boundaries at 20 and 30 ms are gone when the loop waits
  // (more on a loaded machine, never fewer).
  std::this_thread::sleep_for(35ms);
  const int skipped = clock.wait_next();
  EXPECT_GE(skipped, 2);
  EXPECT_EQ(clock.skipped(), static_cast<std::uint64_t>(skipped));
  EXPECT_GT(clock.next(), std::chrono::steady_clock::now());  // the next boundary is ahead again
}

TEST(NodeStatus, AClockedLoopPublishesTheClocksOverrunsNotItsLongSteps) {
  mw::Participant participant(214);
  mw::Reader<msg::ComponentStatusPubSubType>::Options options;
  options.profile = "status_reader";
  options.mailbox = false;
  mw::Reader<msg::ComponentStatusPubSubType> statuses(participant, "hov/component_status", options);
  mw::NodeStatus status(participant, "vehicle", 1, 0.5, 0.1);
  status.step_time(0.3);  // a triggered node's overrun: counted
  EXPECT_EQ(status.overruns(), 1u);
  status.clock_overruns(7);  // from now on the clock says
  status.step_time(0.3);
  EXPECT_EQ(status.overruns(), 7u);
  ASSERT_TRUE(test::eventually([&] { return statuses.matched() > 0; }, 20s));
  status.publish_now();
  msg::ComponentStatus received;
  ASSERT_TRUE(test::eventually([&] { return statuses.take_next(received); }, 20s));
  EXPECT_EQ(received.component_name().to_string(), "vehicle");
  EXPECT_EQ(received.overruns(), 7u);
}

}  // namespace
