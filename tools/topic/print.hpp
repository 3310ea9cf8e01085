#pragma once
// Samples of the project's topics as JSON lines or YAML documents (hov_topic echo).
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "hov_msgs.h"
#include "middleware/convert.hpp"
#include "middleware/lifecycle.hpp"

namespace hov::topic {

/// Writes one sample as a JSON object on one line, or as a YAML document ("---" then key: value).
class Emitter {
 public:
  explicit Emitter(bool yaml) : yaml_(yaml) {}

  std::string take() {
    std::string s = std::move(out_);
    out_.clear();
    return s;
  }
  void begin() {
    first_ = true;
    if (yaml_) {
      out_ += "---\n";
    } else {
      out_ += "{";
    }
  }
  void end() { out_ += yaml_ ? "" : "}\n"; }

  void field(const char* key, double v) { scalar(key, number(v)); }
  void field(const char* key, unsigned long long v) { scalar(key, std::to_string(v)); }
  void field(const char* key, long long v) { scalar(key, std::to_string(v)); }
  void field(const char* key, unsigned v) { scalar(key, std::to_string(v)); }
  void field(const char* key, int v) { scalar(key, std::to_string(v)); }
  void field(const char* key, bool v) { scalar(key, v ? "true" : "false"); }
  void field(const char* key, const std::string& v) { scalar(key, "\"" + v + "\""); }
  template <std::size_t N>
  void field(const char* key, const std::array<double, N>& v) {
    field(key, std::vector<double>(v.begin(), v.end()));
  }
  void field(const char* key, const std::vector<std::string>& v) {
    std::string s = "[";
    for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", \"" : "\"") + v[i] + "\"";
    scalar(key, s + "]");
  }
  void field(const char* key, const std::vector<double>& v) {
    std::string s = "[";
    for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + number(v[i]);
    scalar(key, s + "]");
  }
  /// A nested mapping written by `body`.
  template <class Body>
  void object(const char* key, Body body) {
    open(key);
    if (yaml_) {
      out_ += "\n";
      ++depth_;
    } else {
      out_ += "{";
    }
    first_ = true;
    body();
    if (yaml_) {
      --depth_;
    } else {
      out_ += "}";
    }
    first_ = false;
  }
  /// A list of mappings, each written by `body(element)`.
  template <class List, class Body>
  void objects(const char* key, const List& list, Body body) {
    open(key);
    if (yaml_) {
      out_ += list.empty() ? " []\n" : "\n";
    } else {
      out_ += "[";
    }
    bool first_element = true;
    for (const auto& element : list) {
      if (yaml_) {
        out_ += std::string(2 * depth_ + 2, ' ') + "-\n";
        depth_ += 2;
      } else {
        out_ += first_element ? "{" : ", {";
      }
      first_ = true;
      body(element);
      if (yaml_) {
        depth_ -= 2;
      } else {
        out_ += "}";
      }
      first_element = false;
    }
    if (!yaml_) out_ += "]";
    first_ = false;
  }

 private:
  static std::string number(double v) {
    if (!std::isfinite(v)) return std::isnan(v) ? "NaN" : (v > 0 ? "Infinity" : "-Infinity");
    char text[32];
    std::snprintf(text, sizeof text, "%.17g", v);
    return text;
  }
  void open(const char* key) {
    if (yaml_) {
      out_ += std::string(2 * depth_, ' ') + key + ":";
    } else {
      out_ += std::string(first_ ? "" : ", ") + "\"" + key + "\": ";
    }
    first_ = false;
  }
  void scalar(const char* key, const std::string& value) {
    open(key);
    out_ += yaml_ ? " " + value + "\n" : value;
  }

  bool yaml_;
  bool first_ = true;
  int depth_ = 0;
  std::string out_;
};

inline void emit(Emitter& e, const char* name, const msg::SafetyStop& stop) {
  e.object(name, [&] {
    e.field("stage", stop.stage());
    e.field("input", stop.input());
  });
}

inline void emit(Emitter& e, const msg::MessageHeader& h) {
  e.object("header", [&] {
    e.field("source_sequence", static_cast<unsigned long long>(h.source_sequence()));
    e.field("source_incarnation", static_cast<unsigned long long>(h.source_incarnation()));
    e.field("source_time", h.source_time());
    emit(e, "stop", h.stop());
    e.field("publish_time_ns", static_cast<long long>(h.publish_time_ns()));
  });
}

inline void emit(Emitter& e, const msg::VehicleState& s) {
  e.field("vehicle_id", s.vehicle_id());
  emit(e, s.header());
  e.field("pose", s.pose());
  e.field("speed_over_ground", s.speed_over_ground());
  e.field("speed_through_water", s.speed_through_water());
  e.field("thrust_applied", s.thrust_applied());
  e.field("thrust_timed_out", s.thrust_timed_out());
  emit(e, "thrust_stop", s.thrust_stop());
  e.field("true_current", s.true_current());
  e.field("true_efficiency", s.true_efficiency());
}

