#pragma once
// Comparing a distributed lockstep run with the in-process runner: the same CSV columns at every
// step (timing columns excepted) and the same metrics table (solve-time block excepted).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "sim/closed_loop.hpp"
#include "sim/csv_writer.hpp"
#include "stack_support.hpp"

namespace hov::test {

/// The in-process run of `scenario` as CSV (what hov_scenario --csv writes) and its metrics table.
inline std::string in_process(sim::Scenario scenario, const std::filesystem::path& csv_path) {
  sim::ClosedLoop loop;
  loop.configure(scenario);
  sim::CsvWriter csv(csv_path.string(), scenario.thrusters.size());
  sim::MetricsAccumulator metrics(scenario);
  while (!loop.done()) {
    const auto& record = loop.step();
    metrics.add(record);
    csv.write(record);
  }
  csv.close();
  return sim::format_metrics(scenario, metrics.finish());
}

/// The table without its last block (solve times: wall-clock, differ between any two runs).
inline std::string without_timing(const std::string& table) { return table.substr(0, table.find("solve time (us)")); }

/// Largest |difference| per column between two runs' CSVs, timing columns excepted.
inline void expect_same_trajectory(const Csv& distributed, const Csv& reference, double tolerance) {
  ASSERT_EQ(distributed.header, reference.header);
  ASSERT_EQ(distributed.rows.size(), reference.rows.size());
  const int kin_us = reference.column("kinematics_us"), alloc_us = reference.column("allocation_us");
  double max_pose_difference = 0.0;
  for (std::size_t k = 0; k < reference.rows.size(); ++k) {
    for (int c = 0; c < static_cast<int>(reference.header.size()); ++c) {
      if (c == kin_us || c == alloc_us) continue;
      const double d = std::abs(distributed.rows[k][static_cast<std::size_t>(c)] - reference.rows[k][static_cast<std::size_t>(c)]);
      if (c >= 1 && c <= 4) max_pose_difference = std::max(max_pose_difference, d);
      ASSERT_LE(d, tolerance) << "step " << k << ", column " << reference.header[static_cast<std::size_t>(c)];
    }
  }
  std::printf("max |pose difference| over %zu steps: %.3g\n", reference.rows.size(), max_pose_difference);
}

}  // namespace hov::test
