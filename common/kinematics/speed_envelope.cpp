#include "kinematics/speed_envelope.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hov::kin {

FaultAwareParams FaultAwareParams::from_yaml(const ConfigNode& node) {
  FaultAwareParams p;
  p.enabled = node.get_bool("enabled", true);
  p.speed_fraction = node.get_double("speed_fraction", p.speed_fraction, 0.0, 1.0);
  p.acceleration_fraction = node.get_double("acceleration_fraction", p.acceleration_fraction, 0.0, 1.0);
  if (!(p.speed_fraction > 0.0)) node.fail("speed_fraction", "must be in (0, 1]");
  if (!(p.acceleration_fraction > 0.0)) node.fail("acceleration_fraction", "must be in (0, 1]");
  node.finish();
  return p;
}

void SpeedEnvelope::configure(const FaultAwareParams& params, const vehicle::HydrodynamicModel& nominal,
                              const Vec4& wrench_scale, const Vec4& speed_max, const Vec4& increment_max,
                              double control_period) {
  if (!(params.speed_fraction > 0.0 && params.speed_fraction <= 1.0) ||
      !(params.acceleration_fraction > 0.0 && params.acceleration_fraction <= 1.0)) {
    throw std::invalid_argument("speed envelope: speed_fraction and acceleration_fraction must be in (0, 1]");
  }
  if (!(control_period > 0.0) || !wrench_scale.allFinite() || !(wrench_scale.minCoeff() > 0.0) ||
      !(speed_max.minCoeff() > 0.0) || !(increment_max.minCoeff() > 0.0)) {
    throw std::invalid_argument("speed envelope: wrench scale, limits and control period must be positive");
  }
  params_ = params;
  model_ = &nominal;
  scale_ = wrench_scale;
  speed_max_ = speed_max;
  increment_max_ = increment_max;
  dt_ = control_period;
  for (int d = 0; d < 4; ++d) inertia_(d) = nominal.mass_matrix()(d, d);
  update(Vec4::Ones());
}

double SpeedEnvelope::speed_for(int axis, double force) const {
  // Largest v in [0, v_max] with |n_d(+-v e_d)| <= force, by bisection (drag grows with |v|).
  auto drag = [&](double v) {
    BodySpeed nu = BodySpeed::Zero();
    nu(axis) = v;
    const double plus = std::abs(model_->velocity_wrench(model_->parameters(), nu)(axis));
    nu(axis) = -v;
    return std::max(plus, std::abs(model_->velocity_wrench(model_->parameters(), nu)(axis)));
  };
  const double top = speed_max_(axis);
  if (drag(top) <= force) return top;
  double lo = 0.0, hi = top;
  for (int i = 0; i < kBisections; ++i) {
    const double mid = 0.5 * (lo + hi);
    (drag(mid) <= force ? lo : hi) = mid;
  }
  return lo;
}

void SpeedEnvelope::update(const Vec4& axis_capacity) {
  if (model_ == nullptr) return;
  for (int d = 0; d < 4; ++d) {
    const double c = std::isfinite(axis_capacity(d)) ? std::max(0.0, axis_capacity(d)) : 0.0;
    const double force = c * scale_(d);  // F_d (N, N m)
    speed_limit_(d) = std::max(kMinSpeedLimit, speed_for(d, params_.speed_fraction * force));
    increment_limit_(d) =
        std::max(kMinIncrementLimit, std::min(increment_max_(d), params_.acceleration_fraction * force * dt_ / inertia_(d)));
  }
}

void FaultAwareLimits::configure(const FaultAwareParams& params, const vehicle::HydrodynamicModel& nominal,
                                 const alloc::ThrusterConfiguration& thrusters, const alloc::AllocatorParams& allocator,
                                 const Vec4& speed_max, const Vec4& increment_max, double control_period) {
  if (thrusters.rows() != 4 || thrusters.wrench_scale.size() != 4) {
    throw std::invalid_argument("fault-aware limits: the thruster configuration must have the rows X Y Z N");
  }
  const Vec4 scale(thrusters.wrench_scale(0), thrusters.wrench_scale(1), thrusters.wrench_scale(2), thrusters.wrench_scale(3));
  envelope_.configure(params, nominal, scale, speed_max, increment_max, control_period);
  allocator_.configure(thrusters.normalised, allocator);
  efficiency_ = ThrusterVector::Ones(thrusters.size());
  allocator_.set_efficiency(efficiency_);
  for (int d = 0; d < 4; ++d) capacity_(d) = allocator_.axis_capacity()(d);
  envelope_.update(capacity_);
}

bool FaultAwareLimits::update(const ThrusterVector& handled_efficiency) {
  if (handled_efficiency.size() != efficiency_.size() || handled_efficiency == efficiency_) return false;
  efficiency_ = handled_efficiency;
  allocator_.set_efficiency(efficiency_);
  for (int d = 0; d < 4; ++d) capacity_(d) = allocator_.axis_capacity()(d);
  envelope_.update(capacity_);
  return true;
}

}  // namespace hov::kin
