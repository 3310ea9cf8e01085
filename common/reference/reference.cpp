#include "reference/reference.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "core/angles.hpp"

namespace hov::ref {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct ScheduleError {
  int index;  ///< waypoint index, -1 for the list as a whole
  std::string key;
  std::string message;
};

std::string number(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

/// Arrival times of the waypoints (see the header), or the first problem found.
std::optional<ScheduleError> schedule(const std::vector<Waypoint>& wps, double default_speed,
                                      std::vector<double>& times) {
  times.clear();
  if (wps.size() < 2) return ScheduleError{-1, "", "needs at least 2 waypoints, got " + std::to_string(wps.size())};
  times.reserve(wps.size());
  for (std::size_t i = 0; i < wps.size(); ++i) {
    const Waypoint& w = wps[i];
    const int idx = static_cast<int>(i);
    if (!w.position.allFinite()) return ScheduleError{idx, "position", "must be finite"};
    if (!std::isfinite(w.heading)) return ScheduleError{idx, "heading", "must be finite"};
    const bool has_time = !std::isnan(w.time);
    const bool has_speed = !std::isnan(w.speed);
    if (has_time && !std::isfinite(w.time)) return ScheduleError{idx, "time", "must be finite"};
    if (has_speed && !(std::isfinite(w.speed) && w.speed > 0.0)) {
      return ScheduleError{idx, "speed", "must be finite and > 0, got " + number(w.speed)};
    }
    if (i == 0) {
      if (has_speed) return ScheduleError{idx, "speed", "the first waypoint ends no leg: give no speed"};
      times.push_back(has_time ? w.time : 0.0);
      continue;
    }
    if (has_time && has_speed) return ScheduleError{idx, "time", "give either time or speed, not both"};
    double t = 0.0;
    if (has_time) {
      t = w.time;
    } else {
      const double length = (w.position - wps[i - 1].position).norm();
      if (!(length > 0.0)) {
        return ScheduleError{idx, "position", "same position as the previous waypoint: give a time for this leg"};
      }
      const double v = has_speed ? w.speed : default_speed;
      t = times.back() + length / v;
    }
    if (!(t > times.back())) {
      return ScheduleError{
          idx, "time",
          "arrival time " + number(t) + " must be later than the previous waypoint's " + number(times.back())};
    }
    times.push_back(t);
  }
  return std::nullopt;
}

/// A value in (0, hi].
double read_positive(const ConfigNode& node, const std::string& key, double fallback, double hi) {
  const double v = node.get_double(key, fallback, 0.0, hi);
  if (!(v > 0.0)) node.fail(key, "must be > 0, got " + number(v));
  return v;
}

/// A position within kMaxReferenceDistance of the origin, per axis (m).
Vec3 read_position(const ConfigNode& node, const std::string& key, const Vec3& fallback) {
  const std::vector<double> v =
      node.get_doubles(key, {fallback.x(), fallback.y(), fallback.z()}, 3, -kMaxReferenceDistance, kMaxReferenceDistance);
  return Vec3(v[0], v[1], v[2]);
}

constexpr double kTwoPi = 2.0 * std::numbers::pi;

void require(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument("ReferenceParams: " + message);
}

std::vector<Waypoint> polygon_waypoints(const ReferenceParams& p) {
  const double l = p.speed * p.leg_duration;
  const double t = p.leg_duration;
  const double pi = std::numbers::pi;
  std::vector<Waypoint> wps(5);
  const Vec3 corners[5] = {Vec3(0, 0, 0), Vec3(0, 0, l), Vec3(l, 0, l), Vec3(l, l, l), Vec3(0, l, l)};
  const double headings[5] = {0.0, 0.0, pi / 2, pi, pi};
  for (int i = 0; i < 5; ++i) {
    wps[i].position = p.origin + corners[i];
    wps[i].heading = headings[i];
    wps[i].time = i * t;
  }
  return wps;
}

}  // namespace

BodySpeed body_speed(const ReferencePoint& point) {
  // J(psi)^-1 = J(psi)^T (a rotation about z plus identity on z and psi).
  return kinematic_jacobian(point.pose(3)).transpose() * point.pose_rate;
}

ReferenceParams ReferenceParams::from_yaml(const ConfigNode& node) {
  if (!node.is_map()) node.fail("", "expected a mapping with at least 'type'");
  if (!node.has("type")) node.fail("type", "missing required key; expected one of: polygon, helix, waypoints");
  ReferenceParams p;
  const std::string type = node.get_choice("type", "polygon", {"polygon", "helix", "waypoints"});
  if (type == "polygon") {
    p.type = Type::kPolygon;
    p.speed = read_positive(node, "speed", p.speed, kMaxReferenceSpeed);
    p.leg_duration = read_positive(node, "leg_duration", p.leg_duration, kMaxReferenceTime);
    p.origin = read_position(node, "origin", p.origin);
  } else if (type == "helix") {
    p.type = Type::kHelix;
    p.radius = read_positive(node, "radius", p.radius, kMaxReferenceDistance);
    p.angular_rate = node.get_double("angular_rate", p.angular_rate, -kMaxReferenceTurnRate, kMaxReferenceTurnRate);
    // Slower than one turn in ~17 hours is a straight line, not a helix (and 2 pi / rate, the
    // default duration, would be astronomical).
    if (std::abs(p.angular_rate) < kMinReferenceTurnRate) {
      node.fail("angular_rate", "|angular_rate| must be at least " + number(kMinReferenceTurnRate) + " rad/s, got " +
                                    number(p.angular_rate));
    }
    if (p.radius * std::abs(p.angular_rate) > kMaxReferenceSpeed) {
      node.fail("angular_rate", "radius x |angular_rate| = " + number(p.radius * std::abs(p.angular_rate)) +
                                    " m/s: the helix is faster than " + number(kMaxReferenceSpeed) + " m/s");
    }
    p.descent_rate = node.get_double("descent_rate", p.descent_rate, -kMaxReferenceSpeed, kMaxReferenceSpeed);
    p.centre = read_position(node, "centre", p.centre);
    p.start_angle = node.get_double("start_angle", p.start_angle, -kTwoPi, kTwoPi);
    p.duration = node.get_double("duration", p.duration, 0.0, kMaxReferenceTime);
  } else {
    p.type = Type::kWaypoints;
    p.speed = read_positive(node, "speed", p.speed, kMaxReferenceSpeed);
    const std::string mode = node.get_choice("heading_mode", "step", {"step", "interpolate"});
    p.heading_mode = mode == "step" ? HeadingMode::kStep : HeadingMode::kInterpolate;
    const std::filesystem::path file = node.get_path("file");
    std::optional<ConfigNode> doc;
    try {
      doc = ConfigNode::load_file(file);
    } catch (const ConfigError& e) {
      node.fail("file", e.what());
    }
    if (!doc->is_map()) doc->fail("", "expected a mapping with the key 'waypoints'");
    const ConfigNode list = doc->child("waypoints");
    if (!list.is_sequence()) list.fail("", "expected a list of waypoints");
    std::vector<ConfigNode> elements;
    for (std::size_t i = 0; i < list.size(); ++i) {
      ConfigNode w = list.at(i);
      if (!w.is_map()) w.fail("", "expected a mapping {position: [x, y, z], heading: psi, time: t | speed: v}");
      Waypoint wp;
      const std::vector<double> pos = w.get_doubles_in("position", 3, -kMaxReferenceDistance, kMaxReferenceDistance);
      wp.position = Vec3(pos[0], pos[1], pos[2]);
      wp.heading = w.get_double_in("heading", -kTwoPi, kTwoPi);
      wp.time = w.has("time") ? w.get_double("time", kNaN, 0.0, kMaxReferenceTime) : w.get_double("time", kNaN);
      wp.speed = w.has("speed") ? w.get_double("speed", kNaN, 0.0, kMaxReferenceSpeed) : w.get_double("speed", kNaN);
      w.finish();
      p.waypoints.push_back(wp);
      elements.push_back(w);
    }
    doc->finish();
    std::vector<double> times;
    if (const auto error = schedule(p.waypoints, p.speed, times)) {
      if (error->index < 0) list.fail("", error->message);
      elements[static_cast<std::size_t>(error->index)].fail(error->key, error->message);
    }
  }
  node.finish_validated([&] { validate(p); });
  return p;
}

void validate(const ReferenceParams& p) {
  switch (p.type) {
    case ReferenceParams::Type::kPolygon:
      require(std::isfinite(p.speed) && p.speed > 0.0, "speed must be finite and > 0");
      require(std::isfinite(p.leg_duration) && p.leg_duration > 0.0, "leg_duration must be finite and > 0");
      require(p.origin.allFinite(), "origin must be finite");
      break;
    case ReferenceParams::Type::kHelix:
      require(std::isfinite(p.radius) && p.radius > 0.0, "radius must be finite and > 0");
      require(std::isfinite(p.angular_rate) && p.angular_rate != 0.0, "angular_rate must be finite and non-zero");
      require(std::isfinite(p.descent_rate), "descent_rate must be finite");
      require(p.centre.allFinite(), "centre must be finite");
      require(std::isfinite(p.start_angle), "start_angle must be finite");
      require(std::isfinite(p.duration) && p.duration >= 0.0, "duration must be finite and >= 0");
      break;
    case ReferenceParams::Type::kWaypoints: {
      require(std::isfinite(p.speed) && p.speed > 0.0, "speed must be finite and > 0");
      std::vector<double> times;
      if (const auto error = schedule(p.waypoints, p.speed, times)) {
        const std::string where = error->index < 0 ? std::string("waypoints")
                                                   : "waypoints[" + std::to_string(error->index) + "]." + error->key;
        throw std::invalid_argument("ReferenceParams: " + where + ": " + error->message);
      }
      break;
    }
  }
}

void ReferenceGenerator::configure(const ReferenceParams& params) {
  validate(params);
  type_ = params.type;
  times_.clear();
  positions_.clear();
  headings_.clear();
  interpolate_heading_ = false;
  if (params.type == ReferenceParams::Type::kHelix) {
    radius_ = params.radius;
    omega_ = params.angular_rate;
    descent_ = params.descent_rate;
    theta0_ = params.start_angle;
    centre_ = params.centre;
    start_time_ = 0.0;
    end_time_ = params.duration > 0.0 ? params.duration : 2.0 * std::numbers::pi / std::abs(omega_);
    return;
  }
  const std::vector<Waypoint> wps =
      params.type == ReferenceParams::Type::kPolygon ? polygon_waypoints(params) : params.waypoints;
  schedule(wps, params.speed, times_);  // validated above
  for (const Waypoint& w : wps) {
    positions_.push_back(w.position);
    headings_.push_back(wrap_angle(w.heading));
  }
  interpolate_heading_ = params.type == ReferenceParams::Type::kWaypoints &&
                         params.heading_mode == ReferenceParams::HeadingMode::kInterpolate;
  start_time_ = times_.front();
  end_time_ = times_.back();
}

ReferencePoint ReferenceGenerator::helix_at(double t) const {
  const bool moving = t >= start_time_ && t < end_time_;
  const double tc = std::clamp(t, start_time_, end_time_);
  const double theta = theta0_ + omega_ * tc;
  const double c = std::cos(theta), s = std::sin(theta);
  ReferencePoint p;
  p.pose << centre_.x() + radius_ * c, centre_.y() + radius_ * s, centre_.z() + descent_ * tc,
      wrap_angle(theta + std::copysign(0.5 * std::numbers::pi, omega_));
  if (moving) p.pose_rate << -radius_ * omega_ * s, radius_ * omega_ * c, descent_, omega_;
  return p;
}

ReferencePoint ReferenceGenerator::path_at(double t) const {
  ReferencePoint p;
  const std::size_t n = times_.size();
  if (t < times_.front()) {
    p.pose << positions_.front(), headings_.front();
    return p;
  }
  if (t >= times_.back()) {
    p.pose << positions_.back(), headings_.back();
    return p;
  }
  // times_[i] <= t < times_[i + 1]
  const std::size_t i =
      static_cast<std::size_t>(std::upper_bound(times_.begin(), times_.end(), t) - times_.begin()) - 1;
  const std::size_t j = std::min(i + 1, n - 1);
  const double span = times_[j] - times_[i];
  const double frac = (t - times_[i]) / span;
  const Vec3 rate = (positions_[j] - positions_[i]) / span;
  const Vec3 pos = positions_[i] + frac * (positions_[j] - positions_[i]);
  double psi = headings_[i];
  double psi_rate = 0.0;
  if (interpolate_heading_) {
    const double turn = wrap_angle(headings_[j] - headings_[i]);
    psi = wrap_angle(headings_[i] + frac * turn);
    psi_rate = turn / span;
  }
  p.pose << pos, psi;
  p.pose_rate << rate, psi_rate;
  return p;
}

ReferencePoint ReferenceGenerator::at(double t) const {
  if (std::isnan(t)) t = -std::numeric_limits<double>::infinity();  // start pose
  return type_ == ReferenceParams::Type::kHelix ? helix_at(t) : path_at(t);
}

double ReferenceGenerator::distance_to_path(const Vec3& position) const {
  if (!position.allFinite()) return std::numeric_limits<double>::quiet_NaN();
  return type_ == ReferenceParams::Type::kHelix ? helix_distance(position) : polyline_distance(position);
}

double ReferenceGenerator::polyline_distance(const Vec3& position) const {
  double best2 = (position - positions_.front()).squaredNorm();
  for (std::size_t i = 0; i + 1 < positions_.size(); ++i) {
    const Vec3& a = positions_[i];
    const Vec3 along = positions_[i + 1] - a;
    const double length2 = along.squaredNorm();
    const double u = length2 > 0.0 ? std::clamp((position - a).dot(along) / length2, 0.0, 1.0) : 0.0;
    best2 = std::min(best2, (position - (a + u * along)).squaredNorm());
  }
  return std::sqrt(best2);
}

double ReferenceGenerator::helix_distance(const Vec3& position) const {
  // f(s): the squared distance to the helix point at time s in [0, end_time_] (start_time_ is 0).
  auto f = [&](double s) {
    const double theta = theta0_ + omega_ * s;
    const double dx = position.x() - centre_.x() - radius_ * std::cos(theta);
    const double dy = position.y() - centre_.y() - radius_ * std::sin(theta);
    const double dz = position.z() - centre_.z() - descent_ * s;
    return dx * dx + dy * dy + dz * dz;
  };
  const double end = end_time_;
  if (!(end > 0.0)) return std::sqrt(f(0.0));
  // The window of two turns about the time whose depth is the point's (header).
  const double period = 2.0 * std::numbers::pi / std::abs(omega_);
  const double depth_time = descent_ != 0.0 ? (position.z() - centre_.z()) / descent_ : 0.0;
  const double s1 = std::clamp(std::isfinite(depth_time) ? depth_time : 0.0, 0.0, end);
  const double lo = std::max(0.0, s1 - period), hi = std::min(end, s1 + period);
  const int intervals = std::max(1, static_cast<int>(std::ceil((hi - lo) / period * kHelixSamplesPerTurn)));
  const double step = (hi - lo) / intervals;
  // Golden-section search for a local minimum of f on [a, b].
  auto refine = [&](double a, double b) {
    constexpr double kInvPhi = 0.6180339887498949;
    double c = b - kInvPhi * (b - a), d = a + kInvPhi * (b - a);
    double fc = f(c), fd = f(d);
    for (int k = 0; k < 60 && b - a > 1e-12 * (1.0 + std::abs(b)); ++k) {
      if (fc <= fd) {  // a local minimum in [a, d]
        b = d;
        d = c;
        fd = fc;
        c = b - kInvPhi * (b - a);
        fc = f(c);
      } else {  // in [c, b]
        a = c;
        c = d;
        fc = fd;
        d = a + kInvPhi * (b - a);
        fd = f(d);
      }
    }
    return std::min(fc, fd);
  };
  // Samples s_k = lo + k step, k = 0..intervals; each sampled local minimum refined on [s_k-1, s_k+1].
  double best2 = std::numeric_limits<double>::infinity();
  double previous = std::numeric_limits<double>::infinity(), current = f(lo);
  for (int k = 0; k <= intervals; ++k) {
    const double next = k < intervals ? f(k + 1 == intervals ? hi : lo + (k + 1) * step)
                                      : std::numeric_limits<double>::infinity();
    best2 = std::min(best2, current);
    if (current <= previous && current <= next) {
      const double a = std::max(lo, lo + (k - 1) * step), b = std::min(hi, lo + (k + 1) * step);
      best2 = std::min(best2, refine(a, b));
    }
    previous = current;
    current = next;
  }
  return std::sqrt(best2);
}

void ReferenceGenerator::preview(double t, double dt, int count, ReferencePreview& out) const {
  out.count = std::clamp(count, 0, kMaxPreview);
  for (int k = 0; k < out.count; ++k) out.points[static_cast<std::size_t>(k)] = at(t + k * dt);
}

}  // namespace hov::ref
