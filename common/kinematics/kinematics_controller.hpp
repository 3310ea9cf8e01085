#pragma once
// Kinematics controllers: from the pose error and the reference preview to the commanded speed
// through the water v_c (body frame, [u v w r]).
//
// 1. MPC (paper section 2.2, eq. 4-21), solved by QPSO as in the paper or exactly by a dense QP.
//
//   Speed synthesis (eq. 5-6): the relative reference speed is  v_d,i = J(psi_l,i)^-1 (eta_d,i' - c_hat),
//   with c_hat the observer's inertial current estimate [cx cy cz 0].
//   Linear error model (eq. 7-9), about the reference point i of the preview, at the linearisation
//   heading psi_l,i = psi_d,i + (psi(k) - psi_d(k)) (the paper: psi_l,i = psi_d,i; see
//   linearise_at_vehicle_heading):
//     eta~(i+1) = A_i eta~(i) + B_i (v(i) - v_d,i) + d_i   (linearised at psi_d,i + the present heading
//     error, see build_problem; the paper linearises at psi_d,i)
//     A_i = I + T dJ(psi)v/dpsi |_(psi_l,i, v_d,i)   (only column psi non-zero: [-u sin - v cos, u cos - v sin, 0, 0])
//     B_i = T J(psi_l,i)
//     d_i = eta_d,i + T eta_d,i' - eta_d,i+1       (zero on smooth legs; carries the heading steps)
//   Augmented state (eq. 10-11): xi = [eta~(k); v(k-1)], decision = the increments
//     Delta V = [dv_0 ... dv_{Nc-1}],  v(i) = v(k-1) + sum_{j <= min(i, Nc-1)} dv_j.
//   Condensed prediction (eq. 13): eta~(1..Np) = F + G Delta V.
//   Output (eq. 12): gamma(i) = [eta~(i); v~(i-1)], the pose error and the speed error v~ = v - v_d.
//   Cost (eq. 14, 17-18): sum_{i=1}^{Np} (||eta~(i)||^2_Q + ||v~(i-1)||^2_S) + sum_{j=0}^{Nc-1} ||dv_j||^2_R
//     + rho ||eps||^2_Q. The speed-error weight S is the part of eq. 14's output weight on the augmented
//     state's speed: it gives the 1 s horizon the damping it lacks (without it the MPC commands the
//     full yaw rate on a heading step and cannot stop in time); S = 0 is the bare printed cost.
//     The terminal "stability constraint" eta~(Np) = 0 (eq. 17) is softened to eta~(Np) = eps
//     (NOTES item 2): the term rho ||eps||^2_Q makes the terminal weight (1 + rho) Q on eta~(Np).
//     In QP form: 0.5 x'Hx + g'x with H = 2 (G' Qbar G + Rbar), g = 2 G' Qbar F.
//   Constraints (eq. 15-16, 19): v_min <= v(i) <= v_max and dv_min <= dv_j <= dv_max, i, j < Nc.
//   Receding horizon (eq. 20-21): v_c(k) = v_c(k-1) + dv_0*. The command's derivative, which the
//   adaptive dynamics controller needs for nu_ref' (eq. 30), is then exactly v_c'(k) = dv_0* / T
//   (the increment the MPC chose, within its bounds, not a difference of received commands).
//
// 2. Traditional law (the paper's baseline, NOTES item 10): v_c = J(psi)^-1 (eta_d' - k eta~) - c_hat_body,
//    with no speed or increment limits. It has no increment of its own: its v_c' is the stated filter
//      a(k) = a(k-1) + T / (tau + T) * ((v_c(k) - v_c(k-1)) / T - a(k-1)),   tau = traditional_rate_time_constant,
//    a first-order low pass of the difference (tau = 0: the plain difference, which turns a pi/2
//    heading step into a yaw acceleration of 15.7 rad/s^2 for one period).
//
// Whenever a command is held (solver failure, missing preview) its derivative is 0.
//
// 3. Beyond the paper (each part off by default; the paper's scenarios are unchanged bit for bit):
//  * Prediction step (key prediction_step = T_p, a multiple of the control period T). The model
//    steps above use T_p instead of T, so Np steps see Np T_p ahead (the polygon's corners,
//    known in advance, are met within the increment limits only if they are seen coming: a pi/2
//    heading step at 0.1 rad/s^2 takes about 8 s). With T_p > T the speed is a ramp between the
//    nodes (first-order hold): node i+1 = node i + dv_i, the speed over interval i is
//    node i + dv_i / 2, so the forced response of eta~(i+1) takes B_i / 2 for dv_i and B_i for
//    dv_j, j < i. The increment bound per model step is increment_max T_p / T, and the receding
//    horizon applies the ramp's first control period: v_c(k) = v_c(k-1) + dv_0 T / T_p, with
//    v_c'(k) = dv_0 / T_p (so every period's change is still within increment_max).
//  * Linearisation along the prediction (key linearise_along_prediction): over a long horizon the
//    heading changes (a corner's turn), and linearising every node at psi_d,i + the present heading
//    error puts the nodes after a heading step a whole step off. Node i is linearised instead at
//    psi_l,i = the heading the last plan predicts for it: psi_l,0 = psi(k), psi_l,i+1 = psi_l,i +
//    T_p (r_i + d_psi), r_i the yaw rate of the last plan's node i (v_c(k-1) plus its increments);
//    the model above holds with the per-node offset psi_l,i - psi_d,i in place of the common one.
//  * Offset-free tracking (key disturbance): an inertial drift d_hat = [dx dy dz dpsi] (m/s, rad/s)
//    on top of the observer's current, estimated from the one-step prediction error of the pose:
//      eta_pred(k) = eta(k-1) + T (J(psi(k-1)) v_c(k-1) + [c_hat(k-1); 0] + d_hat(k-1))
//      d_hat(k)    = sat_dmax( d_hat(k-1) + (eta(k) - eta_pred(k)) / tau_d )
//    (the heading component wrapped), and the MPC predicts with c_hat + d_hat in place of c_hat.
//    At rest on a leg, eta(k) = eta_pred(k) forces the drift the model misses (speed-loop error,
//    a current estimate's bias, a model error) into d_hat, so the MPC's steady state has zero pose
//    error: integral action on the pose, with time constant tau_d. Speed-loop lag in transients
//    leaks into d_hat too; tau_d (several seconds) and the bound d_max keep it a slow correction.
//  * Fault-aware limits (set_limits, fed by kin::SpeedEnvelope from the allocator's attainable
//    wrench): the speed and increment limits in effect are the configured ones narrowed to what
//    the thrusters can still do. When v_c(k-1) lies outside narrowed speed limits, node j's bound
//    becomes max(speed_max, v_c(k-1) - (j+1) dv_max) (and its mirror), so the QP stays feasible
//    and the command returns inside at the increment limit; with the ramp, the period's command is
//    also clamped into [min(speed_min, v_c(k-1) + dv_max), max(speed_max, v_c(k-1) - dv_max)] (dv_max
//    per period; a no-op inside the limits, where node 1 and v_c(k-1) are), with v_c' its change / T.
//    An axis narrowed to the floor (kMinSpeedLimit: the thrusters cannot drive it any more, e.g.
//    surge with both main thrusters lost) is not commanded: v_c(k-1) on it is the measured speed
//    through the water (KinematicsInput::speed_through_water), so the plan predicts the drift the
//    vehicle really has (coupling, current) instead of a speed nothing can make, and the dynamics
//    controller asks nothing of that axis.
#include <Eigen/Core>

