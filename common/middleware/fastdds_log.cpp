#include "middleware/fastdds_log.hpp"

#include <fastdds/dds/log/Log.hpp>
#include <spdlog/spdlog.h>

#include <cerrno>
#include <cstdio>
#include <memory>
#include <mutex>

namespace hov::mw {

bool FastDdsLogLimit::admit(const std::string& category, std::chrono::steady_clock::time_point now, std::uint64_t& left_out) {
  int i = 0;
  while (i < used_ && names_[i] != category) ++i;
  if (i == used_) {
    if (used_ < kCategories) {
      names_[used_++] = category;
    } else {
      i = kCategories - 1;  // the last slot is shared by every further category
    }
  }
  Window& w = windows_[i];
  if (w.written == 0 || now - w.start >= window) {
    w.start = now;
    w.written = 0;
  }
  if (w.written >= burst) {
    ++w.left_out;
    left_out = 0;
    return false;
  }
  ++w.written;
  left_out = w.left_out;
  w.left_out = 0;
  return true;
}

namespace {

using eprosima::fastdds::dds::Log;

class StderrConsumer : public eprosima::fastdds::dds::LogConsumer {
 public:
  void Consume(const Log::Entry& entry) override {
    const std::string category = entry.context.category != nullptr ? entry.context.category : "";
    const bool security = category.rfind("SECURITY", 0) == 0;
    if (entry.kind != Log::Kind::Error && !(entry.kind == Log::Kind::Warning && security)) return;
    std::uint64_t left_out = 0;
    if (!limit_.admit(category, std::chrono::steady_clock::now(), left_out)) return;
    std::string text = "Fast DDS [" + category + "] " + entry.message;
    if (left_out > 0) text += " (" + std::to_string(left_out) + " earlier lines of " + category + " left out)";
    const auto logger = spdlog::default_logger();
    if (logger && !logger->name().empty()) {
      // A security warning is what tells an operator that a peer was refused: an error here.
      logger->log(entry.kind == Log::Kind::Error || security ? spdlog::level::err : spdlog::level::warn, "{}", text);
    } else {
      std::fprintf(stderr, "%s: %s\n", program_invocation_short_name, text.c_str());
    }
  }

 private:
  FastDdsLogLimit limit_;  // Fast DDS calls Consume from its one logging thread
};

}  // namespace

void route_fastdds_log() {
  static std::once_flag once;
  std::call_once(once, [] {
    Log::ClearConsumers();
    Log::RegisterConsumer(std::make_unique<StderrConsumer>());
    Log::SetVerbosity(Log::Kind::Warning);  // the SECURITY warnings; the consumer drops the others
  });
}

}  // namespace hov::mw
