#pragma once
// Ocean current observer (paper section 2.5, eq. 32; NOTES item 8).
//
// Continuous model, per DOF i in {x, y, z, psi} (heading errors wrapped to (-pi, pi]):
//     x2 = eta - eta_hat                          position estimation error (the innovation)
//     eta_hat' = J(psi) nu_r + x1 + Kp x2         nu_r: measured speed through the water (body)
//     x1'      = Ki x2
// With the plant eta' = J(psi) nu_r + eta_E', eta_E' = c the inertial current, the error obeys
//     x1' = Ki x2,   x2' = -x1 - Kp x2 + c                                         (eq. 32)
// so x1 -> c: the estimate is x1 (xyz). The fourth channel estimates a yaw-rate bias (the
// current has none, eq. 5); it is decoupled from xyz (J uses the MEASURED heading) and is
// available as heading_rate_estimate(). From c to x1: Ki / (s^2 + Kp s + Ki), i.e.
// omega_n = sqrt(Ki), zeta = Kp / (2 sqrt(Ki)).
//
// Discretisation (exact sampled-data form, stable for any dt and any positive gains). Let the
// state be (x2, x1) per DOF and, over one period [t_{k-1}, t_k], the apparent current
//     d = (eta_k - eta_{k-1} - Delta_kin) / dt,
//     Delta_kin = integral of J(psi) nu_r dt  (u, v, w, r averaged over the two samples; heading
//                 assumed linear between the two measured headings, which integrates the rotation
//                 exactly: dt sinc(dpsi/2) R(psi_{k-1} + dpsi/2) [u v]).
// Holding d and the gains constant over the period, the continuous error system is integrated
// exactly:  [x2; x1]_k = Phi [x2; x1]_{k-1} + Gamma d,  Phi = exp(A dt), A = [-Kp -1; Ki 0],
// Gamma = A^-1 (Phi - I) [1; 0] = [-Phi_12; 1 - Phi_22]  (closed form, no matrix functions).
// For a constant current and constant speeds this reproduces the continuous observer exactly at
// the samples. eta_hat_k = eta_k - x2_k.
//
// Plain PI (Type::kPi): constant Kp, Ki (paper: 1, 1 -> zeta = 0.5: about 16 % overshoot and
// about 8 s to the 2 % band for a current step).
//
// Adaptive PI (Type::kAdaptivePi), this project's design (the paper gives none). The gains are
// parametrised by the two real closed-loop poles -lambda_f (fixed, fast) and -lambda_s(t)
// (adapted, slow), lambda_s in [lambda_min, lambda_max], lambda_max <= lambda_f:
//     Kp = lambda_f + lambda_s,  Ki = lambda_f lambda_s,
//     omega_n = sqrt(lambda_f lambda_s),  zeta = (lambda_f + lambda_s) / (2 omega_n) >= 1.
// Adaptation of the slow pole (natural frequency) by the normalised translational innovation,
// with leakage back to the nominal value:
//     xbar' = (x2_xyz - xbar) / tau_f                    low-pass filtered innovation
//     rho = |xbar| / e_ref,   g(rho) = rho^2 / (1 + rho^2)
//     lambda_s' = gamma g(rho) (lambda_max - lambda_s) - sigma (lambda_s - lambda_min)
// A current change produces a persistent innovation of one sign, which the filter keeps, while
// white position-measurement noise is averaged out; e_ref is the noise floor: innovations well
// inside it hardly move the gains, large ones drive them toward lambda_max, and the leakage
// sigma relaxes them back. Set e_ref to about 3 x the std of the position noise (0.05 m by
// default). Both ODEs are integrated exactly over each period (rho frozen), so lambda_s stays in
// [lambda_min, lambda_max] by construction. x, y and z share lambda_s; the heading channel keeps
// the nominal gains. At the nominal gains the noise gain of the estimate (H2 norm^2 of
// Ki s / (s^2 + Kp s + Ki), = Ki^2 / (2 Kp) with the one-sided convention, 0.45 against 0.5
// for the paper's plain PI; the ratio is what matters).
// No-overshoot property: for every lambda_s the line x2 = -(x1 - c)/lambda_f is the slow
// eigenvector of the error system (the same line for all gains, since lambda_f is fixed), and
// the sector between it and x2 = 0 is invariant under the exact flow for any gain schedule. A
// current step from a settled state starts on the sector's edge (x2 = 0), so each component of
// the estimate approaches the new current monotonically: no overshoot, whatever lambda_s does.
//
// Calling convention: reset(eta0) at the instant of eta0, then one step() per period dt with the
// measurement at the end of that period. A first step() after reset() whose pose equals the reset
// pose exactly is taken as the same instant (it only latches the speed), so calling step() at the
// reset instant is harmless too. Non-finite measurements are ignored (estimate held; the next
// finite sample re-latches).
//
// Restarts and gaps (docs/ARCHITECTURE.md, "Restart into the running vehicle"). reset(eta) is a
// cold start: the estimate starts at 0 (the in-process runner, and a stack at state 0). Joining a
// vehicle that is already moving, warm_start(eta) instead takes the apparent current d of the first
// whole period after eta as the estimate (x1 = d, x2 = 0): for a constant current and speeds d is
// the current exactly (eq. 32's steady state), otherwise it is off by the period's unmodelled
// acceleration, O(dt). warming() is true until that period has been measured. A gap in the
// measurements (samples lost, the observer paused) is resync(): the next step() only latches the
// pose and speed, x2 = 0 (eta_hat = eta there), and x1 and the gains are kept, so the estimate goes
// on from where it was instead of treating the gap's displacement as one period's.
//
// Design rules: configure() may allocate and throws std::invalid_argument on bad parameters;
// reset()/step()/queries never allocate, never throw, and are deterministic.
#include <cstdint>

