// hov_record: records topics of a running stack into an MCAP file.
//
//   hov_record -o run.mcap [--overwrite] [--domain N] [--topics hov/state,hov/wrench]
//              [--compression zstd|none] [--duration S] [--vehicle-id N]
//
// Never overwrites (issue 12: a recorder restarted by the launcher kept only the last part of the
// run): when run.mcap or a split of it exists, it writes the next name after the highest one,
// run.1.mcap, run.2.mcap, ... (a name without .mcap gets .1, .2, ...), and says so on stderr. The
// file is created with O_CREAT|O_EXCL (McapWriterOptions::exclusive), so two recorders started at
// once never share a file. --overwrite truncates FILE instead (the old behaviour).
//
// One channel per topic (message encoding cdr: the serialized payload with its 4-byte
// encapsulation header, as the writer sent it), one schema per type (encoding omgidl, the text of
// idl/hov_msgs.idl, named like hov::msg::VehicleState). Log time = reception (CLOCK_REALTIME ns),
// publish time = the sample's header.publish_time_ns (stamped by the writer). Chunks are closed and
// flushed at least every second, so a killed recorder loses at most the last second. Stops on
// SIGINT/SIGTERM (after --stop-grace) or after --duration, then writes the summary (indexes, statistics) and prints the
// message count per topic.
//
// Topics: reads the chosen topics with the monitor_reader profile (reliable, deep history, no
// deadline), health and component status with their transient-local profiles.
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <set>
#include <sstream>

#include "hov_msgsPubSubTypes.h"
#include "middleware/dds.hpp"
#include "middleware/participant_cli.hpp"
#include "middleware/node.hpp"
#include "middleware/mcap_topic.hpp"
#include "middleware/startup_barrier.hpp"
#include "middleware/topics.hpp"
#include "record/mcap_writer.hpp"

namespace {

using namespace hov;

/// One recorded topic: a typed reader in queue mode and its MCAP channel.
class Channel {
 public:
  virtual ~Channel() = default;
  /// Writes every queued sample; returns how many.
  virtual std::size_t drain() = 0;
  /// Writers matched with this channel's reader.
  virtual int matched() const = 0;
  /// The topic's writer is optional (mw::TopicSpec::optional): readiness does not wait for it.
  bool optional = false;
};

template <class PubSub>
class TypedChannel : public Channel {
 public:
  TypedChannel(mw::Participant& participant, const std::string& topic, const std::string& profile, int vehicle_id,
               mw::Wakeup& wakeup, record::McapWriter& writer)
      : reader_(participant, topic, mw::queue(profile)), topic_(writer, topic) {
    if (vehicle_id >= 0) reader_.accept_only_vehicle(static_cast<unsigned>(vehicle_id));
    reader_.set_wakeup(&wakeup);
  }
  int matched() const override { return reader_.matched(); }
  std::size_t drain() override {
    std::size_t n = 0;
    while (reader_.take_next(sample_)) {
      n += topic_.write(sample_, static_cast<std::uint64_t>(mw::wall_time_ns()),
                        static_cast<std::uint64_t>(sample_.header().publish_time_ns()))
               ? 1
               : 0;
    }
    return n;
  }

