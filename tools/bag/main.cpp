// hov_bag: look at and replay MCAP recordings of the stack (written by hov_record).
//
//   hov_bag info FILE
//   hov_bag play FILE [--domain N] [--rate X | --as-fast-as-possible] [--topics a,b] [--start S] [--end S]
//                     [--loop] [--topic-prefix P] [--pace-on TOPIC] [--timeout S]
//
// info prints the duration, the message count, rate and size per topic, the chunks, and whether
// the file is complete (summary and footer) or was cut short. play republishes the recorded
// samples (decoded with the generated types and written with the control_writer profile;
// thruster health with health_writer) at the recorded timing scaled by --rate, or as fast as
// possible; --start/--end are offsets (s) from the first message; --topic-prefix publishes on
// PREFIX + topic so a replay does not collide with a live stack. --pace-on TOPIC replays state by
// state: every sample deriving from state k (whatever order the recorder wrote them in) is
// published only once a sample of TOPIC answering state k-1 has arrived (e.g. hov/speed_command
// from a lone kinematics controller in lockstep mode).
// A bad file (wrong magic, corrupted chunk, malformed record) is one clear error and exit 1.
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <thread>
#include <type_traits>
#include <algorithm>
#include <cstring>
#include <limits>

#include "hov_msgsPubSubTypes.h"
#include "middleware/dds.hpp"
#include "middleware/mcap_topic.hpp"
#include "middleware/participant_cli.hpp"
#include "middleware/topics.hpp"
#include "middleware/node.hpp"
#include "record/mcap_reader.hpp"

namespace {

using namespace hov;
using Clock = std::chrono::steady_clock;

int run_info(const std::string& file) {
  record::McapReader reader(file);
  struct Stats {
    std::uint64_t count = 0, bytes = 0;
  };
  std::map<std::uint16_t, Stats> stats;
  std::uint64_t first = 0, last = 0, total = 0;
  reader.read([&](const record::McapMessage& m) {
    if (total == 0) first = last = m.log_time;
    first = std::min(first, m.log_time);
    last = std::max(last, m.log_time);
    ++total;
    stats[m.channel_id].count++;
    stats[m.channel_id].bytes += m.size;
  });
  const double duration = total > 1 ? 1e-9 * static_cast<double>(last - first) : 0.0;
  std::printf("file:      %s (%zu bytes)\n", file.c_str(), reader.file_size());
  std::printf("complete:  %s\n", reader.has_footer() ? "yes (summary and footer)"
                                                   : (reader.truncated() ? "no: cut short (read up to the last complete record)"
                                                                         : "no footer"));
  std::printf("duration:  %.3f s\n", duration);
  std::printf("messages:  %llu in %zu chunks\n", static_cast<unsigned long long>(total), reader.chunks());
  std::printf("%-24s %-28s %10s %10s %12s\n", "topic", "type", "messages", "rate (Hz)", "bytes");
  for (const auto& [id, channel] : reader.channels()) {
    const Stats s = stats.count(id) ? stats.at(id) : Stats{};
    const std::string type = reader.schemas().count(channel.schema_id) ? reader.schemas().at(channel.schema_id).name : "-";
    std::printf("%-24s %-28s %10llu %10.2f %12llu\n", channel.topic.c_str(), type.c_str(),
                static_cast<unsigned long long>(s.count), duration > 0 ? static_cast<double>(s.count) / duration : 0.0,
                static_cast<unsigned long long>(s.bytes));
  }
  return 0;
}

/// Republishes one topic's payloads: decode with the generated type, write.
class Player {
 public:
  virtual ~Player() = default;
  /// Publishes the payload; returns its source_sequence (or false if it does not decode).
  /// Decodes the payload; its source_sequence into `sequence` (false if it does not decode).
  /// nullptr, or why the payload is not a sample of the channel's type.
  virtual const char* decode(const std::uint8_t* data, std::size_t size, std::uint64_t& sequence) = 0;
  /// Publishes the last decoded sample.
  virtual bool publish() = 0;
  virtual int matched() const = 0;
};

template <class PubSub>
class TypedPlayer : public Player {
 public:
  TypedPlayer(mw::Participant& participant, const std::string& topic, const std::string& profile)
      : writer_(participant, topic, profile) {}
  int matched() const override { return writer_.matched(); }
  const char* decode(const std::uint8_t* data, std::size_t size, std::uint64_t& sequence) override {
    if (const char* why = mw::decode_sample<PubSub>(data, size, sample_, last_error_)) return why;
    sequence = sample_.header().source_sequence();
    return nullptr;
  }
  bool publish() override { return writer_.write(sample_); }

