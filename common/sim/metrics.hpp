#pragma once
// The metrics of a closed-loop run (the scenario runner's table, the study's named metrics):
// MetricsAccumulator takes the StepRecord of every step (sim/closed_loop.hpp) and finish() gives
// the Metrics; format_metrics prints them.
//
// Fault events: every entry of Scenario::faults (the file's, stably sorted by time; 1-based in the
// table and the study's keys events.N.*) gets figures of its own, measured from its own time: the
// settle time, the detector's delay for the thrusters that event faulted, and the distance to the
// path from 30 s after it. A thruster is "faulted by an event" when the event changes its
// efficiency to below 1 - diagnosis.min_loss. With the detector (diagnosis.enabled), for the
// members of a collinear group of thrusters (fdi/thruster_diagnosis.hpp, "Collinear groups": e.g.
// the default geometry's vertical pair, whose separate efficiencies the 4-DOF motion cannot tell)
// the efficiency compared, here and in the detector's figures, is the group's net efficiency: the
// mean of the members' efficiencies weighted by their columns' norms (what the group delivers when
// told alike), which is what the detector reports for them.
#include <string>
#include <utility>
#include <vector>

#include "reference/reference.hpp"
#include "sim/scenario.hpp"

namespace hov::sim {

struct StepRecord;  // sim/closed_loop.hpp

/// Summary statistics of a solve-time series (seconds in, microseconds out).
struct TimingSummary {
  double mean_us = 0, p50_us = 0, p99_us = 0, max_us = 0;
  static TimingSummary of(std::vector<double> seconds);
};

struct ErrorSummary {
  double rms_position = 0, max_position = 0, rms_heading = 0, max_heading = 0;
  int samples = 0;
};

/// The figures of one fault event (Scenario::faults[i]), each measured from the event's own time.
struct EventMetrics {
  double time = 0.0;     ///< s
  bool reported = true;  ///< told to the allocator (false: silent)
  /// 0-based thrusters this event faulted: its efficiency changed by the event to below
  /// 1 - diagnosis.min_loss (a collinear group's members: the group's net efficiency; header).
  std::vector<int> faulted;
  /// s from the event until the position error is below Metrics::kSettleBand and stays below it for
  /// Metrics::kSettleHoldTime, or until the next event or the end of the run if that comes first;
  /// -1: not below the band so by the next event or the end.
  double settle_time = -1.0;
  /// With the detector, for an event that faulted thrusters: s from the event to the first step
  /// whose handled diagnosis has every one of `faulted` diagnosed (reported below 1) while still
  /// faulted, and to the first step with one of them so; -1: never.
  double diagnosis_delay = -1.0;
  double first_diagnosis_delay = -1.0;
  /// max distance to the path (m) over the steps from the event + kPathDistanceSettleTime to the end
  /// of the run; -1 when the run ends before.
  double max_path_distance_after = -1.0;
};

struct Metrics {
  /// The band and the hold of the settle times (EventMetrics::settle_time).
  static constexpr double kSettleBand = 0.1;      ///< m
  static constexpr double kSettleHoldTime = 5.0;  ///< s
  /// The max distance to the path is taken from this long after each event (the goal "with both
  /// main thrusters lost, the distance to the path stays below 0.5 m from 30 s after the loss").
  static constexpr double kPathDistanceSettleTime = 30.0;  ///< s

