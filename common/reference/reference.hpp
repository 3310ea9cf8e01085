#pragma once
// Reference trajectories eta_d(t) with their inertial rates eta_d'(t) (paper section 4.1,
// NOTES item 1). Frames: inertial NED (z down), heading psi from north, wrapped to (-pi, pi].
//
// Polygon (the paper's polygonal line, typos fixed as in NOTES item 1), with v = speed,
// T = leg_duration, L = v T (defaults 0.3 m/s, 50 s, so L = 15 m), o = origin:
//     0  <= t < T : eta_d = o + [0, 0, v t, 0]                 rate [0 0 v 0]
//     T  <= t < 2T: eta_d = o + [v (t-T), 0, L, 0]             rate [v 0 0 0]
//     2T <= t < 3T: eta_d = o + [L, v (t-2T), L, pi/2]         rate [0 v 0 0]
//     3T <= t < 4T: eta_d = o + [L - v (t-3T), L, L, pi]       rate [-v 0 0 0]
//     t >= 4T: hold o + [0, L, L, pi], zero rate;  t < 0: hold o + [0 0 0 0], zero rate.
// Position is continuous; the heading steps at 2T and 3T (psi_d' = 0: the step is not in the
// rate). At a leg boundary the point of the leg that starts there is returned (right-continuous).
// The body-frame reference speed is J(psi_d)^-1 eta_d' (body_speed()).
//
// Helix, radius R, angular rate omega (rad/s, != 0; > 0 turns clockwise seen from above, i.e.
// psi increasing), descent rate w (m/s, > 0 down), centre p_c, start angle theta_0:
//     theta = theta_0 + omega t,
//     eta_d = [x_c + R cos(theta), y_c + R sin(theta), z_c + w t, theta + sign(omega) pi/2],
//     eta_d' = [-R omega sin(theta), R omega cos(theta), w, omega]
// (the heading is the tangent of the horizontal path). Defined on [0, duration]
// (default one revolution, 2 pi / |omega|); held with zero rate outside.
//
// Waypoints p_0 .. p_n with headings psi_0 .. psi_n and arrival times t_0 < t_1 < ... < t_n:
// t_0 = the first waypoint's `time` (default 0); t_i = its `time` if given, else
// t_{i-1} + |p_i - p_{i-1}| / speed_i (speed_i = the waypoint's `speed`, else the reference
// `speed`). Position: linear on [t_i, t_{i+1}], eta_d' = (p_{i+1} - p_i) / (t_{i+1} - t_i).
// Heading: psi_d(t_i) = psi_i; between waypoints either held (step mode: psi_i on
// [t_i, t_{i+1}), rate 0, so the heading of a waypoint applies from its arrival on) or
// interpolated along the shorter arc (rate wrap(psi_{i+1} - psi_i) / (t_{i+1} - t_i)).
// Held with zero rate before t_0 and after t_n. The polygon is exactly the waypoint list
// o, o+[0 0 L], o+[L 0 L], o+[L L L], o+[0 L L] with headings 0, 0, pi/2, pi, pi, step mode,
// times 0, T, 2T, 3T, 4T (tests/data/waypoints_square.yaml).
//
// Distance to the path (distance_to_path): the distance from a point to the reference's path as a
// curve in space, {p_d(t) : start_time <= t <= duration}, whatever the time (not |p - p_d(t)|, the
// time-indexed tracking error). Polygon and waypoints: exact, the least distance to the segments
// [p_i, p_i+1] (the held ends are the first and last points). Helix: the squared distance to the
// point at time s,
//     f(s) = R^2 + rho^2 - 2 R rho cos(theta_0 + omega s - phi) + (dz - w s)^2
// (rho, phi: the point's distance from the axis and its angle about it; dz: its depth below the
// centre at t = 0), is minimised over s in [0, duration]. Only a window of two turns can hold the
// minimum: with s_1 the time whose depth is the point's, clamped to [0, duration], and P = 2 pi /
// |omega|, every s with |s - s_1| > P has (dz - w s)^2 larger than the depth term of the closest
// point of the turn nearest s_1 (some s* with |s* - s_1| <= P lies at the horizontal minimum
// |R - rho|), so the minimiser lies in [s_1 - P, s_1 + P] (and with w = 0, f has period P: one
// turn). The window is sampled at kHelixSamplesPerTurn points a turn and every sampled local
// minimum is refined by golden-section search over its two neighbouring intervals: the result is
// the exact minimum (to ~1e-9 m) whenever the closest point's basin holds a sampled local minimum,
// and never more than half the arc between two samples, pi sqrt(R^2 + (w / omega)^2) /
// kHelixSamplesPerTurn, above it otherwise. It is the distance to a point of the path, so never
// below the true distance.
//
// Design rules: configure() may allocate and throws std::invalid_argument on bad parameters;
// at()/preview()/duration()/distance_to_path() never allocate and never throw (non-finite t gives
// the start pose; a non-finite point gives NaN).
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "core/types.hpp"

