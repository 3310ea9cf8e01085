// trace/ddsperf.hpp: ddsperf ping's per-second round-trip lines, as Cyclone DDS 0.10 prints them
// (captured on this machine, 2026-12-20), read into the latency tool's second baseline.
#include "trace/ddsperf.hpp"

#include <gtest/gtest.h>

namespace {

// Three seconds of `ddsperf -i 199 -D 4 ping 100Hz size 300`, with its other lines.
const char* const kOutput =
    "[15776] 1.000  vm:15765 size 300 mean 244.480us min 113.028us 50% 162.857us 90% 244.604us 99% 1454.062us max 1454.062us cnt 99\n"
    "[15776] 1.000  rss:7.4MB vcsw:242 ivcsw:38 ddsperf:2%+1%\n"
    "[15776] 2.000  vm:15765 size 300 mean 278.988us min 125.902us 50% 160.734us 90% 336.501us 99% 1493.671us max 1493.671us cnt 100\n"
    "[15776] 2.000  rss:7.4MB vcsw:215 ivcsw:21 ddsperf:1%+2%\n"
    "[15776] 3.000  vm:15765 size 300 mean 293.209us min 125.547us 50% 161.761us 90% 1344.594us 99% 1.466ms max 1.5ms cnt 100\n"
    "[15765] participant vm:15776: gone\n"
    "garbage size 3 mean x\n";

TEST(DdsperfParse, ReadsTheRoundTripLinesAndSkipsTheOthers) {
  const auto seconds = hov::trace::parse_ddsperf_ping(kOutput);
  ASSERT_EQ(seconds.size(), 3u);
  EXPECT_DOUBLE_EQ(seconds[0].time_s, 1.0);
  EXPECT_EQ(seconds[0].payload_bytes, 300u);
  EXPECT_DOUBLE_EQ(seconds[0].mean_us, 244.480);
  EXPECT_DOUBLE_EQ(seconds[0].min_us, 113.028);
  EXPECT_DOUBLE_EQ(seconds[0].p50_us, 162.857);
  EXPECT_DOUBLE_EQ(seconds[0].p90_us, 244.604);
  EXPECT_DOUBLE_EQ(seconds[0].p99_us, 1454.062);
  EXPECT_EQ(seconds[0].count, 99u);
  EXPECT_DOUBLE_EQ(seconds[2].p99_us, 1466.0);  // "1.466ms"
  EXPECT_DOUBLE_EQ(seconds[2].max_us, 1500.0);  // "1.5ms"
}

TEST(DdsperfParse, TheWarmUpIsLeftOutAndTheFiguresAreMediansOfTheSeconds) {
  const auto all = hov::trace::summarise_ddsperf(hov::trace::parse_ddsperf_ping(kOutput));
  EXPECT_EQ(all.pings, 299u);
  EXPECT_DOUBLE_EQ(all.rtt_p50_us, 161.761);  // median of 162.857, 160.734, 161.761
  EXPECT_DOUBLE_EQ(all.rtt_p90_us, 336.501);
  EXPECT_DOUBLE_EQ(all.rtt_p99_us, 1466.0);
  EXPECT_DOUBLE_EQ(all.rtt_max_us, 1500.0);
  EXPECT_DOUBLE_EQ(all.one_way_p50_us(), 0.5 * 161.761);
  const auto after = hov::trace::summarise_ddsperf(hov::trace::parse_ddsperf_ping(kOutput, 1.5));
  ASSERT_EQ(after.seconds.size(), 2u);
  EXPECT_EQ(after.pings, 200u);
  EXPECT_DOUBLE_EQ(after.rtt_p50_us, 0.5 * (160.734 + 161.761));  // an even count: the mean of the middle two
  const auto none = hov::trace::summarise_ddsperf({});
  EXPECT_EQ(none.pings, 0u);
  EXPECT_DOUBLE_EQ(none.rtt_p50_us, 0.0);
}

}  // namespace
