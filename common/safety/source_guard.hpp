#pragma once
// Which samples of an input may steer the vehicle (DESIGN.md, safety invariants 1-4). No middleware
// in here: the node's reader hands each sample's writer identity, incarnation, sequence and arrival
// time to a SourceGuard (on the listener thread, before the sample can enter the mailbox), and the
// node checks what it took against the newest state with check_freshness().
//
// Terms. A *source* of an input is one writer (its 16-byte DDS GUID). An *incarnation* is one run
// of the vehicle (MessageHeader.source_incarnation: random, non-zero, new at each start); every
// stage copies it from the state its output derives from, so a source's incarnation changes when
// the vehicle restarts, and its sequences start again from 0.
//
// SourceGuard rules, for one input of one node (vehicle id already filtered):
//  R1 (follow one source). The first admitted sample's writer becomes the followed source. A
//     sample from any other writer is rejected ("another writer for this vehicle id") while the
//     followed one is alive, i.e. has had a sample admitted within `source_timeout`; so one stray
//     sample, or a second vehicle claiming the same id, never reaches the node while the real
//     source speaks. Its writer and count are kept: duplicate_source() turns true once one other
//     writer has been rejected `duplicate_after` times in a row (not a stray sample: a second
//     publisher of this vehicle id), and false again when it has been quiet for source_timeout.
//  R2 (take over from a dead source). Once the followed source has been silent for longer than
//     `source_timeout`, the next valid sample from any writer is admitted and its writer followed
//     (a restarted stage has a new writer). Sequence expectations restart with it.
//  R3 (follow a new incarnation). A sample of the followed writer with another incarnation is
//     admitted and restarts the sequence expectations (the vehicle restarted upstream).
//  R4 (not from the past). Within one writer and incarnation a sequence below the last admitted
//     one is rejected; an equal one is admitted (a repeated state in lockstep, a stage that
//     publishes twice for one state).
//  R5 (not ahead of time). Within one writer and incarnation, with Delta_t the time since the last
//     admitted sample, a sequence more than
//         sequence_slack + ceil(Delta_t * max_rate)
//     ahead of the last admitted one is rejected ("sequence ahead of what time allows"): the
//     vehicle numbers at most max_rate states a second (2 / loop period in real time), so a
//     sample 5000 periods ahead of the clock that produced the previous one is not real.
//  R6 (a jump confirmed). A source that was behind catches up with one jump (a stage resumed
//     after SIGSTOP publishes what it had queued, then the present): the rejected jump is held as
//     a candidate, and once `confirm_after` consecutive samples of the same writer and incarnation
//     continue it (each within R5 of the one before), the last of them is admitted
//     (admitted_jump) and the sequence expectations move there. One stray sample, or any sample
//     that does not continue the candidate, is rejected and restarts the candidate.
//
// Complexity O(1), no allocation, no exception (the listener thread calls it for every sample).
#include <array>
#include <cstdint>

namespace hov::safety {

/// A writer's identity (the DDS GUID: 12-byte prefix and 4-byte entity id).
using WriterId = std::array<std::uint8_t, 16>;

struct SourceGuardParams {
  std::int64_t source_timeout_ns = 250'000'000;  ///< R1/R2: a followed source silent this long is gone
  double max_rate = 20.0;                        ///< R5: states a second the source can produce, (0, 1e9]
  std::uint64_t sequence_slack = 10;             ///< R5: sequences allowed beyond max_rate x elapsed
  std::uint64_t duplicate_after = 3;             ///< R1: rejections of one other writer before it is a duplicate
  std::uint64_t confirm_after = 3;               ///< R6: consecutive samples that confirm a jump, >= 2
};

/// a - b, saturated at the int64 range (times from any clock, however far apart).
std::int64_t saturated_difference(std::int64_t a, std::int64_t b);

/// Throws std::invalid_argument naming the first bad parameter.
void validate(const SourceGuardParams& params);

enum class SourceVerdict {
  admitted,              ///< same source, same incarnation, sequence plausible
  admitted_new_source,   ///< R1 (first) or R2 (takeover): a new writer is followed from now on
  admitted_incarnation,  ///< R3: the followed writer moved to another incarnation
  admitted_jump,         ///< R6: a jump confirmed by confirm_after consecutive samples
  other_source,          ///< R1: another writer while the followed one is alive
  from_the_past,         ///< R4
  ahead_of_time,         ///< R5
};
/// A short static reason for a rejected verdict (nullptr for the admitted ones).
const char* reason(SourceVerdict verdict);
inline bool admitted(SourceVerdict v) {
  return v == SourceVerdict::admitted || v == SourceVerdict::admitted_new_source ||
         v == SourceVerdict::admitted_incarnation || v == SourceVerdict::admitted_jump;
}

class SourceGuard {
 public:
  SourceGuard() = default;
  explicit SourceGuard(const SourceGuardParams& params) : params_(params) {}
  void configure(const SourceGuardParams& params) { params_ = params; }

  /// Applies R1-R5 to one sample received at `now_ns` (a monotonic clock) and, if admitted, makes
  /// it the last admitted sample.
  SourceVerdict admit(const WriterId& writer, std::uint64_t incarnation, std::uint64_t sequence, std::int64_t now_ns);

  bool have_source() const { return have_; }
  const WriterId& source() const { return writer_; }
  std::uint64_t incarnation() const { return incarnation_; }
  std::uint64_t last_sequence() const { return sequence_; }
  /// Samples rejected by R1, and whether one other writer persists (see R1).
  std::uint64_t conflicts() const { return conflicts_; }
  bool duplicate_source(std::int64_t now_ns) const {
    return conflict_run_ >= params_.duplicate_after && saturated_difference(now_ns, last_conflict_ns_) <= params_.source_timeout_ns;
  }
  const WriterId& conflicting_writer() const { return conflict_writer_; }

 private:
  /// R5: how far ahead of the last admitted sequence a sample `elapsed_ns` later may be.
  std::uint64_t allowance(std::int64_t elapsed_ns) const;
  SourceGuardParams params_{};
  bool have_ = false;
  WriterId writer_{};
  std::uint64_t incarnation_ = 0, sequence_ = 0;
  std::int64_t last_ns_ = 0;
  WriterId conflict_writer_{};
  std::uint64_t conflicts_ = 0, conflict_run_ = 0;
  std::int64_t last_conflict_ns_ = 0;
  // R6: the candidate jump (its last sample) and how many consecutive samples support it.
  std::uint64_t candidate_sequence_ = 0, candidate_count_ = 0;
  std::int64_t candidate_ns_ = 0;
};

/// Freshness of an input against the newest state a stage has seen (DESIGN.md invariant 2): the
/// input must derive from the same incarnation, from a state at most `window` sequences older than
/// state `newest_sequence` (and not ahead of it by more than `window`), and have been received at
/// most `max_age_ns` ago. nullptr when fresh, else a short static reason. No allocation.
struct Freshness {
  std::uint64_t window = 2;        ///< sequences (control periods)
  std::int64_t max_age_ns = 250'000'000;
};
const char* check_freshness(std::uint64_t input_incarnation, std::uint64_t input_sequence, std::int64_t input_age_ns,
                            std::uint64_t newest_incarnation, std::uint64_t newest_sequence, const Freshness& rule);

/// A new random incarnation (non-zero): from the OS's random source, mixed with the clock and pid.
std::uint64_t new_incarnation();

}  // namespace hov::safety
