#pragma once
// The simulated vehicle: the true 4-DOF dynamics (hydrodynamics.hpp), the true thruster fault
// state, and the ocean current entering through the speed through the water.
//
//   eta'  = J(psi) nu_r + [c; 0]                        (eq. 1, 3, 27: ground speed = nu_r + current)
//   nu_r' = M^-1 (tau - C_RB(nu_r) nu_r + f(nu_r))      (eq. 22, 26)
//   tau   = B diag(w_true) sat(T)                        (eq. 33 in SI: B = effectiveness per unit thrust)
//
// integrated with classical RK4 over `substeps` equal substeps of each control period (the current
// and the thrust are held over the period).
#include "allocation/thruster_geometry.hpp"
#include "core/random.hpp"
#include "core/types.hpp"
#include "vehicle/hydrodynamics.hpp"

namespace hov::vehicle {

struct VehicleState {
  double time = 0.0;              ///< s
  Pose pose = Pose::Zero();       ///< [x y z psi], inertial NED (m, rad)
  BodySpeed speed_through_water = BodySpeed::Zero();  ///< nu_r (m/s, rad/s)
  BodySpeed speed_over_ground = BodySpeed::Zero();    ///< nu = nu_r + current in body frame
};

struct SimulatorParams {
  int substeps = 10;            ///< RK4 substeps per control period
  double thrust_limit = 1.0;    ///< |T_i| the thrusters can physically give; 0 = unlimited (idealised baseline)
  double thrust_disturbance = 0.0;  ///< relative random disturbance of each thruster's force (paper 4.4: 0.05..0.2)
  std::uint64_t seed = 1;
  static SimulatorParams from_yaml(const ConfigNode& node);
};

class VehicleSimulator {
 public:
  void configure(const VehicleParams& vehicle, const alloc::EffectivenessMatrix& effectiveness_si,
                 const SimulatorParams& params);
  void reset(const Pose& pose, const BodySpeed& speed_through_water, const Vec3& current, double time = 0.0);
  /// The true fault state: efficiency per thruster in [0, 1] (values are clamped).
  void set_efficiency(const ThrusterVector& efficiency);
  const ThrusterVector& efficiency() const { return efficiency_; }

  /// Applies the thrust command (non-finite entries are treated as 0) for dt seconds. dt is the
  /// control period and is the same on every call: the time is kept as start + k dt, not as a sum,
  /// so t = 100 s is exactly 100.0 at step 1000 (a sum of 0.1 s is 99.9999999999986).
  const VehicleState& step(const ThrusterVector& thrust_command, const Vec3& current_inertial, double dt);

  const VehicleState& state() const { return state_; }
  const Wrench& applied_wrench() const { return applied_wrench_; }
  const ThrusterVector& applied_thrust() const { return applied_thrust_; }
  const HydrodynamicModel& model() const { return model_; }
  int num_thrusters() const { return static_cast<int>(effectiveness_.cols()); }

 private:
  HydrodynamicModel model_;
  alloc::EffectivenessMatrix effectiveness_;
  SimulatorParams params_;
  ThrusterVector efficiency_;
  ThrusterVector applied_thrust_;
  Wrench applied_wrench_ = Wrench::Zero();
  VehicleState state_;
  double start_time_ = 0.0;
  std::uint64_t steps_ = 0;
  Random random_;
};

}  // namespace hov::vehicle
