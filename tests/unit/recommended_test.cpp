// The recommended controller (issue 31) in one process, seed 1: the goals of the issue that one
// seed can show (the 30-seed figures are deploy/study/recommended.yaml's claims), each against the
// paper's method (a) on the same scenario, and the scenario keys' errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "config_error.hpp"
#include "sim/closed_loop.hpp"

namespace hov::sim {
namespace {

std::string scenario_path(const std::string& name) {
  return std::string(HOV_SOURCE_DIR) + "/deploy/scenarios/" + name + ".yaml";
}

struct LoopRun {
  Scenario scenario;
  Metrics metrics;
  double max_command_increment_excess = -1.0;  ///< max over steps of |v_c(k) - v_c(k-1)| - increment_max
};

LoopRun run_loop(const Scenario& scenario) {
  LoopRun out;
  out.scenario = scenario;
  ClosedLoop loop;
  loop.configure(scenario);
  MetricsAccumulator metrics(scenario);
  BodySpeed previous = scenario.initial_speed_through_water;
  while (!loop.done()) {
    const StepRecord& r = loop.step();
    metrics.add(r);
    for (int d = 0; d < 4; ++d) {
      out.max_command_increment_excess = std::max(
          out.max_command_increment_excess, std::abs(r.speed_command(d) - previous(d)) - scenario.kinematics.increment_max(d));
    }
    previous = r.speed_command;
  }
  EXPECT_FALSE(loop.diverged());
  out.metrics = metrics.finish();
  return out;
}

LoopRun run_loop(const std::string& name) { return run_loop(Scenario::load(scenario_path(name))); }

// The paper's scenario: a third of (a)'s error after the fault at most (0.384 m on seed 1; the
// NMPC 0.137 m), the settled legs below 1 cm, |T| <= 1, every command within the limits.
TEST(Recommended, OnThePapersScenarioItBeatsTheProposedMethodThreefoldAndSettlesBelowACentimetre) {
  const LoopRun a = run_loop("a_qpso_mpc_hybrid");
  const LoopRun rec = run_loop("recommended_a");
  EXPECT_LT(rec.metrics.after_fault.rms_position, a.metrics.after_fault.rms_position / 3.0);
  EXPECT_LT(rec.metrics.after_fault.rms_position, 0.06);
  ASSERT_EQ(rec.metrics.windows.size(), 4u);
  for (const auto& [window, error] : rec.metrics.windows) {
    EXPECT_LT(error.max_position, 0.01) << window.start << "-" << window.end << " s";
  }
  EXPECT_LE(rec.metrics.max_thrust, 1.0);
  EXPECT_EQ(rec.metrics.commanded_speed_violations, 0);
  EXPECT_LE(rec.max_command_increment_excess, 1e-12);
  EXPECT_EQ(rec.metrics.kinematics_solver_failures, 0);
  // The fault itself is recovered from within 10 s (its own settle time, not the next corner's).
  ASSERT_EQ(rec.metrics.events.size(), 1u);
  EXPECT_GE(rec.metrics.events[0].settle_time, 0.0);
  EXPECT_LT(rec.metrics.events[0].settle_time, 10.0);
}

// The time-varying current: settled legs below 2 cm, still a third of (a)'s error.
TEST(Recommended, InTheTimeVaryingCurrentTheSettledLegsStayBelowTwoCentimetres) {
  const LoopRun a = run_loop("g_time_varying_current");
  const LoopRun rec = run_loop("recommended_g_time_varying_current");
  EXPECT_LT(rec.metrics.after_fault.rms_position, a.metrics.after_fault.rms_position / 3.0);
  for (const auto& [window, error] : rec.metrics.windows) {
    EXPECT_LT(error.max_position, 0.02) << window.start << "-" << window.end << " s";
  }
  EXPECT_LE(rec.metrics.max_thrust, 1.0);
  EXPECT_EQ(rec.metrics.commanded_speed_violations, 0);
}

// Each part on its own, switched off one at a time, on the figure it is there for (seed 1; the
// governor and least error beyond capacity act only after harder faults: the study measures them):
//  - the 10 s horizon and the linearisation along the plan: the error after the fault (the corners);
//  - the bandwidth design: the settled error (Table 1's Kd leaves 1 cm on the last leg);
//  - the drift estimate: the settled error in the time-varying current.
double worst_settled(const LoopRun& r) {
  double worst = 0.0;
  for (const auto& [window, error] : r.metrics.windows) worst = std::max(worst, error.max_position);
  return worst;
}

TEST(Recommended, EachPartCountsOnItsOwn) {
  const Scenario base = Scenario::load(scenario_path("recommended_a"));
  const LoopRun full = run_loop(base);
  Scenario short_horizon = base;  // the paper's 1 s horizon: 10 steps of 0.1 s
  short_horizon.kinematics.prediction_step = 0.0;
  short_horizon.kinematics.prediction_horizon = 10;
  short_horizon.kinematics.control_horizon = 10;
  EXPECT_GT(run_loop(short_horizon).metrics.after_fault.rms_position, 1.5 * full.metrics.after_fault.rms_position);
  Scenario reference_linearisation = base;
  reference_linearisation.kinematics.linearise_along_prediction = false;
  EXPECT_GT(run_loop(reference_linearisation).metrics.after_fault.rms_position, 1.2 * full.metrics.after_fault.rms_position);
  Scenario paper_gains = base;  // Table 1's Kd and Lambda
  paper_gains.dynamics.bandwidth = Vec4::Zero();
  EXPECT_GT(worst_settled(run_loop(paper_gains)), 1.3 * worst_settled(full));
  const Scenario varying = Scenario::load(scenario_path("recommended_g_time_varying_current"));
  Scenario no_drift = varying;
  no_drift.kinematics.disturbance.enabled = false;
  EXPECT_GT(worst_settled(run_loop(no_drift)), 1.1 * worst_settled(run_loop(varying)));
}

TEST(Recommended, ScenarioKeysAreCheckedWithFileKeyAndLine) {
  auto message = [](const std::string& extra) {
    std::string text = "vehicle: {model: " + std::string(HOV_SOURCE_DIR) + "/deploy/vehicles/deep_sea_warrior.yaml, thrusters: " +
                       std::string(HOV_SOURCE_DIR) + "/deploy/vehicles/thrusters_default.yaml}\nreference: {type: polygon}\n" + extra;
    return test::config_error_of([&] { Scenario::from_yaml(ConfigNode::load_string(text, "s.yaml")); });
  };
  EXPECT_NE(message("kinematics: {prediction_step: 0.25}\n").find("prediction_step"), std::string::npos);
  EXPECT_NE(message("path_governor: {enabled: true}\n").find("fault_aware"), std::string::npos);
  EXPECT_NE(message("allocator: {demand_weight: [1, 2]}\n").find("demand_weight"), std::string::npos);
  EXPECT_NE(message("allocator: {beyond_capacity: clip}\n").find("beyond_capacity"), std::string::npos);
  EXPECT_EQ(message("kinematics: {prediction_step: 0.5, fault_aware: {enabled: true}}\npath_governor: {enabled: true}\n"),
            "no error");
}

}  // namespace
}  // namespace hov::sim