namespace hov::ref {

struct ReferencePoint {
  Pose pose = Pose::Zero();       ///< eta_d = [x y z psi]
  Vec4 pose_rate = Vec4::Zero();  ///< inertial [x' y' z' psi']
};

/// Body-frame reference speed nu_d = J(psi_d)^-1 eta_d' (NOTES item 1).
BodySpeed body_speed(const ReferencePoint& point);

constexpr int kMaxPreview = 64;

struct ReferencePreview {
  std::array<ReferencePoint, kMaxPreview> points;
  int count = 0;
};

struct Waypoint {
  Vec3 position = Vec3::Zero();  ///< inertial NED (m)
  double heading = 0.0;          ///< psi (rad)
  /// Arrival time (s) or NaN; for the first waypoint the start time (NaN = 0).
  double time = std::numeric_limits<double>::quiet_NaN();
  /// Speed on the leg ending here (m/s) or NaN (use ReferenceParams::speed). Not with `time`.
  double speed = std::numeric_limits<double>::quiet_NaN();
};

/// Bounds on what a reference file may say (ReferenceParams::from_yaml, file/key/line errors).
inline constexpr double kMaxReferenceDistance = 1.2e4;  ///< m: positions, radius (the deepest ocean is 11 km)
inline constexpr double kMaxReferenceSpeed = 5.0;       ///< m/s: speeds along the path
inline constexpr double kMaxReferenceTurnRate = 1.0;    ///< rad/s: helix angular rate
inline constexpr double kMinReferenceTurnRate = 1e-4;   ///< rad/s: below, a helix is a straight line
inline constexpr double kMaxReferenceTime = 1e7;        ///< s: durations and waypoint times (~4 months)

struct ReferenceParams {
  enum class Type { kPolygon, kHelix, kWaypoints };
  enum class HeadingMode { kStep, kInterpolate };
  Type type = Type::kPolygon;

  // Polygon and waypoints:
  double speed = 0.3;  ///< m/s, > 0 (polygon: speed on every leg; waypoints: default leg speed)
  // Polygon:
  double leg_duration = 50.0;  ///< s, > 0
  Vec3 origin = Vec3::Zero();  ///< start point (m)
  // Helix:
  double radius = 10.0;        ///< m, > 0
  double angular_rate = 0.02;  ///< rad/s, != 0
  double descent_rate = 0.1;   ///< m/s (+ down)
  Vec3 centre = Vec3::Zero();  ///< centre of the circle at t = 0 (m)
  double start_angle = 0.0;    ///< theta_0 (rad)
  double duration = 0.0;       ///< s, >= 0; 0: one revolution
  // Waypoints:
  std::vector<Waypoint> waypoints;  ///< at least 2
  HeadingMode heading_mode = HeadingMode::kStep;

  /// Reads one of
  ///   {type: polygon[, speed: 0.3, leg_duration: 50, origin: [0, 0, 0]]}
  ///   {type: helix, radius: 10, angular_rate: 0.02, descent_rate: 0.1[, centre: [x, y, z],
  ///    start_angle: 0, duration: 314]}
  ///   {type: waypoints, file: waypoints.yaml[, speed: 0.3, heading_mode: step|interpolate]}
  /// The waypoint file (path relative to the referencing file) holds
  ///   waypoints: [{position: [x, y, z], heading: psi[, time: t | speed: v]}, ...]
  /// Only the keys of the chosen type are accepted. Throws hov::ConfigError naming the file and
  /// key (for a bad waypoint: the waypoint file and e.g. waypoints[2].time).
  static ReferenceParams from_yaml(const ConfigNode& node);
};

/// Throws std::invalid_argument describing the first bad parameter.
void validate(const ReferenceParams& params);

class ReferenceGenerator {
 public:
  /// Default: the paper's polygon.
  ReferenceGenerator() { configure(ReferenceParams{}); }
  void configure(const ReferenceParams& params);
  ReferencePoint at(double t) const;
  /// Points at t, t+dt, ..., t+(count-1) dt; count is clamped to [0, kMaxPreview].
  void preview(double t, double dt, int count, ReferencePreview& out) const;
  /// End of the trajectory (s): after it the last pose is held with zero rate.
  double duration() const { return end_time_; }
  /// Start of the trajectory (s): before it the first pose is held with zero rate.
  double start_time() const { return start_time_; }
  /// The distance (m) from `position` (inertial NED) to the path as a curve in space (header:
  /// "Distance to the path"): exact for the polygon and waypoints, sampled and refined for the helix.
  double distance_to_path(const Vec3& position) const;
  /// Helix samples a turn for distance_to_path (header).
  static constexpr int kHelixSamplesPerTurn = 64;

 private:
  ReferencePoint helix_at(double t) const;
  ReferencePoint path_at(double t) const;
  double helix_distance(const Vec3& position) const;
  double polyline_distance(const Vec3& position) const;

  ReferenceParams::Type type_ = ReferenceParams::Type::kPolygon;
  // Piecewise-linear path (polygon and waypoints).
  std::vector<double> times_;
  std::vector<Vec3> positions_;
  std::vector<double> headings_;
  bool interpolate_heading_ = false;
  // Helix.
  double radius_ = 0.0, omega_ = 0.0, descent_ = 0.0, theta0_ = 0.0;
  Vec3 centre_ = Vec3::Zero();
  double start_time_ = 0.0, end_time_ = 0.0;
};

}  // namespace hov::ref
