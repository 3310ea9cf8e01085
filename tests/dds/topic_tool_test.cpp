// hov_topic against samples this test publishes: list shows the topic, its type and its writer;
// echo prints the samples' values (JSON lines and YAML), filtered by vehicle id; hz counts them;
// an unknown topic is refused. Own DDS domain 69.
#include <gtest/gtest.h>

#include <atomic>
#include <regex>
#include <thread>

#include "hov_msgsPubSubTypes.h"
#include "middleware/dds.hpp"
#include "middleware/topics.hpp"
#include "stack_support.hpp"

namespace {

using namespace std::chrono_literals;
const std::string kTopic = std::string(HOV_BIN_DIR) + "/hov_topic";

class Publisher {
 public:
  Publisher() : participant_(69), writer_(participant_, hov::mw::topic::wrench) {
    thread_ = std::thread([this] {
      std::uint64_t k = 0;
      while (!stop_) {
        hov::msg::Wrench w;
        w.vehicle_id(k % 2 == 0 ? 1 : 2);  // vehicle 2's samples must be filtered out
        w.header().source_sequence(k);
        w.header().source_time(0.1 * static_cast<double>(k));
        w.tau({1.5, -2.25, 3.0, static_cast<double>(k)});
        writer_.write(w);
        ++k;
        std::this_thread::sleep_for(20ms);
      }
    });
  }
  ~Publisher() {
    stop_ = true;
    thread_.join();
  }

 private:
  hov::mw::Participant participant_;
  hov::mw::Writer<hov::msg::WrenchPubSubType> writer_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

hov::test::ChildProcess run(const std::filesystem::path& dir, const std::string& name, std::vector<std::string> args) {
  return hov::test::ChildProcess(kTopic, std::move(args), dir / (name + ".out"), dir / (name + ".err"));
}

TEST(TopicTool, ListEchoAndHzShowWhatIsPublished) {
  const auto dir = hov::test::temp_dir("topic_tool");
  Publisher publisher;

  auto list = run(dir, "list", {"--domain", "69", "list", "--wait", "2"});
  ASSERT_EQ(list.wait_exit(60s), 0) << list.err();
  EXPECT_TRUE(std::regex_search(list.out(), std::regex("hov/wrench +hov::msg::Wrench +1 +0"))) << list.out();

  auto echo = run(dir, "echo", {"--domain", "69", "echo", "hov/wrench", "--vehicle-id", "1", "--count", "3"});
  ASSERT_EQ(echo.wait_exit(60s), 0) << echo.err();
  const std::string out = echo.out();
  int lines = 0;
  std::smatch m;
  for (auto it = out.cbegin(); std::regex_search(it, out.cend(), m, std::regex("\\{\"vehicle_id\": ([0-9]+), .*\n")); it = m.suffix().first) {
    EXPECT_EQ(m[1].str(), "1");
    ++lines;
  }
  EXPECT_EQ(lines, 3) << out;
  EXPECT_NE(out.find("\"tau\": [1.5, -2.25, 3, "), std::string::npos) << out;

  auto yaml = run(dir, "yaml", {"--domain", "69", "echo", "hov/wrench", "--count", "1", "--format", "yaml"});
  ASSERT_EQ(yaml.wait_exit(60s), 0) << yaml.err();
  EXPECT_NE(yaml.out().find("---\nvehicle_id: "), std::string::npos) << yaml.out();
  EXPECT_NE(yaml.out().find("header:\n  source_sequence: "), std::string::npos) << yaml.out();

  auto hz = run(dir, "hz", {"--domain", "69", "hz", "hov/wrench", "--vehicle-id", "1", "--count", "3", "--window", "2"});
  ASSERT_EQ(hz.wait_exit(60s), 0) << hz.err();
  EXPECT_TRUE(std::regex_search(hz.out(), std::regex("hov/wrench: rate [0-9.]+ Hz, gaps min [0-9.]+ mean [0-9.]+ max [0-9.]+ ms")))
      << hz.out();

  auto bad = run(dir, "bad", {"--domain", "69", "echo", "hov/nope"});
  EXPECT_EQ(bad.wait_exit(60s), 1);
  EXPECT_NE(bad.err().find("unknown topic 'hov/nope'"), std::string::npos) << bad.err();
  std::filesystem::remove_all(dir);
}

}  // namespace
