#pragma once
// The whole cascade of the paper (Fig. 1, Fig. 3) composed in one process, in lockstep:
//
//   state k -> observer -> kinematics (reference preview, current estimate) -> dynamics -> allocator
//           -> thruster command k -> vehicle integrates [t_k, t_k + T] -> state k+1
//
// The distributed stack runs exactly these objects in this order, one per process. With
// controller.type nmpc the paper's NMPC baseline takes the place of kinematics, dynamics and
// allocator (state k -> observer -> NMPC (reference preview, current estimate, reported faults) ->
// thruster command k).
#include <bitset>
#include <chrono>
#include <limits>
#include <vector>

#include "sim/fault_state.hpp"
#include "sim/metrics.hpp"
#include "sim/scenario.hpp"

namespace hov::sim {

/// Everything observable about one control step (one CSV row).
struct StepRecord {
  std::uint64_t sequence = 0;
  double time = 0.0;
  Pose pose = Pose::Zero();
  Pose reference = Pose::Zero();
  BodySpeed speed_over_ground = BodySpeed::Zero();
  BodySpeed speed_through_water = BodySpeed::Zero();
  BodySpeed speed_command = BodySpeed::Zero();
  BodySpeed command_rate = BodySpeed::Zero();     ///< v_c' the kinematics controller gave with it
  Wrench wrench = Wrench::Zero();
  ThrusterVector thrust;             ///< commanded, normalised
  ThrusterVector efficiency;         ///< the true fault state applied by the vehicle
  Vec3 current = Vec3::Zero();
  Vec3 current_estimate = Vec3::Zero();
  double position_error = 0.0;       ///< |p - p_d| (m)
  /// Distance from p to the reference's path as a curve in space (m; ref::ReferenceGenerator::
  /// distance_to_path), not to the point of this time; NaN: not recorded (the metrics compute it).
  double path_distance = std::numeric_limits<double>::quiet_NaN();
  double heading_error = 0.0;        ///< wrap(psi - psi_d) (rad)
  double thrust_inf_norm = 0.0;
  double unallocated_norm = 0.0;     ///< |unallocated normalised wrench|_inf
  bool reallocated = false;
  double kinematics_seconds = 0.0;   ///< solve time of the kinematics step
  double allocation_seconds = 0.0;   ///< solve time of the allocation step
  double mpc_cost = 0.0;
  BodySpeed reference_speed = BodySpeed::Zero();  ///< v_d of the first preview point
  int kinematics_iterations = 0;
  BodySpeed sliding = BodySpeed::Zero();          ///< s of the adaptive law
  Vec4 achieved = Vec4::Zero();                   ///< normalised wrench delivered
  Vec4 unallocated = Vec4::Zero();                ///< normalised wrench not delivered
  double pinv_inf_norm = 0.0;
  double delivered_fraction = 1.0;
  const char* allocation_method = "";
  bool kinematics_solver_ok = true;  ///< false: the exact QP failed and the command was held
  std::uint64_t allocator_fallbacks = 0;  ///< allocator solver fallbacks so far (cumulative)
  /// The fault detector's diagnosis the allocator handles at this step, made from the period that
  /// ended in this state (scenario diagnosis.enabled; the stack's AllocationStatus
  /// diagnosed_efficiency): per thruster the efficiency it reports (1 unless diagnosed faulty);
  /// empty without a detector.
  ThrusterVector diagnosed;
  /// The adaptive law's estimate theta_hat after this step, and which entries sit on their
  /// projection bound (empty without the cascade's dynamics controller, e.g. in the stack's records).
  vehicle::ParameterVector parameters;
  std::bitset<vehicle::kInertiaParams + vehicle::kMaxHydroParams> parameters_at_bound;
};

class ClosedLoop {
 public:
  void configure(const Scenario& scenario);
  int total_steps() const { return total_steps_; }
  int steps_done() const { return steps_done_; }
  /// All steps run, or the run diverged (see diverged()).
  bool done() const { return steps_done_ >= total_steps_ || diverged_; }
  /// The vehicle's state became non-finite during step diverged_step() (parameters the range
  /// checks let through but the model cannot integrate): the run ends there, it is an error.
  bool diverged() const { return diverged_; }
  int diverged_step() const { return diverged_step_; }
  /// Runs one control period and returns what happened in it.
  const StepRecord& step();
  const Scenario& scenario() const { return scenario_; }
  const vehicle::VehicleSimulator& vehicle() const { return vehicle_; }
  const kin::KinematicsController& kinematics() const { return kinematics_; }
  const nmpc::NmpcController& nmpc() const { return nmpc_; }
  /// The reference preview and the observer of the last step (for recordings of a run).
  const ref::ReferencePreview& preview() const { return preview_; }
  const obs::CurrentObserver& observer() const { return observer_; }
  /// The fault state the allocator (or the NMPC) handles: the reported faults (silent ones
  /// excluded) and, with a detector, its diagnoses (the lower of the two per thruster).
  const ThrusterVector& handled_efficiency() const { return handled_; }
  /// The reported faults alone (what the allocator is told: its lockstep acknowledgement).
  const ThrusterVector& reported_efficiency() const { return faults_.allocation_weights(); }
  /// The fault detector (configured when the scenario's diagnosis is enabled).
  const fdi::ThrusterDiagnoser& diagnoser() const { return diagnoser_; }

 private:
  /// The controller's part of step(): fills the commands of record_ and returns the thrust.
  const ThrusterVector& step_cascade(const vehicle::VehicleState& state, const Vec3& estimate, double t);
  const ThrusterVector& step_nmpc(const vehicle::VehicleState& state, const Vec3& estimate, double t);

  Scenario scenario_;
  vehicle::VehicleSimulator vehicle_;
  env::OceanCurrent current_;
  ref::ReferenceGenerator reference_;
  ref::ReferencePreview preview_;
  obs::CurrentObserver observer_;
  kin::KinematicsController kinematics_;
  vehicle::HydrodynamicModel nominal_model_;
  dyn::AdaptiveDynamicsController dynamics_;
  alloc::Allocator allocator_;
  nmpc::NmpcController nmpc_;  // configured only for controller.type nmpc
  FaultState faults_;  ///< the schedule's faults, as the vehicle node keeps them
  fdi::ThrusterDiagnoser diagnoser_;  // scenario diagnosis.enabled only
  ThrusterVector diagnosed_, handled_;
  bool handled_changed_ = false;  // diagnosed_ changed in the last step: tell the allocator
  bool last_saturated_ = false;
  std::array<bool, 4> last_saturated_axes_{};  // per axis u v w r (dynamics.anti_windup_per_axis)
  kin::FaultAwareLimits fault_aware_;   // kinematics.fault_aware only
  ref::PathGovernor governor_;          // path_governor only
  ThrusterVector limits_efficiency_;    // what the allocator handled in the last step
  Vec3 last_estimate_ = Vec3::Zero();   // the current estimate of the last step
  int total_steps_ = 0;
  int steps_done_ = 0;
  bool diverged_ = false;
  int diverged_step_ = -1;
  StepRecord record_;
};

}  // namespace hov::sim
