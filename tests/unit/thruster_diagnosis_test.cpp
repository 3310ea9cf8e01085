// Thruster fault detection and isolation from the motion (common/fdi/thruster_diagnosis.hpp):
// (HOV_FDI_TRACE=1 prints the diagnosis every 2 s of each run: a tuning aid.)
// the diagnoser fed from the in-process closed loop (sim::ClosedLoop) with the faults silent, so
// that nothing tells the allocator and the diagnosis is all there is. Detection, isolation, the
// estimated efficiency, no false alarm with the 10 % thrust disturbance, "unknown" when a thruster
// is not excited, bad input skipped, and the algorithm contract (no allocation in step,
// deterministic, parameters checked).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "alloc_counter.hpp"
#include "fdi/thruster_diagnosis.hpp"
#include "sim/closed_loop.hpp"

namespace hov::fdi {
namespace {

sim::Scenario scenario_named(const std::string& name) {
  return sim::Scenario::load(std::string(HOV_SOURCE_DIR) + "/deploy/scenarios/" + name + ".yaml");
}

/// What a run of the diagnoser beside a closed loop gave.
struct DiagnosedRun {
  std::vector<double> first_faulty;     ///< per thruster: the time it was first faulty (-1: never)
  std::vector<double> first_healthy;    ///< per thruster: the time it was first healthy (-1: never)
  std::vector<bool> faulty_after_healthy;  ///< faulty again after it was first healthy
  std::vector<int> steps_not_faulty;    ///< steps whose verdict was not faulty
  std::vector<double> reported_min, reported_max;  ///< over the steps it was faulty
  std::vector<double> efficiency_end;   ///< e_hat at the end
  std::vector<double> std_end;          ///< sigma at the end
  std::vector<ThrusterVerdict> verdict_end;
  std::vector<bool> group_diagnosis_end;  ///< the verdict at the end is its group's
  double fault_time = -1.0;
};

/// Runs `scenario` in process with every fault made silent and feeds the diagnoser each period:
/// (nu_r of state k, nu_r of state k + 1, the thrust commanded from state k). `resumed`: thrusters
/// the diagnoser resumes as faulty (resume()) before its first step.
DiagnosedRun diagnose(sim::Scenario scenario, const DiagnosisParams& params = {},
                      const std::vector<std::pair<int, double>>& resumed = {}) {
  for (sim::FaultEvent& event : scenario.faults) event.reported = false;
  sim::ClosedLoop loop;
  loop.configure(scenario);
  ThrusterDiagnoser diagnoser;
  diagnoser.configure(params, scenario.detector_vehicle(), scenario.thrusters.effectiveness, scenario.control_period);
  for (const auto& [thruster, efficiency] : resumed) diagnoser.resume(thruster, efficiency);
  const int n = scenario.thrusters.size();
  const auto size = static_cast<std::size_t>(n);
  DiagnosedRun run;
  run.first_faulty.assign(size, -1.0);
  run.first_healthy.assign(size, -1.0);
  run.faulty_after_healthy.assign(size, false);
  run.steps_not_faulty.assign(size, 0);
  run.reported_min.assign(size, 2.0);
  run.reported_max.assign(size, -1.0);
  run.fault_time = scenario.first_fault_time();
  BodySpeed before = BodySpeed::Zero();
  ThrusterVector thrust = ThrusterVector::Zero(n);
  bool first = true;
  while (!loop.done()) {
    const sim::StepRecord& record = loop.step();
    if (!first) {
      DiagnosisInput input;
      input.speed_before = before;
      input.speed_after = record.speed_through_water;
      input.thrust = thrust;
      EXPECT_TRUE(diagnoser.step(input));
      if (std::getenv("HOV_FDI_TRACE") != nullptr && (static_cast<long>(std::llround(record.time * 10)) % 20 == 0 || (record.time > 49.5 && record.time < 51.5))) {
        std::printf("t %6.1f eff %.2f %.2f bias %.0f %.0f %.0f %.0f", record.time, record.efficiency(0), record.efficiency(1),
                    diagnoser.bias()(0), diagnoser.bias()(1), diagnoser.bias()(2), diagnoser.bias()(3));
        for (int i = 0; i < n; ++i) {
          std::printf(" | T%d %.3f +- %.3f %s thr %.2f", i + 1, diagnoser.thruster(i).efficiency, diagnoser.thruster(i).std,
                      to_string(diagnoser.thruster(i).verdict), thrust(i));
        }
        std::printf("\n");
      }
      for (int i = 0; i < n; ++i) {
        const auto u = static_cast<std::size_t>(i);
        const ThrusterDiagnosis& d = diagnoser.thruster(i);
        if (d.verdict == ThrusterVerdict::faulty) {
          if (run.first_faulty[u] < 0.0) run.first_faulty[u] = record.time;
          if (run.first_healthy[u] >= 0.0) run.faulty_after_healthy[u] = true;
          run.reported_min[u] = std::min(run.reported_min[u], d.reported);
          run.reported_max[u] = std::max(run.reported_max[u], d.reported);
        } else {
          ++run.steps_not_faulty[u];
        }
        if (d.verdict == ThrusterVerdict::healthy && run.first_healthy[u] < 0.0) run.first_healthy[u] = record.time;
      }
    }
    first = false;
    before = record.speed_through_water;
    thrust = record.thrust;
  }
  for (int i = 0; i < n; ++i) {
    run.efficiency_end.push_back(diagnoser.thruster(i).efficiency);
    run.std_end.push_back(diagnoser.thruster(i).std);
    run.verdict_end.push_back(diagnoser.thruster(i).verdict);
    run.group_diagnosis_end.push_back(diagnoser.thruster(i).group_diagnosis);
  }
  return run;
}

std::string describe(const DiagnosedRun& run) {
  std::string out;
  for (std::size_t i = 0; i < run.first_faulty.size(); ++i) {
    char line[160];  // not std::string + to_string(): GCC 12's -Wrestrict false positive
    char reported[48] = "";
    if (run.first_faulty[i] >= 0.0) {
      std::snprintf(reported, sizeof reported, ", reported %.3f-%.3f", run.reported_min[i], run.reported_max[i]);
    }
    std::snprintf(line, sizeof line, "T%zu: faulty at %.1f s, e %.3f +- %.3f %s%s%s\n", i + 1, run.first_faulty[i],
                  run.efficiency_end[i], run.std_end[i], to_string(run.verdict_end[i]),
                  run.group_diagnosis_end[i] ? " (group)" : "", reported);
    out += line;
  }
  return out;
}

/// A resumed diagnosis of `thrusters` withdrawn in a healthy run: healthy again no sooner than
/// confirm_time and within 20 s, and never faulty again.
void expect_withdrawn(const DiagnosedRun& recovered, const std::vector<std::size_t>& thrusters,
                      const DiagnosisParams& params) {
  for (std::size_t i : thrusters) {
    EXPECT_GE(recovered.first_healthy[i], params.confirm_time - 1e-9) << describe(recovered);
    EXPECT_LE(recovered.first_healthy[i], 20.0) << describe(recovered);
    EXPECT_FALSE(recovered.faulty_after_healthy[i]) << describe(recovered);
    EXPECT_EQ(recovered.verdict_end[i], ThrusterVerdict::healthy) << describe(recovered);
  }
}

/// A restarted detector resuming `resumed` on scenario (a) with the exact MPC (fast; the detector
/// sees only motion and thrust): the run with the silent fault `efficiency` from t = 0, and the run
/// without a fault.
std::pair<DiagnosedRun, DiagnosedRun> resumed_runs(const std::vector<double>& efficiency,
                                                   const std::vector<std::pair<int, double>>& resumed,
                                                   const DiagnosisParams& params) {
  sim::Scenario scenario = scenario_named("a_qpso_mpc_hybrid");
  scenario.kinematics.type = kin::KinematicsType::kQpMpc;
  sim::Scenario persisting = scenario;
  persisting.faults = {sim::FaultEvent{0.0, efficiency, false}};
  scenario.faults.clear();
  return {diagnose(persisting, params, resumed), diagnose(scenario, params, resumed)};
}

/// Open loop: the vehicle simulator (no disturbance, no current) and a diagnoser fed each period.
/// sinusoids() tells every thruster a sinusoid of its own frequency, so that each is excited and
/// none is collinear with another.
struct OpenLoop {
  explicit OpenLoop(const sim::Scenario& scenario, const DiagnosisParams& params = {})
      : n(scenario.thrusters.size()), dt(scenario.control_period) {
    simulator.configure(scenario.vehicle, scenario.thrusters.effectiveness, scenario.simulator);
    simulator.reset(Pose::Zero(), BodySpeed::Zero(), Vec3::Zero());
    diagnoser.configure(params, scenario.detector_vehicle(), scenario.thrusters.effectiveness, dt);
  }
  ThrusterVector sinusoids(double t) const {
    ThrusterVector told(n);
    for (int i = 0; i < n; ++i) told(i) = 0.5 * std::sin(2.0 * M_PI * t / (4.0 + 1.7 * i) + i);
    return told;
  }
  /// One period: `applied` drives the vehicle, the diagnoser is given `told`.
  bool step(const ThrusterVector& told, const ThrusterVector& applied) {
    DiagnosisInput input;
    input.speed_before = simulator.state().speed_through_water;
    simulator.step(applied, Vec3::Zero(), dt);
    input.speed_after = simulator.state().speed_through_water;
    input.thrust = told;
    return diagnoser.step(input);
  }
  int n;
  double dt;
  vehicle::VehicleSimulator simulator;
  ThrusterDiagnoser diagnoser;
};

}  // namespace

// The paper's fault, silent: thrusters 1 and 2 lose 40 % at 50 s of scenario (a). Both are found,
// within 5 s, no other thruster is ever diagnosed, and the estimates end within 0.05 of 0.6 and 1.
TEST(ThrusterDiagnosis, FindsThePapersSilentFaultOnTheRightThrustersWithinSeconds) {
  const DiagnosedRun run = diagnose(scenario_named("a_qpso_mpc_hybrid"));
  std::printf("%s", describe(run).c_str());
  ASSERT_EQ(run.fault_time, 50.0);
  for (int i : {0, 1}) {
    EXPECT_GE(run.first_faulty[static_cast<std::size_t>(i)], run.fault_time) << describe(run);
    EXPECT_LE(run.first_faulty[static_cast<std::size_t>(i)], run.fault_time + 5.0) << describe(run);
    EXPECT_NEAR(run.efficiency_end[static_cast<std::size_t>(i)], 0.6, 0.05) << describe(run);
    EXPECT_EQ(run.verdict_end[static_cast<std::size_t>(i)], ThrusterVerdict::faulty) << describe(run);
  }
  for (std::size_t i = 2; i < run.first_faulty.size(); ++i) {
    EXPECT_EQ(run.first_faulty[i], -1.0) << describe(run);
    EXPECT_NEAR(run.efficiency_end[i], 1.0, 0.05) << describe(run);
  }
}

// No fault, the thrust disturbed by 10 % (scenario h's plant without its fault): 200 s without a
// single diagnosis.
TEST(ThrusterDiagnosis, NoFalseAlarmWithTheTenPercentThrustDisturbance) {
  sim::Scenario scenario = scenario_named("h_thrust_disturbance_10");
  scenario.faults.clear();
  const DiagnosedRun run = diagnose(scenario);
  for (double t : run.first_faulty) EXPECT_EQ(t, -1.0) << describe(run);
}

// Two thrusters always told the same thrust have collinear columns over any window: the motion
// says what they give together, not each. In scenario (a) the allocator commands thrusters 3 and
// 4 identically (the vertical pair), so each is unknown on its own (standard error above max_std)
// and never diagnosed on its own; their group, found at configure from their identical columns, is
// known (its net efficiency's standard error below max_std) and healthy, and both report the
// group's verdict. Thrusters 5 and 6 are known healthy on their own.
TEST(ThrusterDiagnosis, ThrustersWithCollinearColumnsAreUnknownAloneAndKnownAsAGroup) {
  const sim::Scenario scenario = scenario_named("a_qpso_mpc_hybrid");
  const DiagnosisParams params;
  ThrusterDiagnoser diagnoser;
  diagnoser.configure(params, scenario.detector_vehicle(), scenario.thrusters.effectiveness, scenario.control_period);
  ASSERT_EQ(diagnoser.num_groups(), 1);
  EXPECT_EQ(diagnoser.group_members(0), (std::vector<int>{2, 3}));
  sim::ClosedLoop loop;
  loop.configure(scenario);
  const sim::StepRecord& first = loop.step();
  BodySpeed before = first.speed_through_water;
  ThrusterVector thrust = first.thrust;
  double largest_difference = 0.0, largest_thrust = 0.0;
  for (int k = 0; k < 450; ++k) {  // to 45 s, before the fault
    const sim::StepRecord& record = loop.step();
    DiagnosisInput input;
    input.speed_before = before;
    input.speed_after = record.speed_through_water;
    input.thrust = thrust;
    ASSERT_TRUE(diagnoser.step(input));
    EXPECT_NE(diagnoser.thruster(2).verdict, ThrusterVerdict::faulty);
    EXPECT_NE(diagnoser.thruster(3).verdict, ThrusterVerdict::faulty);
    largest_difference = std::max(largest_difference, std::abs(thrust(2) - thrust(3)));
    largest_thrust = std::max(largest_thrust, std::abs(thrust(2)));
    before = record.speed_through_water;
    thrust = record.thrust;
  }
  ASSERT_LT(largest_difference, 1e-9) << "thrusters 3 and 4 were told different thrusts";
  ASSERT_GT(largest_thrust, 0.1) << "thrusters 3 and 4 were never told to push";
  const GroupDiagnosis& pair = diagnoser.group(0);
  std::printf("vertical pair: net e %.3f +- %.3f %s; alone +- %.3f and %.3f\n", pair.efficiency, pair.std,
              to_string(pair.verdict), diagnoser.thruster(2).std, diagnoser.thruster(3).std);
  EXPECT_TRUE(pair.active);
  EXPECT_LT(pair.std, params.max_std);
  EXPECT_EQ(pair.verdict, ThrusterVerdict::healthy);
  for (int i : {2, 3}) {
    EXPECT_GT(diagnoser.thruster(i).std, params.max_std);
    EXPECT_EQ(diagnoser.thruster(i).verdict, ThrusterVerdict::healthy);
    EXPECT_TRUE(diagnoser.thruster(i).group_diagnosis);
    EXPECT_EQ(diagnoser.thruster(i).group, 0);
  }
  for (int i : {4, 5}) {
    EXPECT_EQ(diagnoser.thruster(i).verdict, ThrusterVerdict::healthy);
    EXPECT_LT(diagnoser.thruster(i).std, params.max_std);
    EXPECT_FALSE(diagnoser.thruster(i).group_diagnosis);
    EXPECT_EQ(diagnoser.thruster(i).group, -1);
  }
}

// The groups (header "Collinear groups"): parallel and antiparallel columns, joined transitively,
// within kCollinearTolerance (1 - |cos| <= 1e-6: ~1.4e-3 rad); a zero column is in none.
TEST(ThrusterDiagnosis, CollinearGroupsAreFoundFromTheColumns) {
  EXPECT_EQ(collinear_groups(scenario_named("a_qpso_mpc_hybrid").thrusters.effectiveness),
            (std::vector<std::vector<int>>{{2, 3}}));
  alloc::EffectivenessMatrix b = alloc::EffectivenessMatrix::Zero(4, 7);
  b.col(0) << 1, 0, 0, 0;
  b.col(1) << 0, 1, 0, 2;
  b.col(2) << -3, 0, 0, 0;              // antiparallel to 0
  b.col(3) << 0, 2, 0, 4 + 1e-4;        // 1 - cos ~ 1e-10: with 1
  b.col(4) << 0, 1, 0, 2.01;            // 1 - cos ~ 4e-6: not
  b.col(5) << 2 + 1e-9, 0, 0, 1e-4;     // 1 - cos ~ 1e-9: with 0 and 2
  // column 6 stays zero
  EXPECT_EQ(collinear_groups(b), (std::vector<std::vector<int>>{{0, 2, 5}, {1, 3}}));
  EXPECT_EQ(collinear_groups(b, 1e-2), (std::vector<std::vector<int>>{{0, 2, 5}, {1, 3, 4}}));
}

// A silent loss of one vertical thruster (3 at efficiency 0 from 50 s, scenario a): the pair,
// told alike, delivers half of what it did; the detector cannot tell which one was lost, but it
// diagnoses the group at its net efficiency 0.5 and reports it for both members (group_diagnosis),
// within 0.05, within 5 s (2.1 s measured, reported 0.506); no other thruster is diagnosed. Then both lost half (3 and 4 at 0.5):
// the same net efficiency, diagnosed alike.
TEST(ThrusterDiagnosis, ASilentLossInTheVerticalPairIsDiagnosedAsThePairsNetEfficiency) {
  for (const std::vector<double>& efficiency : {std::vector<double>{1, 1, 0.0, 1, 1, 1}, std::vector<double>{1, 1, 0.5, 0.5, 1, 1}}) {
    sim::Scenario scenario = scenario_named("a_qpso_mpc_hybrid");
    scenario.faults = {sim::FaultEvent{50.0, efficiency, false}};
    const DiagnosedRun run = diagnose(scenario);
    std::printf("efficiency %.1f %.1f:\n%s", efficiency[2], efficiency[3], describe(run).c_str());
    for (std::size_t i : {2u, 3u}) {
      EXPECT_GE(run.first_faulty[i], 50.0) << describe(run);
      EXPECT_LE(run.first_faulty[i], 55.0) << describe(run);
      EXPECT_EQ(run.verdict_end[i], ThrusterVerdict::faulty) << describe(run);
      EXPECT_TRUE(run.group_diagnosis_end[i]) << describe(run);
      EXPECT_NEAR(run.reported_min[i], 0.5, 0.05) << describe(run);
      EXPECT_NEAR(run.reported_max[i], 0.5, 0.05) << describe(run);
    }
    EXPECT_EQ(run.first_faulty[2], run.first_faulty[3]);
    for (std::size_t i : {0u, 1u, 4u, 5u}) EXPECT_EQ(run.first_faulty[i], -1.0) << describe(run);
  }
}

// Non-finite and wrongly sized input is skipped and counted; the estimate does not move.
TEST(ThrusterDiagnosis, BadInputIsSkippedAndChangesNothing) {
  const sim::Scenario scenario = scenario_named("a_qpso_mpc_hybrid");
  ThrusterDiagnoser diagnoser;
  diagnoser.configure({}, scenario.detector_vehicle(), scenario.thrusters.effectiveness, scenario.control_period);
  DiagnosisInput input;
  input.thrust = ThrusterVector::Zero(6);
  input.speed_after(0) = std::nan("");
  EXPECT_FALSE(diagnoser.step(input));
  input.speed_after(0) = 0.0;
  input.thrust = ThrusterVector::Zero(5);
  EXPECT_FALSE(diagnoser.step(input));
  input.thrust = ThrusterVector::Constant(6, std::numeric_limits<double>::infinity());
  EXPECT_FALSE(diagnoser.step(input));
  EXPECT_EQ(diagnoser.skipped(), 3u);
  EXPECT_EQ(diagnoser.steps(), 0u);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(diagnoser.thruster(i).efficiency, 1.0);
}

// The algorithm contract: step never allocates, and two diagnosers fed the same data agree bit
// for bit. 60 s of scenario (a): through its fault at 50 s, so the renewal of a suspected
// thruster, the diagnosis and the prior that follows it are in the allocation-free part too.
TEST(ThrusterDiagnosis, StepNeverAllocatesAndIsDeterministic) {
  const sim::Scenario scenario = scenario_named("a_qpso_mpc_hybrid");
  ThrusterDiagnoser a, b;
  a.configure({}, scenario.detector_vehicle(), scenario.thrusters.effectiveness, scenario.control_period);
  b.configure({}, scenario.detector_vehicle(), scenario.thrusters.effectiveness, scenario.control_period);
  sim::ClosedLoop loop;
  loop.configure(scenario);
  std::vector<DiagnosisInput> inputs;
  const sim::StepRecord& first = loop.step();
  BodySpeed before = first.speed_through_water;
  ThrusterVector thrust = first.thrust;  // told over the period from `before`
  for (int k = 0; k < 600; ++k) {
    const sim::StepRecord& record = loop.step();
    DiagnosisInput input;
    input.speed_before = before;
    input.speed_after = record.speed_through_water;
    input.thrust = thrust;
    inputs.push_back(input);
    before = record.speed_through_water;
    thrust = record.thrust;
  }
  std::size_t allocations = 0;
  {
    test::AllocationScope scope;
    for (const DiagnosisInput& input : inputs) a.step(input);
    allocations = scope.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_GT(a.renewals(), 0u);
  EXPECT_EQ(a.thruster(0).verdict, ThrusterVerdict::faulty);
  for (const DiagnosisInput& input : inputs) b.step(input);
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(a.thruster(i).efficiency, b.thruster(i).efficiency);
    EXPECT_EQ(a.thruster(i).std, b.thruster(i).std);
  }
  EXPECT_EQ(a.bias(), b.bias());
}

// Parameters outside their ranges are refused at configure, naming the parameter; the alarm
// threshold follows the stated false-alarm rate (header: a = 0.01/h, N_eff T = 10 s, 6 thrusters).
TEST(ThrusterDiagnosis, ParametersAreCheckedAndTheThresholdFollowsTheFalseAlarmRate) {
  const sim::Scenario scenario = scenario_named("a_qpso_mpc_hybrid");
  ThrusterDiagnoser diagnoser;
  DiagnosisParams bad;
  bad.forgetting = 1.0;
  try {
    diagnoser.configure(bad, scenario.detector_vehicle(), scenario.thrusters.effectiveness, scenario.control_period);
    FAIL() << "forgetting 1 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("forgetting"), std::string::npos) << e.what();
  }
  diagnoser.configure({}, scenario.detector_vehicle(), scenario.thrusters.effectiveness, scenario.control_period);
  // alpha = 0.01 / (360 * 6) = 4.63e-6: z = 4.43.
  EXPECT_NEAR(diagnoser.z_alarm(), 4.43, 0.01);
}

}  // namespace hov::fdi

