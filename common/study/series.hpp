#pragma once
// The time series of one run, by column name, as the report draws it: the columns of the
// hov_scenario / hov_monitor CSV (sim::CsvWriter: t, x, y, z, psi, x_d .. psi_d, u .. r (over
// ground), u_r .. r_r (through the water), u_c .. r_c (commanded), X Y Z N, T1.., eff1..,
// current_x.., estimate_x.., position_error, heading_error, ...). A recording (MCAP) is turned
// into the same columns by tools/report. No DDS in here.
#include <filesystem>
#include <string>
#include <vector>

namespace hov::study {

struct Series {
  std::string label;
  std::filesystem::path source;
  std::vector<std::string> names;
  std::vector<std::vector<double>> columns;  ///< columns[i] belongs to names[i]; all one length
  /// The file ended inside a row or record (a killed writer): what precedes is kept.
  bool truncated = false;
  std::size_t size() const { return columns.empty() ? 0 : columns.front().size(); }
  /// The column `name`, or nullptr.
  const std::vector<double>* column(const std::string& name) const;
  /// Adds an empty column (rows are appended with append_row).
  void add_column(const std::string& name);
  /// Appends one value per column, in the order of `names`.
  void append_row(const std::vector<double>& row);
};

/// Reads a CSV written by sim::CsvWriter. A last line with fewer fields than the header and no
/// newline (a writer killed mid-line) is dropped and marks the series truncated; any other bad
/// field is a std::runtime_error naming the file, the line and the column.
Series read_csv_series(const std::filesystem::path& path, const std::string& label);

}  // namespace hov::study
