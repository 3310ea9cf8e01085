// Writes the binary seed corpora of the fuzz targets (tools/fuzz.sh runs it before fuzzing), so
// no recording or payload is kept in the tree: for admission, one CDR payload of each control
// type (valid samples, prefixed by the target's type byte); for mcap_reader, a small recording
// of those samples made by the project's McapWriter. Usage: make_seeds CORPUS_DIR
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "hov_msgsPubSubTypes.h"
#include "record/mcap_writer.hpp"

namespace {

template <class PubSub>
std::vector<std::uint8_t> serialise(typename PubSub::type sample) {
  PubSub type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&sample)());
  type.serialize(&sample, &payload);
  return std::vector<std::uint8_t>(payload.data, payload.data + payload.length);
}

template <class Sample>
Sample addressed(std::uint64_t k) {
  Sample s;
  s.vehicle_id(1);
  s.header().source_sequence(k);
  s.header().source_incarnation(0x5eed);
  s.header().source_time(0.1 * static_cast<double>(k));
  return s;
}

void put(const std::filesystem::path& file, std::uint8_t prefix, const std::vector<std::uint8_t>& bytes) {
  std::ofstream out(file, std::ios::binary);
  out.put(static_cast<char>(prefix));
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_seeds CORPUS_DIR (writes admission/ and mcap_reader/ in it)\n");
    return 1;
  }
  namespace msg = hov::msg;
  const std::filesystem::path dir(argv[1]);
  std::filesystem::create_directories(dir / "admission");
  std::filesystem::create_directories(dir / "mcap_reader");
  auto state = addressed<msg::VehicleState>(3);
  state.thrust_applied(std::vector<double>(6, 0.25));
  state.true_efficiency(std::vector<double>(6, 1.0));
  auto reference = addressed<msg::Reference>(3);
  reference.points(std::vector<msg::ReferencePoint>(11));
  auto command = addressed<msg::ThrusterCommand>(3);
  command.thrust(std::vector<double>(6, 0.5));
  const std::vector<std::vector<std::uint8_t>> payloads = {
      serialise<msg::VehicleStatePubSubType>(state),
      serialise<msg::ReferencePubSubType>(reference),
      serialise<msg::CurrentEstimatePubSubType>(addressed<msg::CurrentEstimate>(3)),
      serialise<msg::SpeedCommandPubSubType>(addressed<msg::SpeedCommand>(3)),
      serialise<msg::WrenchPubSubType>(addressed<msg::Wrench>(3)),
      serialise<msg::ThrusterCommandPubSubType>(command)};
  for (std::size_t i = 0; i < payloads.size(); ++i) {
    put(dir / "admission" / ("seed_" + std::to_string(i)), static_cast<std::uint8_t>(i), payloads[i]);
  }
  const char* const topics[] = {"hov/state", "hov/reference", "hov/current_estimate", "hov/speed_command", "hov/wrench",
                                "hov/thruster_command"};
  for (const auto compression : {hov::record::Compression::zstd, hov::record::Compression::none}) {
    hov::record::McapWriterOptions options;
    options.compression = compression;
    options.chunk_size = 512;
    const auto file = dir / "mcap_reader" / (compression == hov::record::Compression::zstd ? "zstd.mcap" : "plain.mcap");
    hov::record::McapWriter writer(file.string(), options);
    for (std::size_t i = 0; i < payloads.size(); ++i) {
      const auto schema = writer.add_schema("hov::msg::T" + std::to_string(i), "ros2idl", "struct T { double x; };");
      const auto channel = writer.add_channel(schema, topics[i], "cdr");
      for (std::uint32_t k = 0; k < 3; ++k) {
        writer.write_message(channel, k, 1000 + k, 1000 + k, payloads[i].data(), payloads[i].size());
      }
    }
    writer.close();
  }
  std::printf("seeds written to %s\n", dir.c_str());
  return 0;
}
