// mw::StartupBarrier: the vehicle's wait for the stack before state 0 (DDS domains 213 and 216: ctest
// runs each test case as its own process, in parallel, and component statuses are transient local).
#include "middleware/startup_barrier.hpp"
#include "middleware/topics.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "hov_msgsPubSubTypes.h"
#include "stack_support.hpp"

namespace {

using namespace std::chrono_literals;
using namespace hov;


void publish_status(mw::Writer<msg::ComponentStatusPubSubType>& writer, unsigned vehicle, const char* component,
                    msg::LifecycleState state) {
  msg::ComponentStatus status;
  status.vehicle_id(vehicle);
  status.component_name(component);
  status.lifecycle_state(state);
  writer.write(status);
}

TEST(StartupBarrier, PassesOnceEveryComponentIsReadyAndTheEndpointsAreMatched) {
  mw::Participant participant(213);
  mw::Writer<msg::ComponentStatusPubSubType> statuses(participant, hov::mw::topic::component_status);
  mw::StartupBarrier barrier(participant, 1, {"monitor", "recorder"});
  std::atomic<bool> endpoints{false};
  std::thread stack([&] {
    publish_status(statuses, 1, "monitor", msg::LIFECYCLE_INACTIVE);   // not yet
    publish_status(statuses, 2, "recorder", msg::LIFECYCLE_READY);     // another vehicle's recorder: not ours
    std::this_thread::sleep_for(300ms);
    publish_status(statuses, 1, "monitor", msg::LIFECYCLE_READY);
    publish_status(statuses, 1, "recorder", msg::LIFECYCLE_ACTIVE);
    std::this_thread::sleep_for(300ms);
    endpoints = true;
  });
  const auto start = std::chrono::steady_clock::now();
  EXPECT_TRUE(barrier.wait([&] { return endpoints.load(); }, 30s));
  // Not before the endpoint condition (set 600 ms in): the barrier waited for it.
  EXPECT_GE(std::chrono::steady_clock::now() - start, 550ms);
  EXPECT_EQ(barrier.missing_components(), "");
  stack.join();
}

TEST(StartupBarrier, GivesUpAtTheTimeoutAndNamesWhoIsMissing) {
  mw::Participant participant(216);
  mw::Writer<msg::ComponentStatusPubSubType> statuses(participant, hov::mw::topic::component_status);
  mw::StartupBarrier barrier(participant, 1, {"monitor", "recorder"});
  ASSERT_TRUE(test::eventually([&] { return statuses.matched() > 0; }, 20s));
  publish_status(statuses, 1, "monitor", msg::LIFECYCLE_READY);
  publish_status(statuses, 3, "recorder", msg::LIFECYCLE_READY);  // another vehicle's
  EXPECT_FALSE(barrier.wait([] { return true; }, 500ms));
  EXPECT_EQ(barrier.missing_components(), "recorder");
}

TEST(ReadySettle, ReadyOnlyAfterTheReadersStayedMatchedForTheSettleTime) {
  mw::ReadySettle settle(std::chrono::seconds(1));
  const auto t0 = std::chrono::steady_clock::time_point{} + std::chrono::hours(1);
  EXPECT_FALSE(settle.ready(false, t0));
  EXPECT_FALSE(settle.ready(true, t0));            // matched now: the writers' side may lag
  EXPECT_FALSE(settle.ready(true, t0 + 999ms));
  EXPECT_FALSE(settle.ready(false, t0 + 1500ms));  // a match lost starts the wait again
  EXPECT_FALSE(settle.ready(true, t0 + 1600ms));
  EXPECT_FALSE(settle.ready(true, t0 + 2500ms));
  EXPECT_TRUE(settle.ready(true, t0 + 2600ms));
  mw::ReadySettle none(std::chrono::seconds(0));
  EXPECT_TRUE(none.ready(true, t0));
}

}  // namespace
