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
#include <vector>

#include "sim/fault_state.hpp"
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
  int total_steps_ = 0;
  int steps_done_ = 0;
  bool diverged_ = false;
  int diverged_step_ = -1;
  StepRecord record_;
};

/// Summary statistics of a solve-time series (seconds in, microseconds out).
struct TimingSummary {
  double mean_us = 0, p50_us = 0, p99_us = 0, max_us = 0;
  static TimingSummary of(std::vector<double> seconds);
};

struct ErrorSummary {
  double rms_position = 0, max_position = 0, rms_heading = 0, max_heading = 0;
  int samples = 0;
};

struct Metrics {
  ErrorSummary whole, before_fault, after_fault;
  std::vector<std::pair<TimeWindow, ErrorSummary>> windows;
  double max_thrust = 0.0;            ///< max over steps of ||T||_inf (commanded)
  double time_thrust_above_one = 0.0; ///< s with ||T||_inf > 1
  int commanded_speed_violations = 0; ///< steps whose commanded speed is outside the limits
  int speed_violations = 0;           ///< steps whose speed through the water is outside the limits
  /// steps whose speed through the water changed by more than the kinematics MPC's increment_max
  /// (per period, on any axis) since the step before
  int speed_change_violations = 0;
  /// max over steps of |nu_r,d(k) - nu_r,d(k-1)| per axis (m/s, rad/s), and the largest of these
  /// changes as a multiple of the axis' increment_max (<= 1 would mean every change obeyed eq. 16)
  BodySpeed max_speed_change = BodySpeed::Zero();
  double max_speed_change_ratio = 0.0;
  int reallocations = 0;
  double max_unallocated = 0.0;
  TimingSummary kinematics_time, allocation_time;
  /// s after the first fault until the position error stays < 0.1 m to the end of the run;
  /// -1 when it is >= 0.1 m at the end (not settled) or there is no fault.
  double settle_time_after_fault = -1;
  bool settled_after_fault = false;
  int kinematics_solver_failures = 0;   ///< steps whose exact QP failed (command held)
  std::uint64_t allocator_fallbacks = 0;  ///< allocations where the LP failed and a fallback was used
  /// With the fault detector (scenario diagnosis.enabled). A thruster is "faulted" when its true
  /// efficiency is below 1 - diagnosis.min_loss, "diagnosed" when the detector reports it below 1.
  bool diagnosis = false;
  /// s from the first fault to the first step a faulted thruster is diagnosed (-1: never, or no fault)
  double diagnosis_delay = -1.0;
  /// at the end, the diagnosed thrusters are exactly the faulted ones
  bool diagnosis_isolated = false;
  /// at the end, max over thrusters of |reported - true efficiency|
  double diagnosis_efficiency_error = 0.0;
  /// After convergence: the max over thrusters and over every step from the first fault +
  /// kDiagnosisConvergenceTime to the end of |diagnosed - true efficiency|, the diagnosed efficiency
  /// being what the detector reports (StepRecord::diagnosed: what the allocator handles); -1 when
  /// the run has no fault or ends before that time.
  static constexpr double kDiagnosisConvergenceTime = 10.0;
  double diagnosis_efficiency_error_converged = -1.0;
  /// times a thruster that was not faulted became diagnosed (false alarms)
  int false_diagnoses = 0;
  /// The adaptive law, per parameter (cascade runs in process; empty otherwise): the fraction of
  /// steps its estimate sat on a projection bound, and its true, nominal (initial) and final value.
  struct Parameter {
    std::string name;
    double fraction_at_bound = 0.0;
    double truth = 0.0, nominal = 0.0, final = 0.0;
  };
  std::vector<Parameter> parameters;
  /// fraction of steps with at least one estimate on its bound
  double fraction_any_at_bound = 0.0;
};

class MetricsAccumulator {
 public:
  explicit MetricsAccumulator(const Scenario& scenario);
  void add(const StepRecord& record);
  Metrics finish() const;

 private:
  struct Sums {
    double sq_pos = 0, max_pos = 0, sq_head = 0, max_head = 0;
    int n = 0;
    void add(double p, double h);
    ErrorSummary summary() const;
  };
  const Scenario& scenario_;
  Sums whole_, before_, after_;
  std::vector<Sums> windows_;
  Metrics metrics_;
  std::vector<double> kinematics_times_, allocation_times_;
  BodySpeed previous_speed_ = BodySpeed::Zero();
  bool have_previous_speed_ = false;
  double last_time_outside_band_ = -1;
  ThrusterVector last_diagnosed_, last_efficiency_;
  std::vector<Metrics::Parameter> parameters_;  // truth and nominal from the scenario
  std::vector<int> steps_at_bound_;
  int steps_any_at_bound_ = 0, parameter_steps_ = 0;
  bool last_sample_outside_band_ = false;
  double dt_;
};

/// The metrics table, as printed by the scenario runner and the distributed stack.
std::string format_metrics(const Scenario& scenario, const Metrics& metrics);

}  // namespace hov::sim
