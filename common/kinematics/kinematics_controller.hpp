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
#include <Eigen/Core>

#include "core/config.hpp"
#include "core/random.hpp"
#include "core/types.hpp"
#include "optim/qpso.hpp"
#include "qp/dense_qp.hpp"
#include "reference/reference.hpp"

namespace hov::kin {

enum class KinematicsType { kQpsoMpc, kQpMpc, kTraditional };
const char* to_string(KinematicsType);

/// Bounds on what a scenario may say of the kinematics controller (KinematicsParams::from_yaml).
inline constexpr double kMaxWeight = 1e6;            ///< Q, S, R, rho (relative weights)
inline constexpr double kMinIncrementWeight = 1e-6;  ///< R > 0 keeps the QP strictly convex
inline constexpr double kMaxSpeedLimit = 5.0;        ///< |speed_min|, |speed_max|, increment_max (m/s, rad/s)
inline constexpr double kMaxRateTimeConstant = 100.0;  ///< traditional_rate_time_constant (s)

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

  static KinematicsParams from_yaml(const ConfigNode& node);
};

struct KinematicsInput {
  Pose pose = Pose::Zero();
  Vec3 current_estimate = Vec3::Zero();  ///< inertial
  const ref::ReferencePreview* preview = nullptr;  ///< points k .. k+Np (at least Np + 1)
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
  const KinematicsOutput& step_traditional(const KinematicsInput& input);

  KinematicsParams params_;
  double dt_ = 0.1;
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