#include <limits>

#include "core/config.hpp"
#include "core/random.hpp"
#include "core/types.hpp"
#include "optim/qpso.hpp"
#include "qp/dense_qp.hpp"
#include "kinematics/speed_envelope.hpp"
#include "reference/reference.hpp"

namespace hov::kin {

enum class KinematicsType { kQpsoMpc, kQpMpc, kTraditional };
const char* to_string(KinematicsType);

/// Bounds on what a scenario may say of the kinematics controller (KinematicsParams::from_yaml).
inline constexpr double kMaxWeight = 1e6;            ///< Q, S, R, rho (relative weights)
inline constexpr double kMinIncrementWeight = 1e-6;  ///< R > 0 keeps the QP strictly convex
inline constexpr double kMaxSpeedLimit = 5.0;        ///< |speed_min|, |speed_max|, increment_max (m/s, rad/s)
inline constexpr double kMaxRateTimeConstant = 100.0;  ///< traditional_rate_time_constant (s)
inline constexpr double kMaxPredictionStep = 2.0;      ///< prediction_step (s)
inline constexpr double kMaxDisturbanceTimeConstant = 1000.0;  ///< disturbance.time_constant (s)

struct KinematicsParams {
  KinematicsType type = KinematicsType::kQpsoMpc;
  int prediction_horizon = 10;  ///< Np (Table 1)
  int control_horizon = 10;     ///< Nc (Table 1)
  Vec4 pose_weight = (Vec4() << 1.0, 1.0, 1.0, 1.0).finished();         ///< Q diagonal (1/m^2, 1/rad^2)
  Vec4 speed_error_weight = (Vec4() << 10.0, 10.0, 10.0, 3.0).finished();  ///< S diagonal (s^2/m^2, s^2/rad^2)
  Vec4 increment_weight = (Vec4() << 1.0, 1.0, 1.0, 1.0).finished();    ///< R diagonal (s^2/m^2, s^2/rad^2)
  double terminal_weight = 10.0;  ///< rho of the softened terminal constraint
  Vec4 speed_min = (Vec4() << -1.6, -1.6, -2.0, -1.0).finished();      ///< m/s, rad/s (section 4.2)
  Vec4 speed_max = (Vec4() << 1.6, 1.6, 2.0, 1.0).finished();
  Vec4 increment_max = (Vec4() << 0.01, 0.005, 0.01, 0.01).finished();  ///< per control period, |dv_j| <= this
  QpsoParams qpso{};            ///< population 50, 50 iterations (section 4.1)
  std::uint64_t seed = 1;
  double traditional_gain = 1.0;  ///< k of the traditional law (Table 1)
  /// tau (s) of the traditional law's command-derivative filter (header); 0: the plain difference.
  double traditional_rate_time_constant = 1.0;
  /// Linearise at psi_d,i + the present heading error (true) or at psi_d,i as the paper does (false).
  bool linearise_at_vehicle_heading = true;
  /// Linearise node i at the heading the last plan predicts for it (header, part 3); overrides the above.
  bool linearise_along_prediction = false;
  /// T_p (s): the model's step; 0 = the control period (the paper). A multiple of it (header, part 3).
  double prediction_step = 0.0;
  /// Offset-free tracking (header, part 3): enabled, tau_d (s), d_max (m/s, rad/s per axis).
  struct Disturbance {
    bool enabled = false;
    double time_constant = 5.0;
    double max = 0.2;
  } disturbance;
  /// Fault-aware limits from the allocator's attainable wrench (speed_envelope.hpp); the kinematics
  /// node and the closed loop feed them through set_limits().
  FaultAwareParams fault_aware;

