#pragma once
// Between IDL samples (std::array / std::vector fields) and the control core's Eigen types. None of
// these allocates once the sample's sequences have their size.
#include <array>
#include <vector>

#include "core/types.hpp"
#include "fdi/thruster_diagnosis.hpp"
#include "hov_msgs.h"
#include "reference/reference.hpp"
#include "sim/fault_state.hpp"

namespace hov::mw {

template <std::size_t N>
Eigen::Matrix<double, static_cast<int>(N), 1> to_eigen(const std::array<double, N>& a) {
  Eigen::Matrix<double, static_cast<int>(N), 1> v;
  for (std::size_t i = 0; i < N; ++i) v(static_cast<Eigen::Index>(i)) = a[i];
  return v;
}

template <std::size_t N, class Derived>
void to_array(const Eigen::MatrixBase<Derived>& v, std::array<double, N>& out) {
  for (std::size_t i = 0; i < N; ++i) out[i] = v(static_cast<Eigen::Index>(i));
}

inline ThrusterVector to_thrusters(const std::vector<double>& values) {
  ThrusterVector t(static_cast<Eigen::Index>(values.size()));
  for (std::size_t i = 0; i < values.size(); ++i) t(static_cast<Eigen::Index>(i)) = values[i];
  return t;
}

/// Copies into `out`, which keeps its size (the sample is preallocated with the thruster count).
inline void to_vector(const ThrusterVector& values, std::vector<double>& out) {
  out.resize(static_cast<std::size_t>(values.size()));
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = values(static_cast<Eigen::Index>(i));
}

inline void to_message(const ref::ReferencePreview& preview, msg::Reference& out) {
  out.points().resize(static_cast<std::size_t>(preview.count));
  for (int i = 0; i < preview.count; ++i) {
    to_array(preview.points[static_cast<std::size_t>(i)].pose, out.points()[static_cast<std::size_t>(i)].pose());
    to_array(preview.points[static_cast<std::size_t>(i)].pose_rate,
             out.points()[static_cast<std::size_t>(i)].pose_rate());
  }
}

inline void from_message(const msg::Reference& in, ref::ReferencePreview& preview) {
  preview.count = static_cast<int>(std::min<std::size_t>(in.points().size(), ref::kMaxPreview));
  for (int i = 0; i < preview.count; ++i) {
    preview.points[static_cast<std::size_t>(i)].pose = to_eigen(in.points()[static_cast<std::size_t>(i)].pose());
    preview.points[static_cast<std::size_t>(i)].pose_rate =
        to_eigen(in.points()[static_cast<std::size_t>(i)].pose_rate());
  }
}

/// A validated hov/thruster_health sample as the fault it announces.
/// "operator", "scenario", "detector" (hov_topic, hov_fault list); "invalid" outside the enum.
inline const char* to_string(msg::HealthSource source) {
  switch (source) {
    case msg::HEALTH_OPERATOR: return "operator";
    case msg::HEALTH_SCENARIO: return "scenario";
    case msg::HEALTH_DETECTOR: return "detector";
  }
  return "invalid";
}

inline const char* to_string(msg::ThrusterVerdict verdict) {
  switch (verdict) {
    case msg::VERDICT_UNKNOWN: return "unknown";
    case msg::VERDICT_HEALTHY: return "healthy";
    case msg::VERDICT_FAULTY: return "faulty";
  }
  return "invalid";
}

inline msg::ThrusterVerdict to_message(fdi::ThrusterVerdict verdict) {
  switch (verdict) {
    case fdi::ThrusterVerdict::healthy: return msg::VERDICT_HEALTHY;
    case fdi::ThrusterVerdict::faulty: return msg::VERDICT_FAULTY;
    case fdi::ThrusterVerdict::unknown: break;
  }
  return msg::VERDICT_UNKNOWN;
}

inline sim::ThrusterFault to_fault(const msg::ThrusterHealth& health) {
  sim::ThrusterFault fault;
  fault.thruster = static_cast<int>(health.thruster());
  fault.efficiency = health.efficiency();
  fault.stuck = health.stuck();
  fault.stuck_value = health.stuck_value();
  fault.silent = health.silent();
  return fault;
}

}  // namespace hov::mw
