#pragma once
// Adaptive dynamics controller (paper section 2.4, eq. 27-31) in the Slotine-Li form (NOTES item 4),
// with adaptation gains normalised per parameter.
//
// Sign convention. The paper prints e_c = v_c - v with tau = Phi theta_hat - Kd s, for which -Kd s is
// not restoring. We use the speed error  e = nu_r - v_c  (measured speed through the water minus the
// commanded one), so that -Kd s opposes the error:
//   reference speed      nu_ref  = v_c - Lambda * integral(e)           (so s = nu_r - nu_ref)
//   sliding variable     s       = e + Lambda * integral(e)              (eq. 29 for a first-order plant)
//   control law          tau     = Phi(nu_ref', nu_r) theta_hat - Kd s   (eq. 30)
//   adaptation           theta_hat' = -Gamma Phi^T s                     (eq. 31)
// with nu_ref' = v_c' - Lambda e and Phi theta = M nu_ref' + C_RB(nu_r) nu_r - f(nu_r) the model of
// hydrodynamics.hpp. With V = 0.5 s'Ms + 0.5 theta~' Gamma^-1 theta~ this gives V' = -Kd s's <= 0 for
// every constant, symmetric, positive definite Gamma (here diagonal).
// The paper's eq. 29 writes s = e' + 2 Lambda e + Lambda^2 int(e), the surface of a second-order plant;
// the vehicle's speed dynamics are first order, so the first-order surface above is the consistent one.
//
// The command derivative v_c' is an input (the kinematics controller's own: the MPC's increment
// dv_0 / T, eq. 20-21, or the traditional law's stated filter), not a difference of commands.
//
// Normalised adaptation gains. Table 1's Gamma = 1 acts on a regressor in SI units: one pi/2
// heading step moved the yaw-inertia estimate by about 1e5 against a nominal 9.38 (primed), i.e.
// straight onto its projection bound. Instead each parameter i has a rate gamma_i (1/s) in relative
// units. With the characteristic motion of the vehicle (acceleration a*, speed nu*, sliding s*: all
// > 0, per DOF) the characteristic size of parameter i's regressor column times the sliding is
//   P_i = sum_d |Phi_{d,i}(a*, nu*)| s*_d                                  (N m/s per primed unit)
// and
//   Gamma_ii = gamma_i |theta_nom,i| / P_i,
// so that the relative estimate rho_i = theta_hat_i / |theta_nom,i| obeys
//   rho_i' = -gamma_i (Phi_i^T s) / P_i :
// when the motion that excites parameter i and the sliding are at their characteristic sizes (and
// aligned), the estimate moves by gamma_i of its nominal size per second; slower motion or a
// smaller error moves it proportionally less. gamma_i = 0 freezes parameter i; a parameter whose
// nominal value is 0 never adapts (its projection interval is empty too). Gamma stays constant,
// diagonal and positive, so the Lyapunov argument above holds unchanged.
// Optional sigma-modification (leakage sigma, 1/s): theta_hat' = -Gamma Phi^T s - sigma (theta_hat -
// theta_nom), which keeps the estimate near the nominal model where the motion does not excite it
// (V' <= -Kd s's - sigma theta~' Gamma^-1 (theta_hat - theta_nom): bounded, not asymptotic). Off by
// default: it stops the estimates short of the truth (docs/RESULTS.md, "Adaptation", measures it).
// Anti-windup: while the allocator reports saturation, the integral and the adaptation are frozen
// (anti_windup); with anti_windup_per_axis only on the axes whose wrench was not delivered: the
// integral of a saturated axis d holds, and the adaptation uses the sliding with s_d set to 0, so the
// delivered axes go on learning.
//
// Gains from bandwidth (beyond the paper; key `bandwidth`). Table 1's Kd = 100 N/(m/s) against the
// vehicle's 28-68 t of inertia (added mass included) puts the speed loop's pole at about 0.002-0.004
// rad/s: the inner loop is then model feed-forward and a steady error stays. With an exact model the
// closed loop of axis d is M_dd s_d' = -Kd_d s_d (the coupling m24 neglected), and with x = int(e_d),
// s_d = x' + Lambda_d x:
//     M_dd x'' + (M_dd Lambda_d + Kd_d) x' + Kd_d Lambda_d x = 0,
// i.e. omega_n^2 = a Lambda_d and 2 zeta omega_n = a + Lambda_d with a = Kd_d / M_dd. For a stated
// bandwidth omega_n,d (rad/s) and damping zeta >= 1 (real poles: the integral does not overshoot):
//     Kd_d     = M_dd omega_n,d (zeta + sqrt(zeta^2 - 1))
//     Lambda_d =      omega_n,d (zeta - sqrt(zeta^2 - 1))
// (zeta = 1: a double pole at -omega_n,d, Kd_d = M_dd omega_n,d, Lambda_d = omega_n,d). M_dd is the
// diagonal of the nominal model's mass matrix (rigid body + added mass), computed at configure time;
// kd_axis() and lambda_axis() report the result. Without `bandwidth` every axis has Table 1's
// scalar Kd and Lambda (the paper's law, bit for bit).
// Parameter projection keeps each estimate within nominal +/- bound * |nominal| (and the inertias
// m11..m44 and the rigid-body mass m_rb above 0.1 x nominal), applied after each adaptation step.
// An update that is not finite (an overflow from extreme but finite inputs) is skipped.
#include <array>
#include <map>
#include <string>