namespace hov::fdi {

// The closed loop with the paper's fault silent: the detector in the loop (its diagnosis handled by
// the allocator) against no detector (the adaptive controller alone) and against the fault told
// (the oracle, scenario a). The detector must close most of the gap in the RMS position error after
// the fault, find the right thrusters, and report their efficiency within 0.05 at the end. The
// controllers on the exact model, as issue 17 measured it (with the default model error of issue
// 20, seed 1's diagnosis came 3.1 s after the fault).
TEST(ThrusterDiagnosis, InTheLoopTheDetectorClosesMostOfTheGapToTheToldFault) {
  auto run = [](const std::string& name) {
    sim::Scenario scenario = scenario_named(name);
    scenario.model_error = vehicle::ModelError::exact_model();
    sim::ClosedLoop loop;
    loop.configure(scenario);
    sim::MetricsAccumulator metrics(scenario);
    while (!loop.done()) metrics.add(loop.step());
    return metrics.finish();
  };
  const sim::Metrics detected = run("k_silent_fault_detected");
  const sim::Metrics undetected = run("k_silent_fault_undetected");
  const sim::Metrics told = run("a_qpso_mpc_hybrid");
  std::printf("RMS position error after the fault: detector %.4f m, none %.4f m, told %.4f m; diagnosed after %.1f s\n",
              detected.after_fault.rms_position, undetected.after_fault.rms_position, told.after_fault.rms_position,
              detected.events.at(0).diagnosis_delay);
  ASSERT_TRUE(detected.diagnosis);
  EXPECT_FALSE(undetected.diagnosis);
  EXPECT_GE(detected.events.at(0).diagnosis_delay, 0.0);
  EXPECT_LE(detected.events.at(0).diagnosis_delay, 3.0);
  EXPECT_TRUE(detected.diagnosis_isolated);
  EXPECT_LE(detected.diagnosis_efficiency_error, 0.05);
  EXPECT_EQ(detected.false_diagnoses, 0);
  const double gap = undetected.after_fault.rms_position - told.after_fault.rms_position;
  const double closed = undetected.after_fault.rms_position - detected.after_fault.rms_position;
  EXPECT_GT(gap, 0.0);
  EXPECT_GE(closed, 0.5 * gap) << "closed " << closed << " of " << gap << " m";
}

}  // namespace hov::fdi