  static KinematicsParams from_yaml(const ConfigNode& node);
};

struct KinematicsInput {
  Pose pose = Pose::Zero();
  Vec3 current_estimate = Vec3::Zero();  ///< inertial
  const ref::ReferencePreview* preview = nullptr;  ///< points k .. k+Np (at least Np + 1)
  /// nu_r measured (body, through the water); NaN: not given. Used only on lost axes (header, part 3).
  BodySpeed speed_through_water = BodySpeed::Constant(std::numeric_limits<double>::quiet_NaN());
};

struct KinematicsOutput {
  BodySpeed speed_command = BodySpeed::Zero();  ///< v_c, through the water, body frame
  BodySpeed command_rate = BodySpeed::Zero();   ///< v_c' (m/s^2, rad/s^2): MPC dv_0 / T, or the traditional law's filter
  BodySpeed reference_speed = BodySpeed::Zero();  ///< v_d,0 (relative, body frame)
  double cost = 0.0;         ///< MPC objective of the chosen increments (incl. constant term)
  int iterations = 0;
  bool solver_ok = true;     ///< false: the exact QP failed and the command was held
};

class KinematicsController {
 public:
  /// dt: control period T (s).
  void configure(const KinematicsParams& params, double dt);
  /// Sets v_c(k-1) (clamped into the speed limits).
  void reset(const BodySpeed& previous_command = BodySpeed::Zero());
  const KinematicsOutput& step(const KinematicsInput& input);

