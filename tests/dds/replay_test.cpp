// Record and replay: a recorded lockstep run of (a); its state, reference and current-estimate
// topics replayed (hov_bag play --pace-on) into a lone kinematics controller in lockstep mode
// reproduce the recorded speed commands exactly, the way a user debugs one stage from a field
// recording. hov_bag info reports the recording; bad files (wrong magic, truncated, corrupted
// chunk) give one clear error. Own DDS domains 80 (the run) and 81 (the replay).
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <map>
#include <regex>

#include "hov_msgsPubSubTypes.h"
#include "record/mcap_reader.hpp"
#include "stack_support.hpp"

namespace {

using namespace std::chrono_literals;
const std::string kSource = HOV_SOURCE_DIR;
const std::string kBin = HOV_BIN_DIR;
const std::string kScenario = kSource + "/deploy/scenarios/a_qpso_mpc_hybrid.yaml";

/// Every hov/speed_command of a recording, by source sequence.
std::map<std::uint64_t, hov::msg::SpeedCommand> speed_commands(const std::string& file) {
  std::map<std::uint64_t, hov::msg::SpeedCommand> out;
  hov::record::McapReader reader(file);
  hov::msg::SpeedCommandPubSubType type;
  reader.read([&](const hov::record::McapMessage& m) {
    if (reader.channels().at(m.channel_id).topic != "hov/speed_command") return;
    eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(m.size));
    std::memcpy(payload.data, m.data, m.size);
    payload.length = static_cast<std::uint32_t>(m.size);
    hov::msg::SpeedCommand c;
    if (type.deserialize(&payload, &c)) out[c.header().source_sequence()] = c;
  });
  return out;
}

