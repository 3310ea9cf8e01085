#pragma once
// The metrics of a closed-loop run (the scenario runner's table, the study's named metrics):
// MetricsAccumulator takes the StepRecord of every step (sim/closed_loop.hpp) and finish() gives
// the Metrics; format_metrics prints them.
#include <string>
#include <utility>
#include <vector>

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
