#include "sim/csv_writer.hpp"

#include <cstdio>
#include <stdexcept>

namespace hov::sim {

CsvWriter::CsvWriter(const std::string& path, int num_thrusters) : out_(path), path_(path), num_thrusters_(num_thrusters) {
  if (!out_) throw std::runtime_error(path + ": cannot open for writing");
  out_ << "t,x,y,z,psi,x_d,y_d,z_d,psi_d,u,v,w,r,u_r,v_r,w_r,r_r,u_c,v_c,w_c,r_c,X,Y,Z,N";
  for (int i = 0; i < num_thrusters; ++i) out_ << ",T" << i + 1;
  for (int i = 0; i < num_thrusters; ++i) out_ << ",eff" << i + 1;
  out_ << ",current_x,current_y,current_z,estimate_x,estimate_y,estimate_z,position_error,heading_error,"
          "thrust_inf,unallocated,reallocated,mpc_cost,kinematics_us,allocation_us\n";
}

void CsvWriter::write(const StepRecord& r) {
  char buffer[64];
  auto put = [&](double v) {
    std::snprintf(buffer, sizeof buffer, ",%.17g", v);  // round-trip exact: runs compare to 1e-9
    out_ << buffer;
  };
  std::snprintf(buffer, sizeof buffer, "%.3f", r.time);
  out_ << buffer;
  for (int i = 0; i < 4; ++i) put(r.pose(i));
  for (int i = 0; i < 4; ++i) put(r.reference(i));
  for (int i = 0; i < 4; ++i) put(r.speed_over_ground(i));
  for (int i = 0; i < 4; ++i) put(r.speed_through_water(i));
  for (int i = 0; i < 4; ++i) put(r.speed_command(i));
  for (int i = 0; i < 4; ++i) put(r.wrench(i));
  for (int i = 0; i < num_thrusters_; ++i) put(i < r.thrust.size() ? r.thrust(i) : 0.0);
  for (int i = 0; i < num_thrusters_; ++i) put(i < r.efficiency.size() ? r.efficiency(i) : 1.0);
  for (int i = 0; i < 3; ++i) put(r.current(i));
  for (int i = 0; i < 3; ++i) put(r.current_estimate(i));
  put(r.position_error);
  put(r.heading_error);
  put(r.thrust_inf_norm);
  put(r.unallocated_norm);
  out_ << (r.reallocated ? ",1" : ",0");
  put(r.mpc_cost);
  put(r.kinematics_seconds * 1e6);
  put(r.allocation_seconds * 1e6);
  out_ << '\n';
}

void CsvWriter::close() {
  out_.close();
  if (!out_) throw std::runtime_error(path_ + ": write failed");
}

}  // namespace hov::sim
