// One definition of a step's record on both sides of the middleware (common/middleware/step_samples.hpp):
// the in-process runner's StepRecord turned into the samples the stack publishes
// (StepSamples::from_record, used by `hov_scenario --mcap`) and back (to_record, used by hov_monitor
// and hov_report) gives every field of the record exactly, for the cascade around the paper's fault
// (re-allocation, several methods) and for the NMPC. No DDS participant.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>

#include "middleware/step_samples.hpp"
#include "sim/closed_loop.hpp"

namespace hov {
namespace {

sim::Scenario scenario_named(const std::string& name) {
  return sim::Scenario::load(std::string(HOV_SOURCE_DIR) + "/deploy/scenarios/" + name + ".yaml");
}

// Every field of StepRecord, compared exactly (a copy of a double is exact; the two derived errors
// use the same formula on the same numbers).
void expect_same_record(const sim::StepRecord& a, const sim::StepRecord& b) {
  EXPECT_EQ(a.sequence, b.sequence);
  EXPECT_EQ(a.time, b.time);
  EXPECT_EQ(a.pose, b.pose);
  EXPECT_EQ(a.reference, b.reference);
  EXPECT_EQ(a.speed_over_ground, b.speed_over_ground);
  EXPECT_EQ(a.speed_through_water, b.speed_through_water);
  EXPECT_EQ(a.speed_command, b.speed_command);
  EXPECT_EQ(a.wrench, b.wrench);
  EXPECT_EQ(a.thrust, b.thrust);
  EXPECT_EQ(a.efficiency, b.efficiency);
  EXPECT_EQ(a.current, b.current);
  EXPECT_EQ(a.current_estimate, b.current_estimate);
  EXPECT_EQ(a.position_error, b.position_error);
  EXPECT_EQ(a.heading_error, b.heading_error);
  EXPECT_EQ(a.thrust_inf_norm, b.thrust_inf_norm);
  EXPECT_EQ(a.unallocated_norm, b.unallocated_norm);
  EXPECT_EQ(a.reallocated, b.reallocated);
  EXPECT_EQ(a.kinematics_seconds, b.kinematics_seconds);
  EXPECT_EQ(a.allocation_seconds, b.allocation_seconds);
  EXPECT_EQ(a.mpc_cost, b.mpc_cost);
  EXPECT_EQ(a.reference_speed, b.reference_speed);
  EXPECT_EQ(a.kinematics_iterations, b.kinematics_iterations);
  EXPECT_EQ(a.sliding, b.sliding);
  EXPECT_EQ(a.achieved, b.achieved);
  EXPECT_EQ(a.unallocated, b.unallocated);
  EXPECT_EQ(a.pinv_inf_norm, b.pinv_inf_norm);
  EXPECT_EQ(a.delivered_fraction, b.delivered_fraction);
  EXPECT_STREQ(a.allocation_method, b.allocation_method);
  EXPECT_EQ(a.kinematics_solver_ok, b.kinematics_solver_ok);
  EXPECT_EQ(a.allocator_fallbacks, b.allocator_fallbacks);
  // Without a detector the record has no diagnosis, and the allocator's status says "none" (1).
  if (b.diagnosed.size() == 0) {
    EXPECT_TRUE((a.diagnosed.array() == 1.0).all()) << a.diagnosed.transpose();
  } else {
    EXPECT_EQ(a.diagnosed, b.diagnosed);
  }
}

// Runs `steps` steps of the scenario (from `from` on) and round-trips each record.
void round_trip(const std::string& name, int from, int steps) {
  const sim::Scenario scenario = scenario_named(name);
  sim::ClosedLoop loop;
  loop.configure(scenario);
  int reallocated = 0;
  for (int k = 0; k < from + steps && !loop.done(); ++k) {
    const sim::StepRecord& record = loop.step();
    if (k < from) continue;
    mw::StepSamples::RecordContext context;
    context.control_period = scenario.control_period;
    context.preview_spacing = scenario.preview_spacing();
    context.preview = &loop.preview();
    context.handled_efficiency = loop.handled_efficiency();
    context.reported_efficiency = loop.reported_efficiency();
    const mw::StepSamples samples = mw::StepSamples::from_record(record, context);
    ASSERT_TRUE(samples.complete());
    // The reference says how far apart its points are (the recommended MPC's 0.5 s, not T): a
    // recording the kinematics node would accept on replay.
    ASSERT_EQ(samples.reference->step_period(), scenario.preview_spacing());
    EXPECT_EQ(samples.missing_topics(), "");
    expect_same_record(samples.to_record(), record);
    reallocated += record.reallocated ? 1 : 0;
  }
  if (name == "k_silent_fault_detected") {
    EXPECT_LT(loop.handled_efficiency()(0), 1.0) << "the window should cover the diagnosis";
  }
  if (name == "a_qpso_mpc_hybrid") {
    EXPECT_GT(reallocated, 0) << "the window should cover re-allocated steps";
  }
}

}  // namespace

// Scenario (a): from 40 s, across the paper's fault at 50 s (thrusters 1 and 2 lose 40 %), to the
// heading step at 100 s, where the hybrid allocator re-allocates: methods, achieved and unallocated
// wrenches, fallbacks all vary.
TEST(StepSamples, EveryFieldOfACascadeRecordSurvivesTheTripThroughTheSamples) {
  round_trip("a_qpso_mpc_hybrid", 400, 700);  // to 110 s: the first heading step re-allocates
}

// The recommended controller (issue 31): its preview points are 0.5 s apart; the recording said
// 0.1 s (the control period) before, which the kinematics node now rejects.
TEST(StepSamples, TheRecommendedControllersReferenceKeepsItsSpacing) { round_trip("recommended_a", 490, 30); }

// The fault detector in the loop (issue 17): the silent paper fault at 50 s found a couple of
// seconds later; the diagnosis the allocator handles goes through its status.
TEST(StepSamples, TheDiagnosisOfADetectorRecordSurvivesTheTripThroughTheSamples) {
  round_trip("k_silent_fault_detected", 480, 200);
}

// The NMPC's records (method "nmpc", no pseudo-inverse, SQP iterations).
TEST(StepSamples, EveryFieldOfAnNmpcRecordSurvivesTheTripThroughTheSamples) { round_trip("i_nmpc", 0, 30); }

// What a monitor joins from a stack with samples missing: NaN in every field of the missing
// sample, the rest as sent; a method name no allocator knows is "unknown", not a crash.
TEST(StepSamples, MissingSamplesAreNanAndAnUnknownMethodIsNamedUnknown) {
  const sim::Scenario scenario = scenario_named("a_qpso_mpc_hybrid");
  sim::ClosedLoop loop;
  loop.configure(scenario);
  const sim::StepRecord& record = loop.step();
  mw::StepSamples::RecordContext context;
  context.preview = &loop.preview();
  mw::StepSamples samples = mw::StepSamples::from_record(record, context);
  samples.allocation->method("from_the_future");
  EXPECT_STREQ(samples.to_record().allocation_method, "unknown");
  samples.speed.reset();
  samples.allocation.reset();
  EXPECT_EQ(samples.missing_topics(), "hov/speed_command, hov/allocation_status");
  const sim::StepRecord r = samples.to_record();
  EXPECT_TRUE(std::isnan(r.speed_command(0)) && std::isnan(r.reference_speed(3)) && std::isnan(r.mpc_cost));
  EXPECT_TRUE(std::isnan(r.pinv_inf_norm) && std::isnan(r.delivered_fraction) && std::isnan(r.achieved(0)));
  EXPECT_EQ(r.wrench, record.wrench);
  EXPECT_EQ(r.pose, record.pose);
}

}  // namespace hov
