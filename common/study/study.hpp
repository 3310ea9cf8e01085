#pragma once
// A study: many in-process runs of scenario files x seeds x overrides, what the report draws from
// them, and the paper's claims checked against them (deploy/study/paper.yaml, docs/RESULTS.md).
// No DDS in here: the runs are sim::ClosedLoop, exactly what hov_scenario runs.
//
// A study file:
//   name: paper
//   seeds: 30                        # seeds 1..30 for every run where randomness enters
//   runs:
//     - label: a                     # unique; [A-Za-z0-9_.-]
//       scenario: ../scenarios/a_qpso_mpc_hybrid.yaml   # relative to the study file
//       set: {observer.type: pi}     # overrides: dotted scenario keys -> YAML values
//       vary: {vehicle.thrust_disturbance: [0.05, 0.1]} # one run per value, labelled a_0.05, a_0.1
//       seeds: 1                     # optional: this run's seed count instead of the study's
//   comparisons:                     # paired over the seeds both runs have
//     - {a: a, b: d, metric: after_fault.rms_position, title: "re-allocation against scaling"}
//   figures: [...]                   # see FigureSpec
//   claims: [...]                    # see ClaimSpec
// A run whose scenario has no randomness (Scenario::uses_randomness()) runs once, with the seed
// of its file: more seeds would repeat the same numbers.
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "sim/scenario.hpp"

namespace hov::study {

struct RunSpec {
  std::string label;
  std::filesystem::path scenario;                            ///< absolute
  std::vector<std::pair<std::string, std::string>> overrides;  ///< dotted key -> YAML text
  int seeds = 0;                                             ///< 0: the study's
  /// The scenario with the overrides, named `label`, with the seed of its file; throws
  /// ConfigError naming the scenario file and the key (an override's key says "(override)").
  sim::Scenario load_as_written() const;
  /// The same with `seed` (ClosedLoop derives every stream from it).
  sim::Scenario load(std::uint64_t seed) const;
};

/// A figure of the report (tools/report): `kind` says what is drawn, from the runs' time series
/// (track3d, speeds, thrusts, errors, current_estimate) or from the batch (distribution of `metric`
/// over seeds, one box per run).
struct FigureSpec {
  std::string id;       ///< file name stem, e.g. fig08_tracks_a_b
  std::string paper;    ///< the paper figure it matches, e.g. "Fig. 8"
  std::string kind;
  std::string caption;
  std::vector<std::string> runs;
  std::string metric;   ///< distribution only
  /// Time axis of the time-series kinds (s); both 0: the whole run.
  double time_from = 0.0, time_to = 0.0;
};

/// A claim of the paper and the test that decides it on the batch:
///   at_most / at_least:  the mean (or, with `over: max`, the max over seeds) of `metric` of
///                        `runs[0]` against `value`;
///   ratio_at_least:      mean(runs[0]) / mean(runs[1]) >= value;
///   better:              runs[0] better than runs[1] on `metric`, paired over seeds (the
///                        difference's 95 % interval excludes 0).
struct ClaimSpec {
  std::string claim;        ///< the paper's words
  std::string where;        ///< paper section / figure
  std::string explanation;  ///< anchor in docs/RESULTS.md that explains the result
  std::string test;         ///< at_most | at_least | ratio_at_least | better
  std::vector<std::string> runs;
  std::string metric;
  double value = 0.0;
  bool over_max = false;    ///< at_most / at_least on the max over seeds, not the mean
};

struct ComparisonSpec {
  std::string a, b, metric, title;
};

struct Study {
  std::string name;
  std::filesystem::path file;  ///< empty for a study built from the command line
  int seeds = 30;
  std::vector<RunSpec> runs;
  std::vector<ComparisonSpec> comparisons;
  std::vector<FigureSpec> figures;
  std::vector<ClaimSpec> claims;

  static Study load(const std::filesystem::path& path);
  static Study from_yaml(const ConfigNode& node);
  const RunSpec* find(const std::string& label) const;
};

/// One run of a study: a spec and a seed.
struct Job {
  const RunSpec* spec = nullptr;
  std::uint64_t seed = 0;
  /// Its expected work relative to other jobs (steps x the per-step cost of the controller: a QPSO
  /// swarm evaluates population x iterations candidates a step), for a progress estimate.
  double work = 1.0;
};

/// Every run of the study in a fixed order (runs in file order, seeds ascending). Loads each
/// scenario once to decide whether randomness enters (throws ConfigError on a bad scenario, so a
/// study fails before its first run, not after an hour).
std::vector<Job> plan(const Study& study);

/// Identifies what a run computes: the bytes of its scenario file and of the vehicle and thruster
/// files it names, the overrides and the seed (FNV-1a 64, hex). A batch resumes only runs with an
/// equal fingerprint.
std::string fingerprint(const RunSpec& spec, std::uint64_t seed);

}  // namespace hov::study
