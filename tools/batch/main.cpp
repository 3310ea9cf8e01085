// hov_batch: runs a study (scenario files x seeds x overrides) in parallel, in process, and writes
// one record per run (<out>/runs.jsonl), the aggregate over seeds (<out>/summary.csv) and the
// paired comparisons (<out>/comparisons.csv). Interrupted (Ctrl-C, a kill), it resumes where it
// stopped when run again with the same --out. Exit status: 0 ok, 1 bad input, 2 a run failed,
// 3 interrupted.
//
//   hov_batch deploy/study/paper.yaml --out study/            # the paper study
//   hov_batch deploy/scenarios/a_qpso_mpc_hybrid.yaml deploy/scenarios/d_pinv_scaling.yaml
//                 --seeds 30 --compare a_qpso_mpc_hybrid,d_pinv_scaling --out ad/
#include <CLI/CLI.hpp>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>

#include <yaml-cpp/yaml.h>

#include "core/config.hpp"
#include "study/batch.hpp"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

std::string duration_text(double seconds) {
  char text[32];
  const int s = static_cast<int>(seconds + 0.5);
  if (s >= 3600) {
    std::snprintf(text, sizeof text, "%dh%02dm", s / 3600, (s / 60) % 60);
  } else {
    std::snprintf(text, sizeof text, "%dm%02ds", s / 60, s % 60);
  }
  return text;
}

/// A study of scenario files given on the command line: one run per file, labelled by its stem.
hov::study::Study study_of_files(const std::vector<std::string>& files, const std::vector<std::string>& sets,
                                 int seeds, const std::vector<std::string>& compares, const std::string& metric) {
  hov::study::Study study;
  study.name = "command line";
  study.seeds = seeds;
  for (const std::string& file : files) {
    hov::study::RunSpec spec;
    spec.scenario = std::filesystem::absolute(file).lexically_normal();
    spec.label = spec.scenario.stem().string();
    for (const std::string& set : sets) {
      const auto eq = set.find('=');
      if (eq == std::string::npos || eq == 0) throw hov::ConfigError("--set " + set + ": expected KEY=VALUE");
      // The value as YAML writes it, so "[1,2]" and "[1, 2]" are one override (one fingerprint).
      spec.overrides.emplace_back(set.substr(0, eq),
                                  hov::ConfigNode::load_string(set.substr(eq + 1), "--set " + set).flow_text());
    }
    if (study.find(spec.label)) throw hov::ConfigError(file + ": a second scenario labelled " + spec.label);
    (void)spec.load_as_written();
    study.runs.push_back(spec);
  }
  // What the report draws from such a batch: the tracks and errors of every run (first seed) and
  // the metric over seeds.
  std::vector<std::string> labels;
  for (const auto& run : study.runs) labels.push_back(run.label);
  study.figures.push_back({"tracks", "", "track3d", "3-D tracks of the first seed of each run.", labels, "-"});
  study.figures.push_back({"errors", "", "errors", "Position and heading errors of the first seed of each run.", labels, "-"});
  study.figures.push_back({"distribution", "", "distribution", metric + " over seeds.", labels, metric});
  for (const std::string& pair : compares) {
    const auto comma = pair.find(',');
    if (comma == std::string::npos) throw hov::ConfigError("--compare " + pair + ": expected LABEL_A,LABEL_B");
    hov::study::ComparisonSpec c{pair.substr(0, comma), pair.substr(comma + 1), metric, ""};
    if (!study.find(c.a) || !study.find(c.b)) throw hov::ConfigError("--compare " + pair + ": no such run label");
    study.comparisons.push_back(c);
  }
  return study;
}

