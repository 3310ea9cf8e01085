// sim::FaultState: the vehicle's fault state of record, merged from the scenario's schedule and
// faults injected at run time; the allocator's weights; stuck thrusters; no allocation after configure.
#include "sim/fault_state.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

#include "alloc_counter.hpp"

namespace {

using hov::ThrusterVector;
using hov::sim::FaultEvent;
using hov::sim::FaultState;
using hov::sim::ThrusterFault;

constexpr int kThrusters = 6;

/// Thrusters 1 and 2 (indices 0, 1) at 0.6 from t = 50 s, thruster 3 at 0.5 silently from t = 80 s.
std::vector<FaultEvent> schedule() {
  return {{50.0, {0.6, 0.6, 1.0, 1.0, 1.0, 1.0}, true}, {80.0, {0.6, 0.6, 0.5, 1.0, 1.0, 1.0}, false}};
}

ThrusterVector vector(std::initializer_list<double> values) {
  ThrusterVector v(static_cast<int>(values.size()));
  int i = 0;
  for (double x : values) v(i++) = x;
  return v;
}

ThrusterFault injected(int thruster, double efficiency, bool stuck = false, double stuck_value = 0.0, bool silent = false) {
  ThrusterFault f;
  f.thruster = thruster;
  f.efficiency = efficiency;
  f.stuck = stuck;
  f.stuck_value = stuck_value;
  f.silent = silent;
  return f;
}

TEST(FaultState, AScenarioEventChangesOnlyTheThrustersItChangesAndTellsTheAllocator) {
  FaultState state;
  state.configure(schedule(), kThrusters);
  EXPECT_EQ(state.advance(49.9), 0);
  EXPECT_FALSE(state.reported_changed());
  EXPECT_TRUE(state.inject(injected(5, 0.2)));  // the fault tool, on thruster 6
  EXPECT_EQ(state.advance(50.0), 2);
  EXPECT_TRUE(state.changed(0));
  EXPECT_TRUE(state.changed(1));
  EXPECT_FALSE(state.changed(5));
  EXPECT_TRUE(state.reported_changed());
  EXPECT_EQ(state.efficiency(), vector({0.6, 0.6, 1.0, 1.0, 1.0, 0.2}));  // thruster 6's injected fault stays
  EXPECT_EQ(state.allocation_weights(), vector({0.6, 0.6, 1.0, 1.0, 1.0, 0.2}));
  EXPECT_FALSE(state.fault(0).silent);
  EXPECT_EQ(state.advance(60.0), 0);  // nothing new due
  EXPECT_FALSE(state.changed(0));
}

TEST(FaultState, ASilentScenarioEventChangesThePhysicsOnly) {
  FaultState state;
  state.configure(schedule(), kThrusters);
  state.advance(50.0);
  EXPECT_EQ(state.advance(80.0), 1);
  EXPECT_TRUE(state.changed(2));
  EXPECT_FALSE(state.reported_changed());
  EXPECT_DOUBLE_EQ(state.efficiency()(2), 0.5);
  EXPECT_DOUBLE_EQ(state.allocation_weights()(2), 1.0);
  EXPECT_TRUE(state.fault(2).silent);
}

TEST(FaultState, EventsDueTogetherAreAppliedInOneAdvance) {
  FaultState state;
  state.configure(schedule(), kThrusters);
  EXPECT_EQ(state.advance(100.0), 3);
  EXPECT_TRUE(state.reported_changed());  // one of the two was reported
  EXPECT_EQ(state.efficiency(), vector({0.6, 0.6, 0.5, 1.0, 1.0, 1.0}));
  EXPECT_EQ(state.allocation_weights(), vector({0.6, 0.6, 1.0, 1.0, 1.0, 1.0}));
}

TEST(FaultState, AStuckThrusterHoldsItsThrustAndGetsWeightZero) {
  FaultState state;
  state.configure({}, kThrusters);
  EXPECT_TRUE(state.inject(injected(3, 1.0, true, -0.4)));
  EXPECT_DOUBLE_EQ(state.allocation_weights()(3), 0.0);
  EXPECT_DOUBLE_EQ(state.efficiency()(3), 1.0);
  ThrusterVector thrust = ThrusterVector::Constant(kThrusters, 0.9);
  state.apply_stuck(thrust);
  EXPECT_EQ(thrust, vector({0.9, 0.9, 0.9, -0.4, 0.9, 0.9}));
  const ThrusterFault f = state.fault(3);
  EXPECT_TRUE(f.stuck);
  EXPECT_DOUBLE_EQ(f.stuck_value, -0.4);
  // Released: commanded again, allocated again.
  EXPECT_TRUE(state.inject(injected(3, 1.0)));
  EXPECT_DOUBLE_EQ(state.allocation_weights()(3), 1.0);
  thrust.setConstant(0.9);
  state.apply_stuck(thrust);
  EXPECT_EQ(thrust, ThrusterVector::Constant(kThrusters, 0.9));
}

TEST(FaultState, ASilentInjectionIsPhysicalOnly) {
  FaultState state;
  state.configure({}, kThrusters);
  EXPECT_TRUE(state.inject(injected(1, 0.3, false, 0.0, true)));
  EXPECT_DOUBLE_EQ(state.efficiency()(1), 0.3);
  EXPECT_DOUBLE_EQ(state.allocation_weights()(1), 1.0);
  EXPECT_TRUE(state.inject(injected(4, 1.0, true, 0.5, true)));
  EXPECT_DOUBLE_EQ(state.allocation_weights()(4), 1.0);  // stuck, but the allocator was not told
  ThrusterVector thrust = ThrusterVector::Zero(kThrusters);
  state.apply_stuck(thrust);
  EXPECT_DOUBLE_EQ(thrust(4), 0.5);
}

TEST(FaultState, ARepeatedInjectionIsNoChangeButANewStuckThrustIs) {
  FaultState state;
  state.configure({}, kThrusters);
  EXPECT_TRUE(state.inject(injected(2, 0.7)));
  EXPECT_FALSE(state.inject(injected(2, 0.7)));  // the fault tool's sample again: not republished
  EXPECT_TRUE(state.inject(injected(2, 0.7, true, 0.2)));
  EXPECT_FALSE(state.inject(injected(2, 0.7, true, 0.2)));
  // Re-stuck at another thrust: a change (it was ignored before FaultState, the old value kept).
  EXPECT_TRUE(state.inject(injected(2, 0.7, true, -0.6)));
  ThrusterVector thrust = ThrusterVector::Zero(kThrusters);
  state.apply_stuck(thrust);
  EXPECT_DOUBLE_EQ(thrust(2), -0.6);
}

TEST(FaultState, AScenarioEventOnAStuckThrusterSaysWhatItNowDoes) {
  FaultState state;
  state.configure(schedule(), kThrusters);
  state.inject(injected(0, 1.0, true, 0.8));
  EXPECT_EQ(state.advance(50.0), 2);
  // The event publishes thruster 1 as efficiency 0.6, not stuck: the physics follow what is published.
  EXPECT_FALSE(state.fault(0).stuck);
  EXPECT_DOUBLE_EQ(state.allocation_weights()(0), 0.6);
  ThrusterVector thrust = ThrusterVector::Constant(kThrusters, 0.1);
  state.apply_stuck(thrust);
  EXPECT_DOUBLE_EQ(thrust(0), 0.1);
}

TEST(FaultState, ConfigureRefusesAnEventOfTheWrongSize) {
  FaultState state;
  EXPECT_THROW(state.configure({{10.0, {0.5, 0.5}, true}}, kThrusters), std::invalid_argument);
  EXPECT_THROW(state.configure({}, 0), std::invalid_argument);
  EXPECT_THROW(state.configure({}, hov::kMaxThrusters + 1), std::invalid_argument);
}

TEST(FaultState, NothingAllocatesAfterConfigure) {
  FaultState state;
  state.configure(schedule(), kThrusters);
  ThrusterVector thrust = ThrusterVector::Zero(kThrusters);
  hov::test::AllocationScope scope;
  for (int step = 0; step < 1000; ++step) {
    state.advance(0.1 * step);
    state.inject(injected(step % kThrusters, 0.5 + 0.001 * step, step % 3 == 0, 0.1));
    state.apply_stuck(thrust);
    (void)state.fault(step % kThrusters);
  }
  EXPECT_EQ(scope.count(), 0u);
}

}  // namespace