namespace hov::fdi {

// The scenario's diagnosis section: each number checked against its range with the file, key and
// line; an unknown key is an error too (the scenario finishes the section).
TEST(ThrusterDiagnosis, TheScenarioSectionIsCheckedWithFileKeyAndLine) {
  try {
    (void)DiagnosisParams::from_yaml(ConfigNode::load_string("enabled: true\nforgetting: 2\n", "scenario.yaml"));
    FAIL() << "forgetting 2 accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("scenario.yaml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("forgetting (line 2)"), std::string::npos) << e.what();
  }
  const DiagnosisParams p = DiagnosisParams::from_yaml(ConfigNode::load_string("min_loss: 0.2\nresidual_std: [1, 2, 3, 4]\n", "s.yaml"));
  EXPECT_EQ(p.min_loss, 0.2);
  EXPECT_EQ(p.residual_std, Vec4(1, 2, 3, 4));
  EXPECT_EQ(p.forgetting, DiagnosisParams{}.forgetting);
  sim::Scenario scenario = scenario_named("k_silent_fault_detected");
  EXPECT_TRUE(scenario.diagnosis_enabled);
  EXPECT_FALSE(scenario_named("a_qpso_mpc_hybrid").diagnosis_enabled);
}

}  // namespace hov::fdi

