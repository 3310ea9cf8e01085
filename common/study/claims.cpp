#include "study/claims.hpp"

#include <cstdio>

namespace hov::study {

namespace {

std::string number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.4g", v);
  return text;
}

std::string seeds_text(int n) { return n == 1 ? "1 run" : std::to_string(n) + " seeds"; }

}  // namespace

ClaimResult evaluate(const ClaimSpec& claim, const Aggregate& aggregate) {
  ClaimResult result;
  const Summary* first = aggregate.summary(claim.runs[0], claim.metric);
  if (!first || first->n == 0) {
    result.measured = "no finished run of " + claim.runs[0] + " with " + claim.metric;
    return result;
  }
  if (claim.test == "at_most" || claim.test == "at_least") {
    const double value = claim.over_max ? (claim.test == "at_most" ? first->max : first->min) : first->mean;
    result.decided = true;
    result.holds = claim.test == "at_most" ? value <= claim.value : value >= claim.value;
    const char* what = claim.over_max ? (claim.test == "at_most" ? "max" : "min") : "mean";
    result.measured = claim.runs[0] + ": " + what + " " + claim.metric + " = " + number(value) + " over " +
                      seeds_text(first->n) + " (" + (claim.test == "at_most" ? "at most " : "at least ") +
                      number(claim.value) + " claimed)";
    return result;
  }
  if (claim.test == "ratio_at_least") {
    const Summary* second = aggregate.summary(claim.runs[1], claim.metric);
    if (!second || second->n == 0 || second->mean == 0.0) {
      result.measured = "no finished run of " + claim.runs[1] + " with a non-zero " + claim.metric;
      return result;
    }
    const double ratio = first->mean / second->mean;
    result.decided = true;
    result.holds = ratio >= claim.value;
    result.measured = claim.metric + ": " + claim.runs[0] + " " + number(first->mean) + " / " + claim.runs[1] + " " +
                      number(second->mean) + " = " + number(ratio) + " (at least " + number(claim.value) +
                      " claimed)";
    return result;
  }
  // better: a paired comparison over the seeds both have.
  for (const Aggregate::Comparison& c : aggregate.comparisons) {
    if (c.spec.a == claim.runs[0] && c.spec.b == claim.runs[1] && c.spec.metric == claim.metric) {
      if (c.result.n == 0) break;
      result.decided = true;
      result.holds = c.result.a_better(c.lower_is_better);
      char text[256];
      std::snprintf(text, sizeof text, "%s: %s - %s = %+.4g, 95 %% interval [%+.4g, %+.4g] over %s; %s better on %d, %s on %d",
                    claim.metric.c_str(), claim.runs[1].c_str(), claim.runs[0].c_str(), c.result.mean_difference,
                    c.result.ci95_low, c.result.ci95_high, seeds_text(c.result.n).c_str(), claim.runs[0].c_str(),
                    c.result.wins_a, claim.runs[1].c_str(), c.result.wins_b);
      result.measured = text;
      return result;
    }
  }
  result.measured = "no paired comparison of " + claim.runs[0] + " and " + claim.runs[1] + " on " + claim.metric +
                    " in the study's comparisons";
  return result;
}

}  // namespace hov::study
