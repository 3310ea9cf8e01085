// The paper's experiments (sections 4.2, 4.3) run in one process: the claims of issue 2 measured on
// the shipped scenario files deploy/scenarios/{a..f}_*.yaml.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>

#include "alloc_counter.hpp"
#include "sim/closed_loop.hpp"

namespace hov::sim {
namespace {

std::string scenario_path(const std::string& name) {
  return std::string(HOV_SOURCE_DIR) + "/deploy/scenarios/" + name + ".yaml";
}

struct ScenarioRun {
  Scenario scenario;
  Metrics metrics;
  double max_increment_excess = 0.0;  ///< max over steps of |dv| - increment_max (should be <= 0)
  double max_thrust_after_fault = 0.0;
};

ScenarioRun run_scenario(const std::string& name) {
  ScenarioRun run;
  run.scenario = Scenario::load(scenario_path(name));
  ClosedLoop loop;
  loop.configure(run.scenario);
  MetricsAccumulator metrics(run.scenario);
  BodySpeed previous = BodySpeed::Zero();
  while (!loop.done()) {
    const StepRecord& r = loop.step();
    metrics.add(r);
    for (int d = 0; d < 4; ++d) {
      run.max_increment_excess = std::max(run.max_increment_excess, std::abs(r.speed_command(d) - previous(d)) -
                                                                        run.scenario.kinematics.increment_max(d));
    }
    previous = r.speed_command;
    if (r.time >= run.scenario.first_fault_time()) {
      run.max_thrust_after_fault = std::max(run.max_thrust_after_fault, r.thrust_inf_norm);
    }
  }
  run.metrics = metrics.finish();
  return run;
}

/// Each scenario runs once per test process.
const ScenarioRun& result(const std::string& name) {
  static std::map<std::string, ScenarioRun> cache;
  auto it = cache.find(name);
  if (it == cache.end()) it = cache.emplace(name, run_scenario(name)).first;
  return it->second;
}

void print(const std::string& name) {
  const ScenarioRun& r = result(name);
  std::printf("[ info ] %-24s RMS pos after fault %.4f m, max |T| %.3f, windows:", name.c_str(),
              r.metrics.after_fault.rms_position, r.metrics.max_thrust);
  for (const auto& [w, e] : r.metrics.windows) std::printf(" %.4f", e.rms_position);
  std::printf("\n");
}

void expect_proposed_method_claims(const std::string& name) {
  const ScenarioRun& r = result(name);
  print(name);
  // |T| <= 1 and the speed limits at every step.
  EXPECT_LE(r.metrics.max_thrust, 1.0 + 1e-9);
  EXPECT_EQ(r.metrics.commanded_speed_violations, 0);
  EXPECT_LE(r.max_increment_excess, 1e-9);
  // After the fault the position error settles again ...
  EXPECT_GE(r.metrics.settle_time_after_fault, 0.0);
  EXPECT_LT(r.metrics.settle_time_after_fault, 150.0);
  // ... and the RMS position error over the last 25 s of every leg is below 0.05 m.
  ASSERT_EQ(r.metrics.windows.size(), 4u);
  for (const auto& [window, error] : r.metrics.windows) {
    EXPECT_LT(error.rms_position, 0.05) << "window " << window.start << "-" << window.end << " s";
    EXPECT_GT(error.samples, 200);
  }
}

TEST(PaperScenario, A_QpsoMpcAdaptiveHybridKeepsTheLimitsAndTracks) { expect_proposed_method_claims("a_qpso_mpc_hybrid"); }

TEST(PaperScenario, F_ExactQpMpcAndExactAllocationKeepTheLimitsAndTrack) { expect_proposed_method_claims("f_qp_mpc_exact"); }

TEST(PaperScenario, B_TraditionalAdaptiveNeedsFarMoreThanFullThrustAfterTheFault) {
  print("b_traditional_adaptive");
  // The paper reports a normalised thrust of 8.97 after the fault.
  EXPECT_GT(result("b_traditional_adaptive").max_thrust_after_fault, 2.0);
}

TEST(PaperScenario, C_TraditionalAdaptiveClippedTracksFarWorseOnceSettled) {
  print("a_qpso_mpc_hybrid");
  print("c_traditional_clipped");
  const ScenarioRun& a = result("a_qpso_mpc_hybrid");
  const ScenarioRun& c = result("c_traditional_clipped");
  EXPECT_LE(c.metrics.max_thrust, 1.0 + 1e-9);
  // Over the settled part of the two legs after the fault (and its heading steps), clipping the
  // traditional law's thrust costs at least a factor 3 in RMS position error. Over the whole time
  // after the fault the two are about equal (docs/RESULTS.md): there the heading steps dominate,
  // which the MPC's increment bounds make (a) take more slowly than the unconstrained law.
  for (std::size_t leg = 2; leg < 4; ++leg) {
    EXPECT_GE(c.metrics.windows[leg].second.rms_position, 3.0 * a.metrics.windows[leg].second.rms_position)
        << "leg " << leg + 1;
  }
}

TEST(PaperScenario, D_PseudoInverseWithScalingTracksWorseAfterTheFault) {
  print("d_pinv_scaling");
  EXPECT_GT(result("d_pinv_scaling").metrics.after_fault.rms_position,
            result("a_qpso_mpc_hybrid").metrics.after_fault.rms_position);
}

TEST(PaperScenario, E_PseudoInverseWithTruncationTracksWorseAfterTheFault) {
  print("e_pinv_truncation");
  EXPECT_GT(result("e_pinv_truncation").metrics.after_fault.rms_position,
            result("a_qpso_mpc_hybrid").metrics.after_fault.rms_position);
}

TEST(ClosedLoop, SameSeedSameTrajectoryBitForBit) {
  Scenario scenario = Scenario::load(scenario_path("a_qpso_mpc_hybrid"));
  scenario.duration = 60.0;  // through the fault at 50 s
  ClosedLoop first, second;
  first.configure(scenario);
  second.configure(scenario);
  while (!first.done()) {
    const StepRecord a = first.step();
    const StepRecord& b = second.step();
    ASSERT_EQ(a.pose, b.pose) << "t = " << a.time;
    ASSERT_EQ(a.thrust, b.thrust) << "t = " << a.time;
    ASSERT_EQ(a.speed_command, b.speed_command) << "t = " << a.time;
  }
  scenario.seed = 2;
  ClosedLoop other;
  other.configure(scenario);
  bool differs = false;
  ClosedLoop reference_run;
  scenario.seed = 1;
  reference_run.configure(scenario);
  while (!other.done()) {
    const BodySpeed with_seed_2 = other.step().speed_command;
    const BodySpeed with_seed_1 = reference_run.step().speed_command;
    if (with_seed_2 != with_seed_1) differs = true;
  }
  EXPECT_TRUE(differs);
}

TEST(ClosedLoop, WholeControlStepDoesNotAllocate) {
  for (const char* name : {"a_qpso_mpc_hybrid", "f_qp_mpc_exact", "c_traditional_clipped"}) {
    Scenario scenario = Scenario::load(scenario_path(name));
    scenario.duration = 110.0;  // through the fault and the first heading step
    ClosedLoop loop;
    loop.configure(scenario);
    loop.step();
    test::AllocationScope scope;
    while (!loop.done()) loop.step();
    EXPECT_EQ(scope.count(), 0u) << name;
  }
}

}  // namespace
}  // namespace hov::sim
