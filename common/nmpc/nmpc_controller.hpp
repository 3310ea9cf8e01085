#pragma once
// The paper's NMPC baseline (section 4.2, Fig. 13; after Shen, Buckingham and Shi 2017): a nonlinear
// MPC of the full 4-DOF dynamics whose decision variables are the normalised thrusts themselves. It
// "only considers thrust constraints": no speed and no increment constraints, which is the point
// of the paper's comparison. It takes the place of the kinematics controller, the dynamics
// controller and the allocator of the cascade (the reported fault weights enter its model).
//
// Prediction model (the vehicle simulator's equations with the controller's nominal parameters):
//   x = [eta; nu_r] (8 states: pose [x y z psi], speed through the water [u v w r])
//   x' = f(x, T) = [ J(psi) nu_r + [c_hat; 0] ;
//                    M^-1 (B diag(w) T - C_RB(nu_r) nu_r + f_h(nu_r)) ]            (eq. 1, 22, 26, 33)
// with c_hat the observer's inertial current estimate, w the reported thruster efficiencies, B the
// thrusters' effectiveness (SI, per unit of normalised thrust), both held over the horizon.
// Discretised with classical RK4, `substeps` equal substeps per control period T, thrust held over
// the period: x_{k+1} = F(x_k, T_k) (the simulator's integrator, so with the same substeps and
// parameters the predictions equal the simulator's states to rounding).
//
// Optimal control problem over the horizon Np (decision U = [T_0; ...; T_{Np-1}], n Np entries):
//   min  sum_{k=1}^{Np} ||eta_k - eta_d,k||^2_{Q_k} + rho_T sum_{k=0}^{Np-1} ||T_k||^2
//   s.t. x_{k+1} = F(x_k, T_k),  x_0 = the measured state,  -1 <= T_k,i <= 1
// with Q_k = Q for k < Np and (1 + rho) Q at k = Np (a terminal weight, as the kinematics MPC's
// softened terminal constraint), the heading error wrapped into (-pi, pi].
//
// Solver: real-time iteration SQP with the Gauss-Newton Hessian (Diehl, Bock, Schloeder 2005),
// single shooting, condensed, one dense QP per iteration (common/qp/dense_qp.hpp). Chosen over
// C/GMRES (Shen et al.) because the box constraints |T| <= 1 are exactly what the paper's NMPC
// keeps, and the QP takes them as constraints, where C/GMRES needs them smoothed into the cost
// or slack variables; and because the project's exact QP already exists and is verified.
//   Linearisation about the current guess U^0 (the previous solution shifted by one period, its
//   last block repeated): simulate x^0_k, and with the exact derivatives of the discrete map
//     A_k = dF/dx (x^0_k, T^0_k),   B_k = dF/dT (x^0_k, T^0_k)
//   the pose deviations are  eta_k ~ eta^0_k + sum_{j<k} G_kj dT_j,  G_kj = C A_{k-1} ... A_{j+1} B_j
//   (C selects the pose rows). With e^0_k = eta^0_k - eta_d,k and U = U^0 + dU:
//     QP:  min 1/2 U'HU + g'U   s.t.  -1 <= U <= 1
//     H = 2 (G' Qbar G + rho_T I),  g = 2 G' Qbar (e^0 - G U^0)
//   (the Gauss-Newton model of the cost in U: the residual e^0 + G (U - U^0)). The QP is solved for
//   U itself, so its bounds are the thrust bounds; its solution is the next guess. `sqp_iterations`
//   iterations per step (1: RTI), stopping early when max |U - U^0| < step_tolerance.
// Derivatives of F: forward sensitivities of RK4, exact for the discrete map (not finite
// differences): for one substep of length h from (x, T) with stages x_1 = x, x_2 = x + h/2 k_1,
// x_3 = x + h/2 k_2, x_4 = x + h k_3 and k_i = f(x_i, T),
//   dk_1 = A(x_1) dx + B_c dT,  dk_2 = A(x_2) (dx + h/2 dk_1) + B_c dT,  ...,
//   dx+ = dx + h/6 (dk_1 + 2 dk_2 + 2 dk_3 + dk_4)
// with the continuous Jacobians A(x) = df/dx (analytic: dJ(psi)nu_r/dpsi, J(psi), and
// -M^-1 d(C_RB nu_r - f_h)/dnu_r from HydrodynamicModel::velocity_wrench_jacobian) and
// B_c = df/dT = [0; M^-1 B diag(w)], constant.
//
// Output: T_0 of the QP's solution (|T_i| <= 1 by construction). A failed QP (or non-finite data)
// holds a safe output: the first block of the shifted previous solution (within the bounds), and
// counts a failure; never a NaN.
//
// Contract: configure() allocates and throws std::invalid_argument on bad parameters; step() never
// allocates, never throws and is deterministic (no randomness at all).
#include <Eigen/Core>

