#include "sim/csv_writer.hpp"

#include <cstdio>
#include <stdexcept>

namespace hov::sim {

namespace {
std::string indexed(const char* prefix, int i) {
  std::string name = prefix;  // not prefix + to_string(): GCC 12's -Wrestrict false positive
  name += std::to_string(i + 1);
  return name;
}
}  // namespace

std::string thrust_column(int i) { return indexed("T", i); }
std::string efficiency_column(int i) { return indexed("eff", i); }

std::vector<std::string> step_columns(int num_thrusters) {
  std::vector<std::string> names{"t",   "x",   "y",   "z",   "psi", "x_d", "y_d", "z_d", "psi_d",
                                 "u",   "v",   "w",   "r",   "u_r", "v_r", "w_r", "r_r", "u_c",
                                 "v_c", "w_c", "r_c", "X",   "Y",   "Z",   "N"};
  for (int i = 0; i < num_thrusters; ++i) names.push_back(thrust_column(i));
  for (int i = 0; i < num_thrusters; ++i) names.push_back(efficiency_column(i));
  for (const char* name : {"current_x", "current_y", "current_z", "estimate_x", "estimate_y", "estimate_z",
                           "position_error", "heading_error", "thrust_inf", "unallocated", "reallocated", "mpc_cost",
                           "kinematics_us", "allocation_us"}) {
    names.push_back(name);
  }
  return names;
}

void step_values(const StepRecord& r, int num_thrusters, std::vector<double>& v) {
  v.clear();
  v.push_back(r.time);
  for (int i = 0; i < 4; ++i) v.push_back(r.pose(i));
  for (int i = 0; i < 4; ++i) v.push_back(r.reference(i));
  for (int i = 0; i < 4; ++i) v.push_back(r.speed_over_ground(i));
  for (int i = 0; i < 4; ++i) v.push_back(r.speed_through_water(i));
  for (int i = 0; i < 4; ++i) v.push_back(r.speed_command(i));
  for (int i = 0; i < 4; ++i) v.push_back(r.wrench(i));
  for (int i = 0; i < num_thrusters; ++i) v.push_back(i < r.thrust.size() ? r.thrust(i) : 0.0);
  for (int i = 0; i < num_thrusters; ++i) v.push_back(i < r.efficiency.size() ? r.efficiency(i) : 1.0);
  for (int i = 0; i < 3; ++i) v.push_back(r.current(i));
  for (int i = 0; i < 3; ++i) v.push_back(r.current_estimate(i));
  v.push_back(r.position_error);
  v.push_back(r.heading_error);
  v.push_back(r.thrust_inf_norm);
  v.push_back(r.unallocated_norm);
  v.push_back(r.reallocated ? 1.0 : 0.0);
  v.push_back(r.mpc_cost);
  v.push_back(r.kinematics_seconds * 1e6);
  v.push_back(r.allocation_seconds * 1e6);
}

CsvWriter::CsvWriter(const std::string& path, int num_thrusters) : out_(path), path_(path), num_thrusters_(num_thrusters) {
  if (!out_) throw std::runtime_error(path + ": cannot open for writing");
  const std::vector<std::string> names = step_columns(num_thrusters);
  for (std::size_t i = 0; i < names.size(); ++i) out_ << (i ? "," : "") << names[i];
  out_ << '\n';
  values_.reserve(names.size());
}

void CsvWriter::write(const StepRecord& r) {
  step_values(r, num_thrusters_, values_);
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.3f", values_[0]);  // the time, to the millisecond
  out_ << buffer;
  for (std::size_t i = 1; i < values_.size(); ++i) {
    std::snprintf(buffer, sizeof buffer, ",%.17g", values_[i]);  // round-trip exact: runs compare to 1e-9
    out_ << buffer;
  }
  out_ << '\n';
}

void CsvWriter::close() {
  out_.close();
  if (!out_) throw std::runtime_error(path_ + ": write failed");
}

}  // namespace hov::sim