  int preview_points_needed() const { return preview_points_needed(params_); }
  /// Spacing (s) of the preview points: T_p, or the control period T when prediction_step is 0.
  static double preview_spacing(const KinematicsParams& params, double control_period) {
    return params.prediction_step > 0.0 ? params.prediction_step : control_period;
  }
  /// The speed and increment limits in effect: |v_d| <= speed_limit(d) and |dv_d| <= increment_limit(d)
  /// per control period, each narrowed into the configured ones (never widened). Never allocates.
  void set_limits(const Vec4& speed_limit, const Vec4& increment_limit);
  const Vec4& speed_min() const { return speed_min_; }
  const Vec4& speed_max() const { return speed_max_; }
  const Vec4& increment_max() const { return increment_max_; }
  /// d_hat of the offset-free part (zero when disabled).
  const Vec4& disturbance() const { return disturbance_; }
  /// Reference points one step needs: k .. k+Np (the reference node publishes this many).
  static int preview_points_needed(const KinematicsParams& params) { return params.prediction_horizon + 1; }
  const KinematicsParams& params() const { return params_; }

  // Exposed for tests and benchmarks: the condensed QP of the last step.
  const Eigen::MatrixXd& hessian() const { return hessian_; }
  const Eigen::VectorXd& gradient() const { return gradient_; }
  double constant_cost() const { return constant_cost_; }
  /// Objective 0.5 x'Hx + g'x + const of increments x for the last built problem.
  double objective(const Eigen::Ref<const Eigen::VectorXd>& increments) const;
  /// Solves the last built problem exactly (dense QP) or by QPSO into `increments` and returns its
  /// objective. Neither changes the command, the increments or the problem of the last step, but
  /// both write the output's `iterations` and `solver_ok`, and solve_qpso_last draws from the
  /// random generator (a later step() then differs from one without the call).
  double solve_exact_last(Eigen::Ref<Eigen::VectorXd> increments);
  double solve_qpso_last(Eigen::Ref<Eigen::VectorXd> increments);
  const Eigen::VectorXd& last_increments() const { return increments_; }
  const BodySpeed& previous_command() const { return previous_command_; }

 private:
  void build_problem(const KinematicsInput& input);
  /// Holds v_c(k-1) with a zero derivative and solver_ok false.
  void hold_command();
  void repair(Eigen::Ref<Eigen::VectorXd> increments) const;
  void update_disturbance(const KinematicsInput& input);
  bool axis_lost(int d) const { return speed_max_(d) <= kMinSpeedLimit * (1.0 + 1e-12) && -speed_min_(d) <= kMinSpeedLimit * (1.0 + 1e-12); }
  const KinematicsOutput& step_traditional(const KinematicsInput& input);

  KinematicsParams params_;
  double dt_ = 0.1;
  double step_ = 0.1;           // T_p
  double ramp_ = 1.0;           // weight of dv_i on eta~(i+1): 1 (zero-order hold) or 1/2 (ramp)
  double step_ratio_ = 1.0;     // T_p / T
  Vec4 speed_min_ = Vec4::Zero(), speed_max_ = Vec4::Zero(), increment_max_ = Vec4::Zero();  // in effect, per T
  Vec4 disturbance_ = Vec4::Zero();
  Pose last_pose_ = Pose::Zero();
  Vec3 last_current_ = Vec3::Zero();
  bool have_last_ = false;
  int num_vars_ = 0;
  BodySpeed previous_command_ = BodySpeed::Zero();
  KinematicsOutput output_;

  // Problem data (preallocated).
  Eigen::MatrixXd prediction_gain_;   // G: 8Np x 4Nc, rows [eta~(i+1); v~(i)] per step i
  Eigen::VectorXd prediction_free_;   // F: 8Np
  Eigen::VectorXd weights_;           // Qbar diagonal: 8Np
  Eigen::MatrixXd weighted_gain_;     // Qbar G
  Eigen::MatrixXd hessian_;
  Eigen::VectorXd gradient_;
  double constant_cost_ = 0.0;
  Eigen::MatrixXd constraint_matrix_;  // A_in (x >= b form): 4 blocks of 4Nc rows
  Eigen::VectorXd constraint_bound_;
  Eigen::MatrixXd no_equalities_;
  Eigen::VectorXd no_equalities_rhs_;
  Eigen::VectorXd increments_;
  Eigen::VectorXd candidate_;
  Eigen::VectorXd lower_, upper_;
  Eigen::MatrixXd initial_particles_;
  Eigen::VectorXd scratch_;

  qp::DenseQpSolver qp_;
  Qpso qpso_;
  Random random_;
};

}  // namespace hov::kin