#include "allocation/thruster_geometry.hpp"
#include "core/config.hpp"
#include "core/types.hpp"
#include "qp/dense_qp.hpp"
#include "reference/reference.hpp"
#include "vehicle/hydrodynamics.hpp"

namespace hov::nmpc {

/// Bounds on what a scenario may say of the NMPC (NmpcParams::from_yaml).
inline constexpr int kMaxHorizon = 40;             ///< Np
inline constexpr int kMaxSubsteps = 20;            ///< RK4 substeps per period in the prediction
inline constexpr int kMaxSqpIterations = 20;
inline constexpr double kMaxWeight = 1e6;          ///< Q, rho, rho_T
inline constexpr double kMinThrustWeight = 1e-8;   ///< rho_T > 0 keeps the QP strictly convex

struct NmpcParams {
  int prediction_horizon = 10;  ///< Np (Table 1's horizon)
  int substeps = 1;             ///< RK4 substeps per control period in the prediction
  Vec4 pose_weight = (Vec4() << 1.0, 1.0, 1.0, 1.0).finished();  ///< Q diagonal (1/m^2, 1/rad^2)
  double terminal_weight = 10.0;  ///< rho: Q_Np = (1 + rho) Q
  double thrust_weight = 1e-2;    ///< rho_T on ||T_k||^2 (normalised thrust)
  int sqp_iterations = 1;         ///< Gauss-Newton SQP iterations per step (1: real-time iteration)
  double step_tolerance = 1e-6;   ///< stop the iterations when max |U - U^0| is below this

  static NmpcParams from_yaml(const ConfigNode& node);
};
void validate(const NmpcParams& params);

/// The continuous and discrete prediction model (exposed for the tests).
class PredictionModel {
 public:
  using State = Eigen::Matrix<double, 8, 1>;
  using StateJacobian = Eigen::Matrix<double, 8, 8>;
  using InputJacobian = Eigen::Matrix<double, 8, Eigen::Dynamic, 0, 8, kMaxThrusters>;

  void configure(const vehicle::VehicleParams& nominal, const alloc::EffectivenessMatrix& effectiveness_si, double dt,
                 int substeps);
  /// Held over the horizon: the reported efficiencies (clamped to [0, 1]) and the current estimate.
  void set_conditions(const ThrusterVector& efficiency, const Vec3& current_inertial);
  /// x' = f(x, T) with tau = B diag(w) T.
  State derivative(const State& x, const Wrench& tau) const;
  /// df/dx at x.
  StateJacobian state_jacobian(const State& x) const;
  /// One control period: x_{k+1} = F(x_k, T), and, if given, A = dF/dx and B = dF/dT.
  State step(const State& x, const ThrusterVector& thrust, StateJacobian* a = nullptr, InputJacobian* b = nullptr) const;
  /// B diag(w) T (SI): the wrench the model expects thrust T to deliver.
  Wrench delivered(const ThrusterVector& thrust) const { return effective_ * thrust.head(num_thrusters()); }
  int num_thrusters() const { return static_cast<int>(effectiveness_.cols()); }
  double dt() const { return dt_; }

