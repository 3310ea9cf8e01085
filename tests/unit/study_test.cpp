// The study library (common/study): statistics against hand-computed values, a paired comparison
// with a known difference, study files and their errors, and a batch interrupted and resumed that
// aggregates exactly as an uninterrupted one.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "study/batch.hpp"
#include "study/claims.hpp"
#include "study/series.hpp"
#include "study/statistics.hpp"

namespace hov::study {
namespace {

namespace fs = std::filesystem;

TEST(Statistics, SummaryOfOneToFiveIsTheHandComputedOne) {
  const std::vector<double> values{3, 1, 5, 2, 4};
  const Summary s = summarise(values);
  EXPECT_EQ(s.n, 5);
  EXPECT_DOUBLE_EQ(s.mean, 3.0);
  EXPECT_NEAR(s.stddev, std::sqrt(2.5), 1e-15);  // sum of squares 10 over n - 1 = 4
  // t_{0.975, 4} = 2.7764451051977987 (tables: 2.776); half width t s / sqrt(5) = 1.96324316...
  EXPECT_NEAR(student_t_quantile(0.975, 4), 2.7764451051977987, 1e-12);
  EXPECT_NEAR(s.ci95_low, 3.0 - 1.9632431614775607, 1e-12);
  EXPECT_NEAR(s.ci95_high, 3.0 + 1.9632431614775607, 1e-12);
  EXPECT_DOUBLE_EQ(s.min, 1.0);
  EXPECT_DOUBLE_EQ(s.max, 5.0);
  EXPECT_TRUE(s.interval_defined);
}

TEST(Statistics, MedianAndP95AreNearestRank) {
  // Nearest rank (core/latency_stats.hpp): rank ceil(p / 100 n), always one of the values.
  const Summary five = summarise(std::vector<double>{3, 1, 5, 2, 4});
  EXPECT_DOUBLE_EQ(five.median, 3.0);  // rank 3 of 5
  EXPECT_DOUBLE_EQ(five.p95, 5.0);     // rank ceil(4.75) = 5
  const Summary four = summarise(std::vector<double>{4, 1, 3, 2});
  EXPECT_DOUBLE_EQ(four.median, 2.0);  // rank 2 of 4: the lower middle value, not 2.5
  std::vector<double> thirty;
  for (int i = 30; i >= 1; --i) thirty.push_back(i);
  const Summary s30 = summarise(thirty);
  EXPECT_DOUBLE_EQ(s30.median, 15.0);  // rank 15
  EXPECT_DOUBLE_EQ(s30.p95, 29.0);     // rank ceil(28.5) = 29
  EXPECT_DOUBLE_EQ(summarise(std::vector<double>{0.25}).p95, 0.25);
}

TEST(Statistics, TQuantilesMatchTheTables) {
  EXPECT_NEAR(student_t_quantile(0.975, 1), 12.706204736174707, 1e-9);
  EXPECT_NEAR(student_t_quantile(0.975, 29), 2.045229642132703, 1e-12);
  EXPECT_NEAR(student_t_quantile(0.975, 100000), 1.959963984540054, 1e-4);  // the normal's 1.96
  EXPECT_THROW(student_t_quantile(1.0, 3), std::invalid_argument);
  EXPECT_THROW(student_t_quantile(0.5, 0), std::invalid_argument);
}

TEST(Statistics, OneValueHasNoIntervalAndNoneIsEmpty) {
  const std::vector<double> one{0.25};
  const Summary s = summarise(one);
  EXPECT_EQ(s.n, 1);
  EXPECT_DOUBLE_EQ(s.mean, 0.25);
  EXPECT_DOUBLE_EQ(s.stddev, 0.0);
  EXPECT_FALSE(s.interval_defined);
  EXPECT_DOUBLE_EQ(s.ci95_low, 0.25);
  EXPECT_EQ(summarise({}).n, 0);
}

TEST(Statistics, PairedComparisonFindsAKnownDifferenceThatUnpairedNoiseWouldHide) {
  // a_i: a large seed-to-seed spread (sd 1); b_i = a_i + 0.1 + small noise (sd 0.01). The
  // difference (0.1) is a tenth of the spread: unpaired intervals overlap, the paired one does not.
  std::mt19937_64 generator(42);
  std::normal_distribution<double> spread(0.0, 1.0), noise(0.0, 0.01);
  std::vector<double> a, b;
  for (int i = 0; i < 30; ++i) {
    a.push_back(5.0 + spread(generator));
    b.push_back(a.back() + 0.1 + noise(generator));
  }
  const PairedComparison c = compare_paired(a, b, /*lower_is_better=*/true);
  EXPECT_EQ(c.n, 30);
  EXPECT_NEAR(c.mean_difference, 0.1, 0.01);
  EXPECT_LT(c.ci95_low, 0.1);
  EXPECT_GT(c.ci95_high, 0.1);
  EXPECT_GT(c.ci95_low, 0.0);
  EXPECT_TRUE(c.significant());
  EXPECT_TRUE(c.a_better(true));
  EXPECT_FALSE(c.a_better(false));
  EXPECT_EQ(c.wins_a, 30);
  EXPECT_EQ(c.wins_b, 0);
  const Summary sa = summarise(a), sb = summarise(b);
  EXPECT_GT(sa.ci95_high, sb.ci95_low);  // unpaired: the intervals overlap
  // No difference: not significant, a is not better.
  const PairedComparison same = compare_paired(a, a, true);
  EXPECT_EQ(same.ties, 30);
  EXPECT_FALSE(same.significant());
  EXPECT_FALSE(same.a_better(true));
  EXPECT_THROW(compare_paired(a, std::vector<double>(3, 0.0), true), std::invalid_argument);
}

/// A small study in a temporary folder: scenario (a) and (f) shortened to 8 s, a fault at 3 s, a
/// small swarm, 4 seeds.
class StudyFolder : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("hov_study_test_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path write_study(const std::string& extra = "") {
    const std::string scenarios = std::string(HOV_SOURCE_DIR) + "/deploy/scenarios/";
    const fs::path file = dir_ / "study.yaml";
    std::ofstream out(file);
    out << "name: small\nseeds: 4\nruns:\n"
        << "  - label: a\n    scenario: " << scenarios << "a_qpso_mpc_hybrid.yaml\n"
        << "    set: {duration: 8, kinematics.qpso: {population: 8, iterations: 6},"
           " faults: [{time: 3, efficiency: [0.6, 0.6, 1, 1, 1, 1]}], metrics.settle_windows: [[5, 8]]}\n"
        << "  - label: f\n    scenario: " << scenarios << "f_qp_mpc_exact.yaml\n"
        << "    set: {duration: 8, faults: [{time: 3, efficiency: [0.6, 0.6, 1, 1, 1, 1]}],"
           " metrics.settle_windows: [[5, 8]], dynamics.model_error: exact}\n"
        << "comparisons:\n  - {a: f, b: a, metric: after_fault.rms_position}\n"
        << extra;
    return file;
  }