namespace hov::fdi {

// A stuck thruster (the fault tool's `stuck`) gives a constant force whatever it is told. Open
// loop, every thruster told a sinusoid of its own frequency (so that each is excited and none is
// collinear with another), thruster 3 stuck at +0.3 from 20 s: within 10 s it is diagnosed failed (e -> 0, the
// allocator gives a stuck thruster weight 0 too) and the part of the bias along its column says
// the force it is stuck at; no other thruster is diagnosed.
TEST(ThrusterDiagnosis, AStuckThrusterIsDiagnosedFailedWithItsStuckForce) {
  OpenLoop open(scenario_named("a_qpso_mpc_hybrid"));
  const int n = open.n;
  const ThrusterDiagnoser& diagnoser = open.diagnoser;
  constexpr int kStuck = 2;
  constexpr double kStuckAt = 0.3;
  double first_faulty = -1.0;
  for (int k = 0; k < 600; ++k) {
    const double t = k * open.dt;
    const ThrusterVector told = open.sinusoids(t);
    ThrusterVector applied = told;
    if (t >= 20.0) applied(kStuck) = kStuckAt;
    ASSERT_TRUE(open.step(told, applied));
    for (int i = 0; i < n; ++i) {
      const ThrusterVerdict v = diagnoser.thruster(i).verdict;
      if (i != kStuck) {
        ASSERT_NE(v, ThrusterVerdict::faulty) << "thruster " << i + 1 << " at " << t << " s";
      } else if (v == ThrusterVerdict::faulty && first_faulty < 0.0) {
        first_faulty = t + open.dt;
      }
    }
  }
  std::printf("stuck at 20 s: diagnosed at %.1f s, e %.3f, stuck force %.3f\n", first_faulty,
              diagnoser.thruster(kStuck).efficiency, diagnoser.thruster(kStuck).stuck_force);
  EXPECT_GE(first_faulty, 20.0);
  EXPECT_LE(first_faulty, 30.0);  // 28.5 s (25.7 s before the renewal of a suspected thruster; a stuck force first reads as bias)
  EXPECT_EQ(diagnoser.thruster(kStuck).verdict, ThrusterVerdict::faulty);
  EXPECT_LT(diagnoser.thruster(kStuck).reported, 0.1);
  EXPECT_NEAR(diagnoser.thruster(kStuck).stuck_force, kStuckAt, 0.05);
}

}  // namespace hov::fdi