  ErrorSummary whole, before_fault, after_fault;
  std::vector<std::pair<TimeWindow, ErrorSummary>> windows;
  /// The distance from the vehicle to the reference's path as a curve in space (StepRecord::
  /// path_distance), RMS and max over the run (m).
  double rms_path_distance = 0.0, max_path_distance = 0.0;
  double max_thrust = 0.0;            ///< max over steps of ||T||_inf (commanded)
  double time_thrust_above_one = 0.0; ///< s with ||T||_inf > 1
  int commanded_speed_violations = 0; ///< steps whose commanded speed is outside the limits
  int speed_violations = 0;           ///< steps whose speed through the water is outside the limits
  /// steps whose speed through the water (the vehicle's, not the command's) changed by more than the
  /// kinematics MPC's increment_max (per period, on any axis) since the step before
  int vehicle_speed_change_violations = 0;
  /// steps whose commanded speed changed by more than increment_max (per period, on any axis) since
  /// the step before (the first step: since the initial speed, where the MPC starts); the MPC's
  /// constraint (eq. 16), so 0 for the cascade; with the NMPC the "command" is the vehicle's speed
  int command_speed_change_violations = 0;
  /// max over steps of |nu_r(k) - nu_r(k-1)| per axis (m/s, rad/s: the vehicle's speed through the
  /// water), and the largest of these changes as a multiple of the axis' increment_max (<= 1 would
  /// mean every change of the vehicle's speed obeyed eq. 16)
  BodySpeed max_speed_change = BodySpeed::Zero();
  double max_speed_change_ratio = 0.0;
  /// Steps the allocator re-allocated (StepRecord::reallocated) and delivered the whole demand
  /// (|unallocated|_inf <= alloc::kSaturationTolerance), and steps whose demand was beyond the
  /// thrusters' capacity (|unallocated|_inf > kSaturationTolerance: not delivered, whatever the
  /// method did).
  int reallocations_within_limits = 0;
  int demands_beyond_capacity = 0;
  double max_unallocated = 0.0;
  TimingSummary kinematics_time, allocation_time;
  /// The whole-run figure: s from the first fault to the end of the last step whose position error
  /// is >= kSettleBand (0: none); -1 when the last step's is (or there is no fault). Not the fault's
  /// settle time: later transients (the polygon's heading steps) set it; see events.
  double last_above_band_after_fault = -1.0;
  /// Per fault event, in Scenario::faults' order.
  std::vector<EventMetrics> events;
  int kinematics_solver_failures = 0;   ///< steps whose exact QP failed (command held)
  std::uint64_t allocator_fallbacks = 0;  ///< allocations where the LP failed and a fallback was used
  /// With the fault detector (scenario diagnosis.enabled). A thruster is "faulted" when its true
  /// efficiency (a collinear group's member: the group's net efficiency; header) is below
  /// 1 - diagnosis.min_loss, "diagnosed" when the detector reports it below 1. The delays are per
  /// event (EventMetrics).
  bool diagnosis = false;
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
  /// A record whose path_distance is NaN (one made from the stack's topics) has it computed here
  /// from its pose and the scenario's reference.
  void add(const StepRecord& record);
  Metrics finish() const;

 private:
  struct Sums {
    double sq_pos = 0, max_pos = 0, sq_head = 0, max_head = 0;
    int n = 0;
    void add(double p, double h);
    ErrorSummary summary() const;
  };
  /// Per event: where its settle time and detector delay stand.
  struct EventState {
    double below_since = -1.0;  ///< first step of the current run of steps below the band
    bool closed = false;        ///< settle time decided (or the next event came)
  };
  /// `efficiency` with each collinear group's members replaced by the group's net efficiency.
  void net_efficiency(ThrusterVector& efficiency) const;
  void add_event_steps(const StepRecord& record, double path_distance);

  const Scenario& scenario_;
  Sums whole_, before_, after_;
  std::vector<Sums> windows_;
  Metrics metrics_;
  std::vector<double> kinematics_times_, allocation_times_;
  BodySpeed previous_speed_ = BodySpeed::Zero();
  bool have_previous_speed_ = false;
  BodySpeed previous_command_ = BodySpeed::Zero();
  double last_time_outside_band_ = -1;
  ThrusterVector last_diagnosed_, last_efficiency_, net_;
  std::vector<std::vector<int>> groups_;  // collinear groups of thrusters (fdi::collinear_groups)
  std::vector<EventState> event_states_;
  ref::ReferenceGenerator path_;          // for records without path_distance
  double sq_path_ = 0.0;
  int path_samples_ = 0;
  std::vector<Metrics::Parameter> parameters_;  // truth and nominal from the scenario
  std::vector<int> steps_at_bound_;
  int steps_any_at_bound_ = 0, parameter_steps_ = 0;
  bool last_sample_outside_band_ = false;
  double dt_;
};

/// The metrics table, as printed by the scenario runner and the distributed stack.
std::string format_metrics(const Scenario& scenario, const Metrics& metrics);

}  // namespace hov::sim
