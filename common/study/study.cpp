#include "study/study.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>

namespace hov::study {

namespace {

bool valid_label(const std::string& label) {
  if (label.empty() || label.size() > 80) return false;
  for (char c : label) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
                    c == '-' || c == '.';
    if (!ok) return false;
  }
  return true;
}

std::vector<std::pair<std::string, std::string>> read_overrides(const ConfigNode& run, const std::string& key) {
  std::vector<std::pair<std::string, std::string>> overrides;
  if (!run.has(key)) return overrides;
  const ConfigNode map = run.child(key);
  if (!map.is_map()) map.fail("", "expected a mapping of dotted scenario keys to values");
  for (const std::string& name : map.keys()) {
    if (name.empty()) map.fail("", "an empty key");
    overrides.emplace_back(name, map.child(name).flow_text());
  }
  return overrides;
}

std::vector<std::string> read_labels(const ConfigNode& node, const std::string& key) {
  std::vector<std::string> labels;
  const ConfigNode list = node.child(key);
  if (!list.is_sequence()) list.fail("", "expected a list of run labels");
  for (std::size_t i = 0; i < list.size(); ++i) labels.push_back(list.at(i).as_string());
  return labels;
}

std::uint64_t fnv1a(std::uint64_t hash, const std::string& bytes) {
  for (unsigned char c : bytes) {
    hash ^= c;
    hash *= 0x100000001b3ULL;
  }
  return hash;
}

std::string file_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

sim::Scenario RunSpec::load_as_written() const {
  ConfigNode node = ConfigNode::load_file(scenario);
  for (const auto& [key, value] : overrides) node = node.with_override(key, value);
  sim::Scenario s = sim::Scenario::from_yaml(node);
  s.name = label;
  return s;
}

sim::Scenario RunSpec::load(std::uint64_t seed) const {
  sim::Scenario s = load_as_written();
  s.seed = seed;
  return s;
}

Study Study::load(const std::filesystem::path& path) { return from_yaml(ConfigNode::load_file(path)); }

Study Study::from_yaml(const ConfigNode& node) {
  Study study;
  study.file = node.file();
  study.name = node.get_string("name", std::filesystem::path(node.file()).stem().string());
  study.seeds = node.get_int("seeds", study.seeds, 1, 10000);
  const ConfigNode runs = node.child("runs");
  if (!runs.is_sequence() || runs.size() == 0) runs.fail("", "expected a non-empty list of runs");
  std::set<std::string> labels;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const ConfigNode run = runs.at(i);
    RunSpec spec;
    spec.label = run.get_string("label");
    if (!valid_label(spec.label)) run.fail("label", "use 1-80 characters of A-Z a-z 0-9 _ - .");
    spec.scenario = std::filesystem::absolute(run.get_path("scenario")).lexically_normal();
    spec.seeds = run.get_int("seeds", 0, 1, 10000);
    spec.overrides = read_overrides(run, "set");
    std::vector<RunSpec> expanded{spec};
    if (run.has("vary")) {
      const ConfigNode vary = run.child("vary");
      if (!vary.is_map() || vary.size() != 1) vary.fail("", "expected one dotted key with a list of values");
      const std::string key = vary.keys().front();
      const ConfigNode values = vary.child(key);
      if (!values.is_sequence() || values.size() == 0) values.fail("", "expected a non-empty list of values");
      expanded.clear();
      for (std::size_t v = 0; v < values.size(); ++v) {
        RunSpec one = spec;
        const std::string text = values.at(v).flow_text();
        one.label = spec.label + "_" + text;
        if (!valid_label(one.label)) values.at(v).fail("", "makes the label '" + one.label + "': use plain values");
        one.overrides.emplace_back(key, text);
        expanded.push_back(one);
      }
    }
    run.finish();
    for (RunSpec& one : expanded) {
      if (!labels.insert(one.label).second) run.fail("label", "'" + one.label + "' is used twice");
      try {
        (void)one.load_as_written();  // a bad scenario or override fails the study at load, naming the run
      } catch (const ConfigError& e) {
        run.fail("scenario", std::string("run ") + one.label + ": " + e.what());
      }
      study.runs.push_back(std::move(one));
    }
  }
  auto known = [&](const ConfigNode& where, const std::string& key, const std::string& label) {
    if (!labels.count(label)) where.fail(key, "no run is labelled '" + label + "'");
  };
  if (const auto comparisons = node.optional_child("comparisons")) {
    for (std::size_t i = 0; i < comparisons->size(); ++i) {
      const ConfigNode c = comparisons->at(i);
      ComparisonSpec spec{c.get_string("a"), c.get_string("b"), c.get_string("metric"), c.get_string("title", "")};
      known(c, "a", spec.a);
      known(c, "b", spec.b);
      c.finish();
      study.comparisons.push_back(spec);
    }
  }
  if (const auto figures = node.optional_child("figures")) {
    for (std::size_t i = 0; i < figures->size(); ++i) {
      const ConfigNode f = figures->at(i);
      FigureSpec spec;
      spec.id = f.get_string("id");
      if (!valid_label(spec.id)) f.fail("id", "use 1-80 characters of A-Z a-z 0-9 _ - .");
      spec.paper = f.get_string("paper", "");
      spec.kind = f.get_choice("kind", "", {"track3d", "speeds", "thrusts", "errors", "current_estimate", "distribution"});
      spec.caption = f.get_string("caption", "");
      spec.runs = read_labels(f, "runs");
      for (const auto& label : spec.runs) known(f, "runs", label);
      spec.metric = f.get_string("metric", spec.kind == "distribution" ? "" : "-");
      if (spec.kind == "distribution" && spec.metric.empty()) f.fail("metric", "a distribution needs a metric");
      if (f.has("time_range")) {
        const std::vector<double> range = f.get_doubles_in("time_range", 2, 0.0, 1e7);
        if (!(range[1] > range[0])) f.fail("time_range", "expected [from, to] with to > from (s)");
        spec.time_from = range[0];
        spec.time_to = range[1];
      }
      f.finish();
      study.figures.push_back(spec);
    }
  }
  if (const auto claims = node.optional_child("claims")) {
    for (std::size_t i = 0; i < claims->size(); ++i) {
      const ConfigNode c = claims->at(i);
      ClaimSpec spec;
      spec.claim = c.get_string("claim");
      spec.where = c.get_string("where", "");
      spec.explanation = c.get_string("explanation", "");
      spec.test = c.get_choice("test", "", {"at_most", "at_least", "ratio_at_least", "better"});
      spec.runs = read_labels(c, "runs");
      for (const auto& label : spec.runs) known(c, "runs", label);
      const std::size_t needed = (spec.test == "at_most" || spec.test == "at_least") ? 1 : 2;
      if (spec.runs.size() != needed) c.fail("runs", "'" + spec.test + "' needs " + std::to_string(needed) + " run(s)");
      spec.metric = c.get_string("metric");
      spec.value = spec.test == "better" ? 0.0 : c.get_double("value", 0.0, -1e12, 1e12);
      spec.over_max = c.get_choice("over", "mean", {"mean", "max"}) == "max";
      c.finish();
      if (spec.test == "better") {  // decided by a paired comparison: make sure the study has it
        const bool listed = std::any_of(study.comparisons.begin(), study.comparisons.end(), [&](const ComparisonSpec& x) {
          return x.a == spec.runs[0] && x.b == spec.runs[1] && x.metric == spec.metric;
        });
        if (!listed) study.comparisons.push_back({spec.runs[0], spec.runs[1], spec.metric, spec.claim});
      }
      study.claims.push_back(spec);
    }
  }
  node.finish();
  return study;
}

