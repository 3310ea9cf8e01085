#include "study/batch.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "sim/csv_writer.hpp"

namespace hov::study {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

namespace {

std::string window_name(const sim::TimeWindow& w) {
  char text[64];
  std::snprintf(text, sizeof text, "window_%g_%g", w.start, w.end);
  return text;
}

fs::path series_file(const fs::path& out, const std::string& label, std::uint64_t seed) {
  return out / "series" / label / ("seed_" + std::to_string(seed) + ".csv");
}

/// The observer's step response in a constant current (paper 4.1, Fig. 7), over the time before the
/// first fault (the whole run without one): the overshoot of the estimate beyond the true current
/// c (largest over the axes with |c_i| > 1e-6, per cent of c_i, 0 if none) and the settling time
/// (the end of the last step whose estimate is off the truth by more than 2 % of ||c||_inf on
/// some axis). Undefined in a time-varying or zero current.
class ObserverMetrics {
 public:
  explicit ObserverMetrics(const sim::Scenario& scenario)
      : active_(scenario.current.model == env::OceanCurrentParams::Model::kConstant &&
                scenario.current.velocity.cwiseAbs().maxCoeff() > 1e-6),
        end_(scenario.first_fault_time() >= 0 ? scenario.first_fault_time() : scenario.duration + 1.0),
        dt_(scenario.control_period) {}
  void add(const sim::StepRecord& r) {
    if (!active_ || r.time >= end_ - 1e-9) return;
    const double band = 0.02 * r.current.cwiseAbs().maxCoeff();
    for (int i = 0; i < 3; ++i) {
      if (std::abs(r.current(i)) > 1e-6) {
        const double beyond = (r.current_estimate(i) - r.current(i)) / r.current(i) * 100.0;
        overshoot_ = std::max(overshoot_, beyond);
      }
      if (std::abs(r.current_estimate(i) - r.current(i)) > band) last_outside_ = r.time + dt_;
    }
  }
  void append_to(std::vector<NamedMetric>& metrics) const {
    metrics.push_back({"observer.overshoot_percent", active_ ? std::optional<double>(overshoot_) : std::nullopt, true, true});
    metrics.push_back({"observer.settle_time", active_ ? std::optional<double>(last_outside_) : std::nullopt, true, true});
  }

