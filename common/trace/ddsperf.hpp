#pragma once
// Cyclone DDS's ddsperf (Debian cyclonedds-tools) as a second, independent baseline of the latency
// tool (tools/latency, issue 19): its ping prints, once a second, the round-trip statistics of the
// pings answered in that second,
//
//   [PID] T.TTT  PEER size S mean Mus min Mus 50% Mus 90% Mus 99% Mus max Mus cnt N
//
// (PEER is "vm:PID" or a host name; times in us, "ms" and "s" also read). ddsperf keeps no
// samples, so the run's figures are of those seconds: the median of the per-second percentiles
// (each second has the same weight: at a fixed rate each holds the same number of pings), the
// largest max, the total count. Lines of other kinds (rss, participant events) are skipped.
#include <cstddef>
#include <string>
#include <vector>

namespace hov::trace {

/// One second of a ddsperf ping (round trip, us).
struct DdsperfSecond {
  double time_s = 0.0;  ///< T.TTT: seconds since ddsperf started
  std::size_t payload_bytes = 0;
  double mean_us = 0.0, min_us = 0.0, p50_us = 0.0, p90_us = 0.0, p99_us = 0.0, max_us = 0.0;
  std::size_t count = 0;
};

/// The round-trip figures of a ddsperf ping run.
struct DdsperfResult {
  std::vector<DdsperfSecond> seconds;  ///< the seconds kept (after the warm-up)
  std::size_t pings = 0;               ///< pings answered in them
  double rtt_p50_us = 0.0, rtt_p90_us = 0.0, rtt_p99_us = 0.0;  ///< medians of the per-second values
  double rtt_max_us = 0.0;                                       ///< the largest per-second max
  double one_way_p50_us() const { return 0.5 * rtt_p50_us; }     ///< half the round trip
};

/// The round-trip lines of ddsperf ping's output `text`, those with T > `warmup_s` only.
std::vector<DdsperfSecond> parse_ddsperf_ping(const std::string& text, double warmup_s = 0.0);

/// The run's figures from its seconds (all zero when there are none).
DdsperfResult summarise_ddsperf(std::vector<DdsperfSecond> seconds);

}  // namespace hov::trace
