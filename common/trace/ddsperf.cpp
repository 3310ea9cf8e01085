#include "trace/ddsperf.hpp"

#include <algorithm>
#include <cstdlib>
#include <sstream>

namespace hov::trace {

namespace {

/// "123.456us" (or ms, s, ns) in us; false when `word` is not a time.
bool parse_time_us(const std::string& word, double& us) {
  char* end = nullptr;
  const double value = std::strtod(word.c_str(), &end);
  if (end == word.c_str()) return false;
  const std::string unit(end);
  if (unit == "us") {
    us = value;
  } else if (unit == "ms") {
    us = 1e3 * value;
  } else if (unit == "s") {
    us = 1e6 * value;
  } else if (unit == "ns") {
    us = 1e-3 * value;
  } else {
    return false;
  }
  return true;
}

double median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

}  // namespace

std::vector<DdsperfSecond> parse_ddsperf_ping(const std::string& text, double warmup_s) {
  std::vector<DdsperfSecond> out;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    std::istringstream words(line);
    std::vector<std::string> w;
    for (std::string x; words >> x;) w.push_back(x);
    // [PID] T PEER size S mean X min X 50% X 90% X 99% X max X cnt N: 19 words.
    if (w.size() < 19 || w[0].front() != '[' || w[3] != "size" || w[5] != "mean" || w[7] != "min" || w[9] != "50%" ||
        w[11] != "90%" || w[13] != "99%" || w[15] != "max" || w[17] != "cnt") {
      continue;
    }
    DdsperfSecond s;
    char* end = nullptr;
    s.time_s = std::strtod(w[1].c_str(), &end);
    if (end == w[1].c_str()) continue;
    s.payload_bytes = static_cast<std::size_t>(std::strtoul(w[4].c_str(), nullptr, 10));
    s.count = static_cast<std::size_t>(std::strtoul(w[18].c_str(), nullptr, 10));
    if (!parse_time_us(w[6], s.mean_us) || !parse_time_us(w[8], s.min_us) || !parse_time_us(w[10], s.p50_us) ||
        !parse_time_us(w[12], s.p90_us) || !parse_time_us(w[14], s.p99_us) || !parse_time_us(w[16], s.max_us)) {
      continue;
    }
    if (s.time_s > warmup_s && s.count > 0) out.push_back(s);
  }
  return out;
}

DdsperfResult summarise_ddsperf(std::vector<DdsperfSecond> seconds) {
  DdsperfResult r;
  std::vector<double> p50, p90, p99;
  for (const auto& s : seconds) {
    p50.push_back(s.p50_us);
    p90.push_back(s.p90_us);
    p99.push_back(s.p99_us);
    r.rtt_max_us = std::max(r.rtt_max_us, s.max_us);
    r.pings += s.count;
  }
  r.rtt_p50_us = median(p50);
  r.rtt_p90_us = median(p90);
  r.rtt_p99_us = median(p99);
  r.seconds = std::move(seconds);
  return r;
}

}  // namespace hov::trace
