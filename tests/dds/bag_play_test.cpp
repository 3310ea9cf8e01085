// hov_bag play on hostile recordings (issue 13, "Recordings"): every wait of the player ends on
// SIGINT/SIGTERM (a message logged 31 years after the first one used to make it sleep through
// signals, its offset overflowing the clock), samples that do not decode as their channel's type
// are counted and named (they used to vanish: "181 published" of 210), and a channel whose schema
// id names no schema is an error naming the channel (it was std::map::at's "map::at").
// The recordings are written here with record::McapWriter. Own DDS domain id 186.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>

#include "middleware/mcap_topic.hpp"
#include "record/mcap_writer.hpp"
#include "stack_support.hpp"

namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;
const std::string kBag = std::string(HOV_BIN_DIR) + "/hov_bag";
constexpr std::uint64_t kSecond = 1'000'000'000ull;
constexpr std::uint64_t kStart = 1'700'000'000ull * kSecond;  // log time of the first message (2023)

hov::msg::VehicleState state(std::uint64_t sequence) {
  hov::msg::VehicleState s;
  s.vehicle_id(1);
  s.header().source_sequence(sequence);
  s.header().source_time(0.1 * static_cast<double>(sequence));
  return s;
}

struct PlayResult {
  int status = -1;
  std::string out, err;
};

/// hov_bag play FILE ARGS...; `signal_after` > 0: SIGTERM that long after the start.
PlayResult play(const fs::path& dir, const fs::path& file, std::vector<std::string> args,
         std::chrono::milliseconds signal_after = 0ms) {
  args.insert(args.begin(), {"play", file.string(), "--domain", "186"});
  hov::test::ChildProcess bag(kBag, args, dir / "stdout.txt", dir / "stderr.txt");
  PlayResult run;
  if (signal_after > 0ms) {
    std::this_thread::sleep_for(signal_after);
    kill(bag.pid(), SIGTERM);
  }
  run.status = bag.wait_exit(60s);
  run.out = bag.out();
  run.err = bag.err();
  return run;
}

TEST(BagPlay, AMessageLoggedYearsAheadIsAWaitThatSigtermEnds) {
  const fs::path dir = hov::test::temp_dir("bag_years_ahead");
  const fs::path file = dir / "years_ahead.mcap";
  {
    hov::record::McapWriter writer(file.string());
    hov::mw::McapTopic<hov::msg::VehicleStatePubSubType> states(writer, "hov/state");
    ASSERT_TRUE(states.write(state(0), kStart, kStart));
    const std::uint64_t later = kStart + 31ull * 365 * 24 * 3600 * kSecond;  // 31 years ahead
    ASSERT_TRUE(states.write(state(1), later, later));
    writer.close();
  }
  // The first sample goes out after the player's second for discovery; then it waits for the
  // second one, 31 years ahead, until SIGTERM.
  const auto sent = std::chrono::steady_clock::now();
  const PlayResult run = play(dir, file, {}, 3s);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count();
  EXPECT_EQ(run.status, 0) << run.err;
  EXPECT_NE(run.out.find("1 messages published"), std::string::npos) << run.out << run.err;
  EXPECT_LT(seconds, 50.0) << "the wait did not end on SIGTERM";  // the ChildProcess's own limit is 60 s
  fs::remove_all(dir);
}

TEST(BagPlay, SamplesThatDoNotDecodeAreCountedAndTheFirstIsNamed) {
  const fs::path dir = hov::test::temp_dir("bag_undecodable");
  const fs::path file = dir / "undecodable.mcap";
  {
    hov::record::McapWriter writer(file.string());
    hov::mw::McapTopic<hov::msg::VehicleStatePubSubType> states(writer, "hov/state");
    for (std::uint64_t k = 0; k < 3; ++k) ASSERT_TRUE(states.write(state(k), kStart + k, kStart + k));
    // Two more messages on the same channel (id 1) that are not CDR of a VehicleState.
    const std::uint8_t garbage[] = {0x00, 0x07, 0x00, 0x00, 0xff, 0xff, 0xff, 0xff, 0x01};
    writer.write_message(1, 3, kStart + 3, kStart + 3, garbage, sizeof garbage);
    writer.write_message(1, 4, kStart + 4, kStart + 4, garbage, 3);
    writer.close();
  }
  const PlayResult run = play(dir, file, {"--as-fast-as-possible"});
  EXPECT_EQ(run.status, 0) << run.err;
  EXPECT_NE(run.out.find("3 messages published"), std::string::npos) << run.out << run.err;
  EXPECT_NE(run.err.find("warning: 2 samples skipped"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find(file.string() + ": offset "), std::string::npos) << run.err;
  EXPECT_NE(run.err.find(": hov/state: "), std::string::npos) << run.err;
  fs::remove_all(dir);
}

TEST(BagPlay, AChannelWhoseSchemaIsNotInTheFileIsAnErrorNamingTheChannel) {
  const fs::path dir = hov::test::temp_dir("bag_no_schema");
  const fs::path file = dir / "no_schema.mcap";
  {
    hov::record::McapWriter writer(file.string());
    const std::uint16_t channel = writer.add_channel(0, "hov/state", "cdr");  // schema 0: none
    const std::uint8_t payload[] = {0x00, 0x01, 0x00, 0x00};
    writer.write_message(channel, 0, kStart, kStart, payload, sizeof payload);
    writer.close();
  }
  const PlayResult run = play(dir, file, {"--as-fast-as-possible"});
  EXPECT_EQ(run.status, 1) << run.out << run.err;
  EXPECT_NE(run.err.find("channel hov/state has no schema (schema id 0)"), std::string::npos) << run.err;
  EXPECT_EQ(run.err.find("map::at"), std::string::npos) << run.err;
  fs::remove_all(dir);
}

}  // namespace
