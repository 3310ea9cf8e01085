#pragma once
// Path governor (issue 31, "Fault-aware kinematics"): the reference re-timed and re-headed to what
// the vehicle can still do. The reference (polygon, helix, waypoints) fixes a path p_d(tau) and a
// heading psi_d(tau); the paper runs it on the clock, tau = t. After a fault the kinematics MPC's
// speed limits (kin::SpeedEnvelope: |u| <= u_lim, |v| <= v_lim, |w| <= w_lim through the water) may
// no longer allow the reference's speed at its heading (both main thrusters lost: u_lim ~ 0, and
// every leg but the vertical one needs surge). Left on the clock, the reference runs away.
//
// Feasibility. At path speed ratio sigma (tau' = sigma) the water-relative inertial velocity the
// vehicle must make is r = sigma p_d'(tau) - c_hat (c_hat: the observer's current). At heading psi
// its body components are u = r_h . (cos psi, sin psi), v = r_h . (-sin psi, cos psi), w = r_z, and
// the load of the limits is
//     L(psi, sigma) = max(|u| / u_lim, |v| / v_lim, |w| / w_lim).
// With r_h = rho (cos theta, sin theta) and phi = psi - theta,
//     max(|cos phi| / u_lim, |sin phi| / v_lim) >= 1 / sqrt(u_lim^2 + v_lim^2),
// with equality at tan phi* = v_lim / u_lim (where the two ratios meet; any other phi raises one of
// them), so the best heading's load is L*(sigma) = max(rho(sigma) / sqrt(u_lim^2 + v_lim^2), |w| / w_lim)
// at psi* in {theta + phi*, theta - phi*, theta + pi + phi*, theta + pi - phi*}.
// Policy, each control period k (at clock t_k, path time tau_k = t_k - lag_k):
//  1. L(psi_d, 1) <= margin: the reference as it is (sigma = 1, psi = psi_d); while this holds the
//     preview is the generator's, bit for bit (lag stays 0, tau = t exactly).
//  2. Otherwise the heading is governed: psi = the psi* closest to the previous governed heading (the
//     vehicle's at the first), and sigma = the largest value in [0, 1] with L*(sigma) <= margin
//     (bisection; L* is convex in sigma: rho is the norm of an affine function). Each preview point i
//     (path time tau + i sigma T_p) gets its own psi*_i from its own r_i + k_p (p_d(tau) - p) (a
//     guidance term: the drivable axes are turned toward where the vehicle's offset closes, which is
//     how an underactuated vehicle corrects what its lost axis cannot), chained to point i-1's, with
//     zero heading rate; its pose rate is sigma p_d'.
//  3. Path following: while governed, a vehicle behind its reference point slows the path down,
//       sigma <- sigma clamp(1 + e_at / wait_distance, 0, 2),   e_at = (p - p_d(tau)) . t_hat
//     (t_hat the path's unit tangent, e_at < 0 behind; a vehicle ahead, drifting on an axis it
//     cannot drive any more, draws the path along at up to twice its pace), so the along-track error cannot build up
//     (the vehicle cannot always close it: surge may be gone) and the MPC is left the cross-track
//     error, which the governed heading's sway can correct without turning.
//  4. lag_k+1 = lag_k + (1 - sigma_k) T. No catch-up: a re-timed reference follows the path at the
//     speed the vehicle can make (the metric for it is the distance to the path, not to p_d(t)).
// step() never allocates, never throws; the same inputs give the same preview.
#include "core/config.hpp"
#include "core/types.hpp"
#include "reference/reference.hpp"

namespace hov::ref {

struct GovernorParams {
  bool enabled = false;
  double margin = 0.8;  ///< the share of the speed limits the governed reference may load, (0, 1]
  double wait_distance = 2.0;  ///< m: an along-track lag of this much stops the governed path (> 0)
  double position_gain = 0.1;  ///< k_p (1/s) of the governed heading's guidance, [0, 10]
  /// Keys enabled, margin, wait_distance, position_gain; finish() called.
  static GovernorParams from_yaml(const ConfigNode& node);
};

struct GovernorInput {
  double time = 0.0;                     ///< t_k (s)
  double heading = 0.0;                  ///< the vehicle's psi (rad): the first governed heading's neighbour
  Vec3 position = Vec3::Zero();          ///< the vehicle's p (m): its along-track lag slows a governed path
  Vec3 current_estimate = Vec3::Zero();  ///< c_hat, inertial (m/s)
  Vec4 speed_limit = Vec4::Constant(1e9);  ///< u_lim v_lim w_lim (r unused) through the water (m/s)
};

class PathGovernor {
 public:
  /// The generator must outlive the governor. Throws std::invalid_argument on bad parameters.
  void configure(const GovernorParams& params, const ReferenceGenerator& generator, double control_period);
  void reset();
  /// The preview of step k: count points spaced `spacing` (s) along the governed path, then the path
  /// time advances by sigma T.
  void step(const GovernorInput& input, double spacing, int count, ReferencePreview& out);
  double lag() const { return lag_; }               ///< t - tau (s)
  double speed_ratio() const { return sigma_; }     ///< sigma of the last step
  bool heading_governed() const { return governed_; }

 private:
  double load(const Vec3& required, double heading, const Vec4& limit) const;
  double best_load(const Vec3& required, const Vec4& limit) const;
  double best_heading(const Vec3& required, const Vec4& limit, double neighbour) const;

  GovernorParams params_;
  const ReferenceGenerator* generator_ = nullptr;
  double dt_ = 0.1;
  double lag_ = 0.0;
  double sigma_ = 1.0;
  bool governed_ = false;
  bool have_heading_ = false;
  double heading_ = 0.0;
};

}  // namespace hov::ref
