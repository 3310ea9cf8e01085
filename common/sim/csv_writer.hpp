#pragma once
// Time series of a run as CSV: one row per control step (see StepRecord).
#include <fstream>
#include <string>

#include "sim/closed_loop.hpp"

namespace hov::sim {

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
};

}  // namespace hov::sim
