#include "study/series.hpp"

#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "core/config.hpp"

namespace hov::study {

const std::vector<double>* Series::column(const std::string& name) const {
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return &columns[i];
  }
  return nullptr;
}

void Series::add_column(const std::string& name) {
  names.push_back(name);
  columns.emplace_back();
}

void Series::append_row(const std::vector<double>& row) {
  for (std::size_t i = 0; i < columns.size() && i < row.size(); ++i) columns[i].push_back(row[i]);
}

namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> fields;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    fields.push_back(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) return fields;
    start = comma + 1;
  }
}

}  // namespace

Series read_csv_series(const std::filesystem::path& path, const std::string& label) {
  if (const char* why = why_not_a_regular_file(path)) throw std::runtime_error(path.string() + ": " + why);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": cannot open file");
  std::ostringstream text;
  text << in.rdbuf();
  const std::string all = text.str();
  Series series;
  series.label = label;
  series.source = path;
  std::size_t start = 0;
  int line_number = 0;
  while (start < all.size()) {
    std::size_t end = all.find('\n', start);
    const bool complete = end != std::string::npos;
    if (!complete) end = all.size();
    std::string line = all.substr(start, end - start);
    start = end + 1;
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const std::vector<std::string> fields = split(line);
    if (series.names.empty()) {
      for (const std::string& name : fields) {
        if (name.empty()) throw std::runtime_error(path.string() + ": line 1: an empty column name");
        series.add_column(name);
      }
      if (!series.column("t")) throw std::runtime_error(path.string() + ": line 1: no column 't': not a run's time series");
      continue;
    }
    if (fields.size() != series.names.size()) {
      if (!complete && fields.size() < series.names.size()) {
        series.truncated = true;
        break;
      }
      throw std::runtime_error(path.string() + ": line " + std::to_string(line_number) + ": " +
                               std::to_string(fields.size()) + " fields, the header has " +
                               std::to_string(series.names.size()));
    }
    std::vector<double> row(fields.size());
    for (std::size_t i = 0; i < fields.size(); ++i) {
      errno = 0;
      char* parsed_end = nullptr;
      row[i] = std::strtod(fields[i].c_str(), &parsed_end);
      if (fields[i].empty() || parsed_end != fields[i].c_str() + fields[i].size() || errno == ERANGE) {
        if (!complete) {  // a number cut in the middle
          series.truncated = true;
          return series;
        }
        throw std::runtime_error(path.string() + ": line " + std::to_string(line_number) + ", column " +
                                 series.names[i] + ": not a number: '" + printable(fields[i]) + "'");
      }
    }
    series.append_row(row);
    if (!complete) series.truncated = true;  // a whole row but no newline: the writer stopped right there
  }
  if (series.names.empty()) throw std::runtime_error(path.string() + ": empty: no header line");
  return series;
}

}  // namespace hov::study
