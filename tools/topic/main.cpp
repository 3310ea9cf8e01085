// hov_topic: look at the topics of a running stack, in the manner of `ros2 topic`.
//
//   hov_topic list [--wait S]                     topics seen, their types, writers and readers
//   hov_topic echo TOPIC [--vehicle-id N] [--format json|yaml] [--count N]
//   hov_topic hz TOPIC [--vehicle-id N] [--window S] [--deadline S] [--count N]
//
// echo prints every sample of the topic (JSON lines by default); hz prints once a second the rate,
// the gaps between samples and the requested-deadline misses over the last window. The topics are
// the project's (idl/hov_msgs.idl); list shows every topic on the domain.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <deque>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>
#include <type_traits>

#include "hov_msgsPubSubTypes.h"
#include "middleware/dds.hpp"
#include "middleware/participant_cli.hpp"
#include "middleware/node.hpp"
#include "middleware/topics.hpp"
#include "print.hpp"

namespace {

using namespace hov;
using Clock = std::chrono::steady_clock;

/// Calls f(std::type_identity<PubSubType>{}) for one of the project's topics; false if unknown.
template <class F>
bool with_topic(const std::string& topic, F&& f) {
  return mw::with_topic(topic, [&](const auto& spec) {
    f(std::type_identity<typename std::decay_t<decltype(spec)>::PubSubType>{});
  });
}

/// Transient-local topics are read with their own profile, so echo shows the current state at once.
std::string reader_profile(const std::string& topic) {
  std::string profile = "monitor_reader";
  mw::with_topic(topic, [&](const auto& spec) { profile = spec.monitor_profile; });
  return profile;
}

class DiscoveryListener : public eprosima::fastdds::dds::DomainParticipantListener {
 public:
  struct Entry {
    std::string type;
    std::set<std::string> writers, readers;  // GUIDs
  };
  void on_publisher_discovery(eprosima::fastdds::dds::DomainParticipant*,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    std::lock_guard<std::mutex> lock(mutex_);
    Entry& e = topics_[info.info.topicName().to_string()];
    e.type = info.info.typeName().to_string();
    std::ostringstream guid;
    guid << info.info.guid();
    if (info.status == eprosima::fastrtps::rtps::WriterDiscoveryInfo::DISCOVERED_WRITER) e.writers.insert(guid.str());
    if (info.status == eprosima::fastrtps::rtps::WriterDiscoveryInfo::REMOVED_WRITER) {
      e.writers.erase(guid.str());
    }
  }
  void on_subscriber_discovery(eprosima::fastdds::dds::DomainParticipant*,
                               eprosima::fastrtps::rtps::ReaderDiscoveryInfo&& info) override {
    std::lock_guard<std::mutex> lock(mutex_);
    Entry& e = topics_[info.info.topicName().to_string()];
    e.type = info.info.typeName().to_string();
    std::ostringstream guid;
    guid << info.info.guid();
    if (info.status == eprosima::fastrtps::rtps::ReaderDiscoveryInfo::DISCOVERED_READER) e.readers.insert(guid.str());
    if (info.status == eprosima::fastrtps::rtps::ReaderDiscoveryInfo::REMOVED_READER) {
      e.readers.erase(guid.str());
    }
  }
  std::map<std::string, Entry> topics() {
    std::lock_guard<std::mutex> lock(mutex_);
    return topics_;
  }

