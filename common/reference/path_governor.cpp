#include "reference/path_governor.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "core/angles.hpp"

namespace hov::ref {

namespace {
constexpr int kSigmaGrid = 100;     // sigma searched on a grid of 1/100, then refined
constexpr int kSigmaBisections = 30;
constexpr double kNoDirection = 1e-9;  // |r_h| (m/s) below which the heading is kept

Vec3 required_velocity(const ReferencePoint& point, double sigma, const Vec3& current) {
  return sigma * point.pose_rate.head<3>() - current;
}
}  // namespace

GovernorParams GovernorParams::from_yaml(const ConfigNode& node) {
  GovernorParams p;
  p.enabled = node.get_bool("enabled", true);
  p.margin = node.get_double("margin", p.margin, 0.0, 1.0);
  if (!(p.margin > 0.0)) node.fail("margin", "must be in (0, 1]");
  p.wait_distance = node.get_double("wait_distance", p.wait_distance, 0.0, 100.0);
  if (!(p.wait_distance > 0.0)) node.fail("wait_distance", "must be in (0, 100] m");
  p.position_gain = node.get_double("position_gain", p.position_gain, 0.0, 10.0);
  node.finish();
  return p;
}

void PathGovernor::configure(const GovernorParams& params, const ReferenceGenerator& generator, double control_period) {
  if (!(params.margin > 0.0 && params.margin <= 1.0)) throw std::invalid_argument("path governor: margin must be in (0, 1]");
  if (!(params.wait_distance > 0.0)) throw std::invalid_argument("path governor: wait_distance must be > 0");
  if (!(control_period > 0.0)) throw std::invalid_argument("path governor: control period must be > 0");
  params_ = params;
  generator_ = &generator;
  dt_ = control_period;
  reset();
}

void PathGovernor::reset() {
  lag_ = 0.0;
  sigma_ = 1.0;
  governed_ = false;
  have_heading_ = false;
  heading_ = 0.0;
}

double PathGovernor::load(const Vec3& r, double psi, const Vec4& limit) const {
  const double c = std::cos(psi), s = std::sin(psi);
  const double u = r(0) * c + r(1) * s, v = -r(0) * s + r(1) * c;
  return std::max({std::abs(u) / limit(0), std::abs(v) / limit(1), std::abs(r(2)) / limit(2)});
}

double PathGovernor::best_load(const Vec3& r, const Vec4& limit) const {
  return std::max(r.head<2>().norm() / std::hypot(limit(0), limit(1)), std::abs(r(2)) / limit(2));
}

double PathGovernor::best_heading(const Vec3& r, const Vec4& limit, double neighbour) const {
  if (r.head<2>().norm() < kNoDirection) return neighbour;
  const double theta = std::atan2(r(1), r(0));
  const double phi = std::atan2(limit(1), limit(0));  // tan phi* = v_lim / u_lim
  const double candidates[4] = {theta + phi, theta - phi, theta + std::numbers::pi + phi, theta + std::numbers::pi - phi};
  double best = candidates[0];
  double distance = 1e9;
  for (double candidate : candidates) {
    const double d = std::abs(wrap_angle(candidate - neighbour));
    if (d < distance) {
      distance = d;
      best = neighbour + wrap_angle(candidate - neighbour);  // continuous with the neighbour
    }
  }
  return best;
}

void PathGovernor::step(const GovernorInput& input, double spacing, int count, ReferencePreview& out) {
  const double tau = input.time - lag_;
  const ReferencePoint now = generator_->at(tau);
  Vec4 limit = input.speed_limit.cwiseMax(1e-9);
  if (!limit.allFinite()) limit = Vec4::Constant(1e9);
  const Vec3 current = input.current_estimate.allFinite() ? input.current_estimate : Vec3::Zero();
  // 1. The reference as it is, when its own heading can carry it.
  if (load(required_velocity(now, 1.0, current), now.pose(3), limit) <= params_.margin) {
    generator_->preview(tau, spacing, count, out);
    sigma_ = 1.0;
    governed_ = false;
    have_heading_ = false;
    return;  // lag unchanged (0 on a reference never governed: tau = t exactly)
  }
  // 2. A governed heading, at the largest path speed ratio it can carry.
  auto best = [&](double sigma) { return best_load(required_velocity(now, sigma, current), limit); };
  double sigma = 1.0;
  if (best(1.0) > params_.margin) {
    double feasible = -1.0, lowest = 1e300, argmin = 0.0;
    for (int i = kSigmaGrid; i >= 0; --i) {
      const double candidate = static_cast<double>(i) / kSigmaGrid;
      const double value = best(candidate);
      if (value < lowest) {
        lowest = value;
        argmin = candidate;
      }
      if (value <= params_.margin) {
        feasible = candidate;
        break;
      }
    }
    if (feasible < 0.0) {
      sigma = argmin;  // nothing meets the margin: the least loaded ratio
    } else {
      double lo = feasible, hi = std::min(1.0, feasible + 1.0 / kSigmaGrid);
      for (int i = 0; i < kSigmaBisections; ++i) {
        const double mid = 0.5 * (lo + hi);
        (best(mid) <= params_.margin ? lo : hi) = mid;
      }
      sigma = lo;
    }
  }
  // 3. Path following: a vehicle behind its point holds the path back.
  const double path_speed = now.pose_rate.head<3>().norm();
  if (path_speed > kNoDirection && input.position.allFinite()) {
    const double along = (input.position - now.pose.head<3>()).dot(now.pose_rate.head<3>()) / path_speed;
    sigma *= std::clamp(1.0 + along / params_.wait_distance, 0.0, 1.0);
  }
  const int n = std::clamp(count, 0, kMaxPreview);
  generator_->preview(tau, sigma * spacing, n, out);
  double neighbour = have_heading_ ? heading_ : input.heading;
  // Guidance (header, 2): the heading carries the velocity the path needs plus k_p times the
  // vehicle's offset from its point, so the drivable axes point where the error is closed.
  Vec3 correction = Vec3::Zero();
  if (input.position.allFinite()) correction = params_.position_gain * (now.pose.head<3>() - input.position);
  for (int i = 0; i < n; ++i) {
    ReferencePoint& point = out.points[static_cast<std::size_t>(i)];
    point.pose_rate *= sigma;
    point.pose_rate(3) = 0.0;
    neighbour = best_heading(required_velocity(point, 1.0, current) + correction, limit, neighbour);
    point.pose(3) = neighbour;
    if (i == 0) heading_ = neighbour;
  }
  have_heading_ = n > 0;
  sigma_ = sigma;
  governed_ = true;
  lag_ += (1.0 - sigma) * dt_;
}

}  // namespace hov::ref
