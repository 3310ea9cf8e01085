#pragma once
// Fault-aware speed and increment limits (issue 31, "Fault-aware kinematics"): from the allocator's
// attainable wrench set to what the kinematics MPC may command.
//
// Input: the allocator's axis capacity c_d (alloc::Allocator::axis_capacity: the largest normalised
// wrench c_d e_d deliverable alone with |T_i| <= 1 under the efficiencies it handles; symmetric in
// sign), in SI  F_d = c_d s_d  with s_d the configuration's wrench_scale (N, N m).
// For each axis d (u v w r) and the nominal model (the controllers' own, vehicle/hydrodynamics.hpp):
//   speed limit      v_lim,d = the largest v in [0, v_max,d] with |n_d(+-v e_d)| <= f_v F_d,
//                    n the velocity wrench C_RB(nu) nu - f(nu) (drag; monotone in v on one axis),
//                    found by bisection (kBisections halvings of [0, v_max,d]);
//   increment limit  dv_lim,d = min(dv_max,d, f_a F_d T / M_dd),  M_dd the nominal inertia with added
//                    mass: the command may accelerate at the fraction f_a of what the axis can push.
// f_v (speed_fraction) and f_a (acceleration_fraction) leave the rest of the capacity for the other
// terms (the current, the coupling, feedback). Floors kMinSpeedLimit and kMinIncrementLimit keep the
// QP's box non-empty on an axis that nothing acts on any more (both main thrusters lost: surge).
// With the default fractions and a healthy default geometry the increment limits are the configured
// ones (every axis can push at least 0.1 m/s^2 at f_a = 0.5), and the speed limits are where the
// drag takes 60 % of the axis (surge 1.6, sway 0.94, heave 0.80 m/s, yaw 0.46 rad/s: section 4.2's
// 1.6 / 2 m/s and 1 rad/s are beyond what the thrusters hold); a fault narrows them further. configure() may allocate and throws; update() never
// allocates, never throws.
#include "allocation/allocator.hpp"
#include "allocation/thruster_geometry.hpp"
#include "core/config.hpp"
#include "core/types.hpp"
#include "vehicle/hydrodynamics.hpp"

namespace hov::kin {

inline constexpr double kMinSpeedLimit = 0.01;       ///< m/s, rad/s
inline constexpr double kMinIncrementLimit = 1e-4;   ///< m/s, rad/s per control period
inline constexpr int kBisections = 60;

struct FaultAwareParams {
  bool enabled = false;
  double speed_fraction = 0.6;         ///< f_v in (0, 1]
  double acceleration_fraction = 0.5;  ///< f_a in (0, 1]
  /// Keys enabled, speed_fraction, acceleration_fraction; finish() called.
  static FaultAwareParams from_yaml(const ConfigNode& node);
};

class SpeedEnvelope {
 public:
  /// wrench_scale: s_d of rows X Y Z N (4 entries); speed_max / increment_max: the configured
  /// limits (|v_d| and per control period T). Throws std::invalid_argument on bad input.
  void configure(const FaultAwareParams& params, const vehicle::HydrodynamicModel& nominal, const Vec4& wrench_scale,
                 const Vec4& speed_max, const Vec4& increment_max, double control_period);
  /// The limits for the capacity c (normalised, rows X Y Z N); a non-finite or negative entry counts
  /// as 0. Never allocates.
  void update(const Vec4& axis_capacity);
  const Vec4& speed_limit() const { return speed_limit_; }
  const Vec4& increment_limit() const { return increment_limit_; }

 private:
  double speed_for(int axis, double force) const;

  FaultAwareParams params_;
  const vehicle::HydrodynamicModel* model_ = nullptr;
  Vec4 scale_ = Vec4::Ones(), speed_max_ = Vec4::Zero(), increment_max_ = Vec4::Zero(), inertia_ = Vec4::Ones();
  double dt_ = 0.1;
  Vec4 speed_limit_ = Vec4::Zero(), increment_limit_ = Vec4::Zero();
};

/// The whole path from the efficiencies the allocator handles (hov/allocation_status
/// handled_efficiency, or the closed loop's) to the limits: an allocator of the same geometry gives
/// the axis capacity, the envelope the limits. One object per consumer (the kinematics stage, the
/// path governor), so each reads the allocator's published state, not its process.
class FaultAwareLimits {
 public:
  /// Throws std::invalid_argument when the configuration has not the rows X Y Z N, or on what
  /// SpeedEnvelope::configure rejects.
  void configure(const FaultAwareParams& params, const vehicle::HydrodynamicModel& nominal,
                 const alloc::ThrusterConfiguration& thrusters, const alloc::AllocatorParams& allocator,
                 const Vec4& speed_max, const Vec4& increment_max, double control_period);
  /// Recomputes the limits when the efficiencies differ from the last ones (a vector of the wrong
  /// size is ignored). Returns true when they changed. Never allocates.
  bool update(const ThrusterVector& handled_efficiency);
  const Vec4& capacity() const { return capacity_; }
  const Vec4& speed_limit() const { return envelope_.speed_limit(); }
  const Vec4& increment_limit() const { return envelope_.increment_limit(); }

 private:
  alloc::Allocator allocator_;
  SpeedEnvelope envelope_;
  ThrusterVector efficiency_;
  Vec4 capacity_ = Vec4::Ones();
};

}  // namespace hov::kin
