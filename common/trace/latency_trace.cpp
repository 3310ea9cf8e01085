#include "trace/latency_trace.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

namespace hov::trace {
namespace {

struct TopicInfo {
  Topic topic;
  const char* name;
  const char* stage;
};
constexpr TopicInfo kTopics[] = {
    {Topic::none, "none", ""},
    {Topic::state, "state", "vehicle"},
    {Topic::reference, "reference", "reference"},
    {Topic::current_estimate, "current_estimate", "observer"},
    {Topic::speed_command, "speed_command", "kinematics"},
    {Topic::wrench, "wrench", "dynamics"},
    {Topic::thruster_command, "thruster_command", "allocator"},
    {Topic::allocation_status, "allocation_status", "allocator"},
};

/// The output of each stage whose records carry its figures, in pipeline order (the allocator's
/// status has the same stamps as its thruster command and is not counted twice).
constexpr Topic kStageOutputs[] = {Topic::reference, Topic::current_estimate, Topic::speed_command,
                                   Topic::wrench,    Topic::thruster_command, Topic::state};

double us(std::int64_t ns) { return 1e-3 * static_cast<double>(ns); }

}  // namespace

Figure make_figure(FigureKind kind, std::string name, std::vector<double> samples) {
  Figure f;
  f.kind = kind;
  f.name = std::move(name);
  f.samples_us = std::move(samples);
  LatencyRecorder recorder;
  recorder.configure(std::max<std::size_t>(f.samples_us.size(), 1));
  for (double v : f.samples_us) recorder.add(v);
  f.summary = recorder.summary();
  return f;
}

const char* topic_name(Topic topic) {
  for (const auto& t : kTopics) {
    if (t.topic == topic) return t.name;
  }
  return "none";
}

const char* stage_of(Topic topic) {
  for (const auto& t : kTopics) {
    if (t.topic == topic) return t.stage;
  }
  return "";
}

Topic topic_from_name(const std::string& name) {
  for (const auto& t : kTopics) {
    if (name == t.name) return t.topic;
  }
  return Topic::none;
}

const char* to_string(FigureKind kind) {
  switch (kind) {
    case FigureKind::end_to_end: return "end_to_end";
    case FigureKind::hop: return "hop";
    case FigureKind::wait: return "wait";
    case FigureKind::compute: return "compute";
    case FigureKind::jitter: return "jitter";
  }
  return "?";
}

std::vector<Figure> analyse(const std::vector<TraceRecord>& records, const AnalysisOptions& options) {
  // One record per (topic, sequence): the first one received.
  std::map<Topic, std::map<std::uint64_t, const TraceRecord*>> by_topic;
  for (const TraceRecord& r : records) {
    if (r.topic == Topic::none || r.sequence < options.warmup_steps) continue;
    by_topic[r.topic].emplace(r.sequence, &r);
  }
  const auto& states = by_topic[Topic::state];

  std::vector<Figure> figures;
  {  // end-to-end: state k published -> thruster command k received by the vehicle (stamped in state k + 1)
    std::vector<double> samples;
    std::set<std::uint64_t> seen;
    for (const auto& [sequence, r] : states) {
      const Stamp& command = r->inputs[0];
      if (command.topic != Topic::thruster_command || command.received_ns == 0) continue;
      if (command.sequence < options.warmup_steps || !seen.insert(command.sequence).second) continue;
      const auto origin = states.find(command.sequence);
      if (origin == states.end()) continue;
      samples.push_back(us(command.received_ns - origin->second->publish_ns));
    }
    if (!samples.empty()) figures.push_back(make_figure(FigureKind::end_to_end, "end-to-end", std::move(samples)));
  }
  // Hops, in pipeline order of the receiving stage, then of the input topic.
  for (Topic output : kStageOutputs) {
    std::map<Topic, std::vector<double>> hops;
    std::map<Topic, std::set<std::uint64_t>> seen;
    for (const auto& [sequence, r] : by_topic[output]) {
      for (const Stamp& s : r->inputs) {
        if (s.topic == Topic::none || s.publish_ns == 0 || s.received_ns == 0) continue;
        if (s.sequence < options.warmup_steps || !seen[s.topic].insert(s.sequence).second) continue;
        hops[s.topic].push_back(us(s.received_ns - s.publish_ns));
      }
    }
    for (auto& [input, samples] : hops) {
      figures.push_back(make_figure(FigureKind::hop, std::string(topic_name(input)) + " -> " + stage_of(output),
                                    std::move(samples)));
    }
  }
  // Wait, compute and period jitter of each stage.
  for (FigureKind kind : {FigureKind::wait, FigureKind::compute, FigureKind::jitter}) {
    for (Topic output : kStageOutputs) {
      const auto& outputs = by_topic[output];
      std::vector<double> samples;
      const TraceRecord* previous = nullptr;
      for (const auto& [sequence, r] : outputs) {
        if (kind == FigureKind::compute && r->step_start_ns != 0) {
          samples.push_back(us(r->publish_ns - r->step_start_ns));
        } else if (kind == FigureKind::wait && output != Topic::state && r->step_start_ns != 0) {
          std::int64_t last_input = 0;
          for (const Stamp& s : r->inputs) last_input = std::max(last_input, s.received_ns);
          if (last_input != 0) samples.push_back(us(r->step_start_ns - last_input));
        } else if (kind == FigureKind::jitter) {
          if (previous != nullptr && previous->sequence + 1 == sequence) {
            samples.push_back(std::abs(us(r->publish_ns - previous->publish_ns) - 1e6 * options.loop_period));
          }
          previous = r;
        }
      }
      if (!samples.empty()) figures.push_back(make_figure(kind, stage_of(output), std::move(samples)));
    }
  }
  return figures;
}

std::size_t deadline_gaps(const std::vector<TraceRecord>& records, const AnalysisOptions& options, double deadline) {
  std::map<Topic, std::map<std::uint64_t, std::int64_t>> publish;
  for (const TraceRecord& r : records) {
    if (r.topic == Topic::none || r.sequence < options.warmup_steps) continue;
    publish[r.topic].emplace(r.sequence, r.publish_ns);
  }
  std::size_t gaps = 0;
  const auto limit = static_cast<std::int64_t>(deadline * 1e9);
  for (Topic output : kStageOutputs) {
    const auto& times = publish[output];
    for (auto it = times.begin(); it != times.end() && std::next(it) != times.end(); ++it) {
      if (std::next(it)->second - it->second > limit) ++gaps;
    }
  }
  return gaps;
}

std::string csv_header() {
  std::string h = "topic,sequence,publish_ns,step_start_ns";
  for (int i = 0; i < 3; ++i) {
    const std::string p = ",in" + std::to_string(i) + "_";
    h += p + "topic" + p + "sequence" + p + "publish_ns" + p + "received_ns";
  }
  return h;
}

std::string to_csv(const TraceRecord& r) {
  std::ostringstream line;
  line << topic_name(r.topic) << ',' << r.sequence << ',' << r.publish_ns << ',' << r.step_start_ns;
  for (const Stamp& s : r.inputs) {
    line << ',' << topic_name(s.topic) << ',' << s.sequence << ',' << s.publish_ns << ',' << s.received_ns;
  }
  return line.str();
}

std::vector<TraceRecord> read_trace_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open the trace file");
  std::vector<TraceRecord> records;
  std::string line;
  int number = 0;
  auto bad = [&](const std::string& why) {
    return std::runtime_error(path + ": line " + std::to_string(number) + ": " + why);
  };
  while (std::getline(in, line)) {
    ++number;
    if (number == 1) {
      if (line != csv_header()) throw bad("not a latency trace (expected the header \"" + csv_header() + "\")");
      continue;
    }
    if (line.empty()) continue;
    std::vector<std::string> fields;
    std::stringstream split(line);
    for (std::string field; std::getline(split, field, ',');) fields.push_back(field);
    if (fields.size() != 16) throw bad("expected 16 fields, found " + std::to_string(fields.size()));
    auto topic = [&](const std::string& name) {
      const Topic t = topic_from_name(name);
      if (t == Topic::none && name != "none") throw bad("unknown topic '" + name + "'");
      return t;
    };
    auto integer = [&](const std::string& text, const char* what) {
      std::size_t used = 0;
      long long value = 0;
      try {
        value = std::stoll(text, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != text.size() || text.empty()) throw bad(std::string("bad ") + what + " '" + text + "'");
      return value;
    };
    TraceRecord r;
    r.topic = topic(fields[0]);
    r.sequence = static_cast<std::uint64_t>(integer(fields[1], "sequence"));
    r.publish_ns = integer(fields[2], "publish_ns");
    r.step_start_ns = integer(fields[3], "step_start_ns");
    for (std::size_t i = 0; i < 3; ++i) {
      const std::size_t base = 4 + 4 * i;
      r.inputs[i].topic = topic(fields[base]);
      r.inputs[i].sequence = static_cast<std::uint64_t>(integer(fields[base + 1], "input sequence"));
      r.inputs[i].publish_ns = integer(fields[base + 2], "input publish_ns");
      r.inputs[i].received_ns = integer(fields[base + 3], "input received_ns");
    }
    records.push_back(r);
  }
  return records;
}

}  // namespace hov::trace
