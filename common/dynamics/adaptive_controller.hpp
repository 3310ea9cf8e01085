#pragma once
// Adaptive dynamics controller (paper section 2.4, eq. 27-31) in the Slotine-Li form (NOTES item 4).
//
// Sign convention. The paper prints e_c = v_c - v with tau = Phi theta_hat - Kd s, for which -Kd s is
// not restoring. We use the speed error  e = nu_r - v_c  (measured speed through the water minus the
// commanded one), so that -Kd s opposes the error:
//   reference speed      nu_ref  = v_c - Lambda * integral(e)           (so s = nu_r - nu_ref)
//   sliding variable     s       = e + Lambda * integral(e)              (eq. 29 for a first-order plant)
//   control law          tau     = Phi(nu_ref', nu_r) theta_hat - Kd s   (eq. 30)
//   adaptation           theta_hat' = -Gamma Phi^T s                     (eq. 31)
// with nu_ref' = v_c' - Lambda e and Phi theta = M nu_ref' + C_RB(nu_r) nu_r - f(nu_r) the model of
// hydrodynamics.hpp. With V = 0.5 s'Ms + 0.5 theta~' Gamma^-1 theta~ this gives V' = -Kd s's <= 0.
// The paper's eq. 29 writes s = e' + 2 Lambda e + Lambda^2 int(e), the surface of a second-order plant;
// the vehicle's speed dynamics are first order, so the first-order surface above is the consistent one.
//
// Parameters are in the model's primed units (x 10^3), so Gamma = 1 (Table 1) is meaningful.
// Anti-windup: while the allocator reports saturation, the integral and the adaptation are frozen.
// Parameter projection keeps each estimate within nominal +/- bound * |nominal|.
#include "core/config.hpp"
#include "core/types.hpp"
#include "vehicle/hydrodynamics.hpp"

namespace hov::dyn {

struct AdaptiveParams {
  double lambda = 1.0;   ///< Lambda (1/s), Table 1
  double gamma = 1.0;    ///< Gamma, Table 1
  double kd = 100.0;     ///< Kd (N per m/s, N m per rad/s), Table 1; traditional baseline 25000
  double parameter_bound = 1.0;  ///< projection half-width as a fraction of |nominal|
  bool adapt = true;
  bool anti_windup = true;
  static AdaptiveParams from_yaml(const ConfigNode& node);
};

struct DynamicsOutput {
  Wrench wrench = Wrench::Zero();           ///< tau = [X Y Z N] (N, N m)
  BodySpeed sliding = BodySpeed::Zero();    ///< s
  BodySpeed speed_error = BodySpeed::Zero();  ///< e = nu_r - v_c
};

class AdaptiveDynamicsController {
 public:
  /// `nominal` supplies the initial parameter estimate; dt is the control period (s).
  void configure(const AdaptiveParams& params, const vehicle::HydrodynamicModel& nominal, double dt);
  void reset();
  /// After a pause of the loop (a safety stop, a restart upstream): the integral of the speed error
  /// and the command memory (for v_c') restart, so neither winds up over the pause nor turns the
  /// jump between the last command before it and the first after it into an acceleration; the
  /// adaptive estimate theta_hat is kept (it is what the controller has learnt of the vehicle).
  void resume();
  /// speed_command: v_c (body, through the water); speed_through_water: measured nu_r;
  /// actuator_saturated: the allocator could not deliver the last demand (freezes integral and adaptation).
  const DynamicsOutput& step(const BodySpeed& speed_command, const BodySpeed& speed_through_water,
                             bool actuator_saturated = false);
  const vehicle::ParameterVector& parameters() const { return theta_; }
  const AdaptiveParams& params() const { return params_; }

 private:
  AdaptiveParams params_;
  const vehicle::HydrodynamicModel* model_ = nullptr;
  double dt_ = 0.1;
  vehicle::ParameterVector theta_, theta_min_, theta_max_;
  vehicle::Regressor regressor_;
  BodySpeed integral_ = BodySpeed::Zero();
  BodySpeed previous_command_ = BodySpeed::Zero();
  bool has_previous_ = false;
  DynamicsOutput output_;
};

}  // namespace hov::dyn