 private:
  std::mutex mutex_;
  std::map<std::string, Entry> topics_;
};

int run_list(const mw::ParticipantOptions& network, double wait) {
  const int domain = network.domain;
  DiscoveryListener listener;
  mw::Participant participant(network, &listener);
  std::this_thread::sleep_for(std::chrono::duration<double>(wait));
  const auto topics = listener.topics();
  std::printf("%-24s %-26s %8s %8s\n", "topic", "type", "writers", "readers");
  for (const auto& [name, e] : topics) {
    std::printf("%-24s %-26s %8zu %8zu\n", name.c_str(), e.type.c_str(), e.writers.size(), e.readers.size());
  }
  if (topics.empty()) std::fprintf(stderr, "no topics seen on domain %d in %.1f s\n", domain, wait);
  return 0;
}

template <class PubSub>
int run_echo(mw::Participant& participant, const std::string& topic, int vehicle_id, bool yaml, long count) {
  mw::Wakeup wakeup;
  mw::Reader<PubSub> reader(participant, topic, mw::queue(reader_profile(topic)));
  if (vehicle_id >= 0) reader.accept_only_vehicle(static_cast<unsigned>(vehicle_id));
  reader.set_wakeup(&wakeup);
  topic::Emitter emitter(yaml);
  typename PubSub::type sample;
  long printed = 0;
  std::uint64_t seen = wakeup.generation();
  while (!mw::stop_requested() && (count <= 0 || printed < count)) {
    while ((count <= 0 || printed < count) && reader.take_next(sample)) {
      emitter.begin();
      topic::emit(emitter, sample);
      emitter.end();
      std::fputs(emitter.take().c_str(), stdout);
      std::fflush(stdout);
      ++printed;
    }
    wakeup.wait_until(seen, Clock::now() + std::chrono::milliseconds(100));
  }
  return 0;
}

template <class PubSub>
int run_hz(mw::Participant& participant, const std::string& topic, int vehicle_id, double window, double deadline,
           long count) {
  mw::Wakeup wakeup;
  mw::Reader<PubSub> reader(participant, topic, mw::queue("monitor_reader", deadline));
  if (vehicle_id >= 0) reader.accept_only_vehicle(static_cast<unsigned>(vehicle_id));
  reader.set_wakeup(&wakeup);
  typename PubSub::type sample;
  std::deque<Clock::time_point> arrivals;
  std::uint64_t seen = wakeup.generation(), total = 0;
  long reports = 0;
  auto next_report = Clock::now() + std::chrono::seconds(1);
  const auto span = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(window));
  while (!mw::stop_requested() && (count <= 0 || reports < count)) {
    while (reader.take_next(sample)) {
      arrivals.push_back(Clock::now());
      ++total;
    }
    const auto now = Clock::now();
    while (!arrivals.empty() && now - arrivals.front() > span) arrivals.pop_front();
    if (now >= next_report) {
      next_report += std::chrono::seconds(1);
      ++reports;
      if (arrivals.size() < 2) {
        std::printf("%s: %zu samples in the last %.1f s (total %llu), deadline misses %llu\n", topic.c_str(),
                    arrivals.size(), window, static_cast<unsigned long long>(total),
                    static_cast<unsigned long long>(reader.deadline_misses()));
      } else {
        double min_gap = 1e9, max_gap = 0.0;
        for (std::size_t i = 1; i < arrivals.size(); ++i) {
          const double gap = std::chrono::duration<double>(arrivals[i] - arrivals[i - 1]).count();
          min_gap = std::min(min_gap, gap);
          max_gap = std::max(max_gap, gap);
        }
        const double spanned = std::chrono::duration<double>(arrivals.back() - arrivals.front()).count();
        const double rate = static_cast<double>(arrivals.size() - 1) / spanned;
        std::printf("%s: rate %.2f Hz, gaps min %.1f mean %.1f max %.1f ms over %zu samples (total %llu), "
                    "deadline misses %llu\n",
                    topic.c_str(), rate, 1e3 * min_gap, 1e3 / rate, 1e3 * max_gap, arrivals.size(),
                    static_cast<unsigned long long>(total), static_cast<unsigned long long>(reader.deadline_misses()));
      }
      std::fflush(stdout);
    }
    wakeup.wait_until(seen, std::min(next_report, Clock::now() + std::chrono::milliseconds(100)));
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Topics of a running HOV stack: list, echo, hz.", "hov_topic"};
  int domain = 0, vehicle_id = -1;
  std::string topic, format = "json";
  mw::ParticipantOptions network;
  network.role = mw::ParticipantOptions::Role::super_client;
  double wait = 2.0, window = 5.0, deadline = 0.25;
  long count = 0;
  app.add_option("--domain", domain, "DDS domain id")->check(CLI::Range(0, 232));
  mw::add_participant_options(app, network);
  app.require_subcommand(1);
  app.fallthrough();  // the common options may also follow the subcommand
  auto* list = app.add_subcommand("list", "Topics on the domain, their types, writers and readers");
  list->add_option("--wait", wait, "s to listen for discovery")->check(CLI::Range(0.1, 600.0));
  auto* echo = app.add_subcommand("echo", "Print every sample of TOPIC");
  echo->add_option("topic", topic, "One of: " + mw::topic_names())->required();
  echo->add_option("--vehicle-id", vehicle_id, "Only this vehicle's samples");
  echo->add_option("--format", format, "json (one line per sample) or yaml")->check(CLI::IsMember({"json", "yaml"}));
  echo->add_option("--count", count, "Stop after this many samples (0: until Ctrl-C)");
  auto* hz = app.add_subcommand("hz", "Rate, gaps and deadline misses of TOPIC, once a second");
  hz->add_option("topic", topic, "One of: " + mw::topic_names())->required();
  hz->add_option("--vehicle-id", vehicle_id, "Only this vehicle's samples");
  hz->add_option("--window", window, "s over which rate and gaps are computed")->check(CLI::Range(0.1, 3600.0));
  hz->add_option("--deadline", deadline, "Requested deadline (s) whose misses are counted")->check(CLI::Range(1e-3, 3600.0));
  hz->add_option("--count", count, "Stop after this many reports (0: until Ctrl-C)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 1;
  }
  mw::install_stop_handlers();
  try {
    network.domain = domain;
    if (*list) return run_list(network, wait);
    mw::Participant participant(network);
    int rc = 0;
    const bool known = with_topic(topic, [&](auto tag) {
      using PubSub = typename decltype(tag)::type;
      rc = *echo ? run_echo<PubSub>(participant, topic, vehicle_id, format == "yaml", count)
                 : run_hz<PubSub>(participant, topic, vehicle_id, window, deadline, count);
    });
    if (!known) {
      std::fprintf(stderr, "error: unknown topic '%s'; the project's topics are: %s\n", topic.c_str(), mw::topic_names().c_str());
      return 1;
    }
    return rc;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
}