 private:
  bool active_;
  double end_, dt_;
  double overshoot_ = 0.0, last_outside_ = 0.0;
};

}  // namespace

bool metric_lower_is_better(const std::string& name) {
  // Every metric of the table is an error, a violation count, a thrust, a time or a cost, but for
  // the detector's yes/no metrics (1: the event's fault was found, the right thrusters).
  // final_over_truth has no direction (1 is best); it is never compared, so it is not "lower".
  const std::string ratio = ".final_over_truth";
  if (name.size() > ratio.size() && name.compare(name.size() - ratio.size(), ratio.size(), ratio) == 0) return false;
  const std::string diagnosed = ".diagnosed";  // events.N.diagnosed
  if (name.size() > diagnosed.size() && name.compare(name.size() - diagnosed.size(), diagnosed.size(), diagnosed) == 0) {
    return false;
  }
  return name != "diagnosis.isolated";
}

bool metric_deterministic(const std::string& name) {
  return !(name.size() > 3 && name.compare(name.size() - 3, 3, "_us") == 0);
}

std::vector<NamedMetric> named_metrics(const sim::Metrics& m, const sim::Scenario& scenario) {
  std::vector<NamedMetric> out;
  auto add = [&](const std::string& name, std::optional<double> value) {
    out.push_back({name, value, metric_lower_is_better(name), metric_deterministic(name)});
  };
  auto errors = [&](const std::string& prefix, const sim::ErrorSummary& e) {
    const bool any = e.samples > 0;
    add(prefix + ".rms_position", any ? std::optional<double>(e.rms_position) : std::nullopt);
    add(prefix + ".max_position", any ? std::optional<double>(e.max_position) : std::nullopt);
    add(prefix + ".rms_heading", any ? std::optional<double>(e.rms_heading) : std::nullopt);
    add(prefix + ".max_heading", any ? std::optional<double>(e.max_heading) : std::nullopt);
  };
  errors("whole", m.whole);
  errors("before_fault", m.before_fault);
  errors("after_fault", m.after_fault);
  for (const auto& [window, summary] : m.windows) errors(window_name(window), summary);
  add("path_distance.rms", m.rms_path_distance);
  add("path_distance.max", m.max_path_distance);
  add("max_thrust", m.max_thrust);
  add("time_thrust_above_one", m.time_thrust_above_one);
  add("commanded_speed_violations", m.commanded_speed_violations);
  add("speed_violations", m.speed_violations);
  add("command_speed_change_violations", m.command_speed_change_violations);
  add("vehicle_speed_change_violations", m.vehicle_speed_change_violations);
  add("max_speed_change.u", m.max_speed_change(0));
  add("max_speed_change.v", m.max_speed_change(1));
  add("max_speed_change.w", m.max_speed_change(2));
  add("max_speed_change.r", m.max_speed_change(3));
  add("max_speed_change_ratio", m.max_speed_change_ratio);
  add("reallocations_within_limits", m.reallocations_within_limits);
  add("demands_beyond_capacity", m.demands_beyond_capacity);
  add("max_unallocated", m.max_unallocated);
  auto defined = [](double v) { return v >= 0.0 ? std::optional<double>(v) : std::nullopt; };
  add("last_above_band_after_fault", defined(m.last_above_band_after_fault));
  // Per fault event (1-based, file order): each measured from its own time (sim/metrics.hpp).
  // settle_time: undefined when it never settles; the detector's: for an event that faulted
  // thrusters, diagnosed 1/0, the delays undefined when never diagnosed.
  char path_key[64];
  std::snprintf(path_key, sizeof path_key, "max_path_distance_after_%gs", sim::Metrics::kPathDistanceSettleTime);
  for (std::size_t j = 0; j < m.events.size(); ++j) {
    const sim::EventMetrics& e = m.events[j];
    const std::string prefix = "events." + std::to_string(j + 1) + ".";
    add(prefix + "settle_time", defined(e.settle_time));
    if (m.diagnosis && !e.faulted.empty()) {
      add(prefix + "diagnosed", e.diagnosis_delay >= 0.0 ? 1.0 : 0.0);
      add(prefix + "diagnosis_delay", defined(e.diagnosis_delay));
      add(prefix + "first_diagnosis_delay", defined(e.first_diagnosis_delay));
    }
    add(prefix + path_key, defined(e.max_path_distance_after));
  }
  add("kinematics_solver_failures", m.kinematics_solver_failures);
  add("allocator_fallbacks", static_cast<double>(m.allocator_fallbacks));
  if (m.diagnosis) {
    const bool fault = scenario.first_fault_time() >= 0.0;
    add("diagnosis.isolated", m.diagnosis_isolated ? 1.0 : 0.0);
    add("diagnosis.efficiency_error", m.diagnosis_efficiency_error);
    add("diagnosis.efficiency_error_after_10s",
        m.diagnosis_efficiency_error_converged >= 0.0 ? std::optional<double>(m.diagnosis_efficiency_error_converged)
                                                      : std::nullopt);
    add("diagnosis.false_alarms", static_cast<double>(m.false_diagnoses));
    // Per hour of fault-free running: the runs without a fault (a run with one is not fault-free
    // after it, and its false alarms are counted above).
    add("diagnosis.false_alarms_per_hour",
        !fault && scenario.duration > 0.0 ? std::optional<double>(m.false_diagnoses * 3600.0 / scenario.duration)
                                          : std::nullopt);
  }
  if (!m.parameters.empty()) {
    // The adaptive law: per parameter the fraction of steps on a projection bound, the final
    // estimate over the truth, and how much of the initial error is left (|final - truth| /
    // |nominal - truth|: < 1 moved toward the truth; undefined for an exact nominal value).
    add("adaptation.any_at_bound", m.fraction_any_at_bound);
    for (const auto& p : m.parameters) {
      const std::string prefix = "adaptation." + p.name;
      add(prefix + ".at_bound", p.fraction_at_bound);
      add(prefix + ".final_over_truth", p.truth != 0.0 ? std::optional<double>(p.final / p.truth) : std::nullopt);
      const double initial_error = std::abs(p.nominal - p.truth);
      add(prefix + ".error_left", initial_error > 1e-6 * std::abs(p.truth) && initial_error > 0.0
                                      ? std::optional<double>(std::abs(p.final - p.truth) / initial_error)
                                      : std::nullopt);
    }
  }
  auto timing = [&](const std::string& prefix, const sim::TimingSummary& t) {
    add(prefix + ".mean_us", t.mean_us);
    add(prefix + ".p50_us", t.p50_us);
    add(prefix + ".p99_us", t.p99_us);
    add(prefix + ".max_us", t.max_us);
  };
  timing("kinematics_time", m.kinematics_time);
  timing("allocation_time", m.allocation_time);
  return out;
}

const double* RunRecord::metric(const std::string& name) const {
  for (const auto& [key, value] : metrics) {
    if (key == name) return value ? &*value : nullptr;
  }
  return nullptr;
}

std::string to_json_line(const RunRecord& r) {
  Json metrics = Json::object();
  for (const auto& [name, value] : r.metrics) metrics[name] = value ? Json(*value) : Json(nullptr);
  Json j = {{"version", r.version}, {"label", r.label},   {"seed", r.seed},   {"fingerprint", r.fingerprint},
            {"scenario", r.scenario}, {"ok", r.ok}, {"error", r.error},
            {"steps", r.steps},   {"total_steps", r.total_steps}, {"wall_seconds", r.wall_seconds},
            {"series", r.series}, {"metrics", metrics}};
  return j.dump();
}

RunRecord from_json_line(const std::string& line) {
  RunRecord r;
  try {
    const Json j = Json::parse(line);
    r.version = j.contains("version") ? j.at("version").get<int>() : 1;
    r.label = j.at("label").get<std::string>();
    r.seed = j.at("seed").get<std::uint64_t>();
    r.fingerprint = j.at("fingerprint").get<std::string>();
    r.scenario = j.at("scenario").get<std::string>();
    r.ok = j.at("ok").get<bool>();
    r.error = j.at("error").get<std::string>();
    r.steps = j.at("steps").get<int>();
    r.total_steps = j.at("total_steps").get<int>();
    r.wall_seconds = j.at("wall_seconds").get<double>();
    r.series = j.at("series").get<std::string>();
    for (const auto& [name, value] : j.at("metrics").items()) {
      r.metrics.emplace_back(name, value.is_null() ? std::nullopt : std::optional<double>(value.get<double>()));
    }
  } catch (const Json::exception& e) {
    throw std::invalid_argument(std::string("not a run record: ") + e.what());
  }
  return r;
}

std::vector<RunRecord> read_records(const fs::path& file, int* torn, std::size_t* complete_bytes) {
  if (torn) *torn = 0;
  std::vector<RunRecord> records;
  std::ifstream in(file, std::ios::binary);
  if (!in) return records;
  std::ostringstream text;
  text << in.rdbuf();
  const std::string all = text.str();
  std::map<std::pair<std::string, std::uint64_t>, std::size_t> index;  // (label, seed) -> records[i]
  std::size_t start = 0;
  int line_number = 0;
  if (complete_bytes) *complete_bytes = 0;
  while (start < all.size()) {
    const std::size_t end = all.find('\n', start);
    ++line_number;
    if (end == std::string::npos) {  // no newline: the writer was stopped in the middle of it
      if (torn) ++*torn;
      break;
    }
    if (complete_bytes) *complete_bytes = end + 1;
    const std::string line = all.substr(start, end - start);
    start = end + 1;
    if (line.empty()) continue;
    try {
      RunRecord record = from_json_line(line);
      // A run written again (a failed or older-version record run anew): the later line wins.
      const auto [where, added] = index.try_emplace({record.label, record.seed}, records.size());
      if (added) {
        records.push_back(std::move(record));
      } else {
        records[where->second] = std::move(record);
      }
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(file.string() + ": line " + std::to_string(line_number) + ": " + e.what());
    }
  }
  return records;
}

RunRecord run_one(const Job& job, const fs::path& series_path) {
  RunRecord r;
  r.label = job.spec->label;
  r.seed = job.seed;
  r.fingerprint = fingerprint(*job.spec, job.seed);
  r.scenario = job.spec->scenario.string();
  const auto start = std::chrono::steady_clock::now();
  try {
    const sim::Scenario scenario = job.spec->load(job.seed);
    sim::ClosedLoop loop;
    loop.configure(scenario);
    sim::MetricsAccumulator metrics(scenario);
    ObserverMetrics observer(scenario);
    r.total_steps = loop.total_steps();
    std::unique_ptr<sim::CsvWriter> csv;
    const fs::path partial = series_path.string() + ".partial";
    if (!series_path.empty()) {
      fs::create_directories(series_path.parent_path());
      csv = std::make_unique<sim::CsvWriter>(partial.string(), scenario.thrusters.size());
    }
    while (!loop.done()) {
      const sim::StepRecord& step = loop.step();
      metrics.add(step);
      observer.add(step);
      if (csv) csv->write(step);
    }
    r.steps = loop.steps_done();
    if (loop.diverged()) {
      r.error = "the vehicle's state became non-finite in step " + std::to_string(loop.diverged_step());
    } else {
      r.ok = true;
      std::vector<NamedMetric> named = named_metrics(metrics.finish(), scenario);
      observer.append_to(named);
      for (const NamedMetric& m : named) r.metrics.emplace_back(m.name, m.value);
    }
    if (csv) {
      csv->close();
      fs::rename(partial, series_path);  // a series file is complete or absent
    }
  } catch (const std::exception& e) {
    r.ok = false;
    r.error = e.what();
  }
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

BatchResult run_batch(const Study& study, const BatchOptions& options) {
  fs::create_directories(options.out);
  const fs::path records_file = options.out / "runs.jsonl";
  BatchResult result;
  std::size_t complete_bytes = 0;
  std::vector<RunRecord> existing = read_records(records_file, &result.torn, &complete_bytes);
  // Cut a torn line off, so that the next record starts on a line of its own.
  if (result.torn > 0) fs::resize_file(records_file, complete_bytes);
  const std::vector<Job> jobs = plan(study);
  result.total = static_cast<int>(jobs.size());

  std::map<std::pair<std::string, std::uint64_t>, RunRecord> done;
  for (RunRecord& r : existing) done[{r.label, r.seed}] = std::move(r);
  std::vector<const Job*> pending;
  for (const Job& job : jobs) {
    const auto it = done.find({job.spec->label, job.seed});
    if (it != done.end()) {
      if (it->second.fingerprint != fingerprint(*job.spec, job.seed)) {
        throw std::runtime_error(records_file.string() + ": run " + job.spec->label + " seed " + std::to_string(job.seed) +
                                 " was made from another scenario, override or vehicle file (fingerprint " +
                                 it->second.fingerprint + "): the study changed; write it to another folder");
      }
      if (it->second.ok && it->second.version == kRecordVersion) {
        ++result.resumed;
        continue;
      }
    }
    pending.push_back(&job);
  }

  std::ofstream append(records_file, std::ios::binary | std::ios::app);
  if (!append) throw std::runtime_error(records_file.string() + ": cannot open for appending");
  std::map<const RunSpec*, std::uint64_t> first_seed;  // the run whose series kFirstSeed keeps
  for (const Job& job : jobs) first_seed.try_emplace(job.spec, job.seed);  // plan(): seeds ascending
  std::mutex mutex;
  std::atomic<std::size_t> next{0};
  int finished = result.resumed;
  double work_total = 0.0, work_done = 0.0;
  for (const Job* job : pending) work_total += job->work;
  auto worker = [&] {
    for (;;) {
      if (options.stop && options.stop->load()) return;
      const std::size_t index = next.fetch_add(1);
      if (index >= pending.size()) return;
      const Job& job = *pending[index];
      const bool keep_series = options.series == SeriesMode::kAll ||
                               (options.series == SeriesMode::kFirstSeed && first_seed.at(job.spec) == job.seed);
      const fs::path series = keep_series ? series_file(options.out, job.spec->label, job.seed) : fs::path();
      RunRecord record = run_one(job, series);
      if (keep_series && record.ok) record.series = fs::relative(series, options.out).string();
      std::lock_guard<std::mutex> lock(mutex);
      append << to_json_line(record) << '\n';
      append.flush();
      ++finished;
      ++result.ran;
      if (!record.ok) ++result.failed;
      work_done += job.work;
      if (options.on_run_done) options.on_run_done(finished, result.total, record, work_done / work_total);
      done[{record.label, record.seed}] = std::move(record);
    }
  };
  std::vector<std::thread> threads;
  const int workers = std::max(1, std::min<int>(options.jobs, static_cast<int>(pending.size())));
  for (int i = 0; i < workers; ++i) threads.emplace_back(worker);
  for (std::thread& t : threads) t.join();
  if (!append) throw std::runtime_error(records_file.string() + ": write failed");
  result.interrupted = next.load() < pending.size();

  for (const Job& job : jobs) {
    const auto it = done.find({job.spec->label, job.seed});
    if (it != done.end()) result.records.push_back(it->second);
  }
  return result;
}

const Aggregate::Row* Aggregate::find(const std::string& label) const {
  for (const Row& row : rows) {
    if (row.label == label) return &row;
  }
  return nullptr;
}

const Summary* Aggregate::summary(const std::string& label, const std::string& metric) const {
  const Row* row = find(label);
  if (!row) return nullptr;
  for (const auto& [named, summary] : row->metrics) {
    if (named.name == metric) return &summary;
  }
  return nullptr;
}

std::vector<std::pair<std::uint64_t, double>> values_by_seed(const std::vector<RunRecord>& records,
                                                             const std::string& label, const std::string& metric) {
  std::vector<std::pair<std::uint64_t, double>> values;
  for (const RunRecord& r : records) {
    if (r.label != label || !r.ok) continue;
    if (const double* v = r.metric(metric)) values.emplace_back(r.seed, *v);
  }
  std::sort(values.begin(), values.end());
  return values;
}

Aggregate aggregate(const Study& study, const std::vector<RunRecord>& records) {
  Aggregate result;
  for (const RunSpec& spec : study.runs) {
    Aggregate::Row row;
    row.label = spec.label;
    std::vector<std::string> names;
    for (const RunRecord& r : records) {
      if (r.label != spec.label) continue;
      ++row.runs;
      if (!r.ok) {
        ++row.failed;
        continue;
      }
      if (names.empty()) {
        for (const auto& [name, value] : r.metrics) names.push_back(name);
      }
    }
    for (const std::string& name : names) {
      std::vector<double> values;
      for (const auto& [seed, value] : values_by_seed(records, spec.label, name)) values.push_back(value);
      row.metrics.emplace_back(NamedMetric{name, std::nullopt, metric_lower_is_better(name), metric_deterministic(name)},
                               summarise(values));
    }
    result.rows.push_back(std::move(row));
  }
  for (const ComparisonSpec& spec : study.comparisons) {
    const auto a = values_by_seed(records, spec.a, spec.metric);
    const auto b = values_by_seed(records, spec.b, spec.metric);
    std::vector<double> paired_a, paired_b;
    if (a.size() == 1 && b.size() > 1) {
      // A run without randomness ran once: its value pairs with every seed of the other.
      for (const auto& [seed, value] : b) {
        paired_a.push_back(a.front().second);
        paired_b.push_back(value);
      }
    } else if (b.size() == 1 && a.size() > 1) {
      for (const auto& [seed, value] : a) {
        paired_a.push_back(value);
        paired_b.push_back(b.front().second);
      }
    } else {
      for (const auto& entry : a) {  // (not a structured binding: clang 14 cannot capture one)
        const auto it = std::find_if(b.begin(), b.end(), [&](const auto& other) { return other.first == entry.first; });
        if (it == b.end()) continue;
        paired_a.push_back(entry.second);
        paired_b.push_back(it->second);
      }
    }
    const bool lower = metric_lower_is_better(spec.metric);
    result.comparisons.push_back({spec, compare_paired(paired_a, paired_b, lower), lower});
  }
  return result;
}

std::vector<DiagnosisRow> diagnosis_rows(const Aggregate& aggregate) {
  std::vector<DiagnosisRow> rows;
  // The count of 1s of a 0/1 metric over its runs (its mean times n, exact for n < 2^52).
  auto ones = [](const Summary* s) { return s ? static_cast<int>(std::llround(s->mean * s->n)) : 0; };
  for (const Aggregate::Row& row : aggregate.rows) {
    const Summary* isolated = aggregate.summary(row.label, "diagnosis.isolated");
    if (!isolated || isolated->n == 0) continue;  // no detector in these runs
    auto summary = [&](const char* name) {
      const Summary* s = aggregate.summary(row.label, name);
      return s ? *s : Summary{};
    };
    DiagnosisRow d;
    d.label = row.label;
    d.runs = isolated->n;
    const Summary detected = summary("events.1.diagnosed");  // the first fault event's
    d.with_fault = detected.n;
    d.detected = ones(&detected);
    d.delay = summary("events.1.diagnosis_delay");
    d.isolated = ones(isolated);
    d.error_after_10s = summary("diagnosis.efficiency_error_after_10s");
    const Summary false_alarms = summary("diagnosis.false_alarms");
    d.false_alarms = ones(&false_alarms);
    d.false_alarms_per_hour = summary("diagnosis.false_alarms_per_hour");
    rows.push_back(d);
  }
  return rows;
}

std::string format_diagnosis_table(const std::vector<DiagnosisRow>& rows) {
  if (rows.empty()) return "";
  std::string out;
  char line[256];
  std::snprintf(line, sizeof line, "%-28s %5s %15s %9s %9s %20s %12s\n", "detector", "runs", "delay p50/p95 s",
                "detected", "isolated", "eff err >10s p50/max", "false /h");
  out += line;
  for (const DiagnosisRow& d : rows) {
    char delay[32] = "-", detected[32] = "-", error[32] = "-", alarms[32];
    if (d.delay.n > 0) std::snprintf(delay, sizeof delay, "%.1f / %.1f", d.delay.median, d.delay.p95);
    if (d.with_fault > 0) std::snprintf(detected, sizeof detected, "%d/%d", d.detected, d.with_fault);
    if (d.error_after_10s.n > 0) {
      std::snprintf(error, sizeof error, "%.3f / %.3f", d.error_after_10s.median, d.error_after_10s.max);
    }
    if (d.false_alarms_per_hour.n > 0) {
      std::snprintf(alarms, sizeof alarms, "%.2f", d.false_alarms_per_hour.mean);
    } else {
      std::snprintf(alarms, sizeof alarms, "(%d)", d.false_alarms);  // runs with a fault: a count
    }
    const double isolated_percent = d.runs > 0 ? 100.0 * d.isolated / d.runs : 0.0;
    std::snprintf(line, sizeof line, "%-28s %5d %15s %9s %8.0f%% %20s %12s\n", d.label.c_str(), d.runs, delay,
                  detected, isolated_percent, error, alarms);
    out += line;
  }
  out += "(the first fault event's: delay from it until every thruster it faulted is diagnosed, over the detected runs; isolated: the diagnosed thrusters at the end are the faulted ones; eff err: "
         "max |diagnosed - true efficiency| from the fault + 10 s on; false /h: per hour of the fault-free runs, "
         "(n): false diagnoses in the runs with a fault)\n";
  return out;
}

std::string format_adaptation_table(const Aggregate& aggregate) {
  std::string out;
  char line[256];
  for (const Aggregate::Row& row : aggregate.rows) {
    const Summary* any = aggregate.summary(row.label, "adaptation.any_at_bound");
    if (any == nullptr || any->n == 0) continue;
    std::snprintf(line, sizeof line, "adaptation %s: %d runs, some estimate on its bound on %.1f %% of steps (mean; max %.1f %%)\n",
                  row.label.c_str(), any->n, 100.0 * any->mean, 100.0 * any->max);
    out += line;
    std::snprintf(line, sizeof line, "  %-8s %10s %24s %12s\n", "param", "at bound", "final/truth p50 (min-max)",
                  "error left");
    out += line;
    const std::string prefix = "adaptation.", suffix = ".at_bound";
    for (const auto& [named, at_bound] : row.metrics) {
      const std::string& name = named.name;
      if (name.rfind(prefix, 0) != 0 || name.size() <= prefix.size() + suffix.size() ||
          name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0) {
        continue;
      }
      const std::string parameter = name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
      const Summary* ratio = aggregate.summary(row.label, prefix + parameter + ".final_over_truth");
      const Summary* left = aggregate.summary(row.label, prefix + parameter + ".error_left");
      char ratio_text[48] = "-", left_text[24] = "-";
      if (ratio && ratio->n > 0) std::snprintf(ratio_text, sizeof ratio_text, "%.3f (%.3f-%.3f)", ratio->median, ratio->min, ratio->max);
      if (left && left->n > 0) std::snprintf(left_text, sizeof left_text, "%.2f", left->median);
      std::snprintf(line, sizeof line, "  %-8s %9.1f%% %24s %12s\n", parameter.c_str(), 100.0 * at_bound.mean, ratio_text,
                    left_text);
      out += line;
    }
  }
  if (!out.empty()) {
    out += "(at bound: mean over seeds of the fraction of steps; error left: |final - truth| / |nominal - truth|, < 1 "
           "moved toward the truth)\n";
  }
  return out;
}

void write_aggregate(const Aggregate& aggregate, const fs::path& out) {
  auto open = [](const fs::path& path) {
    std::ofstream file(path);
    if (!file) throw std::runtime_error(path.string() + ": cannot open for writing");
    return file;
  };
  char line[512];
  {
    std::ofstream file = open(out / "summary.csv");
    file << "label,metric,n,mean,stddev,ci95_low,ci95_high,min,max,median,p95,deterministic\n";
    for (const auto& row : aggregate.rows) {
      for (const auto& [named, s] : row.metrics) {
        std::snprintf(line, sizeof line, "%s,%s,%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%d\n",
                      row.label.c_str(), named.name.c_str(), s.n, s.mean, s.stddev, s.ci95_low, s.ci95_high, s.min,
                      s.max, s.median, s.p95, named.deterministic ? 1 : 0);
        file << line;
      }
    }
    if (!file) throw std::runtime_error((out / "summary.csv").string() + ": write failed");
  }
  std::ofstream file = open(out / "comparisons.csv");
  file << "a,b,metric,n,mean_b_minus_a,ci95_low,ci95_high,wins_a,wins_b,ties,a_better\n";
  for (const auto& c : aggregate.comparisons) {
    std::snprintf(line, sizeof line, "%s,%s,%s,%d,%.17g,%.17g,%.17g,%d,%d,%d,%d\n", c.spec.a.c_str(), c.spec.b.c_str(),
                  c.spec.metric.c_str(), c.result.n, c.result.mean_difference, c.result.ci95_low, c.result.ci95_high,
                  c.result.wins_a, c.result.wins_b, c.result.ties, c.result.a_better(c.lower_is_better) ? 1 : 0);
    file << line;
  }
  if (!file) throw std::runtime_error((out / "comparisons.csv").string() + ": write failed");
}

}  // namespace hov::study