 private:
  mw::Reader<PubSub> reader_;
  mw::McapTopic<PubSub> topic_;
  typename PubSub::type sample_;
};

std::unique_ptr<Channel> make_channel(const std::string& topic, mw::Participant& p, int vehicle, mw::Wakeup& w,
                                      record::McapWriter& writer) {
  std::unique_ptr<Channel> channel;
  mw::with_topic(topic, [&](const auto& spec) {
    using PubSub = typename std::decay_t<decltype(spec)>::PubSubType;
    channel = std::make_unique<TypedChannel<PubSub>>(p, topic, spec.monitor_profile, vehicle, w, writer);
    channel->optional = spec.optional;
  });
  return channel;
}

/// FILE's numbered names are DIR/PREFIX n SUFFIX: run.mcap -> run.1.mcap (prefix "run.", suffix
/// ".mcap"), run -> run.1 (prefix "run.", no suffix).
struct NumberedNames {
  std::filesystem::path dir;
  std::string prefix, suffix;
  explicit NumberedNames(const std::string& file) : dir(std::filesystem::path(file).parent_path()) {
    const std::string ext = ".mcap", name = std::filesystem::path(file).filename().string();
    const bool has_ext = name.size() > ext.size() && name.ends_with(ext);
    prefix = (has_ext ? name.substr(0, name.size() - ext.size()) : name) + ".";
    suffix = has_ext ? ext : "";
  }
  std::string name(unsigned n) const { return (dir / (prefix + std::to_string(n) + suffix)).string(); }
  /// The highest n whose name exists (0: none), from a listing of the directory, so that a removed
  /// earlier split does not put a later recording before the others.
  unsigned highest_existing() const {
    unsigned highest = 0;
    std::error_code ec;
    for (std::filesystem::directory_iterator it(dir.empty() ? "." : dir, ec), end; !ec && it != end; it.increment(ec)) {
      const auto entry = it->path().filename().string();
      if (entry.size() <= prefix.size() + suffix.size() || !entry.starts_with(prefix) || !entry.ends_with(suffix)) {
        continue;
      }
      const auto digits = entry.substr(prefix.size(), entry.size() - prefix.size() - suffix.size());
      if (digits.size() > 9 || digits[0] == '0' ||
          !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) {
        continue;
      }
      highest = std::max(highest, static_cast<unsigned>(std::stoul(digits)));
    }
    return highest;
  }
};

bool path_exists(const std::string& path) {  // a dangling link too: O_EXCL refuses it as well
  std::error_code ec;
  return std::filesystem::exists(std::filesystem::symlink_status(path, ec));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Record topics of a running HOV stack into an MCAP file (omgidl schemas, cdr payloads).", "hov_record"};
  std::string output, compression = "zstd";
  mw::ParticipantOptions network;
  network.role = mw::ParticipantOptions::Role::super_client;
  std::vector<std::string> topics;
  mw::for_each_topic([&](const auto& spec) { topics.emplace_back(spec.name); });
  int domain = 0, vehicle_id = -1;
  double duration = 0.0, stop_grace = 1.5;
  bool overwrite = false;
  app.add_option("-o,--output", output,
                 "MCAP file to write (given twice: the last one); if it or a split of it exists, the next free "
                 "STEM.1.mcap, STEM.2.mcap, ... (FILE.1, ... without .mcap): never overwritten")
      ->required()
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  app.add_flag("--overwrite", overwrite, "Truncate FILE if it exists instead of writing the next free name");
  app.add_option("--domain", domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--topics", topics, "Topics to record (default: all of the project's)")->delimiter(',');
  app.add_option("--vehicle-id", vehicle_id, "Only this vehicle's samples (default: every vehicle)");
  app.add_option("--compression", compression, "Chunk compression")->check(CLI::IsMember({"zstd", "none"}));
  app.add_option("--duration", duration, "Stop after this many seconds (default: until SIGINT/SIGTERM)");
  app.add_option("--stop-grace", stop_grace, "s to keep recording after SIGINT/SIGTERM (final statuses of the others)")
      ->check(CLI::Range(0.0, 60.0));
  mw::add_participant_options(app, network);
  // Accepted so that the recorder can be a component of a stack file (hov_launch passes them).
  std::string unused_scenario, unused_config, unused_mode, unused_log_level;
  app.add_option("--scenario", unused_scenario, "Ignored (given by hov_launch)");
  app.add_option("--config", unused_config, "Ignored (given by hov_launch)");
  app.add_option("--mode", unused_mode, "Ignored (given by hov_launch)");
  app.add_option("--log-level", unused_log_level, "Ignored (given by hov_launch)");
  bool check_only = false;
  app.add_flag("--check", check_only, "Check the options (topics, output) and exit (0: valid); hov_launch --dry-run");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 1;
  }
  for (const auto& t : topics) {
    if (!mw::with_topic(t, [](const auto&) {})) {
      std::fprintf(stderr, "error: unknown topic '%s' (known: %s)\n", t.c_str(), mw::topic_names().c_str());
      return 1;
    }
  }
  if (std::error_code ec; std::filesystem::is_directory(output, ec)) {
    std::fprintf(stderr, "error: %s: is a directory\n", output.c_str());
    return 1;
  }
  if (check_only) {
    std::printf("record: %s: valid\n", output.c_str());
    return 0;
  }
  mw::install_stop_handlers();
  try {
    record::McapWriterOptions options;
    options.compression = compression == "zstd" ? record::Compression::zstd : record::Compression::none;
    // The file: FILE, or (FILE or a split of it exists) the next numbered name after the highest;
    // created exclusively, so a name another recorder took meanwhile is skipped.
    std::unique_ptr<record::McapWriter> file;
    std::string path = output, note;
    if (overwrite) {
      if (path_exists(output)) note = " (--overwrite: " + output + " replaced)";
      file = std::make_unique<record::McapWriter>(output, options);
    } else {
      if (std::error_code ec; std::filesystem::is_directory(output, ec)) {
        throw std::runtime_error(output + ": is a directory");
      }
      options.exclusive = true;
      const NumberedNames names(output);
      const unsigned highest = names.highest_existing();
      std::string kept = path_exists(output) ? output : highest > 0 ? names.name(highest) : "";
      for (unsigned n = kept.empty() ? 0 : highest + 1;; ++n) {
        path = n == 0 ? output : names.name(n);
        try {
          file = std::make_unique<record::McapWriter>(path, options);
          break;
        } catch (const record::FileExists&) {
          if (kept.empty()) kept = path;  // created by another recorder since the listing
          if (n > highest + 1000) throw;
        }
      }
      if (!kept.empty()) note = " (" + kept + " exists: not overwritten)";
    }
    record::McapWriter& writer = *file;
    network.domain = domain;
    mw::Participant participant(network);
    mw::Wakeup wakeup;
    std::vector<std::unique_ptr<Channel>> channels;
    for (const auto& t : topics) channels.push_back(make_channel(t, participant, vehicle_id, wakeup, writer));
    std::fprintf(stderr, "recording %zu topics of domain %d to %s%s\n", channels.size(), domain, path.c_str(),
                 note.c_str());
    // ComponentStatus "ready" once every channel has matched a writer for 1 s (mw::ReadySettle: the
    // writers' side of the match): a lockstep vehicle whose config lists the recorder in
    // startup_components waits for it, so no step is missed. A topic with an optional writer
    // (hov/diagnosis: only stacks with the fault detector) is recorded but not waited for.
    mw::NodeStatus status(participant, "recorder", vehicle_id >= 0 ? static_cast<unsigned>(vehicle_id) : 1u, 1.0, 0.1);
    bool announced_ready = false;
    mw::ReadySettle ready_settle(std::chrono::seconds(1));
    const auto start = std::chrono::steady_clock::now();
    std::uint64_t seen = wakeup.generation();
    // On SIGINT/SIGTERM keep recording for stop_grace: components stopped at the same moment (by
    // the launcher) publish their final status then, and it belongs in the recording.
    std::optional<std::chrono::steady_clock::time_point> stop_at;
    while (!(stop_at && std::chrono::steady_clock::now() >= *stop_at) &&
           (duration <= 0.0 || std::chrono::steady_clock::now() - start < std::chrono::duration<double>(duration))) {
      if (mw::stop_requested() && !stop_at) {
        stop_at = std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                         std::chrono::duration<double>(stop_grace));
      }
      for (auto& c : channels) status.sample_in(c->drain());
      writer.flush_if_due();
      if (!announced_ready) {
        announced_ready = ready_settle.ready(
            std::all_of(channels.begin(), channels.end(), [](const auto& c) { return c->optional || c->matched() > 0; }));
        if (announced_ready) status.ready();
      }
      status.publish_if_due();
      wakeup.wait_until(seen, std::chrono::steady_clock::now() + std::chrono::milliseconds(100));
    }
    for (auto& c : channels) c->drain();
    writer.close();
    std::printf("%llu messages recorded to %s\n", static_cast<unsigned long long>(writer.message_count()),
                path.c_str());
    std::size_t i = 0;
    for (const auto& [channel, n] : writer.channel_message_counts()) {
      std::printf("  %-24s %10llu\n", topics[i++].c_str(), static_cast<unsigned long long>(n));
      (void)channel;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
  return 0;
}
