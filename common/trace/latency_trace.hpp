#pragma once
// The latency figures of a run, computed from the trace every stage writes into the header of what
// it publishes (idl/hov_msgs.idl: MessageHeader.step_start_ns and InputStamp inputs[3]). No DDS in
// here: the probe (tools/latency_probe) turns received messages into TraceRecords, and the latency
// tool (tools/latency) analyses them after the run.
//
// For a message M published by stage S (its output topic), with the wall clock throughout (ns):
//   hop  "IN -> S"    = stamp.received_ns - stamp.publish_time_ns for every input stamp of M: from the
//                       upstream writer's write() to S's listener having the sample (deserialised);
//                       each (S, IN, input sequence) is counted once (an input reused for two steps
//                       in real time is one delivery).
//   wait "S"          = M.step_start_ns - the latest received_ns of M's inputs: S's wake-up and the
//                       join of its inputs (not for the vehicle, whose steps start on its clock).
//   compute "S"       = M.publish_time_ns - M.step_start_ns: the step and the filling of the message
//                       (publish_time_ns is stamped just before write(), so the serialisation
//                       is part of the hop); the vehicle's also holds the fault and status work
//                       of its loop before the next state.
//   end-to-end        = for state k + 1, whose stamp is thruster command k: the command's
//                       received_ns at the vehicle - state k's publish_time_ns.
//   period jitter "S" = |publish(k + 1) - publish(k) - loop period| over consecutive sequences of
//                       S's output.
// Every figure is in microseconds. Warm-up steps (sequence < warmup_steps) are left out.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/latency_stats.hpp"

namespace hov::trace {

/// The traced topics; the values are the TRACE_* codes of idl/hov_msgs.idl.
enum class Topic : std::uint32_t {
  none = 0,
  state = 1,
  reference = 2,
  current_estimate = 3,
  speed_command = 4,
  wrench = 5,
  thruster_command = 6,
  allocation_status = 7,
};
constexpr std::uint32_t kTopicCount = 8;

/// "state", "reference", ...; "none" for Topic::none and unknown codes.
const char* topic_name(Topic topic);
/// The stage that publishes the topic: "vehicle", "reference", "observer", "kinematics",
/// "dynamics", "allocator" ("" for none).
const char* stage_of(Topic topic);
/// The topic of a name of topic_name(); Topic::none if unknown.
Topic topic_from_name(const std::string& name);

struct Stamp {
  Topic topic = Topic::none;
  std::uint64_t sequence = 0;
  std::int64_t publish_ns = 0;
  std::int64_t received_ns = 0;
};

/// One message of a traced topic as the probe received it.
struct TraceRecord {
  Topic topic = Topic::none;
  std::uint64_t sequence = 0;  ///< header.source_sequence
  std::int64_t publish_ns = 0;
  std::int64_t step_start_ns = 0;
  std::array<Stamp, 3> inputs{};
};

struct AnalysisOptions {
  std::uint64_t warmup_steps = 0;  ///< sequences below this are left out
  double loop_period = 0.1;        ///< s: the nominal period of every stage (jitter)
};

enum class FigureKind { end_to_end, hop, wait, compute, jitter };
const char* to_string(FigureKind kind);

/// One figure of the run: its samples (us) and their summary.
struct Figure {
  FigureKind kind = FigureKind::hop;
  std::string name;  ///< "end-to-end", "state -> kinematics", "kinematics", ...
  std::vector<double> samples_us;
  LatencySummary summary;
};

/// A figure of `samples` (us) with its summary.
Figure make_figure(FigureKind kind, std::string name, std::vector<double> samples);

/// The figures of `records` (any order; duplicates of a sequence are kept once per figure), in a
/// fixed order: end-to-end, the hops in pipeline order, then wait, compute and jitter per stage.
/// Figures without samples are left out.
std::vector<Figure> analyse(const std::vector<TraceRecord>& records, const AnalysisOptions& options);

/// Intervals longer than `deadline` (s) between consecutive outputs of a stage (by sequence,
/// missing sequences included: a stall that drops outputs is a gap too), summed over the stages.
/// What a reader's deadline QoS would count as missed once per gap.
std::size_t deadline_gaps(const std::vector<TraceRecord>& records, const AnalysisOptions& options, double deadline);

/// The CSV the probe writes (one record per line, header line first):
///   topic,sequence,publish_ns,step_start_ns,in0_topic,in0_sequence,in0_publish_ns,in0_received_ns,in1_...,in2_...
std::string csv_header();
std::string to_csv(const TraceRecord& record);
/// Reads a file of to_csv() lines. Throws std::runtime_error naming the file and line on a bad line.
std::vector<TraceRecord> read_trace_csv(const std::string& path);

}  // namespace hov::trace
