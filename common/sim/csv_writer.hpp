#pragma once
// Time series of a run as CSV: one row per control step (see StepRecord).
#include <fstream>
#include <string>
#include <vector>

#include "sim/closed_loop.hpp"

namespace hov::sim {

/// The column names of thruster i (0-based): "T<i+1>" (commanded normalised thrust) and
/// "eff<i+1>" (true efficiency).
std::string thrust_column(int i);
std::string efficiency_column(int i);
/// The columns of a run's time series, in order, for `num_thrusters` thrusters (the CSV header;
/// hov_report reads them by these names).
std::vector<std::string> step_columns(int num_thrusters);
/// The values of one record in the order of step_columns() (reallocated as 0 or 1).
void step_values(const StepRecord& record, int num_thrusters, std::vector<double>& values);

class CsvWriter {
 public:
  /// Opens (truncates) `path`; throws std::runtime_error naming the file if it cannot.
  CsvWriter(const std::string& path, int num_thrusters);
  void write(const StepRecord& record);
  void close();

 private:
  std::ofstream out_;
  std::string path_;
  int num_thrusters_;
  std::vector<double> values_;
};

}  // namespace hov::sim
