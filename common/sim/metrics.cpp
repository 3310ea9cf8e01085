#include "sim/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "allocation/allocator.hpp"
#include "core/latency_stats.hpp"
#include "fdi/thruster_diagnosis.hpp"
#include "sim/closed_loop.hpp"

namespace hov::sim {

TimingSummary TimingSummary::of(std::vector<double> seconds) {
  TimingSummary s;
  if (seconds.empty()) return s;
  std::sort(seconds.begin(), seconds.end());
  double sum = 0;
  for (double v : seconds) sum += v;
  s.mean_us = sum / seconds.size() * 1e6;
  s.p50_us = nearest_rank(seconds, 50.0) * 1e6;  // the latency tool's percentiles (core/latency_stats.hpp)
  s.p99_us = nearest_rank(seconds, 99.0) * 1e6;
  s.max_us = seconds.back() * 1e6;
  return s;
}

void MetricsAccumulator::Sums::add(double p, double h) {
  sq_pos += p * p;
  max_pos = std::max(max_pos, p);
  sq_head += h * h;
  max_head = std::max(max_head, std::abs(h));
  ++n;
}

ErrorSummary MetricsAccumulator::Sums::summary() const {
  ErrorSummary e;
  e.samples = n;
  if (n == 0) return e;
  e.rms_position = std::sqrt(sq_pos / n);
  e.max_position = max_pos;
  e.rms_heading = std::sqrt(sq_head / n);
  e.max_heading = max_head;
  return e;
}

MetricsAccumulator::MetricsAccumulator(const Scenario& scenario)
    : scenario_(scenario), windows_(scenario.settle_windows.size()), dt_(scenario.control_period) {
  path_.configure(scenario.reference);
  previous_command_ = scenario.initial_speed_through_water;
  const int n = scenario.thrusters.size();
  // With the detector, a collinear group's members are judged by the group's net efficiency (header).
  if (n > 0 && scenario.diagnosis_enabled) groups_ = fdi::collinear_groups(scenario.thrusters.effectiveness);
  net_ = ThrusterVector::Ones(n);
  // The thrusters each event faults: its efficiency changed by it to below 1 - min_loss (net, header).
  const double faulted_below = 1.0 - scenario.diagnosis.min_loss;
  ThrusterVector before = ThrusterVector::Ones(n), after(n);
  for (const FaultEvent& event : scenario.faults) {
    EventMetrics e;
    e.time = event.time;
    e.reported = event.reported;
    for (int i = 0; i < n && static_cast<std::size_t>(i) < event.efficiency.size(); ++i) {
      after(i) = event.efficiency[static_cast<std::size_t>(i)];
    }
    net_efficiency(after);
    for (int i = 0; i < n; ++i) {
      if (after(i) < faulted_below && after(i) != before(i)) e.faulted.push_back(i);
    }
    before = after;
    metrics_.events.push_back(e);
  }
  event_states_.resize(metrics_.events.size());
  if (scenario.controller != ControllerType::kCascade) return;
  vehicle::HydrodynamicModel truth, nominal;
  truth.configure(scenario.vehicle);
  nominal.configure(scenario.nominal_vehicle());
  for (int i = 0; i < truth.num_parameters(); ++i) {
    parameters_.push_back({truth.parameter_name(i), 0.0, truth.parameters()(i), nominal.parameters()(i), nominal.parameters()(i)});
  }
  steps_at_bound_.assign(parameters_.size(), 0);
}

void MetricsAccumulator::net_efficiency(ThrusterVector& efficiency) const {
  const alloc::EffectivenessMatrix& b = scenario_.thrusters.effectiveness;
  for (const std::vector<int>& group : groups_) {
    double weighted = 0.0, weights = 0.0;
    for (int i : group) {
      if (i >= efficiency.size()) return;
      const double w = b.col(i).norm();
      weighted += w * efficiency(i);
      weights += w;
    }
    if (!(weights > 0.0)) continue;
    for (int i : group) efficiency(i) = weighted / weights;
  }
}

void MetricsAccumulator::add_event_steps(const StepRecord& r, double path_distance) {
  const double p = r.position_error;
  const double faulted_below = 1.0 - scenario_.diagnosis.min_loss;
  const bool with_diagnosis = scenario_.diagnosis_enabled && r.diagnosed.size() == r.efficiency.size();
  for (std::size_t j = 0; j < metrics_.events.size(); ++j) {
    EventMetrics& e = metrics_.events[j];
    if (r.time < e.time - 1e-9) break;  // sorted by time: this and the later ones have not come
    // Settle: below the band for the hold time, or until the next event (then decided there).
    EventState& s = event_states_[j];
    const bool next_came = j + 1 < metrics_.events.size() && r.time >= metrics_.events[j + 1].time - 1e-9;
    if (!s.closed && next_came) {
      if (s.below_since >= 0.0) e.settle_time = s.below_since - e.time;
      s.closed = true;
    }
    if (!s.closed) {
      if (p < Metrics::kSettleBand) {
        if (s.below_since < 0.0) s.below_since = r.time;
        if (r.time + dt_ - s.below_since >= Metrics::kSettleHoldTime - 1e-9) {
          e.settle_time = s.below_since - e.time;
          s.closed = true;
        }
      } else {
        s.below_since = -1.0;
      }
    }
    // The detector: this event's faulted thrusters diagnosed (while still faulted).
    if (with_diagnosis && !e.faulted.empty() && e.diagnosis_delay < 0.0) {
      std::size_t diagnosed = 0;
      for (int i : e.faulted) {
        if (i < r.diagnosed.size() && r.diagnosed(i) < 1.0 && net_(i) < faulted_below) ++diagnosed;
      }
      if (diagnosed > 0 && e.first_diagnosis_delay < 0.0) e.first_diagnosis_delay = r.time - e.time;
      if (diagnosed == e.faulted.size()) e.diagnosis_delay = r.time - e.time;
    }
    if (r.time >= e.time + Metrics::kPathDistanceSettleTime - 1e-9 && std::isfinite(path_distance)) {
      e.max_path_distance_after = std::max(e.max_path_distance_after, path_distance);
    }
  }
}

void MetricsAccumulator::add(const StepRecord& r) {
  const double p = r.position_error, h = r.heading_error;
  whole_.add(p, h);
  const double fault_time = scenario_.first_fault_time();
  if (fault_time < 0 || r.time < fault_time - 1e-9) {
    before_.add(p, h);
  } else {
    after_.add(p, h);
    last_sample_outside_band_ = p >= Metrics::kSettleBand;
    if (last_sample_outside_band_) last_time_outside_band_ = r.time;
  }
  for (std::size_t i = 0; i < windows_.size(); ++i) {
    const TimeWindow& w = scenario_.settle_windows[i];
    if (r.time >= w.start - 1e-9 && r.time < w.end - 1e-9) windows_[i].add(p, h);
  }
  const double path_distance = std::isnan(r.path_distance) ? path_.distance_to_path(r.pose.head<3>()) : r.path_distance;
  if (std::isfinite(path_distance)) {
    sq_path_ += path_distance * path_distance;
    metrics_.max_path_distance = std::max(metrics_.max_path_distance, path_distance);
    ++path_samples_;
  }
  if (r.efficiency.size() == net_.size()) {
    net_ = r.efficiency;
    net_efficiency(net_);
  }
  add_event_steps(r, path_distance);
  metrics_.max_thrust = std::max(metrics_.max_thrust, r.thrust_inf_norm);
  if (r.thrust_inf_norm > 1.0 + 1e-9) metrics_.time_thrust_above_one += dt_;
  const auto& k = scenario_.kinematics;
  bool command_outside = false, speed_outside = false, command_change_outside = false;
  for (int d = 0; d < 4; ++d) {
    const double tol = 1e-9;
    if (r.speed_command(d) < k.speed_min(d) - tol || r.speed_command(d) > k.speed_max(d) + tol) command_outside = true;
    if (r.speed_through_water(d) < k.speed_min(d) - tol || r.speed_through_water(d) > k.speed_max(d) + tol) {
      speed_outside = true;
    }
    if (std::abs(r.speed_command(d) - previous_command_(d)) > k.increment_max(d) + tol) command_change_outside = true;
  }
  metrics_.commanded_speed_violations += command_outside ? 1 : 0;
  metrics_.speed_violations += speed_outside ? 1 : 0;
  metrics_.command_speed_change_violations += command_change_outside ? 1 : 0;
  previous_command_ = r.speed_command;
  // The vehicle's speed change over the period against the kinematics MPC's increment limits
  // (eq. 16): what the NMPC baseline, which has no such constraint, does with its freedom.
  if (have_previous_speed_) {
    bool change_outside = false;
    for (int d = 0; d < 4; ++d) {
      const double change = std::abs(r.speed_through_water(d) - previous_speed_(d));
      if (change > k.increment_max(d) + 1e-9) change_outside = true;
      metrics_.max_speed_change(d) = std::max(metrics_.max_speed_change(d), change);
      if (k.increment_max(d) > 0.0) {
        metrics_.max_speed_change_ratio = std::max(metrics_.max_speed_change_ratio, change / k.increment_max(d));
      }
    }
    metrics_.vehicle_speed_change_violations += change_outside ? 1 : 0;
  }
  previous_speed_ = r.speed_through_water;
  have_previous_speed_ = true;
  if (!parameters_.empty() && static_cast<std::size_t>(r.parameters.size()) == parameters_.size()) {
    for (std::size_t i = 0; i < parameters_.size(); ++i) {
      parameters_[i].final = r.parameters(static_cast<int>(i));
      steps_at_bound_[i] += r.parameters_at_bound[i] ? 1 : 0;
    }
    steps_any_at_bound_ += r.parameters_at_bound.any() ? 1 : 0;
    ++parameter_steps_;
  }
  const bool beyond_capacity = r.unallocated_norm > alloc::kSaturationTolerance;
  metrics_.reallocations_within_limits += r.reallocated && !beyond_capacity ? 1 : 0;
  metrics_.demands_beyond_capacity += beyond_capacity ? 1 : 0;
  metrics_.max_unallocated = std::max(metrics_.max_unallocated, r.unallocated_norm);
  metrics_.kinematics_solver_failures += r.kinematics_solver_ok ? 0 : 1;
  metrics_.allocator_fallbacks = r.allocator_fallbacks;
  kinematics_times_.push_back(r.kinematics_seconds);
  allocation_times_.push_back(r.allocation_seconds);
  if (scenario_.diagnosis_enabled && r.diagnosed.size() == r.efficiency.size()) {
    metrics_.diagnosis = true;
    const double faulted_below = 1.0 - scenario_.diagnosis.min_loss;
    for (int i = 0; i < r.diagnosed.size(); ++i) {
      const bool diagnosed = r.diagnosed(i) < 1.0;
      const bool was_diagnosed = last_diagnosed_.size() == r.diagnosed.size() && last_diagnosed_(i) < 1.0;
      const bool faulted = net_(i) < faulted_below;
      if (diagnosed && !was_diagnosed && !faulted) ++metrics_.false_diagnoses;
    }
    if (fault_time >= 0.0 && r.time >= fault_time + Metrics::kDiagnosisConvergenceTime - 1e-9) {
      const double error = (r.diagnosed - net_).cwiseAbs().maxCoeff();
      metrics_.diagnosis_efficiency_error_converged = std::max(metrics_.diagnosis_efficiency_error_converged, error);
    }
    last_diagnosed_ = r.diagnosed;
    last_efficiency_ = net_;
  }
}

Metrics MetricsAccumulator::finish() const {
  Metrics m = metrics_;
  m.whole = whole_.summary();
  m.before_fault = before_.summary();
  m.after_fault = after_.summary();
  for (std::size_t i = 0; i < windows_.size(); ++i) m.windows.emplace_back(scenario_.settle_windows[i], windows_[i].summary());
  if (path_samples_ > 0) m.rms_path_distance = std::sqrt(sq_path_ / path_samples_);
  if (parameter_steps_ > 0) {
    m.parameters = parameters_;
    for (std::size_t i = 0; i < parameters_.size(); ++i) {
      m.parameters[i].fraction_at_bound = static_cast<double>(steps_at_bound_[i]) / parameter_steps_;
    }
    m.fraction_any_at_bound = static_cast<double>(steps_any_at_bound_) / parameter_steps_;
  }
  m.kinematics_time = TimingSummary::of(kinematics_times_);
  m.allocation_time = TimingSummary::of(allocation_times_);
  if (m.diagnosis && last_diagnosed_.size() == last_efficiency_.size()) {
    m.diagnosis_isolated = true;
    m.diagnosis_efficiency_error = 0.0;
    for (int i = 0; i < last_diagnosed_.size(); ++i) {
      const bool faulted = last_efficiency_(i) < 1.0 - scenario_.diagnosis.min_loss;
      if ((last_diagnosed_(i) < 1.0) != faulted) m.diagnosis_isolated = false;
      m.diagnosis_efficiency_error = std::max(m.diagnosis_efficiency_error, std::abs(last_diagnosed_(i) - last_efficiency_(i)));
    }
  }
  // An event still below the band at the end of the run has settled (to the end of the run).
  for (std::size_t j = 0; j < m.events.size(); ++j) {
    const EventState& s = event_states_[j];
    if (!s.closed && s.below_since >= 0.0) m.events[j].settle_time = s.below_since - m.events[j].time;
  }
  const double fault_time = scenario_.first_fault_time();
  if (fault_time >= 0 && after_.n > 0 && !last_sample_outside_band_) {
    m.last_above_band_after_fault = last_time_outside_band_ < 0 ? 0.0 : last_time_outside_band_ + dt_ - fault_time;
  }
  return m;
}

std::string format_metrics(const Scenario& scenario, const Metrics& m) {
  std::ostringstream out;
  char line[256];
  out << "scenario: " << scenario.name << "\n";
  if (!scenario.description.empty()) out << "  " << scenario.description << "\n";
  if (scenario.controller == ControllerType::kNmpc) {
    out << "  NMPC (Np " << scenario.nmpc.prediction_horizon << ", " << scenario.nmpc.sqp_iterations
        << " SQP iteration(s) a step), seed " << scenario.seed << "\n\n";
  } else {
    out << "  kinematics " << kin::to_string(scenario.kinematics.type);
    if (scenario.kinematics.prediction_step > 0.0) {
      out << " (" << scenario.kinematics.prediction_horizon << " x " << scenario.kinematics.prediction_step << " s)";
    }
    const Vec4& bandwidth = scenario.dynamics.bandwidth;
    if (bandwidth.cwiseAbs().maxCoeff() > 0.0) {
      out << ", dynamics bandwidth [" << bandwidth(0) << " " << bandwidth(1) << " " << bandwidth(2) << " " << bandwidth(3)
          << "] rad/s, damping " << scenario.dynamics.damping;
    } else {
      out << ", dynamics kd " << scenario.dynamics.kd;
    }
    out << ", allocator " << alloc::to_string(scenario.allocator.method);
    if (scenario.allocator.beyond_capacity == alloc::BeyondCapacity::kLeastError) out << " (least error beyond capacity)";
    out << ", seed " << scenario.seed << "\n\n";
  }
  std::snprintf(line, sizeof line, "%-22s %12s %12s %14s %14s\n", "tracking error", "RMS pos (m)", "max pos (m)",
                "RMS head (rad)", "max head (rad)");
  out << line;
  auto row = [&](const char* name, const ErrorSummary& e) {
    if (e.samples == 0) {
      std::snprintf(line, sizeof line, "%-22s %12s %12s %14s %14s\n", name, "-", "-", "-", "-");
    } else {
      std::snprintf(line, sizeof line, "%-22s %12.4f %12.4f %14.4f %14.4f\n", name, e.rms_position, e.max_position,
                    e.rms_heading, e.max_heading);
    }
    out << line;
  };
  row("whole run", m.whole);
  row("before fault", m.before_fault);
  row("after fault", m.after_fault);
  for (const auto& [w, e] : m.windows) {
    char name[64];
    std::snprintf(name, sizeof name, "window %.0f-%.0f s", w.start, w.end);
    row(name, e);
  }
  out << "\n";
  auto field = [&](const char* name, const char* format, auto value) {
    char text[64];
    std::snprintf(text, sizeof text, format, value);
    std::snprintf(line, sizeof line, "%-34s %10s\n", name, text);
    out << line;
  };
  field("RMS distance to the path (m)", "%.4f", m.rms_path_distance);
  field("max distance to the path (m)", "%.4f", m.max_path_distance);
  field("max |T| (normalised thrust)", "%.4f", m.max_thrust);
  field("time with |T| > 1 (s)", "%.1f", m.time_thrust_above_one);
  field("commanded speed-limit violations", "%d", m.commanded_speed_violations);
  field("speed-limit violations (vehicle)", "%d", m.speed_violations);
  field("command speed changes > increment", "%d", m.command_speed_change_violations);
  field("vehicle speed changes > increment", "%d", m.vehicle_speed_change_violations);
  field("max vehicle speed change / limit", "%.2f", m.max_speed_change_ratio);
  field("re-allocations within the limits", "%d", m.reallocations_within_limits);
  field("steps with demand beyond capacity", "%d", m.demands_beyond_capacity);
  field("max unallocated |tau_bar|", "%.4f", m.max_unallocated);
  if (scenario.first_fault_time() >= 0) {
    if (m.last_above_band_after_fault >= 0.0) {
      field("last >= 0.1 m after 1st fault (s)", "%.1f", m.last_above_band_after_fault);
    } else {
      field("last >= 0.1 m after 1st fault (s)", "%s", "at end");
    }
  }
  for (std::size_t j = 0; j < m.events.size(); ++j) {
    const EventMetrics& e = m.events[j];
    char thrusters[128] = " none";  // (not std::string + to_string(): GCC 12's -Wrestrict false positive)
    std::size_t used = 0;
    for (int i : e.faulted) {
      if (used + 8 >= sizeof thrusters) break;
      used += static_cast<std::size_t>(std::snprintf(thrusters + used, sizeof thrusters - used, " %d", i + 1));
    }
    std::snprintf(line, sizeof line, "fault event %zu at %.1f s (%s; faulted:%s)\n", j + 1, e.time,
                  e.reported ? "told" : "silent", thrusters);
    out << line;
    if (e.settle_time >= 0.0) {
      field("  settled < 0.1 m (5 s held) (s)", "%.1f", e.settle_time);
    } else {
      field("  settled < 0.1 m (5 s held) (s)", "%s", "never");
    }
    if (m.diagnosis && !e.faulted.empty()) {
      if (e.diagnosis_delay >= 0.0) {
        field("  its thrusters diagnosed in (s)", "%.1f", e.diagnosis_delay);
      } else {
        field("  its thrusters diagnosed in (s)", "%s", "never");
      }
      if (e.faulted.size() > 1 && e.first_diagnosis_delay >= 0.0) {
        field("  first of them diagnosed in (s)", "%.1f", e.first_diagnosis_delay);
      }
    }
    if (e.max_path_distance_after >= 0.0) field("  max path distance from +30 s (m)", "%.4f", e.max_path_distance_after);
  }
  if (m.diagnosis) {
    field("right thrusters diagnosed (end)", "%s", m.diagnosis_isolated ? "yes" : "no");
    field("diagnosed efficiency error (end)", "%.3f", m.diagnosis_efficiency_error);
    if (m.diagnosis_efficiency_error_converged >= 0.0) {
      field("efficiency error after 10 s (max)", "%.3f", m.diagnosis_efficiency_error_converged);
    }
    field("false diagnoses", "%d", m.false_diagnoses);
  }
  field("exact MPC solver failures", "%d", m.kinematics_solver_failures);
  field("allocator LP fallbacks", "%llu", static_cast<unsigned long long>(m.allocator_fallbacks));
  out << "\n";
  std::snprintf(line, sizeof line, "%-22s %10s %10s %10s %10s\n", "solve time (us)", "mean", "p50", "p99", "max");
  out << line;
  auto timing = [&](const char* name, const TimingSummary& t) {
    std::snprintf(line, sizeof line, "%-22s %10.1f %10.1f %10.1f %10.1f\n", name, t.mean_us, t.p50_us, t.p99_us, t.max_us);
    out << line;
  };
  timing("kinematics", m.kinematics_time);
  timing("allocation", m.allocation_time);
  return out.str();
}

}  // namespace hov::sim
