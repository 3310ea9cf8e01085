// The one lifecycle state machine of every node (common/middleware/lifecycle.hpp): each transition
// of its table, every request outside the table refused without a change, the final states final,
// and the names hov_topic prints. No DDS participant (the enum is the IDL's).
#include <gtest/gtest.h>

#include <vector>

#include "middleware/lifecycle.hpp"

using namespace hov;

namespace {

// Every event of the table, by name, so that a test can apply each to each state.
using Event = bool (mw::Lifecycle::*)();
struct NamedEvent {
  const char* name;
  Event event;
};
const std::vector<NamedEvent> kEvents = {
    {"configured", &mw::Lifecycle::configured}, {"ready", &mw::Lifecycle::ready},
    {"not_ready", &mw::Lifecycle::not_ready},   {"active", &mw::Lifecycle::active},
    {"safe_stop", &mw::Lifecycle::safe_stop},   {"error", &mw::Lifecycle::error},
    {"finalize", &mw::Lifecycle::finalize},
};

// A machine brought to `state` through the table's own transitions.
mw::Lifecycle in_state(msg::LifecycleState state) {
  mw::Lifecycle l;
  switch (state) {
    case msg::LIFECYCLE_UNCONFIGURED: break;
    case msg::LIFECYCLE_INACTIVE: l.configured(); break;
    case msg::LIFECYCLE_READY: l.configured(); l.ready(); break;
    case msg::LIFECYCLE_ACTIVE: l.configured(); l.active(); break;
    case msg::LIFECYCLE_SAFE_STOP: l.configured(); l.active(); l.safe_stop(); break;
    case msg::LIFECYCLE_ERROR: l.error(); break;
    case msg::LIFECYCLE_FINALIZED: l.finalize(); break;
  }
  EXPECT_EQ(l.state(), state);
  return l;
}

}  // namespace

// The whole table of the header, state by state and event by event: the allowed transitions land
// where the table says (and return true), everything else returns false and changes nothing.
TEST(Lifecycle, EveryStateAndEventFollowsTheTable) {
  using S = msg::LifecycleState;
  constexpr S U = msg::LIFECYCLE_UNCONFIGURED, I = msg::LIFECYCLE_INACTIVE, R = msg::LIFECYCLE_READY,
              A = msg::LIFECYCLE_ACTIVE, X = msg::LIFECYCLE_SAFE_STOP, E = msg::LIFECYCLE_ERROR,
              F = msg::LIFECYCLE_FINALIZED;
  // Rows: state; columns: configured, ready, not_ready, active, safe_stop, error, finalize. The
  // state itself: no transition.
  const std::vector<std::pair<S, std::vector<S>>> table = {
      {U, {I, U, U, U, U, E, F}},
      {I, {I, R, I, A, X, E, F}},
      {R, {R, R, I, A, X, E, F}},
      {A, {A, A, A, A, X, E, F}},
      {X, {X, X, X, A, X, E, F}},
      {E, {E, E, E, E, E, E, E}},
      {F, {F, F, F, F, F, F, F}},
  };
  for (const auto& [from, to] : table) {
    for (std::size_t e = 0; e < kEvents.size(); ++e) {
      mw::Lifecycle l = in_state(from);
      const bool moved = (l.*kEvents[e].event)();
      EXPECT_EQ(l.state(), to[e]) << mw::to_string(from) << " + " << kEvents[e].name;
      EXPECT_EQ(moved, to[e] != from) << mw::to_string(from) << " + " << kEvents[e].name;
    }
  }
}

// A stage's life: inactive until its first normal output, safe_stop while an input is stale,
// active again with the next normal output, finalized at the end; a late stop does not reopen it.
TEST(Lifecycle, AStageRunsStopsRecoversAndEndsFinal) {
  mw::Lifecycle l;
  EXPECT_EQ(l.state(), msg::LIFECYCLE_UNCONFIGURED);
  EXPECT_TRUE(l.configured());
  EXPECT_EQ(l.state(), msg::LIFECYCLE_INACTIVE);
  EXPECT_TRUE(l.active());
  EXPECT_FALSE(l.active());  // already active: no transition
  EXPECT_TRUE(l.safe_stop());
  EXPECT_EQ(l.state(), msg::LIFECYCLE_SAFE_STOP);
  EXPECT_TRUE(l.active());
  EXPECT_TRUE(l.finalize());
  EXPECT_TRUE(l.is_final());
  EXPECT_FALSE(l.safe_stop());
  EXPECT_FALSE(l.active());
  EXPECT_FALSE(l.error());  // an error after a clean end is not the end's status
  EXPECT_EQ(l.state(), msg::LIFECYCLE_FINALIZED);
}

// Names as hov_topic and the logs print them; a value outside the enum (a newer or broken writer:
// CDR carries any 32-bit value) is named, not undefined.
TEST(Lifecycle, NamesOfEveryStateAndOfAValueOutsideTheEnum) {
  EXPECT_STREQ(mw::to_string(msg::LIFECYCLE_UNCONFIGURED), "unconfigured");
  EXPECT_STREQ(mw::to_string(msg::LIFECYCLE_INACTIVE), "inactive");
  EXPECT_STREQ(mw::to_string(msg::LIFECYCLE_READY), "ready");
  EXPECT_STREQ(mw::to_string(msg::LIFECYCLE_ACTIVE), "active");
  EXPECT_STREQ(mw::to_string(msg::LIFECYCLE_SAFE_STOP), "safe_stop");
  EXPECT_STREQ(mw::to_string(msg::LIFECYCLE_ERROR), "error");
  EXPECT_STREQ(mw::to_string(msg::LIFECYCLE_FINALIZED), "finalized");
  EXPECT_STREQ(mw::to_string(static_cast<msg::LifecycleState>(77)), "invalid");
}
