#include "safety/source_guard.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

namespace hov::safety {

void validate(const SourceGuardParams& params) {
  if (params.source_timeout_ns <= 0) throw std::invalid_argument("source_timeout must be > 0");
  if (!std::isfinite(params.max_rate) || params.max_rate <= 0.0 || params.max_rate > 1e9) {
    throw std::invalid_argument("max_rate must be in (0, 1e9] states per second");
  }
  if (params.duplicate_after == 0) throw std::invalid_argument("duplicate_after must be >= 1");
  if (params.confirm_after < 2) throw std::invalid_argument("confirm_after must be >= 2");
}

std::int64_t saturated_difference(std::int64_t a, std::int64_t b) {
  std::int64_t d = 0;
  if (__builtin_sub_overflow(a, b, &d)) return a < b ? INT64_MIN : INT64_MAX;
  return d;
}

const char* reason(SourceVerdict verdict) {
  switch (verdict) {
    case SourceVerdict::other_source: return "another writer for this vehicle id";
    case SourceVerdict::from_the_past: return "sequence from the past";
    case SourceVerdict::ahead_of_time: return "sequence ahead of what time allows";
    default: return nullptr;
  }
}

SourceVerdict SourceGuard::admit(const WriterId& writer, std::uint64_t incarnation, std::uint64_t sequence,
                                 std::int64_t now_ns) {
  const std::int64_t silent_ns = saturated_difference(now_ns, last_ns_);
  SourceVerdict verdict = SourceVerdict::admitted;
  if (!have_) {
    verdict = SourceVerdict::admitted_new_source;  // R1: the first one
  } else if (writer != writer_) {
    if (silent_ns <= params_.source_timeout_ns) {  // R1: the followed source is alive
      ++conflicts_;
      if (writer == conflict_writer_ && saturated_difference(now_ns, last_conflict_ns_) <= params_.source_timeout_ns) {
        ++conflict_run_;
      } else {
        conflict_writer_ = writer;
        conflict_run_ = 1;
      }
      last_conflict_ns_ = now_ns;
      return SourceVerdict::other_source;
    }
    verdict = SourceVerdict::admitted_new_source;  // R2: takeover from a silent source
  } else if (incarnation != incarnation_) {
    verdict = SourceVerdict::admitted_incarnation;  // R3
  } else if (sequence < sequence_) {
    candidate_count_ = 0;
    return SourceVerdict::from_the_past;  // R4
  } else if (sequence - sequence_ > allowance(silent_ns)) {  // R5
    // R6: does it continue the candidate jump?
    const bool continues = candidate_count_ > 0 && sequence >= candidate_sequence_ &&
                           sequence - candidate_sequence_ <= allowance(saturated_difference(now_ns, candidate_ns_));
    candidate_count_ = continues ? candidate_count_ + 1 : 1;
    candidate_sequence_ = sequence;
    candidate_ns_ = now_ns;
    if (candidate_count_ < params_.confirm_after) return SourceVerdict::ahead_of_time;
    verdict = SourceVerdict::admitted_jump;
  }
  candidate_count_ = 0;
  if (verdict == SourceVerdict::admitted_new_source && have_ && writer == conflict_writer_) conflict_run_ = 0;
  have_ = true;
  writer_ = writer;
  incarnation_ = incarnation;
  sequence_ = sequence;
  last_ns_ = now_ns;
  return verdict;
}

std::uint64_t SourceGuard::allowance(std::int64_t elapsed_ns) const {
  // sequence_slack + ceil(elapsed * max_rate). The elapsed time is clamped at 0 (a clock read on
  // another thread may be a little older) and at 10^6 s; max_rate <= 1e9 (validate), so the
  // product is at most 1e15: no overflow in the cast or the sum.
  const double elapsed_s = std::min(1e6, std::max(0.0, 1e-9 * static_cast<double>(elapsed_ns)));
  return params_.sequence_slack + static_cast<std::uint64_t>(std::ceil(elapsed_s * std::min(params_.max_rate, 1e9)));
}

const char* check_freshness(std::uint64_t input_incarnation, std::uint64_t input_sequence, std::int64_t input_age_ns,
                            std::uint64_t newest_incarnation, std::uint64_t newest_sequence, const Freshness& rule) {
  if (input_incarnation != newest_incarnation) return "from another incarnation of the vehicle";
  if (input_sequence + rule.window < newest_sequence) return "derives from a state older than the freshness window";
  if (input_sequence > newest_sequence + rule.window) return "derives from a state ahead of the newest one";
  if (input_age_ns > rule.max_age_ns) return "received longer ago than the deadline";
  return nullptr;
}

std::uint64_t new_incarnation() {
  std::random_device device;
  std::uint64_t value = (static_cast<std::uint64_t>(device()) << 32) ^ device();
  value ^= static_cast<std::uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count()) * 0x9E3779B97F4A7C15ull;
  value ^= static_cast<std::uint64_t>(getpid()) << 17;
  return value == 0 ? 1 : value;
}

}  // namespace hov::safety
