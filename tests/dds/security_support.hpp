#pragma once
// What the DDS Security tests share (security_test.cpp, security_flood_test.cpp): a deployment's
// PKI made by hov_pki, and the options of a secured participant.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "middleware/dds.hpp"
#include "stack_support.hpp"

namespace hov::test {

/// A deployment's PKI in `dir` (hov_pki init with the project's policy, and `options`).
inline std::filesystem::path make_pki(const std::filesystem::path& dir, const std::string& options = "") {
  EXPECT_EQ(run_quietly(std::string(HOV_BIN_DIR) + "/hov_pki init " + dir.string() + " " + options), 0);
  return dir;
}

/// A participant on `domain` with the identity directory `identity` (empty: no security), keeping
/// at most `max_participants` participants (0: the default, see mw::ParticipantOptions).
inline mw::ParticipantOptions secured(int domain, const std::filesystem::path& identity, int max_participants = 0) {
  mw::ParticipantOptions options;
  options.domain = domain;
  options.security_dir = identity.string();
  options.max_participants = max_participants;
  return options;
}

}  // namespace hov::test