TEST(Replay, RecordedInputsIntoALoneKinematicsControllerReproduceItsCommands) {
  const auto dir = hov::test::temp_dir("replay");
  const auto recording = dir / "run.mcap";
  {
    hov::test::ChildProcess run(kBin + "/hov_launch",
                                {kSource + "/deploy/stacks/paper_a_lockstep_recorded.yaml", "--domain", "80", "--log-level",
                                 "warn", "--arg", "recorder=--output=" + recording.string(), "--arg",
                                 "vehicle=--duration=20", "--arg", "monitor=--duration=20"},
                                dir / "run.out", dir / "run.err");
    ASSERT_EQ(run.wait_exit(300s), 0) << run.err();
  }
  // info: complete, 200 messages on the control topics.
  {
    hov::test::ChildProcess info(kBin + "/hov_bag", {"info", recording.string()}, dir / "info.out", dir / "info.err");
    ASSERT_EQ(info.wait_exit(60s), 0) << info.err();
    EXPECT_NE(info.out().find("complete:  yes"), std::string::npos) << info.out();
    EXPECT_TRUE(std::regex_search(info.out(), std::regex("hov/speed_command +hov::msg::SpeedCommand +200 ")))
        << info.out();
  }
  const auto recorded = speed_commands(recording.string());
  ASSERT_EQ(recorded.size(), 200u);

  // The in-process runner writes the same recording: same channels and schemas, same commands.
  const auto in_process = dir / "in_process.mcap";
  {
    hov::test::ChildProcess runner(kBin + "/hov_scenario",
                                   {kScenario, "--duration", "20", "--mcap", in_process.string(), "--no-progress"},
                                   dir / "scenario.out", dir / "scenario.err");
    ASSERT_EQ(runner.wait_exit(300s), 0) << runner.err();
    hov::record::McapReader distributed(recording.string()), local(in_process.string());
    distributed.read([](const hov::record::McapMessage&) {});
    local.read([](const hov::record::McapMessage&) {});
    std::map<std::string, std::string> types_distributed, types_local;
    for (const auto& [id, c] : distributed.channels()) types_distributed[c.topic] = distributed.schemas().at(c.schema_id).name;
    for (const auto& [id, c] : local.channels()) types_local[c.topic] = local.schemas().at(c.schema_id).name;
    for (const auto& [topic, type] : types_local) EXPECT_EQ(types_distributed[topic], type) << topic;
    EXPECT_EQ(types_local.size(), 7u);  // the control topics (no health, no component status in one process)
    const auto local_commands = speed_commands(in_process.string());
    ASSERT_EQ(local_commands.size(), recorded.size());
    for (const auto& [k, c] : recorded) {
      for (int i = 0; i < 4; ++i) {
        ASSERT_EQ(local_commands.at(k).speed()[static_cast<std::size_t>(i)], c.speed()[static_cast<std::size_t>(i)]) << k;
      }
      ASSERT_EQ(local_commands.at(k).cost(), c.cost()) << k;
    }
  }

  // The lone kinematics controller, and a recorder of its answers, on another domain.
  const auto answers = dir / "answers.mcap";
  hov::test::ChildProcess kinematics(kBin + "/hov_kinematics",
                                     {"--scenario", kScenario, "--config", kSource + "/deploy/config/kinematics.yaml",
                                      "--domain", "81", "--mode", "lockstep", "--log-level", "warn"},
                                     dir / "kin.out", dir / "kin.err");
  hov::test::ChildProcess recorder(kBin + "/hov_record",
                                   {"--domain", "81", "--topics", "hov/speed_command", "--output", answers.string()},
                                   dir / "rec.out", dir / "rec.err");
  std::this_thread::sleep_for(1s);  // the recorder's reader (the player itself waits for the kinematics)
  hov::test::ChildProcess play(kBin + "/hov_bag",
                               {"play", recording.string(), "--domain", "81", "--topics",
                                "hov/state,hov/reference,hov/current_estimate", "--pace-on", "hov/speed_command",
                                "--timeout", "30"},
                               dir / "play.out", dir / "play.err");
  ASSERT_EQ(play.wait_exit(300s), 0) << play.err() << kinematics.err();
  EXPECT_NE(play.out().find("600 messages published"), std::string::npos) << play.out();
  std::this_thread::sleep_for(500ms);
  ASSERT_EQ(kill(recorder.pid(), SIGTERM), 0);
  ASSERT_EQ(recorder.wait_exit(60s), 0) << recorder.err();

  const auto replayed = speed_commands(answers.string());
  ASSERT_EQ(replayed.size(), recorded.size());
  for (const auto& [k, original] : recorded) {
    const auto& again = replayed.at(k);
    for (int i = 0; i < 4; ++i) {
      ASSERT_EQ(again.speed()[static_cast<std::size_t>(i)], original.speed()[static_cast<std::size_t>(i)]) << "step " << k;
    }
    ASSERT_EQ(again.cost(), original.cost()) << "step " << k;
    ASSERT_EQ(again.iterations(), original.iterations()) << "step " << k;
  }

  // Bad files: one clear error each, exit 1; a truncated file is read up to its last complete record.
  const std::string bytes = hov::test::read_file(recording);
  auto write = [&](const std::string& name, const std::string& content) {
    std::ofstream(dir / name, std::ios::binary) << content;
    return (dir / name).string();
  };
  std::string corrupted = bytes;
  corrupted[corrupted.size() / 3] = static_cast<char>(corrupted[corrupted.size() / 3] ^ 0x5a);
  const std::pair<std::string, std::string> bad[] = {
      {write("magic.mcap", "NOT MCAP" + bytes.substr(8)), "not an MCAP file (wrong magic at offset 0)"},
      {write("corrupted.mcap", corrupted), "corrupted chunk"},
  };
  for (const auto& [file, message] : bad) {
    hov::test::ChildProcess info(kBin + "/hov_bag", {"info", file}, dir / "bad.out", dir / "bad.err");
    EXPECT_EQ(info.wait_exit(60s), 1) << file;
    EXPECT_NE(info.err().find(message), std::string::npos) << info.err();
  }
  hov::test::ChildProcess cut(kBin + "/hov_bag", {"info", write("cut.mcap", bytes.substr(0, bytes.size() - 5000))},
                              dir / "cut.out", dir / "cut.err");
  EXPECT_EQ(cut.wait_exit(60s), 0) << cut.err();
  EXPECT_NE(cut.out().find("complete:  no: cut short"), std::string::npos) << cut.out();
  std::filesystem::remove_all(dir);
}

}  // namespace
