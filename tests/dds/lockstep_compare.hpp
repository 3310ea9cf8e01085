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

/// The two runs' CSVs are identical, value for value (the CSV prints every value but the time
/// round-trip exact, %.17g), the wall-clock timing columns excepted: a lockstep run over DDS is the
/// in-process run, bit for bit.
inline void expect_identical_trajectory(const Csv& distributed, const Csv& reference) {
  ASSERT_EQ(distributed.header, reference.header);
  ASSERT_EQ(distributed.rows.size(), reference.rows.size());
  const int kin_us = reference.column("kinematics_us"), alloc_us = reference.column("allocation_us");
  for (std::size_t k = 0; k < reference.rows.size(); ++k) {
    for (int c = 0; c < static_cast<int>(reference.header.size()); ++c) {
      if (c == kin_us || c == alloc_us) continue;
      const auto column = static_cast<std::size_t>(c);
      ASSERT_EQ(distributed.rows[k][column], reference.rows[k][column]) << "step " << k << ", column " << reference.header[column];
    }
  }
  std::printf("%zu steps identical\n", reference.rows.size());
}

}  // namespace hov::test
