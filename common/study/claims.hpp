#pragma once
// The paper's claims decided on a batch (study::ClaimSpec says how). No DDS.
#include <string>
#include <vector>

#include "study/batch.hpp"

namespace hov::study {

struct ClaimResult {
  bool decided = false;  ///< false: the runs it needs are missing or failed
  bool holds = false;
  std::string measured;  ///< the figure it rests on, in words
};

ClaimResult evaluate(const ClaimSpec& claim, const Aggregate& aggregate);

}  // namespace hov::study
