// The paper's experiments (sections 4.2, 4.3) run in one process: the claims of issue 2 measured on
// the shipped scenario files deploy/scenarios/{a..f}_*.yaml.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <string>
#include <vector>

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
  BodySpeed max_speed_change = BodySpeed::Zero();  ///< max over steps of |nu_r(k) - nu_r(k-1)| per axis
  int saturated_steps = 0;                          ///< steps with ||T||_inf >= 0.999
  double max_path_excess = -1.0;  ///< max over steps of path_distance - position_error (<= 0: never farther)
  int reallocated_within = 0, beyond_capacity = 0;  ///< counted here from the records
};

/// How a scenario is varied: `exact_mpc` solves the kinematics by the exact QP instead of QPSO,
/// which makes a comparison of allocators free of QPSO's run-to-run noise; `exact_model` gives the
/// controllers the true model (the exact-model variant; the files' default is the documented model
/// error of vehicle/model_error.hpp, drawn from the seed); `adapt` false switches adaptation off.
struct Variant {
  bool exact_mpc = false;
  bool exact_model = false;
  bool adapt = true;
  auto key() const { return std::make_tuple(exact_mpc, exact_model, adapt); }
};

ScenarioRun run_scenario(const std::string& name, const Variant& variant) {
  ScenarioRun run;
  run.scenario = Scenario::load(scenario_path(name));
  if (variant.exact_mpc) run.scenario.kinematics.type = kin::KinematicsType::kQpMpc;
  if (variant.exact_model) run.scenario.model_error = vehicle::ModelError::exact_model();
  run.scenario.dynamics.adapt = run.scenario.dynamics.adapt && variant.adapt;
  ClosedLoop loop;
  loop.configure(run.scenario);
  MetricsAccumulator metrics(run.scenario);
  BodySpeed previous = BodySpeed::Zero();
  BodySpeed previous_speed = run.scenario.initial_speed_through_water;
  while (!loop.done()) {
    const StepRecord& r = loop.step();
    metrics.add(r);
    run.max_speed_change = run.max_speed_change.cwiseMax((r.speed_through_water - previous_speed).cwiseAbs());
    previous_speed = r.speed_through_water;
    run.saturated_steps += r.thrust_inf_norm >= 0.999 ? 1 : 0;
    run.max_path_excess = std::max(run.max_path_excess, std::isfinite(r.path_distance)
                                                            ? r.path_distance - r.position_error
                                                            : std::numeric_limits<double>::infinity());
    run.reallocated_within += r.reallocated && r.unallocated_norm <= alloc::kSaturationTolerance ? 1 : 0;
    run.beyond_capacity += r.unallocated_norm > alloc::kSaturationTolerance ? 1 : 0;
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
const ScenarioRun& result(const std::string& name, const Variant& variant = {}) {
  static std::map<std::pair<std::string, std::tuple<bool, bool, bool>>, ScenarioRun> cache;
  const auto key = std::make_pair(name, variant.key());
  auto it = cache.find(key);
  if (it == cache.end()) it = cache.emplace(key, run_scenario(name, variant)).first;
  return it->second;
}
const ScenarioRun& result(const std::string& name, bool exact_mpc) { return result(name, Variant{exact_mpc}); }

void print(const std::string& name, const Variant& variant = {}) {
  const ScenarioRun& r = result(name, variant);
  std::printf("[ info ] %-24s%s%s%s RMS pos after fault %.4f m, max |T| %.3f, windows:", name.c_str(),
              variant.exact_mpc ? " (exact MPC)" : "", variant.exact_model ? " (exact model)" : "",
              variant.adapt ? "" : " (no adaptation)", r.metrics.after_fault.rms_position, r.metrics.max_thrust);
  for (const auto& [w, e] : r.metrics.windows) std::printf(" %.4f", e.rms_position);
  std::printf("\n");
}
void print(const std::string& name, bool exact_mpc) { print(name, Variant{exact_mpc}); }

/// The paper's claims for the proposed method, on the exact-model variant (the paper's own
/// simulation gives the controller the vehicle's model); with the default model error the settled
/// windows are asserted below 0.1 m and adaptation against none by WithTheDefaultModelError... .
void expect_proposed_method_claims(const std::string& name) {
  const Variant exact_model{false, true, true};
  const ScenarioRun& r = result(name, exact_model);
  print(name, exact_model);
  // |T| <= 1 and the speed limits at every step.
  EXPECT_LE(r.metrics.max_thrust, 1.0 + 1e-9);
  EXPECT_EQ(r.metrics.commanded_speed_violations, 0);
  EXPECT_LE(r.max_increment_excess, 1e-9);
  EXPECT_EQ(r.metrics.command_speed_change_violations, 0);  // the MPC's increment limits (eq. 16)
  // After the fault (and the two heading steps that follow it) the position error settles again
  // below 0.1 m, at least 20 s before the end of the run.
  EXPECT_GE(r.metrics.last_above_band_after_fault, 0.0);
  EXPECT_LT(r.scenario.first_fault_time() + r.metrics.last_above_band_after_fault, r.scenario.duration - 20.0);
  // The fault's own settle time, from 50 s, is the recovery from the fault, not from the heading steps.
  ASSERT_EQ(r.metrics.events.size(), 1u);
  EXPECT_GE(r.metrics.events[0].settle_time, 0.0);
  EXPECT_LT(r.metrics.events[0].settle_time, 20.0);
  // The distance to the path is never more than the distance to the reference point of the time.
  EXPECT_LE(r.max_path_excess, 1e-12);
  EXPECT_EQ(r.metrics.kinematics_solver_failures, 0);
  EXPECT_EQ(r.metrics.allocator_fallbacks, 0u);
  // ... and the RMS position error over the last 25 s of every leg is below 0.05 m.
  ASSERT_EQ(r.metrics.windows.size(), 4u);
  for (const auto& [window, error] : r.metrics.windows) {
    EXPECT_LT(error.rms_position, 0.05) << "window " << window.start << "-" << window.end << " s";
    EXPECT_GT(error.samples, 200);
  }
}

TEST(PaperScenario, A_QpsoMpcAdaptiveHybridKeepsTheLimitsAndTracks) { expect_proposed_method_claims("a_qpso_mpc_hybrid"); }

// Issue 20: with the documented default model error (seed 1's draw) the adaptive law earns its
// name: the same controller with adaptation off tracks worse after the fault, and the limits and
// the settling hold. Exact MPC, so that the two runs differ only in the adaptation.
TEST(PaperScenario, WithTheDefaultModelErrorAdaptationTracksBetterThanNone) {
  const Variant adaptive{true, false, true}, fixed{true, false, false};
  print("a_qpso_mpc_hybrid", adaptive);
  print("a_qpso_mpc_hybrid", fixed);
  const ScenarioRun& a = result("a_qpso_mpc_hybrid", adaptive);
  const ScenarioRun& n = result("a_qpso_mpc_hybrid", fixed);
  ASSERT_FALSE(a.scenario.model_error.exact());
  EXPECT_LT(a.metrics.after_fault.rms_position, n.metrics.after_fault.rms_position - 0.02);
  EXPECT_LE(a.metrics.max_thrust, 1.0 + 1e-9);
  EXPECT_EQ(a.metrics.commanded_speed_violations, 0);
  EXPECT_GE(a.metrics.last_above_band_after_fault, 0.0);
  for (const auto& [window, error] : a.metrics.windows) EXPECT_LT(error.rms_position, 0.1) << window.start;
  // The estimates stay off their projection bounds on most steps (the batch: docs/RESULTS.md).
  EXPECT_LT(a.metrics.fraction_any_at_bound, 0.25);
}

TEST(PaperScenario, F_ExactQpMpcAndExactAllocationKeepTheLimitsAndTrack) { expect_proposed_method_claims("f_qp_mpc_exact"); }

// Section 4.4: the tracking still converges with a 20 % random disturbance on every thrust.
TEST(PaperScenario, H_TrackingSurvivesA20PercentThrustDisturbance) { expect_proposed_method_claims("h_thrust_disturbance_20"); }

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
  // Over the settled part of the two legs after the fault (the last 25 s of legs 3 and 4, after
  // the heading steps), clipping the traditional law's thrust costs at least a factor 3 in RMS
  // position error. Over the whole time after the fault the two are about equal (docs/RESULTS.md):
  // there the heading steps dominate, which the MPC's increment bounds make (a) take more slowly
  // than the unconstrained law.
  auto settled_rms = [](const ScenarioRun& r) {
    const double leg3 = r.metrics.windows[2].second.rms_position, leg4 = r.metrics.windows[3].second.rms_position;
    return std::sqrt(0.5 * (leg3 * leg3 + leg4 * leg4));
  };
  std::printf("[ info ] settled RMS after the fault: (a) %.4f m, (c) %.4f m\n", settled_rms(a), settled_rms(c));
  EXPECT_GE(settled_rms(c), 3.0 * settled_rms(a));
}

// (d) and (e) against (a) with the kinematics solved exactly: the runs differ only in the allocator.
// With QPSO-MPC the difference (1-4 %) is of the size of QPSO's seed-to-seed spread (docs/RESULTS.md
// gives the figures over six seeds), so a single-seed comparison would test the noise.
TEST(PaperScenario, D_PseudoInverseWithScalingTracksWorseAfterTheFault) {
  print("a_qpso_mpc_hybrid", true);
  print("d_pinv_scaling", true);
  EXPECT_GT(result("d_pinv_scaling", true).metrics.after_fault.rms_position,
            1.01 * result("a_qpso_mpc_hybrid", true).metrics.after_fault.rms_position);
}

TEST(PaperScenario, E_PseudoInverseWithTruncationTracksWorseAfterTheFault) {
  print("a_qpso_mpc_hybrid", true);
  print("e_pinv_truncation", true);
  EXPECT_GT(result("e_pinv_truncation", true).metrics.after_fault.rms_position,
            1.01 * result("a_qpso_mpc_hybrid", true).metrics.after_fault.rms_position);
}

// Section 4.2, Fig. 13: the NMPC "only considers thrust constraints, but does not consider speed
// changes", and its "deviation is large and the tracking effect is poor from the initial stage".
// The first part holds and is asserted: with the same vehicle, current and fault, the NMPC changes
// the speed in a period up to 2-5 times the kinematics MPC's increment limits (the cascade's vehicle
// stays within about 1.2-2.3 times them: its commands obey them, its dynamics add the rest) and runs
// its thrusters into the bound on more steps. The second does not: an NMPC with the full model, the
// observer's current and the reported fault tracks better than the cascade, whose speed and
// increment limits slow it through the polygon's corners (docs/RESULTS.md, "NMPC baseline").
TEST(PaperScenario, I_NmpcChangesSpeedBeyondTheMpcsIncrementLimitsAndSaturatesMore) {
  const ScenarioRun& nmpc = result("i_nmpc");
  const ScenarioRun& proposed = result("a_qpso_mpc_hybrid");
  const Vec4& limit = nmpc.scenario.kinematics.increment_max;  // the same as (a)'s (paper defaults)
  EXPECT_EQ(limit, proposed.scenario.kinematics.increment_max);
  for (int d : {0, 1}) {  // surge and sway
    EXPECT_GT(nmpc.max_speed_change(d), 2.0 * limit(d)) << "axis " << d;
    EXPECT_GT(nmpc.max_speed_change(d), 1.5 * proposed.max_speed_change(d)) << "axis " << d;
  }
  EXPECT_GT(nmpc.saturated_steps, proposed.saturated_steps);
  EXPECT_GT(nmpc.metrics.vehicle_speed_change_violations, 0);
  EXPECT_GT(nmpc.metrics.command_speed_change_violations, 0);  // its "command" is the vehicle's speed
  EXPECT_LE(nmpc.metrics.max_thrust, 1.0);
  EXPECT_EQ(nmpc.metrics.speed_violations, 0);
  EXPECT_EQ(nmpc.metrics.kinematics_solver_failures, 0);
  // Not the paper's: the NMPC's tracking is the better one (measured 0.140 against 0.399 m RMS
  // after the fault); a regression of the NMPC would show here.
  EXPECT_LT(nmpc.metrics.after_fault.rms_position, 0.2);
  EXPECT_LT(nmpc.metrics.after_fault.rms_position, proposed.metrics.after_fault.rms_position);
}

TEST(ClosedLoop, LinearisingAtTheVehicleHeadingTracksTheHeadingStepsBetter) {
  // The paper linearises the error model at the reference heading; across a heading step that maps
  // the position feedback through the new heading while the vehicle still has the old one.
  auto after_fault_rms = [](bool at_vehicle_heading) {
    Scenario scenario = Scenario::load(scenario_path("f_qp_mpc_exact"));
    scenario.kinematics.linearise_at_vehicle_heading = at_vehicle_heading;
    ClosedLoop loop;
    loop.configure(scenario);
    MetricsAccumulator metrics(scenario);
    while (!loop.done()) metrics.add(loop.step());
    return metrics.finish().after_fault.rms_position;
  };
  const double paper = after_fault_rms(false), ours = after_fault_rms(true);
  std::printf("[ info ] RMS position error after the fault: linearised at psi_d %.4f m, at the vehicle's heading %.4f m\n",
              paper, ours);
  EXPECT_LT(ours, 0.8 * paper);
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

TEST(ClosedLoop, TheLastTimeAboveTheBandIsUndefinedForARunThatEndsOffTrack) {
  Scenario scenario = Scenario::load(scenario_path("f_qp_mpc_exact"));
  scenario.duration = 153.0;  // ends in the transient of the second heading step
  ClosedLoop loop;
  loop.configure(scenario);
  MetricsAccumulator metrics(scenario);
  double last_error = 0;
  while (!loop.done()) {
    const StepRecord& r = loop.step();
    metrics.add(r);
    last_error = r.position_error;
  }
  ASSERT_GE(last_error, 0.1);
  EXPECT_EQ(metrics.finish().last_above_band_after_fault, -1.0);
  // The fault at 50 s settled long before (its own settle time is defined).
  EXPECT_GE(metrics.finish().events.at(0).settle_time, 0.0);
}

TEST(ClosedLoop, HeadingStepsLandOnTheirControlStep) {
  // The time is start + k T: at step 1000 it is exactly 100 s, where the polygon turns to pi/2.
  Scenario scenario = Scenario::load(scenario_path("f_qp_mpc_exact"));
  scenario.duration = 100.1;
  ClosedLoop loop;
  loop.configure(scenario);
  StepRecord last;
  while (!loop.done()) last = loop.step();
  EXPECT_EQ(last.time, 100.0);
  EXPECT_DOUBLE_EQ(last.reference(3), std::numbers::pi / 2);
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

// Issue 13: a model that cannot be integrated (here drag 1e100 times the paper's, which no file
// can say any more) ends the run with diverged() at the step where the state left the finite
// numbers, instead of running on and reporting NaN metrics.
TEST(ClosedLoop, ANonFiniteStateEndsTheRunAndNamesTheStep) {
  Scenario scenario = Scenario::load(scenario_path("a_qpso_mpc_hybrid")).with_derived_seeds();
  for (double& c : scenario.vehicle.velocity_coefficients) c *= 1e100;
  ClosedLoop loop;
  loop.configure(scenario);
  int steps = 0;
  while (!loop.done() && steps < 1000) {
    loop.step();
    ++steps;
  }
  ASSERT_TRUE(loop.diverged());
  EXPECT_LT(loop.diverged_step(), 1000);
  EXPECT_EQ(loop.steps_done(), loop.diverged_step() + 1);
  EXPECT_TRUE(loop.done());
  EXPECT_FALSE(loop.vehicle().state().pose.allFinite() && loop.vehicle().state().speed_through_water.allFinite());
}

// Issue 31, honest metrics. Hand-made records on scenario (f)'s polygon: the figures from the
// records alone, exactly.
Scenario polygon_with_faults(const std::vector<double>& times) {
  Scenario scenario = Scenario::load(scenario_path("f_qp_mpc_exact"));
  scenario.faults.clear();
  for (double t : times) scenario.faults.push_back(FaultEvent{t, {0.6, 0.6, 1, 1, 1, 1}, true});
  return scenario;
}

/// Step k (t = k / 10) of a 200 s run whose position error is `error(k)`, on the reference's path
/// (path_distance 0) unless told.
StepRecord hand_made(int k, double error, double path_distance = 0.0) {
  StepRecord r;
  r.sequence = static_cast<std::uint64_t>(k);
  r.time = k * 0.1;
  r.position_error = error;
  r.path_distance = path_distance;
  return r;
}

// (a) Each event's settle time runs from its own time to the start of the first 5 s below 0.1 m.
// The error profile of scenario (a) (issue 31): above the band in 50.5-59.4, 100.4-121.1 and
// 150.1-172.2 s. The fault at 50 s settles after 9.5 s (its 0.4 s below the band at 50.0-50.4 s
// are shorter than the hold), not 122.3 s, which is the last time above the band (the heading
// step at 150 s), kept as last_above_band_after_fault. Events at 100 and 170 s settle 21.2 s and
// 2.3 s after them; an event cut short by the next one while above the band never settles.
TEST(Metrics, EachFaultEventSettlesFromItsOwnTime) {
  auto above = [](int k) { return (k >= 505 && k <= 594) || (k >= 1004 && k <= 1211) || (k >= 1501 && k <= 1722); };
  auto run = [&](const Scenario& scenario) {
    MetricsAccumulator metrics(scenario);
    for (int k = 0; k < 2000; ++k) metrics.add(hand_made(k, above(k) ? 0.3 : 0.02));
    return metrics.finish();
  };
  const Metrics one = run(polygon_with_faults({50.0}));
  ASSERT_EQ(one.events.size(), 1u);
  EXPECT_NEAR(one.events[0].settle_time, 9.5, 1e-9);
  EXPECT_NEAR(one.last_above_band_after_fault, 122.3, 1e-9);
  const Metrics three = run(polygon_with_faults({50.0, 100.0, 170.0}));
  ASSERT_EQ(three.events.size(), 3u);
  EXPECT_NEAR(three.events[0].settle_time, 9.5, 1e-9);
  EXPECT_NEAR(three.events[1].settle_time, 21.2, 1e-9);
  EXPECT_NEAR(three.events[2].settle_time, 2.3, 1e-9);
  const Metrics cut = run(polygon_with_faults({50.0, 57.0}));
  EXPECT_EQ(cut.events[0].settle_time, -1.0);  // above the band when the next event came
  EXPECT_NEAR(cut.events[1].settle_time, 2.5, 1e-9);
  const std::string table = format_metrics(polygon_with_faults({50.0}), one);
  EXPECT_NE(table.find("  settled < 0.1 m (5 s held) (s)          9.5"), std::string::npos) << table;
  EXPECT_NE(table.find("last >= 0.1 m after 1st fault (s)       122.3"), std::string::npos) << table;
}

// (c) A re-allocation within the limits is counted apart from a demand beyond capacity: steps
// re-allocated and delivered (|unallocated| <= kSaturationTolerance) 2, demands not delivered 3
// (2 of them re-allocated, 1 not); before, all 4 re-allocated steps were "re-allocations".
TEST(Metrics, ReallocationsWithinTheLimitsAreCountedApartFromDemandsBeyondCapacity) {
  const Scenario scenario = polygon_with_faults({50.0});
  MetricsAccumulator metrics(scenario);
  for (int k = 0; k < 20; ++k) {
    StepRecord r = hand_made(k, 0.0);
    r.reallocated = k == 3 || k == 4 || k == 7 || k == 8;
    r.unallocated_norm = k == 7 || k == 8 || k == 12 ? 0.25 : k == 4 ? 0.5 * alloc::kSaturationTolerance : 0.0;
    metrics.add(r);
  }
  const Metrics m = metrics.finish();
  EXPECT_EQ(m.reallocations_within_limits, 2);
  EXPECT_EQ(m.demands_beyond_capacity, 3);
}

// (d) The vehicle's speed changes beyond the increment limits are counted apart from the
// command's: the command ramps by 0.01 m/s a period in surge (= increment_max), the vehicle's speed
// by 0.02 on 2 steps (2 violations of the vehicle's, 0 of the command's); then the command jumps
// by 0.05 once (1 of the command's). The first step's command is compared with the initial speed.
TEST(Metrics, TheVehiclesSpeedChangesAreCountedApartFromTheCommands) {
  const Scenario scenario = polygon_with_faults({});
  ASSERT_EQ(scenario.kinematics.increment_max(0), 0.01);
  MetricsAccumulator metrics(scenario);
  for (int k = 0; k < 10; ++k) {
    StepRecord r = hand_made(k, 0.0);
    r.speed_command(0) = 0.01 * (k + 1) + (k == 9 ? 0.05 : 0.0);
    r.speed_through_water(0) = 0.02 * std::min(k, 2);
    metrics.add(r);
  }
  const Metrics m = metrics.finish();
  EXPECT_EQ(m.vehicle_speed_change_violations, 2);
  EXPECT_EQ(m.command_speed_change_violations, 1);
}

// (e) The distance to the path is to the curve, not to the reference point of the time: at 25 s
// the polygon's reference is o + [0 0 7.5] (its descent), a vehicle at o + [0.3 0 12] is 4.51 m
// from that point but 0.3 m from the path. A record without path_distance (NaN: one made from the
// stack's topics) has it computed from its pose. The max from 30 s after each event: the fault at
// 50 s, 80 s on.
TEST(Metrics, PathDistanceIsToTheCurveAndItsMaxIsTakenFrom30SecondsAfterEachEvent) {
  const Scenario scenario = polygon_with_faults({50.0});
  MetricsAccumulator metrics(scenario);
  for (int k = 0; k < 2000; ++k) {
    StepRecord r = hand_made(k, 0.0, k < 500 ? 0.0 : k < 800 ? 0.9 : 0.2);
    if (k == 250) {
      r.pose.head<3>() = scenario.reference.origin + Vec3(0.3, 0.0, 12.0);
      r.position_error = (r.pose.head<3>() - scenario.reference.origin - Vec3(0.0, 0.0, 7.5)).norm();
      r.path_distance = std::numeric_limits<double>::quiet_NaN();
    }
    metrics.add(r);
  }
  const Metrics m = metrics.finish();
  EXPECT_NEAR(m.max_path_distance, 0.9, 1e-12);
  EXPECT_NEAR(m.rms_path_distance, std::sqrt((0.3 * 0.3 + 300 * 0.81 + 1200 * 0.04) / 2000), 1e-12);
  EXPECT_NEAR(m.events.at(0).max_path_distance_after, 0.2, 1e-12);
}

// The vertical pair (thrusters 3 and 4, collinear columns): the detector reports the pair's net
// efficiency for both, and the metrics judge both by it. Thruster 3 fails at 50 s (net 0.5), both
// diagnosed at 0.5 from 52 s: the event faulted both (net), they are diagnosed 2 s after it, the
// right thrusters at the end, no false diagnosis, no efficiency error. Before, thruster 4 (true
// efficiency 1) counted as a false diagnosis with an error of 0.5.
TEST(Metrics, ACollinearGroupsMembersAreJudgedByTheGroupsNetEfficiency) {
  Scenario scenario = Scenario::load(scenario_path("k_silent_fault_detected"));
  scenario.faults = {FaultEvent{50.0, {1, 1, 0.0, 1, 1, 1}, false}};
  MetricsAccumulator metrics(scenario);
  for (int k = 0; k < 1000; ++k) {
    StepRecord r = hand_made(k, 0.0);
    r.efficiency = ThrusterVector::Ones(6);
    r.diagnosed = ThrusterVector::Ones(6);
    if (k >= 500) r.efficiency(2) = 0.0;
    if (k >= 520) r.diagnosed(2) = r.diagnosed(3) = 0.5;
    metrics.add(r);
  }
  const Metrics m = metrics.finish();
  EXPECT_EQ(m.events.at(0).faulted, (std::vector<int>{2, 3}));
  EXPECT_NEAR(m.events[0].diagnosis_delay, 2.0, 1e-9);
  EXPECT_EQ(m.false_diagnoses, 0);
  EXPECT_TRUE(m.diagnosis_isolated);
  EXPECT_NEAR(m.diagnosis_efficiency_error, 0.0, 1e-12);
  EXPECT_NEAR(m.diagnosis_efficiency_error_converged, 0.0, 1e-12);
}

// (b) Each event's detector figures are about its own thrusters, from its own time
// (tests/data/mixed_told_silent_faults.yaml): thrusters 1 and 2 lose 40 % at 50 s, told; thruster 5
// loses half at 100 s, silent. Before, the run reported one "fault diagnosed after 2.0 s": the told
// thrusters, from the first fault; the silent loss had no figure. Now event 1 is about thrusters 1
// and 2 from 50 s, event 2 about thruster 5 from 100 s, each delay the step its thrusters are first
// handled as diagnosed (found here from the records).
TEST(ClosedLoop, EachFaultEventIsMeasuredFromItsOwnTime) {
  const Scenario scenario = Scenario::load(std::string(HOV_SOURCE_DIR) + "/tests/data/mixed_told_silent_faults.yaml");
  ClosedLoop loop;
  loop.configure(scenario);
  MetricsAccumulator metrics(scenario);
  double both_diagnosed = -1.0, fifth_diagnosed = -1.0;
  while (!loop.done()) {
    const StepRecord& r = loop.step();
    metrics.add(r);
    if (both_diagnosed < 0.0 && r.diagnosed(0) < 1.0 && r.diagnosed(1) < 1.0) both_diagnosed = r.time;
    if (fifth_diagnosed < 0.0 && r.diagnosed(4) < 1.0) fifth_diagnosed = r.time;
  }
  const Metrics m = metrics.finish();
  std::printf("[ info ] event 1 (told, 1 2) diagnosed in %.1f s, event 2 (silent, 5) in %.1f s; settled %.1f / %.1f s\n",
              m.events.at(0).diagnosis_delay, m.events.at(1).diagnosis_delay, m.events[0].settle_time,
              m.events[1].settle_time);
  ASSERT_EQ(m.events.size(), 2u);
  EXPECT_TRUE(m.events[0].reported);
  EXPECT_FALSE(m.events[1].reported);
  EXPECT_EQ(m.events[0].faulted, (std::vector<int>{0, 1}));
  EXPECT_EQ(m.events[1].faulted, (std::vector<int>{4}));  // thrusters 1 and 2 are unchanged by it
  ASSERT_GT(fifth_diagnosed, 100.0);
  EXPECT_NEAR(m.events[0].diagnosis_delay, both_diagnosed - 50.0, 1e-9);
  EXPECT_NEAR(m.events[1].diagnosis_delay, fifth_diagnosed - 100.0, 1e-9);
  EXPECT_GT(m.events[1].diagnosis_delay, 0.0);
  EXPECT_LT(m.events[1].diagnosis_delay, 10.0);
  EXPECT_EQ(m.false_diagnoses, 0);
  const std::string table = format_metrics(scenario, m);
  EXPECT_NE(table.find("fault event 2 at 100.0 s (silent; faulted: 5)"), std::string::npos) << table;
}

// The table and the study name the figures for what they count (scenario a): re-allocations within
// the limits are few, most "re-allocations" were demands beyond capacity; the command never
// changes beyond the increment limits, the vehicle's speed does.
TEST(PaperScenario, A_TheFiguresCountWhatTheirNamesSay) {
  const ScenarioRun& a = result("a_qpso_mpc_hybrid");
  std::printf("[ info ] (a): re-allocations within the limits %d, demands beyond capacity %d; speed changes beyond "
              "the increment limits: command %d, vehicle %d; fault settled after %.1f s, last above 0.1 m %.1f s after it; "
              "path distance RMS %.4f max %.4f, max from +30 s %.4f m\n",
              a.metrics.reallocations_within_limits, a.metrics.demands_beyond_capacity,
              a.metrics.command_speed_change_violations, a.metrics.vehicle_speed_change_violations,
              a.metrics.events.at(0).settle_time, a.metrics.last_above_band_after_fault, a.metrics.rms_path_distance,
              a.metrics.max_path_distance, a.metrics.events[0].max_path_distance_after);
  EXPECT_EQ(a.metrics.reallocations_within_limits, a.reallocated_within);
  EXPECT_EQ(a.metrics.demands_beyond_capacity, a.beyond_capacity);
  EXPECT_GT(a.metrics.demands_beyond_capacity, a.metrics.reallocations_within_limits);
  EXPECT_EQ(a.metrics.command_speed_change_violations, 0);
  EXPECT_GT(a.metrics.vehicle_speed_change_violations, 0);
  EXPECT_LT(a.metrics.events[0].settle_time, 20.0);
  EXPECT_GT(a.metrics.last_above_band_after_fault, 100.0);
  EXPECT_LE(a.max_path_excess, 1e-12);
  EXPECT_LE(a.metrics.rms_path_distance, a.metrics.whole.rms_position);
}

}  // namespace
}  // namespace hov::sim