const RunSpec* Study::find(const std::string& label) const {
  for (const RunSpec& run : runs) {
    if (run.label == label) return &run;
  }
  return nullptr;
}

std::vector<Job> plan(const Study& study) {
  std::vector<Job> jobs;
  for (const RunSpec& run : study.runs) {
    const sim::Scenario scenario = run.load_as_written();
    // Per step: 1 for the model and the exact solvers, plus the swarm's candidates (a 50 x 50
    // QPSO-MPC step measures about 50 times an exact-MPC step), plus the NMPC's SQP iterations.
    double per_step = 1.0;
    if (scenario.controller == sim::ControllerType::kNmpc) {
      per_step += 2.0 * scenario.nmpc.sqp_iterations;
    } else if (scenario.kinematics.type == kin::KinematicsType::kQpsoMpc) {
      per_step += scenario.kinematics.qpso.population * scenario.kinematics.qpso.iterations / 50.0;
    }
    const double work = per_step * scenario.total_steps();
    if (!scenario.uses_randomness()) {
      // One run with the file's own seed (after overrides): every seed gives the same numbers.
      jobs.push_back({&run, scenario.seed, work});
      continue;
    }
    const int seeds = run.seeds > 0 ? run.seeds : study.seeds;
    for (int seed = 1; seed <= seeds; ++seed) jobs.push_back({&run, static_cast<std::uint64_t>(seed), work});
  }
  return jobs;
}

std::string fingerprint(const RunSpec& spec, std::uint64_t seed) {
  std::uint64_t hash = 0xcbf29ce484222325ULL;
  hash = fnv1a(hash, file_bytes(spec.scenario));
  const ConfigNode scenario = ConfigNode::load_file(spec.scenario);
  if (const auto vehicle = scenario.optional_child("vehicle")) {
    for (const char* key : {"model", "thrusters"}) {
      if (vehicle->has(key)) hash = fnv1a(hash, file_bytes(vehicle->get_path(key)));
    }
  }
  for (const auto& [key, value] : spec.overrides) hash = fnv1a(fnv1a(hash, key + "\n"), value + "\n");
  hash = fnv1a(hash, std::to_string(seed));
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(hash));
  return text;
}

}  // namespace hov::study
