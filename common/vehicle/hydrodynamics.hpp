#pragma once
// The 4-DOF hydrodynamic model of the Deep-sea Warrior HOV (paper eq. 22-26, NOTES item 5),
// written linear in its parameters so that the simulator (the "truth") and the adaptive dynamics
// controller (eq. 30-31) share one definition.
//
//   M nu_r' + C_RB(nu_r) nu_r - f(nu_r) = tau                                    (eq. 22, 26)
//
// with nu_r = [u v w r] the speed through the water (Fossen's relative-velocity form, exact for an
// irrotational current that is constant in the inertial frame),
//   M    = [[m11 0 0 0], [0 m22 0 m24], [0 0 m33 0], [0 m24 0 m44]]
//          m11 = m - X_udot, m22 = m - Y_vdot, m33 = m - Z_wdot, m44 = I_z - N_rdot, m24 = -Y_rdot
//   C_RB(nu_r) nu_r = m [-v r, u r, 0, 0]          (the rigid-body terms m(u' - vr), m(v' + ur) of eq. 26)
//   f(nu_r) = sum_k c_k * 1e-3 * (rho/2) L^p_k * monomial_k(nu_r)   (the velocity derivatives of eq. 26)
//
// All parameters are stored in the paper's units: non-dimensional ("primed") values times 10^3,
// i.e. SI = theta' * 1e-3 * (rho/2) L^p with p the power of L the term carries (eq. 26: 2 for forces
// from two speeds, one more per yaw-rate factor, one more in the yaw-moment equation). This puts all
// parameters of the adaptive law at the same order of magnitude (tens to hundreds).
//
// Deviations from the printed eq. 26, documented in docs/MODEL.md: terms proportional to forward speed
// (Y'_v u v, Y'_r u r, Z'_w u w, N'_v u v, N'_r u r) use |u| so the model stays dissipative when the
// vehicle backs; the rigid-body Coriolis uses the speed through the water; Z'_|w| u|w| (37.25) is
// kept as printed (even in w, it is no damping of w; about 150 N at u = w = 0.3 m/s), and the second
// Z'_ww of the paper's list (-116.17) is left out: it repeats Z'_wdot (-116.125) to 0.04 %, a
// misprint of the added mass, not a velocity term eq. 26 has room for; the cross-flow
// factors (v^2 + w^2)^1/2 of eq. 26 are simplified to |v| (sway) and |w| (heave), i.e. the
// terms v|v|, |v|w, w|w| of the usual submarine equations.
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "core/types.hpp"

namespace hov::vehicle {

constexpr int kInertiaParams = 6;  ///< m11 m22 m33 m44 m24 m_rb
constexpr int kMaxHydroParams = 40;
constexpr std::size_t kNumHydroTerms = 25;  ///< velocity terms of eq. 26 in the model

/// One velocity-derivative term of eq. 26.
enum class Monomial { kUAbsU, kVV, kWW, kUW, kVR, kRR, kAbsUV, kAbsUR, kVAbsV, kVAbsR, kRAbsR, kVW, kAbsUW, kUAbsW, kWAbsW, kAbsVW, kAbsVR };

struct HydroTermSpec {
  const char* name;  ///< key in the vehicle file, e.g. "Y_vv" for Y'_{v|v|}
  int dof;           ///< 0 X, 1 Y, 2 Z, 3 N
  int length_power;  ///< p in (rho/2) L^p
  Monomial monomial;
  const char* formula;  ///< human-readable monomial, for docs and errors
};

/// The terms the model knows (their order is the order of the parameter vector).
const std::array<HydroTermSpec, kNumHydroTerms>& hydro_terms();
/// Names of the parameter vector's entries, in order: m11 m22 m33 m44 m24 m_rb, then the terms' keys
/// (the same for every vehicle).
const std::vector<std::string>& parameter_names();

using ParameterVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kInertiaParams + kMaxHydroParams, 1>;
using Regressor = Eigen::Matrix<double, 4, Eigen::Dynamic, 0, 4, kInertiaParams + kMaxHydroParams>;

/// |primed coefficient| bound (x 10^3 non-dimensional, added mass and damping): 30 times the
/// largest of the paper's (337); beyond, the model is not a vehicle and the RK4 step overflows.
inline constexpr double kMaxPrimedCoefficient = 1e4;

struct VehicleParams {
  std::string name = "deep_sea_warrior";
  double mass = 20000.0;        ///< kg (in air; neutrally buoyant, eq. 26 has no restoring terms)
  double length = 9.3;          ///< m
  double width = 3.0;           ///< m
  double height = 4.0;          ///< m
  double water_density = 1025;  ///< kg/m^3
  double yaw_inertia = 0.0;     ///< kg m^2; 0 = from a uniform box: m (L^2 + W^2) / 12
  // acceleration derivatives, primed x 10^3 (NOTES item 5)
  double X_udot = -21.12, Y_vdot = -132.206, Y_rdot = 1.827, Z_wdot = -116.125, N_vdot = 1.827, N_rdot = -4.916;
  std::array<double, kNumHydroTerms> velocity_coefficients{};  ///< in hydro_terms() order, primed x 10^3

  static VehicleParams from_yaml(const ConfigNode& node);
  static VehicleParams load(const std::filesystem::path& path);
  double box_yaw_inertia() const { return mass * (length * length + width * width) / 12.0; }
};

/// The model in linear-in-parameters form: tau = Phi(nu_dot, nu_r) theta.
class HydrodynamicModel {
 public:
  /// Throws std::invalid_argument on non-physical parameters (mass <= 0, M not positive definite).
  void configure(const VehicleParams& params);

  int num_parameters() const { return static_cast<int>(theta_.size()); }
  const ParameterVector& parameters() const { return theta_; }
  /// Names of the parameters, in order.
  const std::string& parameter_name(int i) const { return parameter_names()[static_cast<std::size_t>(i)]; }

  /// SI scale of each parameter: SI value = theta' * scale.
  const ParameterVector& scales() const { return scale_; }

  /// Regressor Phi (4 x P) such that Phi theta = M nu_dot + C_RB(nu_r) nu_r - f(nu_r). Writes into
  /// `out` (resized within its fixed capacity: no heap allocation).
  void regressor(const BodySpeed& acceleration, const BodySpeed& speed_through_water, Regressor& out) const;

  /// M (SI) from a parameter vector.
  Mat4 mass_matrix(const ParameterVector& theta) const;
  /// C_RB(nu_r) nu_r - f(nu_r) (SI) from a parameter vector: the non-inertial part of the wrench.
  Wrench velocity_wrench(const ParameterVector& theta, const BodySpeed& speed_through_water) const;

  /// d(C_RB(nu_r) nu_r - f(nu_r)) / d nu_r (SI) for a parameter vector: the Jacobian of
  /// velocity_wrench, with d|x|/dx taken as sign(x) (0 at x = 0: the model is not differentiable
  /// there; the NMPC's Gauss-Newton iteration needs only a consistent choice).
  Mat4 velocity_wrench_jacobian(const ParameterVector& theta, const BodySpeed& speed_through_water) const;

  /// nu_r' for the true parameters: M^-1 (tau - C_RB nu_r + f).
  BodySpeed acceleration(const Wrench& tau, const BodySpeed& speed_through_water) const;

  const Mat4& mass_matrix() const { return mass_; }
  const Mat4& mass_matrix_inverse() const { return mass_inverse_; }

 private:
  ParameterVector theta_;
  ParameterVector scale_;
  Mat4 mass_ = Mat4::Identity();
  Mat4 mass_inverse_ = Mat4::Identity();
};

}  // namespace hov::vehicle
