#pragma once
// Vocabulary types of the 4-DOF problem (surge, sway, heave, yaw). Units: m, rad, m/s, rad/s,
// N, N m. Frames: the inertial frame is North-East-Down (z positive down); the body frame is
// x forward, y starboard, z down, with roll and pitch held at zero (paper section 2).
#include <Eigen/Core>

namespace hov {

constexpr int kDof = 4;            ///< surge, sway, heave, yaw
constexpr int kMaxThrusters = 16;  ///< upper bound used for allocation-free fixed-capacity storage
constexpr int kMaxWrenchRows = 6;  ///< the paper's B_bar has 6 rows (X Y Z K M N)

using Vec4 = Eigen::Matrix<double, 4, 1>;
using Mat4 = Eigen::Matrix<double, 4, 4>;
using Vec3 = Eigen::Matrix<double, 3, 1>;

/// Pose eta = [x y z psi] in the inertial frame (m, m, m, rad).
using Pose = Vec4;
/// Body-frame speed nu = [u v w r] (m/s, m/s, m/s, rad/s).
using BodySpeed = Vec4;
/// Wrench tau = [X Y Z N] in the body frame (N, N, N, N m).
using Wrench = Vec4;

/// Column vector with at most kMaxThrusters entries, stored inline (never heap-allocates).
using ThrusterVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxThrusters, 1>;

/// Rotation J(psi) of eq. 3: maps body speed to inertial pose rate.
inline Mat4 kinematic_jacobian(double psi) {
  const double c = std::cos(psi), s = std::sin(psi);
  Mat4 j = Mat4::Zero();
  j(0, 0) = c;
  j(0, 1) = -s;
  j(1, 0) = s;
  j(1, 1) = c;
  j(2, 2) = 1.0;
  j(3, 3) = 1.0;
  return j;
}

/// Inertial current [cx cy cz] expressed in the body frame as a 4-DOF speed [u v w 0] (eq. 5).
inline BodySpeed current_in_body(const Vec3& current_inertial, double psi) {
  const double c = std::cos(psi), s = std::sin(psi);
  BodySpeed out;
  out << c * current_inertial.x() + s * current_inertial.y(), -s * current_inertial.x() + c * current_inertial.y(),
      current_inertial.z(), 0.0;
  return out;
}

}  // namespace hov