namespace hov::fdi {

// resume() (a restarted detector resuming the diagnosis it published): the thruster is faulty at
// once with the efficiency given, clamped to [0, 1]; a thruster out of range or a non-finite
// efficiency is ignored; nothing throws.
TEST(ThrusterDiagnosis, ResumeStartsFaultyAtTheGivenEfficiencyAndIgnoresBadArguments) {
  const sim::Scenario scenario = scenario_named("a_qpso_mpc_hybrid");
  ThrusterDiagnoser diagnoser;
  diagnoser.configure({}, scenario.detector_vehicle(), scenario.thrusters.effectiveness, scenario.control_period);
  EXPECT_NO_THROW(diagnoser.resume(-1, 0.5));
  EXPECT_NO_THROW(diagnoser.resume(6, 0.5));
  EXPECT_NO_THROW(diagnoser.resume(1, std::nan("")));
  for (int i = 0; i < 6; ++i) EXPECT_NE(diagnoser.thruster(i).verdict, ThrusterVerdict::faulty) << i;
  diagnoser.resume(0, 0.6);
  diagnoser.resume(2, 1.7);
  diagnoser.resume(3, -0.3);
  EXPECT_EQ(diagnoser.thruster(0).verdict, ThrusterVerdict::faulty);
  EXPECT_EQ(diagnoser.thruster(0).reported, 0.6);
  EXPECT_EQ(diagnoser.thruster(0).efficiency, 0.6);
  EXPECT_EQ(diagnoser.thruster(2).reported, 1.0);
  EXPECT_EQ(diagnoser.thruster(3).reported, 0.0);
  // reset() forgets it: back to the prior of configure().
  diagnoser.reset();
  EXPECT_NE(diagnoser.thruster(0).verdict, ThrusterVerdict::faulty);
  EXPECT_EQ(diagnoser.thruster(0).reported, 1.0);
}

// A restarted detector resumes thrusters 1 and 2 as faulty at 0.6 (what it had published). While
// the true fault persists (the paper's fault from t = 0, silent), they stay faulty all run, the
// report within 0.05 of 0.6; where the thrusters are in fact healthy, they are found healthy again
// once excited, no sooner than confirm_time, and stay healthy. Exact MPC (fast; the detector sees
// only motion and thrust).
TEST(ThrusterDiagnosis, AResumedDiagnosisStandsWhileTheFaultPersistsAndIsWithdrawnWhenHealthy) {
  const DiagnosisParams params;
  const auto [faulty, recovered] = resumed_runs({0.6, 0.6, 1, 1, 1, 1}, {{0, 0.6}, {1, 0.6}}, params);
  for (std::size_t i : {0u, 1u}) {
    EXPECT_EQ(faulty.steps_not_faulty[i], 0) << describe(faulty);
    EXPECT_GE(faulty.reported_min[i], 0.55) << describe(faulty);
    EXPECT_LE(faulty.reported_max[i], 0.65) << describe(faulty);
    EXPECT_NEAR(faulty.efficiency_end[i], 0.6, 0.05) << describe(faulty);
  }
  for (std::size_t i = 2; i < faulty.first_faulty.size(); ++i) EXPECT_EQ(faulty.first_faulty[i], -1.0) << describe(faulty);
  std::printf("resumed at 0.6: healthy again at %.1f s (thruster 1) and %.1f s (thruster 2)\n",
              recovered.first_healthy[0], recovered.first_healthy[1]);
  expect_withdrawn(recovered, {0u, 1u}, params);
}

}  // namespace hov::fdi

