#pragma once
// Runs a study's jobs in parallel, one sim::ClosedLoop per job, and keeps one record per run in
// <out>/runs.jsonl (JSON lines, appended and flushed as each run ends). A batch that is
// interrupted (SIGINT, a kill, a power cut) resumes: records already in the file whose
// fingerprint matches are not run again, a torn last line is dropped. Runs are deterministic per
// seed, and the aggregate sorts by seed, so a resumed batch aggregates exactly as an uninterrupted
// one (the wall-clock solve-time metrics excepted: they are marked non-deterministic).
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "sim/closed_loop.hpp"
#include "study/statistics.hpp"
#include "study/study.hpp"

namespace hov::study {

/// One metric of the metrics table, named for the records and the report.
struct NamedMetric {
  std::string name;                 ///< e.g. after_fault.rms_position, window_175_200.rms_position
  std::optional<double> value;      ///< empty: not defined for this run (no fault, never settled)
  bool lower_is_better = true;
  bool deterministic = true;        ///< false for wall-clock solve times
};

/// Every metric of `metrics` in the order of the metrics table (format_metrics).
std::vector<NamedMetric> named_metrics(const sim::Metrics& metrics, const sim::Scenario& scenario);

/// The version of what a record holds (its metrics): a record of another version is run again on
/// resume (the later line of a run wins when the file is read), so a batch never mixes metric sets.
/// 3: diagnosis.detected, .efficiency_error_after_10s, .false_alarms_per_hour.
/// 4 (issue 31): per fault event events.N.{settle_time, diagnosed, diagnosis_delay,
/// first_diagnosis_delay, max_path_distance_after_30s} replace settle_time_after_fault (kept as
/// last_above_band_after_fault), diagnosis.delay and diagnosis.detected; speed_change_violations is
/// vehicle_speed_change_violations, with command_speed_change_violations beside it; reallocations is
/// reallocations_within_limits and demands_beyond_capacity; path_distance.rms and .max.
inline constexpr int kRecordVersion = 4;

/// What a finished run leaves: its identity, whether it completed, and its metrics.
struct RunRecord {
  int version = kRecordVersion;
  std::string label;
  std::uint64_t seed = 0;
  std::string fingerprint;
  std::string scenario;               ///< the scenario file
  int steps = 0, total_steps = 0;
  bool ok = false;                    ///< ran to the end with a finite state
  std::string error;                  ///< why not
  /// In the order of the metrics table; empty value: not defined for this run.
  std::vector<std::pair<std::string, std::optional<double>>> metrics;
  double wall_seconds = 0.0;
  std::string series;                 ///< time-series CSV relative to the batch folder, or empty
  /// The value of `name`, or nullptr when the record has no such metric or it is undefined.
  const double* metric(const std::string& name) const;
};

/// Direction and determinism of a metric, from its name (solve times, "..._us", are wall clock).
bool metric_lower_is_better(const std::string& name);
bool metric_deterministic(const std::string& name);

std::string to_json_line(const RunRecord& record);
/// Throws std::invalid_argument on a line that is not a record.
RunRecord from_json_line(const std::string& line);

/// Reads <out>/runs.jsonl: every complete record (of a run written twice, the later); a torn last
/// line (no newline) is counted in `torn` and dropped; a malformed complete line is an error naming
/// the file and line.
/// `complete_bytes`: the length of the file up to its last complete line.
std::vector<RunRecord> read_records(const std::filesystem::path& file, int* torn = nullptr,
                                    std::size_t* complete_bytes = nullptr);

/// Which runs keep their time series (<out>/series/<label>/seed_<n>.csv, the hov_scenario CSV).
enum class SeriesMode { kNone, kFirstSeed, kAll };

struct BatchOptions {
  std::filesystem::path out;
  int jobs = 1;
  SeriesMode series = SeriesMode::kFirstSeed;
  /// Called after each run (from the thread that ran it, serialised): runs done and total, and the
  /// fraction of this session's work (Job::work) done so far, for an estimate of the time left.
  std::function<void(int done, int total, const RunRecord& record, double work_fraction)> on_run_done;
  /// Set to true (e.g. from a signal handler) to stop starting new runs; running ones finish.
  const std::atomic<bool>* stop = nullptr;
};

struct BatchResult {
  int total = 0, resumed = 0, ran = 0, failed = 0, torn = 0;
  bool interrupted = false;
  std::vector<RunRecord> records;  ///< every record of the study, sorted by label order, then seed
};

/// Runs what is missing from <out>/runs.jsonl and returns every record. Throws
/// std::runtime_error if <out> holds a record of the same run with another fingerprint (the study
/// or a scenario changed: use another folder).
BatchResult run_batch(const Study& study, const BatchOptions& options);

/// Runs one job in this thread (what each worker does); writes the series when `series_path` is
/// not empty.
RunRecord run_one(const Job& job, const std::filesystem::path& series_path);

/// Aggregates of a batch: per run label and metric, the summary over seeds; per comparison of the
/// study, the paired comparison over the seeds both runs have.
struct Aggregate {
  struct Row {
    std::string label;
    int runs = 0, failed = 0;
    std::vector<std::pair<NamedMetric, Summary>> metrics;  ///< value of NamedMetric unused
  };
  struct Comparison {
    ComparisonSpec spec;
    PairedComparison result;
    bool lower_is_better = true;
  };
  std::vector<Row> rows;
  std::vector<Comparison> comparisons;
  const Row* find(const std::string& label) const;
  /// The summary of `metric` for `label`, or nullptr.
  const Summary* summary(const std::string& label, const std::string& metric) const;
};

Aggregate aggregate(const Study& study, const std::vector<RunRecord>& records);

/// The values of `metric` over the ok runs of `label`, by ascending seed, with their seeds.
std::vector<std::pair<std::uint64_t, double>> values_by_seed(const std::vector<RunRecord>& records,
                                                             const std::string& label, const std::string& metric);

/// The fault detector's figures of one run label (issue 17), read off the aggregate's diagnosis.*
/// metrics: what "over 30 seeds" says of detection, isolation, convergence and false alarms.
struct DiagnosisRow {
  std::string label;
  int runs = 0;                   ///< ok runs with the detector
  /// runs whose first fault event faulted thrusters; of those, the runs where all of them were
  /// diagnosed (events.1.diagnosed)
  int with_fault = 0, detected = 0;
  /// s from the first fault event until all its thrusters are diagnosed (events.1.diagnosis_delay),
  /// over the detected runs only (a missed fault has no delay)
  Summary delay;
  int isolated = 0;               ///< runs whose diagnosed thrusters at the end are the faulted ones
  Summary error_after_10s;        ///< diagnosis.efficiency_error_after_10s (runs with a fault)
  int false_alarms = 0;           ///< over all runs
  Summary false_alarms_per_hour;  ///< the fault-free runs only
};

/// One row per run label whose runs had the detector, in the aggregate's order.
std::vector<DiagnosisRow> diagnosis_rows(const Aggregate& aggregate);

/// The rows as the text table hov_batch prints (empty for no rows).
std::string format_diagnosis_table(const std::vector<DiagnosisRow>& rows);

/// The adaptive law's figures of every run label that has them (issue 20), as the text table
/// hov_batch prints: per label the fraction of steps with any estimate on its projection bound, and
/// per parameter the fraction of steps on a bound (mean over seeds), the final estimate over the
/// truth (median, min - max over seeds) and the part of the initial error left (median of
/// |final - truth| / |nominal - truth|). Empty when no label has them.
std::string format_adaptation_table(const Aggregate& aggregate);

/// Writes <out>/summary.csv (label, metric, n, mean, sd, ci low, ci high, min, max, median, p95) and
/// <out>/comparisons.csv.
void write_aggregate(const Aggregate& aggregate, const std::filesystem::path& out);

}  // namespace hov::study