 private:
  vehicle::HydrodynamicModel model_;
  alloc::EffectivenessMatrix effectiveness_;
  alloc::EffectivenessMatrix effective_;  // B diag(w)
  InputJacobian input_rate_;              // B_c = [0; M^-1 B diag(w)]
  Vec3 current_ = Vec3::Zero();
  double dt_ = 0.1;
  int substeps_ = 1;
};

struct NmpcInput {
  Pose pose = Pose::Zero();
  BodySpeed speed_through_water = BodySpeed::Zero();
  Vec3 current_estimate = Vec3::Zero();  ///< inertial
  ThrusterVector efficiency;             ///< reported, one per thruster (empty: all healthy)
  const ref::ReferencePreview* preview = nullptr;  ///< points k .. k+Np (at least Np + 1)
};

struct NmpcOutput {
  ThrusterVector thrust;       ///< T_0, normalised, |T_i| <= 1
  Wrench wrench = Wrench::Zero();  ///< B diag(w) T_0 (SI): what the model expects it to deliver
  double cost = 0.0;           ///< 1/2 U'HU + g'U of the last QP at its solution (the Gauss-Newton cost less its constant)
  int sqp_iterations = 0;      ///< QPs solved this step
  int qp_iterations = 0;       ///< active-set steps of those QPs
  bool solver_ok = true;       ///< false: a QP failed (or the data were not finite); output held
};

class NmpcController {
 public:
  /// dt: control period T (s). nominal: the controller's model of the vehicle.
  void configure(const NmpcParams& params, const vehicle::VehicleParams& nominal,
                 const alloc::EffectivenessMatrix& effectiveness_si, double dt);
  /// Forgets the previous solution (the next step starts from zero thrust).
  void reset();
  const NmpcOutput& step(const NmpcInput& input);

  static int preview_points_needed(const NmpcParams& params) { return params.prediction_horizon + 1; }
  int preview_points_needed() const { return preview_points_needed(params_); }
  const NmpcParams& params() const { return params_; }
  const PredictionModel& model() const { return model_; }
  std::uint64_t failures() const { return failures_; }

  // The last QP subproblem (for the KKT tests): min 1/2 U'HU + g'U s.t. A_in U >= b_in.
  const Eigen::MatrixXd& hessian() const { return hessian_; }
  const Eigen::VectorXd& gradient() const { return gradient_; }
  const Eigen::MatrixXd& constraint_matrix() const { return constraint_matrix_; }
  const Eigen::VectorXd& constraint_bound() const { return constraint_bound_; }
  const Eigen::VectorXd& solution() const { return solution_; }
  const qp::DenseQpSolver& qp() const { return qp_; }
  qp::QpStatus last_qp_status() const { return last_status_; }

 private:
  /// Simulates the guess U^0 and fills the condensed H, g. False on non-finite data.
  bool build_problem(const NmpcInput& input);

  NmpcParams params_;
  PredictionModel model_;
  int num_thrusters_ = 0;
  int num_vars_ = 0;
  NmpcOutput output_;
  std::uint64_t failures_ = 0;

  Eigen::VectorXd guess_;             // U^0 (n Np)
  Eigen::VectorXd solution_;          // the last QP's U
  Eigen::MatrixXd prediction_gain_;   // G: 4 Np x n Np
  Eigen::VectorXd residual_;          // e^0: 4 Np
  Eigen::VectorXd weights_;           // Qbar diagonal: 4 Np
  Eigen::MatrixXd weighted_gain_;     // Qbar G
  Eigen::MatrixXd hessian_;
  Eigen::VectorXd gradient_;
  Eigen::MatrixXd constraint_matrix_;  // [I; -I]
  Eigen::VectorXd constraint_bound_;   // [-1; -1]
  Eigen::MatrixXd no_equalities_;
  Eigen::VectorXd no_equalities_rhs_;
  // Per-step sensitivities of the guess trajectory.
  std::array<PredictionModel::StateJacobian, kMaxHorizon> a_{};
  std::array<PredictionModel::InputJacobian, kMaxHorizon> b_{};
  PredictionModel::StateJacobian transition_;  // A_{k-1} ... A_{j+1} while building G
  ThrusterVector thrust_;
  qp::DenseQpSolver qp_;
  qp::QpStatus last_status_ = qp::QpStatus::kOptimal;
};

}  // namespace hov::nmpc