  fs::path dir_;
};

TEST_F(StudyFolder, APlanRunsSeedsOnlyWhereRandomnessEnters) {
  const Study study = Study::load(write_study());
  ASSERT_EQ(study.runs.size(), 2u);
  const std::vector<Job> jobs = plan(study);
  int a = 0, f = 0;
  for (const Job& job : jobs) (job.spec->label == "a" ? a : f)++;
  EXPECT_EQ(a, 4);  // QPSO: seeds 1..4
  EXPECT_EQ(f, 1);  // exact MPC, pseudo-inverse allocator, constant current, exact model: once
  const sim::Scenario scenario = study.runs[0].load(3);
  EXPECT_DOUBLE_EQ(scenario.duration, 8.0);
  EXPECT_EQ(scenario.kinematics.qpso.population, 8);
  EXPECT_EQ(scenario.seed, 3u);
  ASSERT_EQ(scenario.faults.size(), 1u);
  EXPECT_DOUBLE_EQ(scenario.faults[0].time, 3.0);
  EXPECT_NE(fingerprint(study.runs[0], 1), fingerprint(study.runs[0], 2));
  EXPECT_EQ(fingerprint(study.runs[0], 1), fingerprint(study.runs[0], 1));
}

TEST_F(StudyFolder, BadStudyFilesNameTheFileAndKey) {
  auto error_of = [&](const std::string& text) {
    const fs::path file = dir_ / "bad.yaml";
    std::ofstream(file) << text;
    try {
      (void)Study::load(file);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string a = std::string(HOV_SOURCE_DIR) + "/deploy/scenarios/a_qpso_mpc_hybrid.yaml";
  std::string e = error_of("runs:\n  - {label: a, scenario: " + a + ", set: {kinematics.type: magic}}\n");
  EXPECT_NE(e.find("run a"), std::string::npos) << e;
  EXPECT_NE(e.find("kinematics.type"), std::string::npos) << e;
  e = error_of("runs:\n  - {label: a, scenario: " + a + ", set: {duration.x: 3}}\n");
  EXPECT_NE(e.find("duration"), std::string::npos) << e;
  e = error_of("runs:\n  - {label: a, scenario: " + a + "}\n  - {label: a, scenario: " + a + "}\n");
  EXPECT_NE(e.find("used twice"), std::string::npos) << e;
  e = error_of("runs:\n  - {label: a, scenario: " + a + "}\ncomparisons:\n  - {a: a, b: z, metric: m}\n");
  EXPECT_NE(e.find("comparisons[0].b"), std::string::npos) << e;
  EXPECT_NE(e.find("no run is labelled 'z'"), std::string::npos) << e;
  e = error_of("runs:\n  - {label: 'a b', scenario: " + a + "}\n");
  EXPECT_NE(e.find("runs[0].label"), std::string::npos) << e;
  e = error_of("runs:\n  - {label: a, scenario: nope.yaml}\n");
  EXPECT_NE(e.find("nope.yaml"), std::string::npos) << e;
  e = error_of("runs:\n  - {label: a, scenario: " + a + ", seeds: 0}\n");
  EXPECT_NE(e.find("runs[0].seeds"), std::string::npos) << e;
  e = error_of("runs:\n  - {label: a, scenario: " + a + ", vary: {vehicle.thrust_disturbance: [0.05, 0.1]}}\n");
  EXPECT_EQ(e, "no error");
}

TEST_F(StudyFolder, VaryExpandsOneRunPerValue) {
  const std::string a = std::string(HOV_SOURCE_DIR) + "/deploy/scenarios/a_qpso_mpc_hybrid.yaml";
  const fs::path file = dir_ / "vary.yaml";
  std::ofstream(file) << "runs:\n  - {label: h, scenario: " << a << ", vary: {vehicle.thrust_disturbance: [0.05, 0.2]}}\n";
  const Study study = Study::load(file);
  ASSERT_EQ(study.runs.size(), 2u);
  EXPECT_EQ(study.runs[0].label, "h_0.05");
  EXPECT_EQ(study.runs[1].label, "h_0.2");
  EXPECT_DOUBLE_EQ(study.runs[1].load(1).simulator.thrust_disturbance, 0.2);
}

TEST_F(StudyFolder, AnInterruptedBatchResumesToTheSameAggregate) {
  const Study study = Study::load(write_study());
  BatchOptions whole;
  whole.out = dir_ / "whole";
  whole.jobs = 2;
  const BatchResult uninterrupted = run_batch(study, whole);
  ASSERT_EQ(uninterrupted.total, 5);
  ASSERT_EQ(uninterrupted.ran, 5);
  ASSERT_EQ(uninterrupted.failed, 0);

  // Stop after 2 runs, tear the last line as a killed writer would, then resume.
  std::atomic<bool> stop{false};
  BatchOptions first = whole;
  first.out = dir_ / "resumed";
  first.jobs = 1;
  first.stop = &stop;
  first.on_run_done = [&](int done, int, const RunRecord&, double) {
    if (done >= 2) stop = true;
  };
  const BatchResult part = run_batch(study, first);
  EXPECT_TRUE(part.interrupted);
  EXPECT_EQ(part.ran, 2);
  {
    std::ofstream torn(first.out / "runs.jsonl", std::ios::app);
    torn << R"({"label": "a", "seed": 4, "finge)";
  }
  BatchOptions again = whole;
  again.out = first.out;
  const BatchResult resumed = run_batch(study, again);
  EXPECT_EQ(resumed.torn, 1);
  EXPECT_EQ(resumed.resumed, 2);
  EXPECT_EQ(resumed.ran, 3);
  EXPECT_FALSE(resumed.interrupted);
  int torn = -1;
  EXPECT_EQ(read_records(first.out / "runs.jsonl", &torn).size(), 5u);  // the torn line is gone
  EXPECT_EQ(torn, 0);

  const Aggregate x = aggregate(study, uninterrupted.records), y = aggregate(study, resumed.records);
  ASSERT_EQ(x.rows.size(), y.rows.size());
  int compared = 0;
  for (std::size_t r = 0; r < x.rows.size(); ++r) {
    ASSERT_EQ(x.rows[r].metrics.size(), y.rows[r].metrics.size());
    for (std::size_t m = 0; m < x.rows[r].metrics.size(); ++m) {
      const auto& [named, sx] = x.rows[r].metrics[m];
      const Summary& sy = y.rows[r].metrics[m].second;
      if (!named.deterministic) continue;  // wall-clock solve times
      EXPECT_EQ(sx.n, sy.n) << named.name;
      EXPECT_EQ(sx.mean, sy.mean) << x.rows[r].label << " " << named.name;  // bit-equal
      EXPECT_EQ(sx.stddev, sy.stddev) << named.name;
      EXPECT_EQ(sx.min, sy.min) << named.name;
      ++compared;
    }
  }
  EXPECT_GT(compared, 40);
  ASSERT_EQ(x.comparisons.size(), 1u);
  EXPECT_EQ(x.comparisons[0].result.n, 4);  // f (one deterministic run) pairs with each seed of a
  EXPECT_EQ(x.comparisons[0].result.mean_difference, y.comparisons[0].result.mean_difference);
  // The series of the first seed only, complete.
  EXPECT_TRUE(fs::exists(whole.out / "series" / "a" / "seed_1.csv"));
  EXPECT_FALSE(fs::exists(whole.out / "series" / "a" / "seed_2.csv"));
  const Series series = read_csv_series(whole.out / "series" / "a" / "seed_1.csv", "a");
  EXPECT_EQ(series.size(), 80u);
  EXPECT_FALSE(series.truncated);
}

TEST_F(StudyFolder, ARecordOfAnOlderVersionIsRunAgainAndTheNewOneWins) {
  const Study study = Study::load(write_study());
  BatchOptions options;
  options.out = dir_ / "out";
  options.series = SeriesMode::kNone;
  (void)run_batch(study, options);
  // Make the first record an older version's: it is run again, once.
  std::vector<RunRecord> records = read_records(options.out / "runs.jsonl");
  ASSERT_EQ(records.size(), 5u);
  records[0].version = kRecordVersion - 1;
  records[0].metrics.clear();
  {
    std::ofstream out(options.out / "runs.jsonl", std::ios::trunc);
    for (const RunRecord& r : records) out << to_json_line(r) << '\n';
  }
  const BatchResult again = run_batch(study, options);
  EXPECT_EQ(again.ran, 1);
  EXPECT_EQ(again.resumed, 4);
  ASSERT_EQ(again.records.size(), 5u);
  for (const RunRecord& r : again.records) EXPECT_FALSE(r.metrics.empty()) << r.label << " " << r.seed;
  const Aggregate x = aggregate(study, again.records);
  EXPECT_EQ(x.find("a")->runs, 4);
  // Read back (what the report does): the run is in the file twice, the newer line counts.
  const std::vector<RunRecord> read = read_records(options.out / "runs.jsonl");
  ASSERT_EQ(read.size(), 5u);
  EXPECT_EQ(read[0].version, kRecordVersion);
  EXPECT_FALSE(read[0].metrics.empty());
}

TEST_F(StudyFolder, ARecordOfAChangedScenarioIsNotResumed) {
  const Study study = Study::load(write_study());
  BatchOptions options;
  options.out = dir_ / "out";
  options.series = SeriesMode::kNone;
  (void)run_batch(study, options);
  // The same labels from another scenario: refused, not mixed.
  Study other = study;
  other.runs[0].overrides.emplace_back("duration", "7");
  EXPECT_THROW(run_batch(other, options), std::runtime_error);
}

TEST_F(StudyFolder, AMalformedRecordIsAnErrorNamingTheFileAndLine) {
  const fs::path file = dir_ / "runs.jsonl";
  RunRecord good;
  good.label = "a";
  good.seed = 1;
  std::ofstream(file) << to_json_line(good) << "\n{\"label\": 3}\n";
  try {
    (void)read_records(file);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("runs.jsonl: line 2: not a run record"), std::string::npos) << e.what();
  }
  std::ofstream(file) << "garbage\n";
  EXPECT_THROW(read_records(file), std::runtime_error);
}

TEST_F(StudyFolder, ASeriesCutShortIsReadToItsLastCompleteRow) {
  const fs::path file = dir_ / "cut.csv";
  std::ofstream(file) << "t,x,y\n0.000,1,2\n0.100,1.5,2.5\n0.200,1.7";
  const Series s = read_csv_series(file, "cut");
  EXPECT_EQ(s.size(), 2u);
  EXPECT_TRUE(s.truncated);
  EXPECT_DOUBLE_EQ((*s.column("x"))[1], 1.5);
  std::ofstream(dir_ / "bad.csv") << "t,x\n0.0,abc\n0.1,2\n";
  try {
    (void)read_csv_series(dir_ / "bad.csv", "bad");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("line 2, column x"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_csv_series(dir_, "dir"), std::runtime_error);
}

// The detector's metrics (issue 17) from a hand-made run: a fault on thruster 1 (to 0.6) at 1 s,
// diagnosed at 0.5 from 2 s, 0.62 from 5 s, 0.57 from 15 s, and thruster 2 falsely diagnosed at
// 0.7 for one step at 16 s. The efficiency error after 10 s is the largest over the steps from
// 11 s on (the false alarm's 0.3), not the 0.1 before; the run has a fault, so no false alarms per
// hour; the same run without the fault has no delay or detection, and 2 false alarms in 20 s
// (thruster 1's diagnosis is one there too).
TEST(DiagnosisMetrics, DelayDetectionErrorAfterTenSecondsAndFalseAlarmsPerHour) {
  sim::Scenario scenario = sim::Scenario::load(std::string(HOV_SOURCE_DIR) + "/deploy/scenarios/k_silent_fault_detected.yaml");
  scenario.duration = 20.0;
  scenario.faults = {sim::FaultEvent{1.0, {0.6, 1, 1, 1, 1, 1}, false}};
  scenario.settle_windows.clear();
  auto run = [](const sim::Scenario& s) {
    sim::MetricsAccumulator metrics(s);
    for (int k = 0; k < 200; ++k) {
      sim::StepRecord r;
      r.time = k * 0.1;
      r.efficiency = ThrusterVector::Ones(6);
      if (!s.faults.empty() && r.time >= 1.0 - 1e-9) r.efficiency(0) = 0.6;
      r.diagnosed = ThrusterVector::Ones(6);
      if (r.time >= 2.0 - 1e-9) r.diagnosed(0) = r.time < 5.0 - 1e-9 ? 0.5 : r.time < 15.0 - 1e-9 ? 0.62 : 0.57;
      if (std::abs(r.time - 16.0) < 1e-9) r.diagnosed(1) = 0.7;
      metrics.add(r);
    }
    return metrics.finish();
  };
  auto value = [](const std::vector<NamedMetric>& named, const std::string& name) {
    for (const NamedMetric& m : named) {
      if (m.name == name) return m.value;
    }
    ADD_FAILURE() << "no metric " << name;
    return std::optional<double>();
  };
  const sim::Metrics with_fault = run(scenario);
  EXPECT_NEAR(with_fault.events.at(0).diagnosis_delay, 1.0, 1e-9);  // first handled at the step of 2.0 s
  EXPECT_NEAR(with_fault.diagnosis_efficiency_error_converged, 0.3, 1e-12);
  EXPECT_EQ(with_fault.false_diagnoses, 1);
  const std::vector<NamedMetric> named = named_metrics(with_fault, scenario);
  EXPECT_EQ(value(named, "events.1.diagnosed"), std::optional<double>(1.0));
  EXPECT_NEAR(*value(named, "events.1.diagnosis_delay"), 1.0, 1e-9);
  EXPECT_NEAR(*value(named, "diagnosis.efficiency_error_after_10s"), 0.3, 1e-12);
  EXPECT_FALSE(value(named, "diagnosis.false_alarms_per_hour").has_value());
  EXPECT_FALSE(metric_lower_is_better("events.1.diagnosed"));
  EXPECT_FALSE(metric_lower_is_better("diagnosis.isolated"));
  EXPECT_TRUE(metric_lower_is_better("events.1.diagnosis_delay"));
  EXPECT_TRUE(metric_lower_is_better("events.2.settle_time"));
  EXPECT_NE(sim::format_metrics(scenario, with_fault).find("efficiency error after 10 s (max)       0.300"),
            std::string::npos)
      << sim::format_metrics(scenario, with_fault);

  sim::Scenario fault_free = scenario;
  fault_free.faults.clear();
  const std::vector<NamedMetric> none = named_metrics(run(fault_free), fault_free);
  for (const NamedMetric& m : none) EXPECT_NE(m.name.rfind("events.", 0), 0u) << m.name;  // no event, no figures
  EXPECT_FALSE(value(none, "diagnosis.efficiency_error_after_10s").has_value());
  EXPECT_NEAR(*value(none, "diagnosis.false_alarms_per_hour"), 360.0, 1e-9);  // 2 in 20 s
}

// The detector's table of a batch: detected N of M, isolation, delay median and p95 over the
// detected runs only, false alarms per hour of the fault-free runs.
TEST(DiagnosisMetrics, TheTableCountsDetectedRunsAndSummarisesTheirDelays) {
  Aggregate aggregate;
  Aggregate::Row fault, free, plain;
  fault.label = "fault";
  free.label = "free";
  plain.label = "no_detector";
  std::vector<double> delays, detected(30, 1.0), isolated(30, 1.0), errors(30, 0.02);
  for (int i = 1; i <= 29; ++i) delays.push_back(i * 0.1);
  detected[4] = 0.0;   // one run never diagnosed: no delay
  isolated[4] = 0.0;
  auto add = [](Aggregate::Row& row, const std::string& name, const std::vector<double>& values) {
    row.metrics.push_back({{name, {}, metric_lower_is_better(name), true}, summarise(values)});
  };
  add(fault, "events.1.diagnosis_delay", delays);
  add(fault, "events.1.diagnosed", detected);
  add(fault, "diagnosis.isolated", isolated);
  add(fault, "diagnosis.efficiency_error_after_10s", errors);
  add(fault, "diagnosis.false_alarms", std::vector<double>(30, 0.0));
  add(free, "diagnosis.isolated", std::vector<double>(30, 1.0));
  add(free, "diagnosis.false_alarms", std::vector<double>(30, 0.0));
  add(free, "diagnosis.false_alarms_per_hour", std::vector<double>(30, 0.0));
  add(plain, "after_fault.rms_position", std::vector<double>(30, 0.4));
  aggregate.rows = {fault, free, plain};
  const std::vector<DiagnosisRow> rows = diagnosis_rows(aggregate);
  ASSERT_EQ(rows.size(), 2u);  // the run without a detector has no row
  EXPECT_EQ(rows[0].runs, 30);
  EXPECT_EQ(rows[0].with_fault, 30);
  EXPECT_EQ(rows[0].detected, 29);
  EXPECT_EQ(rows[0].isolated, 29);
  EXPECT_EQ(rows[0].delay.n, 29);
  EXPECT_DOUBLE_EQ(rows[0].delay.median, 1.5);  // rank 15 of 29
  EXPECT_DOUBLE_EQ(rows[0].delay.p95, 2.8);     // rank ceil(27.55) = 28
  EXPECT_EQ(rows[1].with_fault, 0);
  EXPECT_EQ(rows[1].false_alarms_per_hour.n, 30);
  const std::string table = format_diagnosis_table(rows);
  EXPECT_NE(table.find("29/30"), std::string::npos) << table;
  EXPECT_NE(table.find("1.5 / 2.8"), std::string::npos) << table;
  EXPECT_NE(table.find("97%"), std::string::npos) << table;
  EXPECT_EQ(format_diagnosis_table({}), "");
}

// Issue 20: the adaptive law's figures per parameter, as the batch records and prints them.
TEST(AdaptationMetrics, PerParameterBoundFractionFinalOverTruthAndErrorLeft) {
  const sim::Scenario scenario = sim::Scenario::load(std::string(HOV_SOURCE_DIR) + "/deploy/scenarios/a_qpso_mpc_hybrid.yaml");
  sim::Metrics m;
  m.parameters = {{"m11", 0.25, 10.0, 8.0, 9.5}, {"X_vv", 0.0, 3.44, 3.44, 3.0}};
  m.fraction_any_at_bound = 0.3;
  const std::vector<NamedMetric> named = named_metrics(m, scenario);
  auto value = [&](const std::string& name) -> std::optional<double> {
    for (const auto& metric : named) {
      if (metric.name == name) return metric.value;
    }
    ADD_FAILURE() << "no metric " << name;
    return std::nullopt;
  };
  EXPECT_DOUBLE_EQ(*value("adaptation.any_at_bound"), 0.3);
  EXPECT_DOUBLE_EQ(*value("adaptation.m11.at_bound"), 0.25);
  EXPECT_DOUBLE_EQ(*value("adaptation.m11.final_over_truth"), 0.95);
  EXPECT_DOUBLE_EQ(*value("adaptation.m11.error_left"), 0.25);  // |9.5 - 10| / |8 - 10|
  EXPECT_FALSE(value("adaptation.X_vv.error_left").has_value());  // the nominal was exact
  // A run without the adaptive law (the NMPC, the stack's records) has none of them.
  for (const auto& metric : named_metrics(sim::Metrics{}, scenario)) {
    EXPECT_NE(metric.name.rfind("adaptation.", 0), 0u) << metric.name;
  }
  Aggregate aggregate;
  Aggregate::Row row;
  row.label = "adaptive";
  for (const auto& metric : named) {
    if (metric.value) row.metrics.push_back({metric, summarise(std::vector<double>(30, *metric.value))});
  }
  aggregate.rows = {row};
  const std::string table = format_adaptation_table(aggregate);
  EXPECT_NE(table.find("adaptation adaptive: 30 runs, some estimate on its bound on 30.0 %"), std::string::npos) << table;
  EXPECT_NE(table.find("m11"), std::string::npos) << table;
  EXPECT_NE(table.find("25.0%"), std::string::npos) << table;
  EXPECT_NE(table.find("0.950 (0.950-0.950)"), std::string::npos) << table;
  EXPECT_EQ(format_adaptation_table(Aggregate{}), "");
}

TEST(Claims, EachTestDecidesOnTheAggregate) {
  Aggregate aggregate;
  Aggregate::Row a, c;
  a.label = "a";
  c.label = "c";
  a.metrics.push_back({{"max_thrust", {}, true, true}, summarise(std::vector<double>{0.9, 1.0})});
  a.metrics.push_back({{"err", {}, true, true}, summarise(std::vector<double>{0.1, 0.1})});
  c.metrics.push_back({{"err", {}, true, true}, summarise(std::vector<double>{0.5})});
  aggregate.rows = {a, c};
  ClaimSpec claim;
  claim.runs = {"a"};
  claim.metric = "max_thrust";
  claim.test = "at_most";
  claim.value = 1.0;
  claim.over_max = true;
  EXPECT_TRUE(evaluate(claim, aggregate).holds);
  claim.value = 0.95;
  EXPECT_FALSE(evaluate(claim, aggregate).holds);
  claim.over_max = false;  // mean 0.95
  EXPECT_TRUE(evaluate(claim, aggregate).holds);
  claim.test = "ratio_at_least";
  claim.runs = {"c", "a"};
  claim.metric = "err";
  claim.value = 5.0;
  const ClaimResult ratio = evaluate(claim, aggregate);
  EXPECT_TRUE(ratio.decided);
  EXPECT_TRUE(ratio.holds) << ratio.measured;  // 0.5 / 0.1 = 5
  claim.runs = {"c", "z"};
  EXPECT_FALSE(evaluate(claim, aggregate).decided);
}

}  // namespace
}  // namespace hov::study