/// The study of a command-line batch as a study file, so hov_report can read the batch.
void write_study_file(const hov::study::Study& study, const std::filesystem::path& path) {
  YAML::Emitter out;
  out << YAML::BeginMap << YAML::Key << "name" << YAML::Value << study.name << YAML::Key << "seeds" << YAML::Value
      << study.seeds << YAML::Key << "runs" << YAML::Value << YAML::BeginSeq;
  for (const auto& run : study.runs) {
    out << YAML::BeginMap << YAML::Key << "label" << YAML::Value << run.label << YAML::Key << "scenario" << YAML::Value
        << run.scenario.string();
    if (!run.overrides.empty()) {
      out << YAML::Key << "set" << YAML::Value << YAML::Flow << YAML::BeginMap;
      for (const auto& [key, value] : run.overrides) out << YAML::Key << key << YAML::Value << YAML::Load(value);
      out << YAML::EndMap;
    }
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  auto labels = [&](const std::vector<std::string>& list) {
    out << YAML::Flow << YAML::BeginSeq;
    for (const auto& label : list) out << label;
    out << YAML::EndSeq;
  };
  if (!study.comparisons.empty()) {
    out << YAML::Key << "comparisons" << YAML::Value << YAML::BeginSeq;
    for (const auto& c : study.comparisons) {
      out << YAML::Flow << YAML::BeginMap << YAML::Key << "a" << YAML::Value << c.a << YAML::Key << "b" << YAML::Value
          << c.b << YAML::Key << "metric" << YAML::Value << c.metric << YAML::EndMap;
    }
    out << YAML::EndSeq;
  }
  out << YAML::Key << "figures" << YAML::Value << YAML::BeginSeq;
  for (const auto& f : study.figures) {
    out << YAML::BeginMap << YAML::Key << "id" << YAML::Value << f.id << YAML::Key << "kind" << YAML::Value << f.kind
        << YAML::Key << "caption" << YAML::Value << f.caption << YAML::Key << "runs" << YAML::Value;
    labels(f.runs);
    if (f.kind == "distribution") out << YAML::Key << "metric" << YAML::Value << f.metric;
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  std::ofstream file(path);
  file << "# Written by hov_batch for a batch of scenario files given on its command line.\n" << out.c_str() << "\n";
  if (!file) throw std::runtime_error(path.string() + ": write failed");
}

}  // namespace

int main(int argc, char** argv) {
  bool print_adaptation = false;
  CLI::App app{"Run a study (scenarios x seeds x overrides) in parallel, in process, with statistics over seeds."};
  std::vector<std::string> inputs, sets, compares;
  std::string out = "study", series = "first", metric = "after_fault.rms_position";
  int jobs = static_cast<int>(std::max(1L, sysconf(_SC_NPROCESSORS_ONLN)));
  int seeds = 30;
  bool progress = isatty(STDERR_FILENO) != 0, no_progress = false, force_progress = false;
  app.add_option("inputs", inputs, "A study file (deploy/study/paper.yaml), or scenario files")->required();
  app.add_option("--out,-o", out, "Folder of the batch: runs.jsonl, summary.csv, comparisons.csv, series/")
      ->capture_default_str();
  app.add_option("-j,--jobs", jobs, "Runs in parallel (default: the number of CPUs)")->check(CLI::Range(1, 256));
  app.add_option("--seeds", seeds, "Scenario files: seeds 1..N where randomness enters")->check(CLI::Range(1, 10000))
      ->capture_default_str();
  app.add_option("--set", sets, "Scenario files: override KEY=VALUE (dotted scenario key, YAML value), repeatable");
  app.add_option("--compare", compares, "Scenario files: paired comparison LABEL_A,LABEL_B (labels: file stems)");
  app.add_option("--metric", metric, "Scenario files: the metric of --compare")->capture_default_str();
  app.add_option("--series", series, "Keep time series (CSV) of: none, first (the first seed of each run), all")
      ->check(CLI::IsMember({"none", "first", "all"}))
      ->capture_default_str();
  app.add_flag("--adaptation", print_adaptation,
               "Print the adaptive law's table: per label and parameter the steps on a projection bound, final / truth, "
               "the error left");
  app.add_flag("--progress", force_progress, "Show the progress bar even when stderr is not a terminal");
  app.add_flag("--no-progress", no_progress, "Never show the progress bar");
  CLI11_PARSE(app, argc, argv);
  if (no_progress) progress = false;
  if (force_progress) progress = true;

  hov::study::Study study;
  try {
    bool is_study = false;
    if (inputs.size() == 1) {
      const hov::ConfigNode node = hov::ConfigNode::load_file(inputs[0]);
      is_study = node.is_map() && node.has("runs");
    }
    if (is_study) {
      if (!sets.empty() || !compares.empty()) throw hov::ConfigError("--set and --compare are for scenario files; a study file says its own");
      study = hov::study::Study::load(inputs[0]);
    } else {
      study = study_of_files(inputs, sets, seeds, compares, metric);
    }
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const auto start = std::chrono::steady_clock::now();
  int ran = 0;
  hov::study::BatchOptions options;
  options.out = out;
  options.jobs = jobs;
  options.series = series == "none" ? hov::study::SeriesMode::kNone
                   : series == "all" ? hov::study::SeriesMode::kAll
                                     : hov::study::SeriesMode::kFirstSeed;
  options.stop = &g_stop;
  options.on_run_done = [&](int done, int total, const hov::study::RunRecord& record, double work_fraction) {
    ++ran;
    if (!record.ok) std::fprintf(stderr, "\r\033[Krun %s seed %llu failed: %s\n", record.label.c_str(),
                                 static_cast<unsigned long long>(record.seed), record.error.c_str());
    if (!progress) return;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    // What is left, from the work done (a QPSO run weighs about 50 exact ones), not the run count.
    const double eta = work_fraction > 0.0 ? elapsed * (1.0 - work_fraction) / work_fraction : 0.0;
    const int filled = total > 0 ? 25 * done / total : 25;
    std::fprintf(stderr, "\r[%-25.*s] %d/%d runs  %s elapsed, about %s left  (%s seed %llu)\033[K", filled,
                 "#########################", done, total, duration_text(elapsed).c_str(), duration_text(eta).c_str(),
                 record.label.c_str(), static_cast<unsigned long long>(record.seed));
    std::fflush(stderr);
  };
  hov::study::BatchResult result;
  try {
    {
      // The batch folder says which study made it (the report reads it).
      std::filesystem::create_directories(out);
      std::filesystem::path study_file = study.file;
      if (study_file.empty()) {  // a batch of scenario files: its study, written out
        study_file = std::filesystem::path(out) / "study.yaml";
        write_study_file(study, study_file);
      }
      std::ofstream about(std::filesystem::path(out) / "study.txt");
      about << std::filesystem::absolute(study_file).string() << "\n";
    }
    result = hov::study::run_batch(study, options);
    if (progress) std::fprintf(stderr, "\r\033[K");
    const hov::study::Aggregate aggregate = hov::study::aggregate(study, result.records);
    hov::study::write_aggregate(aggregate, out);
    std::printf("%s: %d runs (%d resumed from %s/runs.jsonl, %d run now, %d failed) in %.1f s\n", study.name.c_str(),
                result.total, result.resumed, out.c_str(), result.ran, result.failed,
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    if (result.torn > 0) std::printf("a torn last record (the batch was stopped while writing it) was dropped\n");
    std::printf("%-28s %5s %12s %12s %23s %10s %10s\n", "run", "seeds", "mean", "sd", "95 % interval", "median",
                "p95");
    for (const auto& row : aggregate.rows) {
      const hov::study::Summary* s = aggregate.summary(row.label, metric);
      if (s && s->n > 0) {
        std::printf("%-28s %5d %12.4f %12.4f [%10.4f, %10.4f] %10.4f %10.4f\n", row.label.c_str(), s->n, s->mean,
                    s->stddev, s->ci95_low, s->ci95_high, s->median, s->p95);
      } else {
        std::printf("%-28s %5d %12s %12s %23s\n", row.label.c_str(), 0, "-", "-", "(not defined for its runs)");
      }
    }
    std::printf("(%s; median and p95 nearest rank)\n", metric.c_str());
    const std::string diagnosis = hov::study::format_diagnosis_table(hov::study::diagnosis_rows(aggregate));
    if (!diagnosis.empty()) std::printf("\n%s\n", diagnosis.c_str());
    const std::string adaptation = hov::study::format_adaptation_table(aggregate);
    if (!adaptation.empty() && print_adaptation) std::printf("\n%s\n", adaptation.c_str());
    for (const auto& c : aggregate.comparisons) {
      std::printf("%s against %s on %s: b - a = %+.4f [%+.4f, %+.4f] over %d seeds; wins %d / %d (ties %d)%s\n",
                  c.spec.a.c_str(), c.spec.b.c_str(), c.spec.metric.c_str(), c.result.mean_difference,
                  c.result.ci95_low, c.result.ci95_high, c.result.n, c.result.wins_a, c.result.wins_b, c.result.ties,
                  c.result.a_better(c.lower_is_better) ? ": a better" : "");
    }
    std::printf("summary: %s/summary.csv, comparisons: %s/comparisons.csv\n", out.c_str(), out.c_str());
  } catch (const std::exception& e) {
    std::cerr << "\nerror: " << e.what() << "\n";
    return 1;
  }
  if (result.interrupted) {
    std::fprintf(stderr, "interrupted: %d of %d runs done; run the same command again to resume\n",
                 result.resumed + result.ran, result.total);
    return 3;
  }
  return result.failed > 0 ? 2 : 0;
}
