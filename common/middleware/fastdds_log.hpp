#pragma once
// Fast DDS's own log, where an operator reads it. Its default consumer prints to stdout (into a
// program's results: the monitor's table, hov_topic's samples), without the program's name, and
// its 2.9.1 security plugins report a peer whose certificate does not verify only as a warning,
// which the default verbosity drops: both sides of a wrong CA failed silently.
#include <chrono>
#include <cstdint>
#include <string>

namespace hov::mw {

/// Once per process (the first Participant calls it): replaces Fast DDS's log consumers by one
/// that writes to stderr, through spdlog when the program named its default logger (the nodes:
/// "[time] [component] [error] Fast DDS [CATEGORY] message"), else as "PROGRAM: Fast DDS
/// [CATEGORY] message". It passes every error and the warnings of the SECURITY categories, at most
/// FastDdsLogLimit::burst lines per category per window, then one line that counts what it left
/// out (a flood of forged announcements must not flood the log as well).
void route_fastdds_log();

/// The rate limit of route_fastdds_log(), a plain class for the tests: per category, `burst` lines
/// per `window`; the first line of a later window says how many were left out before it.
class FastDdsLogLimit {
 public:
  static constexpr int burst = 10;
  static constexpr std::chrono::seconds window{10};
  /// Whether a line of `category` at `now` is written; `left_out` is set to the lines left out
  /// since the last one written (reported with it), else 0.
  bool admit(const std::string& category, std::chrono::steady_clock::time_point now, std::uint64_t& left_out);

 private:
  struct Window {
    std::chrono::steady_clock::time_point start{};
    int written = 0;
    std::uint64_t left_out = 0;
  };
  static constexpr int kCategories = 64;  ///< categories tracked (Fast DDS has about 40); the rest share one
  std::string names_[kCategories];
  Window windows_[kCategories];
  int used_ = 0;
};

}  // namespace hov::mw