namespace hov::fdi {

// A restarted detector resumes the vertical pair's group diagnosis (both members at 0.5, what it
// published). While the pair's loss persists (thruster 3 failed from the start: net 0.5) both stay
// faulty; where the pair is in fact healthy, the members, faulty on their own but unknown on their
// own, are found healthy on the group's evidence, no sooner than confirm_time. Exact MPC (fast).
TEST(ThrusterDiagnosis, AResumedGroupDiagnosisStandsWhileThePairsLossPersistsAndIsWithdrawnWhenHealthy) {
  const DiagnosisParams params;
  const auto [faulty, recovered] = resumed_runs({1, 1, 0.0, 1, 1, 1}, {{2, 0.5}, {3, 0.5}}, params);
  for (std::size_t i : {2u, 3u}) {
    EXPECT_EQ(faulty.steps_not_faulty[i], 0) << describe(faulty);
    EXPECT_NEAR(faulty.reported_min[i], 0.5, 0.05) << describe(faulty);
    EXPECT_NEAR(faulty.reported_max[i], 0.5, 0.05) << describe(faulty);
  }
  std::printf("resumed pair at 0.5: healthy again at %.1f s and %.1f s\n", recovered.first_healthy[2],
              recovered.first_healthy[3]);
  expect_withdrawn(recovered, {2u, 3u}, params);
  for (std::size_t i : {0u, 1u, 4u, 5u}) EXPECT_EQ(recovered.first_faulty[i], -1.0) << describe(recovered);
}

}  // namespace hov::fdi

