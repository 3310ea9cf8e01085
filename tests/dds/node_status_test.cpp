// The real-time clock's overruns reach ComponentStatus.overruns; a node starved of its own inputs
// requests its stop, one fed by a stop from upstream does not; the supervisor's keep-alive
// (sd_notify datagrams to NOTIFY_SOCKET). Own DDS domain ids 214, 84, 85.
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstdlib>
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

TEST(NodeStatus, StarvedOfItsOwnInputsForStarvedExitItRequestsItsStop) {
  mw::Participant participant(84);
  mw::NodeStatus status(participant, "kinematics", 1, 10.0, 0.1, 1.0);
  // A stale input starts an episode; a normal output ends it, however long it lasted.
  status.stale("hov/reference", "too old");
  std::this_thread::sleep_for(1100ms);
  status.active();
  status.publish_if_due();
  EXPECT_FALSE(status.starved());
  // A missing trigger starts the next one: not starved at its start ...
  status.input_missing("hov/state missed its deadline");
  status.publish_if_due();
  EXPECT_FALSE(status.starved());
  EXPECT_FALSE(mw::stop_requested());
  // ... and still missing after starved_exit: the node requests its stop.
  std::this_thread::sleep_for(1100ms);
  status.input_missing("hov/state missed its deadline");
  status.publish_if_due();
  EXPECT_TRUE(status.starved());
  EXPECT_TRUE(mw::stop_requested());  // the node's loop ends as on SIGTERM; NodeApp::run returns 3
}

TEST(NodeStatus, AStopPassedOnFromUpstreamFeedsTheNode) {
  // The allocator passes on the dynamics controller's stops: the stage that decided them is the
  // starved one. And without --starved-exit (0) nothing ends the node.
  mw::Participant participant(85);
  mw::NodeStatus allocator(participant, "allocator", 1, 10.0, 0.1, 0.2);
  mw::NodeStatus vehicle(participant, "vehicle", 1, 10.0, 0.1);
  allocator.input_missing("hov/wrench missed its deadline");
  vehicle.input_missing("no fresh thruster command");
  for (int i = 0; i < 5; ++i) {
    std::this_thread::sleep_for(100ms);
    allocator.passed_on_stop("a stage upstream stopped the chain");
    allocator.publish_if_due();
    vehicle.input_missing("no fresh thruster command");
    vehicle.publish_if_due();
  }
  EXPECT_FALSE(allocator.starved());
  EXPECT_FALSE(vehicle.starved());
  // (Not mw::stop_requested(): it is the process's, and the test above sets it when the whole
  // binary runs in one process.)
}

/// A datagram socket bound at a fresh path, as hov_launch makes one per watched component.
struct NotifySocket {
  NotifySocket() {
    path = (test::temp_dir("notify") / "c.sock").string();
    fd = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    std::snprintf(address.sun_path, sizeof address.sun_path, "%s", path.c_str());
    bound = ::bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) == 0;
    timeval timeout{0, 200000};
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
  }
  ~NotifySocket() { ::close(fd); }
  /// The next datagram, or "" after 200 ms.
  std::string next() {
    char text[256];
    const ssize_t n = ::recv(fd, text, sizeof text, 0);
    return n > 0 ? std::string(text, static_cast<std::size_t>(n)) : std::string();
  }
  std::string path;
  int fd = -1;
  bool bound = false;
};

TEST(ServiceNotifier, SendsReadyThenAKeepAliveAtMostOncePerQuarterOfTheTimeout) {
  // (The only timing it relies on: two calls in a row take less than a second.)
  NotifySocket socket;
  ASSERT_TRUE(socket.bound);
  ::setenv("NOTIFY_SOCKET", socket.path.c_str(), 1);
  ::setenv("WATCHDOG_USEC", "4000000", 1);  // 4 s: a keep-alive at most once a second
  mw::ServiceNotifier notifier;  // (sd_notify reads NOTIFY_SOCKET at every call)
  ASSERT_TRUE(notifier.watchdog_enabled());
  EXPECT_EQ(notifier.timeout(), std::chrono::microseconds(4000000));
  notifier.keep_alive();
  EXPECT_EQ(socket.next(), "READY=1\nWATCHDOG=1");
  notifier.keep_alive();  // within the second: nothing
  EXPECT_EQ(socket.next(), "");
  std::this_thread::sleep_for(1100ms);
  notifier.keep_alive();
  EXPECT_EQ(socket.next(), "WATCHDOG=1");
  notifier.stopping();
  EXPECT_EQ(socket.next(), "STOPPING=1");
  ::unsetenv("NOTIFY_SOCKET");
  ::unsetenv("WATCHDOG_USEC");
}

TEST(ServiceNotifier, WithoutTheVariablesNothingIsSent) {
  NotifySocket socket;
  ::unsetenv("NOTIFY_SOCKET");
  ::unsetenv("WATCHDOG_USEC");
  mw::ServiceNotifier notifier;
  EXPECT_FALSE(notifier.watchdog_enabled());
  notifier.keep_alive();
  notifier.stopping();
  EXPECT_EQ(socket.next(), "");
}

}  // namespace