inline void emit(Emitter& e, const msg::Reference& r) {
  e.field("vehicle_id", r.vehicle_id());
  emit(e, r.header());
  e.field("step_period", r.step_period());
  e.objects("points", r.points(), [&](const msg::ReferencePoint& p) {
    e.field("pose", p.pose());
    e.field("pose_rate", p.pose_rate());
  });
}

inline void emit(Emitter& e, const msg::CurrentEstimate& c) {
  e.field("vehicle_id", c.vehicle_id());
  emit(e, c.header());
  e.field("current", c.current());
  e.field("kp", c.kp());
  e.field("ki", c.ki());
}

inline void emit(Emitter& e, const msg::SpeedCommand& c) {
  e.field("vehicle_id", c.vehicle_id());
  emit(e, c.header());
  e.field("speed", c.speed());
  e.field("reference_speed", c.reference_speed());
  e.field("cost", c.cost());
  e.field("iterations", static_cast<int>(c.iterations()));
  e.field("solver_ok", c.solver_ok());
  e.field("solve_time", c.solve_time());
}

inline void emit(Emitter& e, const msg::Wrench& w) {
  e.field("vehicle_id", w.vehicle_id());
  emit(e, w.header());
  e.field("tau", w.tau());
  e.field("sliding", w.sliding());
}

inline void emit(Emitter& e, const msg::ThrusterCommand& c) {
  e.field("vehicle_id", c.vehicle_id());
  emit(e, c.header());
  e.field("thrust", c.thrust());
}

inline void emit(Emitter& e, const msg::ThrusterHealth& h) {
  e.field("vehicle_id", h.vehicle_id());
  e.field("thruster", h.thruster());
  emit(e, h.header());
  e.field("efficiency", h.efficiency());
  e.field("stuck", h.stuck());
  e.field("stuck_value", h.stuck_value());
  e.field("silent", h.silent());
  e.field("source", mw::to_string(h.source()));
}

inline void emit(Emitter& e, const msg::FaultDiagnosis& d) {
  e.field("vehicle_id", d.vehicle_id());
  emit(e, d.header());
  e.field("estimated_efficiency", d.estimated_efficiency());
  e.field("standard_error", d.standard_error());
  std::vector<std::string> verdicts;
  for (msg::ThrusterVerdict v : d.verdict()) verdicts.emplace_back(mw::to_string(v));
  e.field("verdict", verdicts);
  e.field("diagnosed_efficiency", d.diagnosed_efficiency());
  e.field("bias", d.bias());
  e.field("periods", static_cast<unsigned long long>(d.periods()));
  e.field("skipped", static_cast<unsigned long long>(d.skipped()));
}

inline void emit(Emitter& e, const msg::AllocationStatus& a) {
  e.field("vehicle_id", a.vehicle_id());
  emit(e, a.header());
  e.field("achieved", a.achieved());
  e.field("unallocated", a.unallocated());
  e.field("thrust_inf_norm", a.thrust_inf_norm());
  e.field("pinv_inf_norm", a.pinv_inf_norm());
  e.field("delivered_fraction", a.delivered_fraction());
  e.field("reallocated", a.reallocated());
  e.field("method", a.method().to_string());
  e.field("handled_efficiency", a.handled_efficiency());
  e.field("reported_efficiency", a.reported_efficiency());
  e.field("diagnosed_efficiency", a.diagnosed_efficiency());
  e.field("solve_time", a.solve_time());
  e.field("solver_fallbacks", static_cast<unsigned long long>(a.solver_fallbacks()));
}

inline void emit(Emitter& e, const msg::ComponentStatus& s) {
  e.field("vehicle_id", s.vehicle_id());
  e.field("component_name", s.component_name().to_string());
  emit(e, s.header());
  e.field("lifecycle_state", mw::to_string(s.lifecycle_state()));
  e.field("samples_in", static_cast<unsigned long long>(s.samples_in()));
  e.field("samples_out", static_cast<unsigned long long>(s.samples_out()));
  e.field("samples_rejected", static_cast<unsigned long long>(s.samples_rejected()));
  e.field("samples_superseded", static_cast<unsigned long long>(s.samples_superseded()));
  e.field("samples_other_vehicle", static_cast<unsigned long long>(s.samples_other_vehicle()));
  e.field("deadline_misses", static_cast<unsigned long long>(s.deadline_misses()));
  e.field("step_time_mean", s.step_time_mean());
  e.field("step_time_max", s.step_time_max());
  e.field("overruns", static_cast<unsigned long long>(s.overruns()));
  e.field("samples_stale", static_cast<unsigned long long>(s.samples_stale()));
  e.field("source_conflicts", static_cast<unsigned long long>(s.source_conflicts()));
  e.field("duplicate_source", s.duplicate_source());
  e.field("safety_stops", static_cast<unsigned long long>(s.safety_stops()));
}

}  // namespace hov::topic
