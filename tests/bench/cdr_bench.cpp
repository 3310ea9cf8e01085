// What zero-copy loans would save on the data-sharing path (issue 19): a data-sharing writer
// serialises each sample into its pool and each reader deserialises it; a loan of a plain type
// (fixed size: no sequences, no strings) would skip both. Serialise + deserialise of the hot
// messages as the stack sends them (6 thrusters; a reference of Np + 1 = 11 points), per sample.
// Results in docs/BENCHMARKS.md (issue 19).
#include <benchmark/benchmark.h>
#include <fastdds/rtps/common/SerializedPayload.h>

#include <vector>

#include "hov_msgsPubSubTypes.h"

namespace {

using namespace hov::msg;
constexpr std::size_t kThrusters = 6, kPreviewPoints = 11;

void prepare(VehicleState& s) {
  s.thrust_applied(std::vector<double>(kThrusters, 0.25));
  s.true_efficiency(std::vector<double>(kThrusters, 1.0));
}
void prepare(Reference& r) { r.points(std::vector<ReferencePoint>(kPreviewPoints)); }
void prepare(ThrusterCommand& c) { c.thrust(std::vector<double>(kThrusters, 0.5)); }
void prepare(Wrench&) {}
void prepare(SpeedCommand&) {}

template <class PubSub>
void serialise_and_back(benchmark::State& state) {
  PubSub type;
  typename PubSub::type sample{}, received{};
  prepare(sample);
  prepare(received);  // a reader's sample keeps its sequences' capacity between takes
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.m_typeSize);
  for (auto _ : state) {
    type.serialize(&sample, &payload);
    type.deserialize(&payload, &received);
    benchmark::DoNotOptimize(received);
  }
  state.counters["bytes"] = static_cast<double>(payload.length);
}

BENCHMARK(serialise_and_back<VehicleStatePubSubType>)->Name("cdr/state");
BENCHMARK(serialise_and_back<ReferencePubSubType>)->Name("cdr/reference");
BENCHMARK(serialise_and_back<SpeedCommandPubSubType>)->Name("cdr/speed_command");
BENCHMARK(serialise_and_back<WrenchPubSubType>)->Name("cdr/wrench");
BENCHMARK(serialise_and_back<ThrusterCommandPubSubType>)->Name("cdr/thruster_command");

}  // namespace
