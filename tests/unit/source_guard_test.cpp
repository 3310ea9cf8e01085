// Which samples of an input may steer the vehicle (safety/source_guard.hpp): rules R1-R5 of
// SourceGuard with their exact verdicts and boundaries, parameter validation, reasons,
// check_freshness(), new_incarnation(), zero allocation and determinism.
#include "safety/source_guard.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "alloc_counter.hpp"

namespace hov::safety {
namespace {

constexpr std::int64_t kMs = 1'000'000;   // ns
constexpr std::int64_t kSec = 1'000'000'000;
constexpr std::int64_t kTimeout = 250 * kMs;  // SourceGuardParams{}.source_timeout_ns

WriterId writer(std::uint8_t tag) {
  WriterId w{};
  for (std::size_t i = 0; i < w.size(); ++i) w[i] = static_cast<std::uint8_t>(0x10 + i);
  w[15] = tag;  // same participant prefix, different entity id
  return w;
}

const WriterId kA = writer(1);
const WriterId kB = writer(2);
const WriterId kC = writer(3);

TEST(SourceGuard, DefaultParametersAreTheDocumentedOnes) {
  const SourceGuardParams p;
  EXPECT_EQ(p.source_timeout_ns, kTimeout);
  EXPECT_EQ(p.max_rate, 20.0);
  EXPECT_EQ(p.sequence_slack, 10u);
  EXPECT_EQ(p.duplicate_after, 3u);
  EXPECT_NO_THROW(validate(p));
  const SourceGuard g;
  EXPECT_FALSE(g.have_source());
  EXPECT_EQ(g.conflicts(), 0u);
  EXPECT_FALSE(g.duplicate_source(0));
}

// R1: the first sample's writer is followed; another writer is rejected while it is alive, and
// after duplicate_after (3) consecutive rejections of the same other writer it is a duplicate,
// until that writer has been quiet for longer than source_timeout.
TEST(SourceGuard, R1FollowsTheFirstWriterAndRejectsOthersWhileItIsAlive) {
  SourceGuard g(SourceGuardParams{});
  EXPECT_EQ(g.admit(kA, 7, 0, 1 * kSec), SourceVerdict::admitted_new_source);
  EXPECT_TRUE(g.have_source());
  EXPECT_EQ(g.source(), kA);
  EXPECT_EQ(g.incarnation(), 7u);
  EXPECT_EQ(g.last_sequence(), 0u);

  // One stray sample of another writer: rejected, counted, not (yet) a duplicate.
  EXPECT_EQ(g.admit(kB, 7, 1, 1 * kSec + 10 * kMs), SourceVerdict::other_source);
  EXPECT_EQ(g.conflicts(), 1u);
  EXPECT_FALSE(g.duplicate_source(1 * kSec + 10 * kMs));
  EXPECT_EQ(g.conflicting_writer(), kB);
  EXPECT_EQ(g.source(), kA);
  EXPECT_EQ(g.last_sequence(), 0u);  // a rejected sample changes nothing of the followed source

  EXPECT_EQ(g.admit(kA, 7, 1, 1 * kSec + 50 * kMs), SourceVerdict::admitted);
  EXPECT_EQ(g.admit(kB, 7, 2, 1 * kSec + 60 * kMs), SourceVerdict::other_source);
  EXPECT_EQ(g.conflicts(), 2u);
  EXPECT_FALSE(g.duplicate_source(1 * kSec + 60 * kMs));  // 2 rejections: not yet

  EXPECT_EQ(g.admit(kA, 7, 2, 1 * kSec + 100 * kMs), SourceVerdict::admitted);
  const std::int64_t third = 1 * kSec + 110 * kMs;
  EXPECT_EQ(g.admit(kB, 7, 3, third), SourceVerdict::other_source);
  EXPECT_EQ(g.conflicts(), 3u);
  EXPECT_TRUE(g.duplicate_source(third));  // 3 in a row of the same other writer
  EXPECT_EQ(g.conflicting_writer(), kB);
  EXPECT_EQ(g.source(), kA);

  // The duplicate stays reported while it speaks, and until it has been quiet > source_timeout.
  EXPECT_TRUE(g.duplicate_source(third + kTimeout));
  EXPECT_FALSE(g.duplicate_source(third + kTimeout + 1));

  // The followed writer is still alive at exactly source_timeout: still other_source (R2 needs
  // "longer than").
  EXPECT_EQ(g.admit(kA, 7, 3, 2 * kSec), SourceVerdict::admitted);
  EXPECT_EQ(g.admit(kB, 7, 4, 2 * kSec + kTimeout), SourceVerdict::other_source);
  EXPECT_EQ(g.conflicts(), 4u);
  EXPECT_EQ(g.source(), kA);
}

TEST(SourceGuard, R1DuplicateNeedsConsecutiveRejectionsOfTheSameWriter) {
  SourceGuard g(SourceGuardParams{});
  std::int64_t t = 5 * kSec;
  ASSERT_EQ(g.admit(kA, 1, 0, t), SourceVerdict::admitted_new_source);
  EXPECT_EQ(g.admit(kB, 1, 0, t += 10 * kMs), SourceVerdict::other_source);
  EXPECT_EQ(g.admit(kB, 1, 0, t += 10 * kMs), SourceVerdict::other_source);
  EXPECT_EQ(g.admit(kC, 1, 0, t += 10 * kMs), SourceVerdict::other_source);  // breaks B's run
  EXPECT_FALSE(g.duplicate_source(t));
  EXPECT_EQ(g.conflicting_writer(), kC);
  EXPECT_EQ(g.admit(kB, 1, 0, t += 10 * kMs), SourceVerdict::other_source);  // B's run restarts at 1
  EXPECT_FALSE(g.duplicate_source(t));
  EXPECT_EQ(g.admit(kB, 1, 0, t += 10 * kMs), SourceVerdict::other_source);
  EXPECT_FALSE(g.duplicate_source(t));
  EXPECT_EQ(g.admit(kB, 1, 0, t += 10 * kMs), SourceVerdict::other_source);
  EXPECT_TRUE(g.duplicate_source(t));
  EXPECT_EQ(g.conflicting_writer(), kB);
  EXPECT_EQ(g.conflicts(), 6u);

  // A run interrupted by a silence longer than source_timeout (the followed writer kept alive)
  // starts again.
  SourceGuard h(SourceGuardParams{});
  t = 5 * kSec;
  ASSERT_EQ(h.admit(kA, 1, 0, t), SourceVerdict::admitted_new_source);
  EXPECT_EQ(h.admit(kB, 1, 0, t += 10 * kMs), SourceVerdict::other_source);
  EXPECT_EQ(h.admit(kB, 1, 0, t += 10 * kMs), SourceVerdict::other_source);
  const std::int64_t last_b = t;
  for (std::uint64_t s = 1; s <= 6; ++s) ASSERT_EQ(h.admit(kA, 1, s, t += 50 * kMs), SourceVerdict::admitted);
  ASSERT_GT(t - last_b, kTimeout);
  EXPECT_EQ(h.admit(kB, 1, 0, t += 10 * kMs), SourceVerdict::other_source);
  EXPECT_FALSE(h.duplicate_source(t));  // run is 1, not 3
}

// R2: once the followed writer has been silent for more than source_timeout the next sample of
// any writer is admitted and followed; not at exactly source_timeout.
TEST(SourceGuard, R2TakesOverFromASilentSourceAfterTheTimeoutOnly) {
  SourceGuard g(SourceGuardParams{});
  ASSERT_EQ(g.admit(kA, 7, 0, 1 * kSec), SourceVerdict::admitted_new_source);
  ASSERT_EQ(g.admit(kA, 7, 1, 1 * kSec + 50 * kMs), SourceVerdict::admitted);
  const std::int64_t last_a = 1 * kSec + 50 * kMs;

  EXPECT_EQ(g.admit(kB, 9, 40, last_a + kTimeout), SourceVerdict::other_source);  // exactly: alive
  EXPECT_EQ(g.source(), kA);
  EXPECT_EQ(g.admit(kB, 9, 40, last_a + kTimeout + 1), SourceVerdict::admitted_new_source);
  EXPECT_EQ(g.source(), kB);
  EXPECT_EQ(g.incarnation(), 9u);
  EXPECT_EQ(g.last_sequence(), 40u);

  // Sequence expectations restart with the new source (R4/R5 against B's 40, not A's 1).
  const std::int64_t t = last_a + kTimeout + 1;
  EXPECT_EQ(g.admit(kB, 9, 39, t + 50 * kMs), SourceVerdict::from_the_past);
  EXPECT_EQ(g.admit(kB, 9, 41, t + 50 * kMs), SourceVerdict::admitted);
  // The old source is now the other writer.
  EXPECT_EQ(g.admit(kA, 7, 2, t + 60 * kMs), SourceVerdict::other_source);
  EXPECT_EQ(g.source(), kB);
}

// R2 after R1: a writer that was rejected as a duplicate and then takes over is the followed
// source, so it is no longer reported as a duplicate.
TEST(SourceGuard, R2TakeoverByTheConflictingWriterClearsTheDuplicate) {
  SourceGuard g(SourceGuardParams{});
  ASSERT_EQ(g.admit(kA, 7, 0, 1 * kSec), SourceVerdict::admitted_new_source);
  EXPECT_EQ(g.admit(kB, 8, 0, 1 * kSec + 100 * kMs), SourceVerdict::other_source);
  EXPECT_EQ(g.admit(kB, 8, 1, 1 * kSec + 200 * kMs), SourceVerdict::other_source);
  EXPECT_EQ(g.admit(kB, 8, 2, 1 * kSec + kTimeout), SourceVerdict::other_source);
  EXPECT_TRUE(g.duplicate_source(1 * kSec + kTimeout));
  EXPECT_EQ(g.admit(kB, 8, 3, 1 * kSec + kTimeout + 1), SourceVerdict::admitted_new_source);
  EXPECT_EQ(g.source(), kB);
  EXPECT_FALSE(g.duplicate_source(1 * kSec + kTimeout + 1));
}

// R3: the followed writer with another incarnation is admitted and restarts the expectations.
TEST(SourceGuard, R3FollowsANewIncarnationOfTheSameWriter) {
  SourceGuard g(SourceGuardParams{});
  std::int64_t t = 3 * kSec;
  ASSERT_EQ(g.admit(kA, 0x1111, 498, t), SourceVerdict::admitted_new_source);
  ASSERT_EQ(g.admit(kA, 0x1111, 499, t += 50 * kMs), SourceVerdict::admitted);
  ASSERT_EQ(g.admit(kA, 0x1111, 500, t += 50 * kMs), SourceVerdict::admitted);
  EXPECT_EQ(g.admit(kA, 0x2222, 0, t += 50 * kMs), SourceVerdict::admitted_incarnation);
  EXPECT_EQ(g.source(), kA);
  EXPECT_EQ(g.incarnation(), 0x2222u);
  EXPECT_EQ(g.last_sequence(), 0u);
  EXPECT_EQ(g.admit(kA, 0x2222, 1, t += 50 * kMs), SourceVerdict::admitted);
  EXPECT_EQ(g.admit(kA, 0x2222, 0, t += 50 * kMs), SourceVerdict::from_the_past);
  EXPECT_EQ(g.last_sequence(), 1u);
  EXPECT_EQ(g.conflicts(), 0u);
}

// R4: below the last admitted sequence is rejected, equal is admitted.
TEST(SourceGuard, R4RejectsThePastAdmitsARepeat) {
  SourceGuard g(SourceGuardParams{});
  std::int64_t t = 1 * kSec;
  ASSERT_EQ(g.admit(kA, 5, 100, t), SourceVerdict::admitted_new_source);
  EXPECT_EQ(g.admit(kA, 5, 99, t += 50 * kMs), SourceVerdict::from_the_past);
  EXPECT_EQ(g.admit(kA, 5, 0, t += 50 * kMs), SourceVerdict::from_the_past);
  EXPECT_EQ(g.last_sequence(), 100u);
  EXPECT_EQ(g.admit(kA, 5, 100, t += 50 * kMs), SourceVerdict::admitted);  // repeated state
  EXPECT_EQ(g.admit(kA, 5, 100, t), SourceVerdict::admitted);              // twice at one instant
  EXPECT_EQ(g.admit(kA, 5, 101, t += 50 * kMs), SourceVerdict::admitted);
  EXPECT_EQ(g.admit(kA, 5, 100, t += 50 * kMs), SourceVerdict::from_the_past);
  EXPECT_EQ(g.last_sequence(), 101u);
}

// R5: a sequence more than slack + ceil(elapsed * max_rate) ahead is rejected.
TEST(SourceGuard, R5RejectsSequencesAheadOfWhatTimeAllows) {
  const SourceGuardParams p;  // max_rate 20 Hz, slack 10
  auto bound = [&](std::int64_t elapsed_ns) {
    return p.sequence_slack + static_cast<std::uint64_t>(std::ceil(1e-9 * static_cast<double>(elapsed_ns) * p.max_rate));
  };
  SourceGuard g(p);
  const std::int64_t t0 = 10 * kSec;
  ASSERT_EQ(g.admit(kA, 1, 1000, t0), SourceVerdict::admitted_new_source);

  // After 0.5 s: 10 + ceil(0.5 * 20) = 20.
  const std::int64_t t1 = t0 + 500 * kMs;
  ASSERT_EQ(bound(t1 - t0), 20u);
  EXPECT_EQ(g.admit(kA, 1, 1000 + 21, t1), SourceVerdict::ahead_of_time);
  EXPECT_EQ(g.last_sequence(), 1000u);  // rejected: nothing changed
  EXPECT_EQ(g.admit(kA, 1, 1000 + 20, t1), SourceVerdict::admitted);
  EXPECT_EQ(g.last_sequence(), 1020u);

  // One period (50 ms) later: 10 + ceil(1) = 11. The attack, 5000 periods ahead, fails.
  const std::int64_t t2 = t1 + 50 * kMs;
  ASSERT_EQ(bound(t2 - t1), 11u);
  EXPECT_EQ(g.admit(kA, 1, 1020 + 5000, t2), SourceVerdict::ahead_of_time);
  EXPECT_EQ(g.admit(kA, 1, 1020 + 12, t2), SourceVerdict::ahead_of_time);
  EXPECT_EQ(g.admit(kA, 1, 1020 + 11, t2), SourceVerdict::admitted);

  // The ceiling: 0.51 s -> 10 + ceil(10.2) = 21.
  const std::int64_t t3 = t2 + 510 * kMs;
  ASSERT_EQ(bound(t3 - t2), 21u);
  EXPECT_EQ(g.admit(kA, 1, 1031 + 22, t3), SourceVerdict::ahead_of_time);
  EXPECT_EQ(g.admit(kA, 1, 1031 + 21, t3), SourceVerdict::admitted);

  // No time at all: the slack only.
  EXPECT_EQ(g.admit(kA, 1, 1052 + 11, t3), SourceVerdict::ahead_of_time);
  EXPECT_EQ(g.admit(kA, 1, 1052 + 10, t3), SourceVerdict::admitted);
}

TEST(SourceGuard, R5NegativeElapsedAllowsOnlyTheSlack) {
  for (const std::int64_t back : {std::int64_t{1}, 100 * kMs, 1000 * kSec}) {
    SourceGuard g(SourceGuardParams{});
    const std::int64_t t0 = 2000 * kSec;
    ASSERT_EQ(g.admit(kA, 1, 50, t0), SourceVerdict::admitted_new_source);
    EXPECT_EQ(g.admit(kA, 1, 50 + 11, t0 - back), SourceVerdict::ahead_of_time) << back;
    EXPECT_EQ(g.admit(kA, 1, 50 + 10, t0 - back), SourceVerdict::admitted) << back;
  }
}

TEST(SourceGuard, R5LongSilenceIsClampedAndHugeJumpsDoNotWrap) {
  // A silence of 10^9 s is clamped at 10^6 s: 10 + 10^6 * 20 sequences.
  SourceGuard g(SourceGuardParams{});
  ASSERT_EQ(g.admit(kA, 1, 0, 0), SourceVerdict::admitted_new_source);
  const std::int64_t later = 1'000'000'000 * kSec;
  EXPECT_EQ(g.admit(kA, 1, 20'000'011, later), SourceVerdict::ahead_of_time);
  EXPECT_EQ(g.admit(kA, 1, 20'000'010, later), SourceVerdict::admitted);
  // The largest sequence is far ahead, not wrapped into the allowed range.
  EXPECT_EQ(g.admit(kA, 1, std::numeric_limits<std::uint64_t>::max(), later + kSec), SourceVerdict::ahead_of_time);
  EXPECT_EQ(g.last_sequence(), 20'000'010u);
}

TEST(SourceGuard, R6AJumpConfirmedByConsecutiveSamplesIsAdmitted) {
  // Bug found by the chaos test: a dynamics controller resumed after SIGSTOP published one wrench
  // of the state it had been working on, then the present one, 24 periods ahead, 0.1 s later; the
  // allocator rejected every wrench as "ahead of what time allows" until its allowance caught up
  // (1.2 s), and the vehicle, in turn, its commands: 5.8 s of zero thrust after a 2.4 s freeze.
  SourceGuard guard;
  const std::uint64_t inc = 7;
  EXPECT_EQ(guard.admit(kA, inc, 100, 0), SourceVerdict::admitted_new_source);
  EXPECT_EQ(guard.admit(kA, inc, 101, 100 * kMs), SourceVerdict::admitted);  // the queued one
  // The present: 24 ahead 0.1 s later (allowance 10 + 2 = 12); then consecutive samples on time.
  EXPECT_EQ(guard.admit(kA, inc, 125, 200 * kMs), SourceVerdict::ahead_of_time);
  EXPECT_EQ(guard.admit(kA, inc, 126, 300 * kMs), SourceVerdict::ahead_of_time);
  EXPECT_EQ(guard.admit(kA, inc, 127, 400 * kMs), SourceVerdict::admitted_jump);
  EXPECT_EQ(guard.last_sequence(), 127u);
  EXPECT_EQ(guard.admit(kA, inc, 128, 500 * kMs), SourceVerdict::admitted);
  EXPECT_EQ(guard.admit(kA, inc, 101, 600 * kMs), SourceVerdict::from_the_past);
}

TEST(SourceGuard, R6OneStraySampleOrAnInconsistentOneIsNeverAdmitted) {
  SourceGuard guard;
  const std::uint64_t inc = 7;
  ASSERT_EQ(guard.admit(kA, inc, 100, 0), SourceVerdict::admitted_new_source);
  // Stray jumps interleaved with the real sequence: each real sample restarts the candidate.
  for (int i = 1; i <= 20; ++i) {
    const std::int64_t t = i * 100 * kMs;
    EXPECT_EQ(guard.admit(kA, inc, 5000 + static_cast<std::uint64_t>(i), t), SourceVerdict::ahead_of_time) << i;
    EXPECT_EQ(guard.admit(kA, inc, 100 + static_cast<std::uint64_t>(i), t + kMs), SourceVerdict::admitted) << i;
  }
  // Candidates that do not continue each other (too far apart for the time between them).
  EXPECT_EQ(guard.admit(kA, inc, 6000, 3 * kSec), SourceVerdict::ahead_of_time);
  EXPECT_EQ(guard.admit(kA, inc, 7000, 3 * kSec + 100 * kMs), SourceVerdict::ahead_of_time);
  EXPECT_EQ(guard.admit(kA, inc, 8000, 3 * kSec + 200 * kMs), SourceVerdict::ahead_of_time);
  EXPECT_EQ(guard.last_sequence(), 120u);
}

TEST(SourceGuard, ValidateRejectsBadParameters) {
  {
    SourceGuardParams p;
    p.confirm_after = 1;
    EXPECT_THROW(validate(p), std::invalid_argument);
  }
  auto message = [](const SourceGuardParams& p) -> std::string {
    try {
      validate(p);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "<no error>";
  };
  SourceGuardParams p;
  p.source_timeout_ns = 0;
  EXPECT_THROW(validate(p), std::invalid_argument);
  EXPECT_NE(message(p).find("source_timeout"), std::string::npos) << message(p);
  p.source_timeout_ns = -1;
  EXPECT_THROW(validate(p), std::invalid_argument);
  p = SourceGuardParams{};
  p.source_timeout_ns = 1;
  EXPECT_NO_THROW(validate(p));

  for (const double rate : {0.0, -20.0, std::nan(""), std::numeric_limits<double>::infinity()}) {
    p = SourceGuardParams{};
    p.max_rate = rate;
    EXPECT_THROW(validate(p), std::invalid_argument) << rate;
    EXPECT_NE(message(p).find("max_rate"), std::string::npos) << message(p);
  }
  p = SourceGuardParams{};
  p.max_rate = 1e-3;
  EXPECT_NO_THROW(validate(p));

  p = SourceGuardParams{};
  p.duplicate_after = 0;
  EXPECT_THROW(validate(p), std::invalid_argument);
  EXPECT_NE(message(p).find("duplicate_after"), std::string::npos) << message(p);
  p.duplicate_after = 1;
  EXPECT_NO_THROW(validate(p));

  p = SourceGuardParams{};
  p.sequence_slack = 0;  // no slack is a valid (strict) choice
  EXPECT_NO_THROW(validate(p));
}

TEST(SourceGuard, ReasonsForRejectionsOnly) {
  for (const SourceVerdict v : {SourceVerdict::other_source, SourceVerdict::from_the_past, SourceVerdict::ahead_of_time}) {
    ASSERT_NE(reason(v), nullptr);
    EXPECT_GT(std::strlen(reason(v)), 0u);
    EXPECT_FALSE(admitted(v));
  }
  EXPECT_STRNE(reason(SourceVerdict::other_source), reason(SourceVerdict::from_the_past));
  EXPECT_STRNE(reason(SourceVerdict::other_source), reason(SourceVerdict::ahead_of_time));
  EXPECT_STRNE(reason(SourceVerdict::from_the_past), reason(SourceVerdict::ahead_of_time));
  for (const SourceVerdict v :
       {SourceVerdict::admitted, SourceVerdict::admitted_new_source, SourceVerdict::admitted_incarnation}) {
    EXPECT_EQ(reason(v), nullptr);
    EXPECT_TRUE(admitted(v));
  }
}

TEST(SourceGuard, ConfigureReplacesTheParameters) {
  SourceGuardParams strict;
  strict.sequence_slack = 0;
  strict.max_rate = 10.0;
  strict.duplicate_after = 1;
  SourceGuard g;
  g.configure(strict);
  ASSERT_EQ(g.admit(kA, 1, 0, kSec), SourceVerdict::admitted_new_source);
  // 100 ms at 10 Hz: 0 + ceil(1) = 1.
  EXPECT_EQ(g.admit(kA, 1, 2, kSec + 100 * kMs), SourceVerdict::ahead_of_time);
  EXPECT_EQ(g.admit(kA, 1, 1, kSec + 100 * kMs), SourceVerdict::admitted);
  EXPECT_EQ(g.admit(kB, 1, 1, kSec + 110 * kMs), SourceVerdict::other_source);
  EXPECT_TRUE(g.duplicate_source(kSec + 110 * kMs));  // duplicate_after 1
}

// check_freshness: four rejections and the fresh case, with the boundaries.
TEST(CheckFreshness, EachRejectionAndTheFreshCaseAtTheBoundaries) {
  const Freshness rule;  // window 2, max age 250 ms
  ASSERT_EQ(rule.window, 2u);
  ASSERT_EQ(rule.max_age_ns, 250 * kMs);
  const std::uint64_t inc = 0xABCD;
  const std::uint64_t newest = 100;

  // Fresh: same state, the window exactly on either side, the age exactly the deadline.
  EXPECT_EQ(check_freshness(inc, newest, 0, inc, newest, rule), nullptr);
  EXPECT_EQ(check_freshness(inc, newest - 2, 0, inc, newest, rule), nullptr);
  EXPECT_EQ(check_freshness(inc, newest + 2, 0, inc, newest, rule), nullptr);
  EXPECT_EQ(check_freshness(inc, newest, rule.max_age_ns, inc, newest, rule), nullptr);
  EXPECT_EQ(check_freshness(inc, newest - 2, rule.max_age_ns, inc, newest + 0, rule), nullptr);

  const char* incarnation = check_freshness(inc + 1, newest, 0, inc, newest, rule);
  const char* older = check_freshness(inc, newest - 3, 0, inc, newest, rule);
  const char* ahead = check_freshness(inc, newest + 3, 0, inc, newest, rule);
  const char* late = check_freshness(inc, newest, rule.max_age_ns + 1, inc, newest, rule);
  ASSERT_NE(incarnation, nullptr);
  ASSERT_NE(older, nullptr);
  ASSERT_NE(ahead, nullptr);
  ASSERT_NE(late, nullptr);
  const std::vector<const char*> reasons{incarnation, older, ahead, late};
  for (std::size_t i = 0; i < reasons.size(); ++i) {
    EXPECT_GT(std::strlen(reasons[i]), 0u);
    for (std::size_t j = i + 1; j < reasons.size(); ++j) EXPECT_STRNE(reasons[i], reasons[j]) << i << " " << j;
  }
  // The same reason for anything further out.
  EXPECT_STREQ(check_freshness(inc, 0, 0, inc, newest, rule), older);
  EXPECT_STREQ(check_freshness(inc, newest + 1000, 0, inc, newest, rule), ahead);
  EXPECT_STREQ(check_freshness(inc, newest, 10 * kSec, inc, newest, rule), late);
  EXPECT_STREQ(check_freshness(0, newest, 0, inc, newest, rule), incarnation);

  // Near state 0 nothing underflows: window 2 around newest 1.
  EXPECT_EQ(check_freshness(inc, 0, 0, inc, 1, rule), nullptr);
  EXPECT_EQ(check_freshness(inc, 3, 0, inc, 1, rule), nullptr);
  EXPECT_STREQ(check_freshness(inc, 4, 0, inc, 1, rule), ahead);

  // A garbage sequence is never fresh.
  EXPECT_NE(check_freshness(inc, std::numeric_limits<std::uint64_t>::max(), 0, inc, newest, rule), nullptr);
  EXPECT_NE(check_freshness(inc, std::numeric_limits<std::uint64_t>::max() - 1, 0, inc, 0, rule), nullptr);

  // Window 0: only the newest state itself.
  Freshness exact = rule;
  exact.window = 0;
  EXPECT_EQ(check_freshness(inc, newest, 0, inc, newest, exact), nullptr);
  EXPECT_STREQ(check_freshness(inc, newest - 1, 0, inc, newest, exact), older);
  EXPECT_STREQ(check_freshness(inc, newest + 1, 0, inc, newest, exact), ahead);
}

TEST(NewIncarnation, NonZeroAndDifferent) {
  const std::uint64_t a = new_incarnation();
  const std::uint64_t b = new_incarnation();
  EXPECT_NE(a, 0u);
  EXPECT_NE(b, 0u);
  EXPECT_NE(a, b);
}

struct Call {
  WriterId writer;
  std::uint64_t incarnation, sequence;
  std::int64_t now_ns;
};

/// Exercises every verdict (and the duplicate detection).
std::vector<Call> script() {
  std::vector<Call> calls;
  std::int64_t t = kSec;
  std::uint64_t s = 0;
  calls.push_back({kA, 1, s, t});  // new source
  for (int k = 0; k < 40; ++k) {
    t += 50 * kMs;
    calls.push_back({kA, 1, ++s, t});                          // admitted
    if (k % 4 == 1) calls.push_back({kB, 2, s, t + kMs});      // other source (x10: duplicate)
    if (k % 7 == 3) calls.push_back({kA, 1, s - 1, t + kMs});  // from the past
    if (k % 9 == 4) calls.push_back({kA, 1, s + 5000, t + kMs});  // ahead of time
  }
  calls.push_back({kA, 3, 0, t += 50 * kMs});    // new incarnation
  calls.push_back({kC, 4, 77, t += kSec});       // takeover
  calls.push_back({kC, 4, 78, t - 10 * kMs});    // a little in the past of the clock
  return calls;
}

TEST(SourceGuard, AdmitAndCheckFreshnessDoNotAllocate) {
  const std::vector<Call> calls = script();
  SourceGuard g(SourceGuardParams{});
  const Freshness rule;
  std::size_t sink = 0;
  std::size_t count = 0;
  {
    test::AllocationScope scope;
    for (const Call& c : calls) {
      const SourceVerdict v = g.admit(c.writer, c.incarnation, c.sequence, c.now_ns);
      sink += static_cast<std::size_t>(v) + (reason(v) != nullptr ? 1u : 0u) + (g.duplicate_source(c.now_ns) ? 1u : 0u);
      sink += check_freshness(c.incarnation, c.sequence, c.now_ns % (400 * kMs), 1, 20, rule) != nullptr ? 1u : 0u;
    }
    count = scope.count();
  }
  EXPECT_EQ(count, 0u);
  EXPECT_GT(sink, 0u);
  EXPECT_TRUE(g.have_source());
}

TEST(SourceGuard, SameCallsSameVerdicts) {
  const std::vector<Call> calls = script();
  auto run = [&](std::vector<bool>& duplicates) {
    SourceGuard g(SourceGuardParams{});
    std::vector<SourceVerdict> verdicts;
    for (const Call& c : calls) {
      verdicts.push_back(g.admit(c.writer, c.incarnation, c.sequence, c.now_ns));
      duplicates.push_back(g.duplicate_source(c.now_ns));
    }
    return verdicts;
  };
  std::vector<bool> dup1, dup2;
  const std::vector<SourceVerdict> first = run(dup1);
  const std::vector<SourceVerdict> second = run(dup2);
  EXPECT_EQ(first, second);
  EXPECT_EQ(dup1, dup2);
  // The script does reach every verdict, and the duplicate.
  for (const SourceVerdict v : {SourceVerdict::admitted, SourceVerdict::admitted_new_source,
                                SourceVerdict::admitted_incarnation, SourceVerdict::other_source,
                                SourceVerdict::from_the_past, SourceVerdict::ahead_of_time}) {
    EXPECT_NE(std::find(first.begin(), first.end(), v), first.end()) << static_cast<int>(v);
  }
  EXPECT_NE(std::find(dup1.begin(), dup1.end(), true), dup1.end());
}

}  // namespace
}  // namespace hov::safety