 private:
  mw::Writer<PubSub> writer_;
  typename PubSub::type sample_;
  std::string last_error_;
};

std::unique_ptr<Player> make_player(const std::string& type, mw::Participant& p, const std::string& topic) {
  std::unique_ptr<Player> player;
  mw::for_each_topic([&](const auto& spec) {  // the recorded schema's type, with its topic's writer profile
    using PubSub = typename std::decay_t<decltype(spec)>::PubSubType;
    if (!player && type == PubSub().getName()) player = std::make_unique<TypedPlayer<PubSub>>(p, topic, spec.writer_profile);
  });
  return player;
}

/// The latest source_sequence seen on the pacing topic.
template <class PubSub>
class Pacer {
 public:
  Pacer(mw::Participant& participant, const std::string& topic) : reader_(participant, topic, mw::queue("monitor_reader")) {}
  bool wait_for(std::uint64_t sequence, Clock::time_point until) {
    while (!mw::stop_requested()) {
      while (reader_.take_next(sample_)) {
        if (!seen_ || sample_.header().source_sequence() > latest_) latest_ = sample_.header().source_sequence();
        seen_ = true;
      }
      if (seen_ && latest_ >= sequence) return true;
      if (Clock::now() >= until) return false;
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    return false;
  }

 private:
  mw::Reader<PubSub> reader_;
  typename PubSub::type sample_;
  std::uint64_t latest_ = 0;
  bool seen_ = false;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"MCAP recordings of the HOV stack: info, play.", "hov_bag"};
  app.require_subcommand(1);
  std::string file, prefix, pace_topic;
  mw::ParticipantOptions network;
  std::vector<std::string> topics;
  int domain = 0;
  double rate = 1.0, start = 0.0, end = 0.0, timeout = 10.0;
  bool fast = false, loop = false;
  auto* info = app.add_subcommand("info", "Duration, counts, rates and sizes per topic");
  info->add_option("file", file, "MCAP file")->required()->check(CLI::ExistingFile);
  auto* play = app.add_subcommand("play", "Republish a recording");
  play->add_option("file", file, "MCAP file")->required()->check(CLI::ExistingFile);
  play->add_option("--domain", domain, "DDS domain id to publish on")->check(CLI::Range(0, 232));
  play->add_option("--rate", rate, "Speed factor on the recorded timing (2: twice as fast)")->check(CLI::Range(1e-3, 1e3));
  play->add_flag("--as-fast-as-possible", fast, "Ignore the recorded timing");
  play->add_option("--topics", topics, "Only these topics")->delimiter(',');
  play->add_option("--start", start, "Start at this offset (s) from the first message")->check(CLI::Range(0.0, 1e9));
  play->add_option("--end", end, "End at this offset (s) (0: the end)")->check(CLI::Range(0.0, 1e9));
  play->add_flag("--loop", loop, "Start again at the end");
  play->add_option("--topic-prefix", prefix, "Publish on PREFIX + topic (e.g. replay/)");
  play->add_option("--pace-on", pace_topic, "Publish state k only after TOPIC answered state k-1");
  play->add_option("--timeout", timeout, "s to wait for readers and for each paced answer")->check(CLI::Range(0.01, 3600.0));
  mw::add_participant_options(*play, network);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 1;
  }
  try {
    if (*info) return run_info(file);
    mw::install_stop_handlers();
    record::McapReader reader(file);
    // Pass 1: the channels and the time span (a cheap walk; the file is in memory).
    std::uint64_t first = 0;
    bool any = false;
    reader.read([&](const record::McapMessage& m) {
      if (!any || m.log_time < first) first = m.log_time;
      any = true;
    });
    if (!any) {
      std::fprintf(stderr, "error: %s: no messages\n", file.c_str());
      return 1;
    }
    network.domain = domain;
    mw::Participant participant(network);
    std::map<std::uint16_t, std::unique_ptr<Player>> players;
    for (const auto& [id, channel] : reader.channels()) {
      if (!topics.empty() && std::find(topics.begin(), topics.end(), channel.topic) == topics.end()) continue;
      const auto found = reader.schemas().find(channel.schema_id);
      if (found == reader.schemas().end()) {
        std::fprintf(stderr, "error: %s: channel %s has no schema (schema id %u): its type is unknown\n", file.c_str(),
                     channel.topic.c_str(), static_cast<unsigned>(channel.schema_id));
        return 1;
      }
      const auto& schema = found->second;
      auto player = make_player(schema.name, participant, prefix + channel.topic);
      if (!player) {
        std::fprintf(stderr, "error: %s: channel %s has type %s, not one of the project's\n", file.c_str(),
                     channel.topic.c_str(), schema.name.c_str());
        return 1;
      }
      players[id] = std::move(player);
    }
    std::unique_ptr<Pacer<msg::SpeedCommandPubSubType>> pacer;
    if (!pace_topic.empty()) {
      if (pace_topic != "hov/speed_command") {
        std::fprintf(stderr, "error: --pace-on supports hov/speed_command (the kinematics controller's answer)\n");
        return 1;
      }
      pacer = std::make_unique<Pacer<msg::SpeedCommandPubSubType>>(participant, prefix + pace_topic);
    }
    const auto wait = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout));
    if (pacer) {
      // State by state: every replayed topic must have its reader before the first sample.
      const auto until = Clock::now() + wait;
      auto all_matched = [&] {
        return std::all_of(players.begin(), players.end(), [](const auto& p) { return p.second->matched() > 0; });
      };
      while (!all_matched() && Clock::now() < until && !mw::stop_requested()) std::this_thread::sleep_for(std::chrono::milliseconds(10));
      if (!all_matched()) {
        std::fprintf(stderr, "error: not every replayed topic has a reader after %.1f s\n", timeout);
        return 3;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(1000));  // discovery of whoever listens
    }
    std::uint64_t published = 0;
    bool failed = false;
    // The samples to play, in file order; paced, in sequence order: a recorder writes what it
    // drains in the order it drains it, so a sample may stand behind a later state in the file.
    struct Entry {
      std::uint64_t sequence;
      std::uint16_t channel;
      double offset;
      std::vector<std::uint8_t> data;
    };
    std::vector<Entry> entries;
    std::uint64_t undecodable = 0;
    std::string first_undecodable;
    reader.read([&](const record::McapMessage& m) {
      auto it = players.find(m.channel_id);
      if (it == players.end()) return;
      const double offset = 1e-9 * static_cast<double>(m.log_time - first);
      if (offset < start - 1e-9 || (end > 0.0 && offset > end + 1e-9)) return;
      std::uint64_t sequence = 0;
      if (const char* why = it->second->decode(m.data, m.size, sequence)) {
        // Counted and reported: never skipped without a word.
        if (undecodable++ == 0) {
          first_undecodable = file + ": offset " + std::to_string(m.offset) + ": " +
                              reader.channels().at(m.channel_id).topic + ": " + why;
        }
        return;
      }
      entries.push_back({sequence, m.channel_id, offset, std::vector<std::uint8_t>(m.data, m.data + m.size)});
    });
    if (pacer) std::stable_sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) { return a.sequence < b.sequence; });
    do {
      const auto wall_start = Clock::now();
      for (const Entry& e : entries) {
        if (mw::stop_requested()) break;
        if (!fast && pacer == nullptr) {
          // In slices, so that SIGINT/SIGTERM ends even a wait for a sample logged years ahead.
          // Clamped (a hostile log time years ahead must not overflow the clock's nanoseconds).
          const double wait_seconds = std::min((e.offset - start) / rate, 1e9);
          const auto due = wall_start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(wait_seconds));
          while (Clock::now() < due && !mw::stop_requested()) {
            std::this_thread::sleep_until(std::min(due, Clock::now() + std::chrono::milliseconds(100)));
          }
          if (mw::stop_requested()) break;
        }
        // Paced: every sample of state k waits until TOPIC has answered state k-1.
        if (pacer && e.sequence > 0 && !pacer->wait_for(e.sequence - 1, Clock::now() + wait)) {
          std::fprintf(stderr, "error: no %s answering state %llu within %.1f s\n", pace_topic.c_str(),
                       static_cast<unsigned long long>(e.sequence - 1), timeout);
          failed = true;
          break;
        }
        Player& player = *players.at(e.channel);
        std::uint64_t sequence = 0;
        if (player.decode(e.data.data(), e.data.size(), sequence) == nullptr && player.publish()) ++published;
      }
      if (pacer && !entries.empty() && !failed) pacer->wait_for(entries.back().sequence, Clock::now() + wait);
    } while (loop && !failed && !mw::stop_requested());
    std::printf("%llu messages published%s\n", static_cast<unsigned long long>(published),
                reader.truncated() ? " (the recording was cut short)" : "");
    if (undecodable > 0) {
      std::fprintf(stderr, "warning: %llu samples skipped: they do not decode as their channel's type (first: %s)\n",
                   static_cast<unsigned long long>(undecodable), first_undecodable.c_str());
    }
    return failed ? 3 : 0;
  } catch (const record::McapError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
}