#include "allocation/allocator.hpp"
#include "core/config.hpp"
#include "core/types.hpp"
#include "vehicle/hydrodynamics.hpp"

namespace hov::dyn {

/// Bounds on what a scenario may say of the adaptive law (AdaptiveParams::from_yaml).
inline constexpr double kMaxAdaptationRate = 10.0;  ///< gamma_i (1/s): 10 x the nominal size per second
/// bandwidth omega_n (rad/s): above 5 the 0.1 s loop no longer resolves the pole (omega T > 0.5)
inline constexpr double kMinBandwidth = 0.01, kMaxBandwidth = 5.0;

struct AdaptiveParams {
  double lambda = 1.0;   ///< Lambda (1/s), Table 1
  double kd = 100.0;     ///< Kd (N per m/s, N m per rad/s), Table 1; traditional baseline 25000
  /// projection half-width as a fraction of |nominal|: 2 lets a coefficient the model got wrong by
  /// the default model error (50 % damping) reach the truth with room to spare (docs/RESULTS.md)
  double parameter_bound = 2.0;
  /// gamma_i (1/s) of every parameter, and per-parameter values by name (m11 m22 m33 m44 m24 m_rb,
  /// then the velocity terms' keys of the vehicle file, e.g. X_uu).
  double adaptation_rate = 0.05;
  std::map<std::string, double> adaptation_rates;
  /// The characteristic motion that normalises the gains (per DOF u v w r): speed nu* (m/s, rad/s)
  /// of the polygon's legs and turns, acceleration a* (m/s^2, rad/s^2) the MPC's increment limits / T,
  /// sliding s* (m/s, rad/s) a tracking error worth learning from.
  Vec4 characteristic_speed = (Vec4() << 0.3, 0.3, 0.3, 0.1).finished();
  Vec4 characteristic_acceleration = (Vec4() << 0.1, 0.05, 0.1, 0.1).finished();
  Vec4 characteristic_sliding = (Vec4() << 0.05, 0.05, 0.05, 0.05).finished();
  /// sigma (1/s) of the sigma-modification theta_hat' = -Gamma Phi^T s - sigma (theta_hat - theta_nom):
  /// a leak back to the nominal model (0: none, the paper's law).
  double leakage = 0.0;
  bool adapt = true;
  bool anti_windup = true;
  /// Freeze the integral and the adaptation only on the saturated axes (header).
  bool anti_windup_per_axis = false;
  /// omega_n per axis u v w r (rad/s); all 0: not set (kd and lambda apply). Header, "Gains from bandwidth".
  Vec4 bandwidth = Vec4::Zero();
  double damping = 1.0;  ///< zeta >= 1 of the bandwidth design
  static AdaptiveParams from_yaml(const ConfigNode& node);
  /// gamma_i of parameter `name`.
  double rate_of(const std::string& name) const;
};

/// Per axis u v w r (the first four rows X Y Z N of the normalised wrench): |unallocated_d| above
/// alloc::kSaturationTolerance, the per-axis anti-windup's flags. Any range of doubles.
template <class Values>
std::array<bool, 4> saturated_axes(const Values& unallocated) {
  std::array<bool, 4> saturated{};
  std::size_t d = 0;
  for (double u : unallocated) {
    if (d < saturated.size()) saturated[d++] = std::abs(u) > alloc::kSaturationTolerance;
  }
  return saturated;
}

struct DynamicsOutput {
  Wrench wrench = Wrench::Zero();           ///< tau = [X Y Z N] (N, N m)
  BodySpeed sliding = BodySpeed::Zero();    ///< s
  BodySpeed speed_error = BodySpeed::Zero();  ///< e = nu_r - v_c
};

class AdaptiveDynamicsController {
 public:
  /// `nominal` supplies the initial parameter estimate and the gains' normalisation; dt is the
  /// control period (s). Throws std::invalid_argument on bad parameters.
  void configure(const AdaptiveParams& params, const vehicle::HydrodynamicModel& nominal, double dt);
  void reset();
  /// After a pause of the loop (a safety stop, a restart upstream): the integral of the speed error
  /// restarts, so it does not wind up over the pause; the adaptive estimate theta_hat is kept (it is
  /// what the controller has learnt of the vehicle).
  void resume();
  /// speed_command: v_c (body, through the water); command_rate: v_c' (the kinematics controller's);
  /// speed_through_water: measured nu_r; actuator_saturated: the allocator could not deliver the last
  /// demand (freezes integral and adaptation). Never allocates; non-finite inputs give a zero wrench
  /// and leave the estimate and the integral untouched.
  const DynamicsOutput& step(const BodySpeed& speed_command, const BodySpeed& command_rate,
                             const BodySpeed& speed_through_water, bool actuator_saturated = false);
  /// The same with the saturation per axis (u v w r: true where the allocator did not deliver the
  /// axis' wrench); the whole vector's "any" is the flag above unless anti_windup_per_axis.
  const DynamicsOutput& step(const BodySpeed& speed_command, const BodySpeed& command_rate,
                             const BodySpeed& speed_through_water, const std::array<bool, 4>& saturated_axes);
  /// Kd_d and Lambda_d per axis in effect (Table 1's scalars, or from the bandwidth).
  const Vec4& kd_axis() const { return kd_; }
  const Vec4& lambda_axis() const { return lambda_; }
  const vehicle::ParameterVector& parameters() const { return theta_; }
  /// Gamma_ii (primed units per (N m/s) s).
  const vehicle::ParameterVector& gains() const { return gain_; }
  /// Parameter i sits on its projection bound (after the last step); never for a parameter with
  /// an empty interval (nominal 0, or parameter_bound 0: it cannot move at all).
  bool at_bound(int i) const {
    return theta_max_(i) > theta_min_(i) && (theta_(i) <= theta_min_(i) || theta_(i) >= theta_max_(i));
  }
  const AdaptiveParams& params() const { return params_; }

 private:
  AdaptiveParams params_;
  const vehicle::HydrodynamicModel* model_ = nullptr;
  double dt_ = 0.1;
  vehicle::ParameterVector theta_, theta_min_, theta_max_, gain_, update_;
  vehicle::Regressor regressor_;
  BodySpeed integral_ = BodySpeed::Zero();
  Vec4 kd_ = Vec4::Zero(), lambda_ = Vec4::Zero();
  DynamicsOutput output_;
};

}  // namespace hov::dyn