namespace hov::fdi {

// A failed thruster the allocator stops using is no longer excited: what the motion says of it
// fades with the memory. Its diagnosis stands: open loop, every thruster told a sinusoid of its
// own frequency, thruster 1 failed (efficiency 0) at 20 s, and from 35 s on told nothing (what an
// allocator that handles the diagnosis does). It stays faulty to 200 s with its report, and its
// estimate stays at the report (the prior follows the diagnosis) instead of drifting back to 1,
// while its standard error grows past max_std (no evidence left: "unknown" but not withdrawn).
TEST(ThrusterDiagnosis, AFailedThrusterNoLongerUsedKeepsItsDiagnosis) {
  const DiagnosisParams params;
  OpenLoop open(scenario_named("a_qpso_mpc_hybrid"), params);
  const int n = open.n;
  const ThrusterDiagnoser& diagnoser = open.diagnoser;
  ThrusterVector efficiency = ThrusterVector::Ones(n);
  double reported_at_35 = -1.0, first_faulty = -1.0;
  bool withdrawn = false;
  for (int k = 0; k < 2000; ++k) {
    const double t = k * open.dt;
    if (t >= 20.0 - 1e-9) efficiency(0) = 0.0;
    open.simulator.set_efficiency(efficiency);
    ThrusterVector told = open.sinusoids(t);
    if (t >= 35.0 - 1e-9) told(0) = 0.0;
    ASSERT_TRUE(open.step(told, told));
    const ThrusterDiagnosis& d = diagnoser.thruster(0);
    if (d.verdict == ThrusterVerdict::faulty && first_faulty < 0.0) first_faulty = t + open.dt;
    if (std::abs(t - 35.0) < 1e-9) reported_at_35 = d.reported;
    if (first_faulty >= 0.0 && d.verdict != ThrusterVerdict::faulty) withdrawn = true;
    if (t > 35.0) {
      ASSERT_EQ(d.reported, reported_at_35) << "re-reported at " << t << " s";
    }
  }
  const ThrusterDiagnosis& d = diagnoser.thruster(0);
  std::printf("failed at 20 s: faulty at %.1f s, reported %.3f; at 200 s: e %.3f +- %.3f %s\n", first_faulty,
              d.reported, d.efficiency, d.std, to_string(d.verdict));
  EXPECT_GE(first_faulty, 20.0);
  EXPECT_LE(first_faulty, 25.0);
  EXPECT_FALSE(withdrawn);
  EXPECT_LT(reported_at_35, 0.05);
  EXPECT_EQ(d.verdict, ThrusterVerdict::faulty);
  EXPECT_NEAR(d.efficiency, d.reported, 0.02);  // not drifted back toward 1
  EXPECT_GT(d.std, params.max_std);             // nothing left to tell from
  for (int i = 1; i < n; ++i) EXPECT_NE(diagnoser.thruster(i).verdict, ThrusterVerdict::faulty) << i;
}

}  // namespace hov::fdi