#include "core/config.hpp"
#include "core/types.hpp"

namespace hov::obs {

/// Bounds on what a scenario may say of the observer (ObserverParams::from_yaml).
inline constexpr double kMaxObserverGain = 1e3;          ///< poles (rad/s), Kp (1/s), Ki (1/s^2), rates, scales
inline constexpr double kMaxObserverTimeConstant = 1e6;  ///< s: innovation_filter

struct ObserverParams {
  enum class Type { kPi, kAdaptivePi };
  Type type = Type::kAdaptivePi;

  // Type::kPi: constant gains (paper: Kp = Ki = 1).
  double kp = 1.0;  ///< > 0 (1/s)
  double ki = 1.0;  ///< > 0 (1/s^2)

  // Type::kAdaptivePi (see the header comment):
  double fast_pole = 3.0;          ///< lambda_f (rad/s), > 0
  double slow_pole_min = 0.6;      ///< lambda_min (rad/s), > 0: nominal (relaxed) slow pole
  double slow_pole_max = 2.5;      ///< lambda_max (rad/s), lambda_min <= lambda_max <= lambda_f
  double innovation_scale = 0.05;  ///< e_ref (m), > 0: noise floor, ~3 x position-noise std
  double innovation_filter = 0.5;  ///< tau_f (s), >= 0: innovation low-pass (0: none)
  double adaptation_rate = 5.0;    ///< gamma (1/s), >= 0
  double leakage = 0.3;            ///< sigma (1/s), > 0

  /// Reads {type: pi, kp: 1, ki: 1} or {type: adaptive_pi, fast_pole: 3, slow_pole_min: 0.6,
  /// slow_pole_max: 2.5, innovation_scale: 0.05, innovation_filter: 0.5, adaptation_rate: 5,
  /// leakage: 0.3}. Only the
  /// keys of the chosen type are accepted. Throws hov::ConfigError naming the file and key.
  static ObserverParams from_yaml(const ConfigNode& node);
};

/// Throws std::invalid_argument describing the first bad parameter.
void validate(const ObserverParams& params);

class CurrentObserver {
 public:
  /// Default: ObserverParams{} at dt = 0.1 s (the paper's sampling time).
  CurrentObserver() { configure(ObserverParams{}, 0.1); }
  /// Validates (std::invalid_argument, also for dt not finite and > 0), then reset(zero pose).
  void configure(const ObserverParams& params, double dt);
  /// eta_hat = eta, x1 = 0, gains back to nominal.
  void reset(const Pose& eta);
  /// reset(eta), then the first whole period after eta sets the estimate (see the header comment).
  void warm_start(const Pose& eta);
  /// True after warm_start() until the estimate has been set from a measured period.
  bool warming() const { return warm_start_; }
  /// A gap before the next measurement: it is latched, not integrated (estimate and gains kept).
  void resync();
  /// One step of period dt: measured pose eta and measured speed through the water nu_r (body
  /// frame). Returns the inertial current estimate [cx cy cz] (= x1 xyz).
  const Vec3& step(const Pose& eta, const BodySpeed& speed_through_water);
  const Vec3& estimate() const { return estimate_; }
  /// Translational gains now (equal to kp / ki for plain PI).
  double kp_now() const { return kp_; }
  double ki_now() const { return ki_; }
  /// x1 of the heading channel: the yaw rate not explained by the measured r, i.e. the estimate
  /// of psi' - r_measured (rad/s; minus a gyro bias, zero for a consistent measurement).
  double heading_rate_estimate() const { return x1_(3); }
  /// Current position estimate eta_hat (heading wrapped).
  Pose eta_hat() const;
  /// The innovation x2 = eta - eta_hat at the last sample.
  const Vec4& innovation() const { return x2_; }

 private:
  struct Discrete {
    double phi11, phi12, phi21, phi22, gamma1, gamma2;
  };
  static Discrete discretise(double kp, double ki, double dt);
  /// The end of a measured period: the estimate from x1, the measurement kept for the next one.
  const Vec3& finish_step(const Pose& eta, double psi, const BodySpeed& nu);
  void set_translational_gains(double slow_pole);

  ObserverParams params_{};
  double dt_ = 0.1;
  // Heading channel: fixed gains.
  Discrete heading_{};
  // Translational channels: gains of the current slow pole.
  Discrete trans_{};
  double slow_pole_ = 0.0;
  double kp_ = 1.0, ki_ = 1.0;

  double filter_gain_ = 1.0;  ///< 1 - exp(-dt / tau_f)
  Vec3 innovation_filtered_ = Vec3::Zero();
  Vec4 x1_ = Vec4::Zero();
  Vec4 x2_ = Vec4::Zero();
  Pose eta_prev_ = Pose::Zero();
  BodySpeed nu_prev_ = BodySpeed::Zero();
  bool have_prev_speed_ = false;
  bool first_after_reset_ = true;
  bool need_latch_ = false;
  bool warm_start_ = false;
  Vec3 estimate_ = Vec3::Zero();
};

}  // namespace hov::obs
