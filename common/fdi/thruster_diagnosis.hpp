#pragma once
// Thruster fault detection and isolation from the vehicle's motion (issue 17): each thruster's
// efficiency estimated online from what a vehicle has, the speed through the water, the thrust it
// told its thrusters and the nominal model, with a statistical decision and the knowledge of when
// it cannot tell. The paper assumes the fault "has been determined by some known fault diagnosis
// method"; this is that method. No middleware; configure() may allocate and throw, step() never
// allocates, never throws and is deterministic.
//
// Observation (one control period k -> k+1, thrust T_k held over it; eq. 22, 26, 33)
// -----------------------------------------------------------------------------------
// The 4-DOF dynamics in the speed through the water nu_r, with the thrusters' true efficiencies
// e = [e_1 .. e_n] (1 healthy, 0 failed):
//     M nu_r' + n(nu_r) = B diag(T) e + d(t),      n(nu_r) = C_RB(nu_r) nu_r - f(nu_r),
// B the thruster effectiveness in SI (N and N m per unit normalised thrust), T the normalised
// thrust told to the thrusters (hov/state thrust_applied: after the vehicle's safety rules, before
// the thrusters' physics), d(t) what the nominal model does not explain (model error, the inertial
// acceleration of a time-varying current, a stuck thruster's constant force). Integrating over
// the period with the trapezoid rule gives the linear regression
//     y_k = M (nu_r,k+1 - nu_r,k) / T_s + (n(nu_r,k) + n(nu_r,k+1)) / 2  =  Psi_k theta + v_k,
//     Psi_k = [ B diag(T_k)   I_4 ],        theta = [ e ; d ]   (n + 4 parameters),
// where d is modelled as slowly varying (a bias per DOF) and v_k as zero-mean noise (the thrust
// disturbance, the discretisation). A thruster loss scales its column b_i T_k,i, so it is seen
// only while T_k,i varies: a loss is told apart from a current change (or a model error) because
// d enters every period with the same unit regressor whatever the thrust, while e_i enters in
// proportion to the thrust thruster i was told. A constant thrust is indistinguishable from a
// bias, which the information matrix below says (the thruster is then "unknown").
//
// Estimator: regularised recursive weighted least squares with forgetting
// -------------------------------------------------------------------------
// With W_k = diag(1 / q_k,j) the noise model's inverse variances, fixed by what is known before
// the period (state k and the thrust told), neither by the residuals (so that a fault's residuals
// never down-weight the data that show it) nor by y_k itself (weights that grow with |y_k|'s own
// noise would bias the fit toward small |y|, i.e. toward low efficiencies),
//     q_k,j = s_j^2 + rho_T^2 sum_i (B_ji T_k,i)^2 + rho_M^2 ((sum_i B_ji T_k,i - n_j(nu_r,k))^2 + n_j(nu_r,k)^2)
// (s_j: residual_std, a floor; rho_T: thrust_noise, the relative disturbance of each thruster's
// force; rho_M: model_uncertainty, a relative error of the nominal inertia and damping, applied to
// the inertial force a healthy vehicle would have, B T_k - n(nu_r,k), and to the velocity terms;
// it also covers the trapezoid's error in fast transients: a heading step's periods weigh less),
// the forgetting factor lambda and a prior theta_0 = [1 .. 1; 0 0 0 0] of information R_0
// (diagonal; theta_0,i follows the diagnosis, below "The prior follows the diagnosis"):
//     R_k = lambda R_k-1 + (1 - lambda) R_0 + Psi_k' W_k Psi_k
//     r_k = lambda r_k-1 + (1 - lambda) R_0 theta_0 + Psi_k' W_k y_k
//     theta_hat_k = argmin 1/2 (theta - R_k^-1 r_k)' R_k (theta - R_k^-1 r_k)   s.t. 0 <= e <= 1
// (R_k stays positive definite: the prior is forgotten into, not away from, so an unexcited
// thruster drifts back to its prior, "unknown", instead of to an arbitrary value. By induction
// R_k = R_0 + S_k and r_k = R_0 theta_0 + s_k, S_k and s_k the forgotten data alone, so a change of
// theta_0 moves r_k by R_0 times the change, exactly, at any k.) The box-
// constrained step is solved exactly with qp::DenseQpSolver. Memory: N_eff = 1 / (1 - lambda)
// periods (lambda = 0.99 at 10 Hz: 10 s).
// Uncertainty: Cov(theta_hat) ~ c R_k^-1, with c >= 1 the variance factor: the running mean of
// the whitened a-posteriori residuals' squares, c <- (1 - beta) c + beta |W^1/2 (y_k - Psi_k
// theta_hat_k)|^2 / 4, floored at 1 (the noise model is a lower bound: the thrust disturbance and
// model errors make it larger, and a fault's transient larger still, which then makes a diagnosis
// wait rather than hurry). The standard error of e_i is sigma_i = sqrt(c [R_k^-1]_ii). sigma_i is
// large when thruster i has not
// been excited over the memory, and also when its column is collinear with others' (or with the
// bias) over the window: [R^-1]_ii is the inverse of what is left of its information once every
// other parameter is fitted (a Schur complement). Both give "unknown" (sigma_i > max_std), never
// a guess.
//
// Decision (per thruster, with hysteresis)
// ----------------------------------------
//   loss_i = 1 - e_hat_i,   z_i = loss_i / sigma_i
//   suspect  when loss_i >= min_loss and z_i >= z_alarm and sigma_i <= max_std
//   renew    on the first suspicion of an episode (a thruster not faulty): its old evidence is
//            dropped (below, "A jump") and the suspicion must be found again on the new data
//   faulty   after suspect for confirm_time without a break; reported efficiency = e_hat_i
//            (re-reported while suspect when it moves by report_step or more: the allocator is
//            not flapped, and the report is within report_step of the estimate)
//   healthy  again after loss_i < min_loss / 2 for confirm_time (the episode ends: the next
//            suspicion renews again)
//   unknown  while sigma_i > max_std (a faulty thruster stays faulty while unknown: a diagnosis
//            is withdrawn only on evidence)
// The prior follows the diagnosis: theta_0,i = the reported efficiency while thruster i is faulty,
// 1 otherwise (moved exactly, as resume() does). A failed thruster the allocator then stops using
// is no longer excited, so its estimate drifts to theta_0,i: to its diagnosis, not back to 1.
// A jump: a fault changes e_i at one instant, but the estimator's memory (N_eff periods) holds the
// data from before it, so the estimate would move only as fast as the memory is forgotten (63 %
// of the way after N_eff periods), the old and new data would be fitted by one compromise, and
// the bias and the other thrusters would absorb the misfit (false alarms on the healthy
// thrusters of the same DOF). Renewing drops e_i's old evidence: with S = R_k - R_0 and
// s = r_k - R_0 theta_0 the data's part and u the unit vector of e_i,
//     S <- S - S u u' S / S_ii,   s <- s - S u s_i / S_ii
// (e_i profiled out of the data's quadratic form, its Schur complement: row and column i become 0,
// what the data say of the other parameters with e_i free is kept). Then sigma_i is the prior's
// until new data come, and e_hat_i is estimated from the data after the suspicion alone. A healthy
// thruster suspected by chance is renewed too, and the new data clear it; a renewal alone never
// makes an alarm, it makes the next decision stand on fresh data.
// Threshold from a stated false-alarm rate: under H0 (e_i = 1) z_i is approximately standard
// normal, and the estimates are correlated over about N_eff periods, so an hour holds about
// m = 3600 / (N_eff T_s) independent decisions per thruster. With false_alarms_per_hour = a for
// the whole vehicle (n thrusters), each decision may err with alpha = a / (m n):
//     z_alarm = Phi^-1(1 - alpha)       (one-sided; e.g. a = 0.01, N_eff T_s = 10 s, n = 6: alpha = 4.6e-6, z_alarm = 4.43)
// plus the min_loss margin, which guards against model errors the noise model does not cover.
// Collinear groups (the vertical pair)
// -----------------------------------
// Two thrusters whose columns of B are parallel (or antiparallel), b_j = c_j u and b_k = c_k u, push
// along one direction u. In the default geometry (deploy/vehicles/thrusters_default.yaml) the
// vertical pair, thrusters 3 and 4, have the same column [0 0 8000 0] N in the 4-DOF model (their
// opposite moment arms act in pitch, which is not modelled), and the allocator, a weighted
// pseudo-inverse, tells them the same thrust. Their part of the observation is then
//     b_j T_j e_j + b_k T_k e_k = u (c_j T_j e_j + c_k T_k e_k),
// one number per period: the data inform the direction v = [c_j T_j, c_k T_k] of [e_j, e_k] and
// nothing across it, so [R^-1]_jj and [R^-1]_kk stay of the prior's size (sigma_i of the order of
// prior_std: "unknown", never diagnosed on its own, and a loss of either would be absorbed by the
// bias and the adaptive controller). What the motion does say is the group's net efficiency, the
// efficiency that the pair, told alike, delivers along u:
//     e_G = sum_i |c_i| a_i e_i / sum_i |c_i| a_i = w' e,     w_i = |c_i| a_i / sum_l |c_l| a_l,
// a_i the mean |T_i| over the memory (lambda, as the estimator; w_i = |c_i| / sum |c_l| before any
// thrust), i.e. w is v normalised to sum 1 when the members are told in fixed proportion. Its
// estimate and standard error come from the same fit,
//     e_hat_G = w' e_hat,      sigma_G = sqrt(c w' R^-1 w),
// and sigma_G is small exactly when v has been excited (w' R^-1 w is R's inverse along the informed
// direction, whatever is unknown across it); e_hat_G is the net efficiency whatever the split of the
// individual estimates (the prior, isotropic, splits the deviation along v, and v' e_hat = v' e is
// what the data fix). The groups are found at configure(): thrusters i, j with
// |b_i . b_j| >= (1 - kCollinearTolerance) |b_i| |b_j| (the angle between the columns below ~1.4e-3
// rad; zero columns in none), joined transitively.
// Decision of a group: the rules above on (e_hat_G, sigma_G), in force while every member is
// unknown on its own (sigma_i > max_std: the motion cannot tell them apart); its first suspicion of
// an episode renews each member (their old evidence dropped, "A jump"). Each member then reports:
// its own verdict when it is faulty on its own or known on its own (the motion tells it apart, e.g.
// when the members are told different thrusts); else the group's, flagged group_diagnosis, with the
// group's reported efficiency e_G when the group is faulty (what heave needs: the allocator, told
// e_G for each member, gives the pair what the lost share requires). The prior follows the reported
// diagnosis (a group-diagnosed member's theta_0,i = e_G). A member that is faulty on its own but
// unknown on its own (a diagnosis resumed by resume()) is found healthy again on its group's evidence
// (the group known and its loss < min_loss / 2 for confirm_time: a net efficiency near 1 needs
// every member near 1). The alarm threshold still counts n decisions: a group decides only while
// its members, unknown, cannot alarm, so no more than n decisions are live at a time.
// Stuck thrusters (the fault tool's `stuck`): a thruster that gives a constant force whatever it
// is told has no response to T_i, so e_hat_i -> 0 and it is diagnosed as failed (the allocator
// gives a stuck thruster weight 0 too); its constant force b_i s_i goes into the bias d, and
// s_hat_i = b_i' d_hat / |b_i|^2 (the part of the bias along its column) is reported with it.
#include <Eigen/Dense>

#include <array>
#include <cstdint>
#include <vector>

#include "allocation/thruster_geometry.hpp"
#include "core/config.hpp"
#include "core/types.hpp"
#include "qp/dense_qp.hpp"
#include "vehicle/hydrodynamics.hpp"

namespace hov::fdi {

struct DiagnosisParams {
  double forgetting = 0.99;             ///< lambda, (0, 1): memory 1 / (1 - lambda) periods
  double prior_std = 0.5;               ///< std of the prior e_i = 1 (regularisation)
  double bias_prior_std = 1e4;          ///< std of the prior d = 0 (N, N m): effectively free
  double residual_smoothing = 0.02;     ///< beta of the variance factor's running mean
  Vec4 residual_std = Vec4::Constant(2.0);  ///< the noise model's floor: std of y per DOF (N, N, N, N m)
  double thrust_noise = 0.1;            ///< relative std of each thruster's force (the thrust disturbance)
  double model_uncertainty = 0.05;      ///< relative std of the nominal model's inertial and velocity terms
  double min_loss = 0.15;               ///< smallest loss 1 - e diagnosed
  double max_std = 0.1;                 ///< above this standard error of e_i: unknown
  double false_alarms_per_hour = 0.01;  ///< for the whole vehicle: sets z_alarm (header)
  double confirm_time = 1.0;            ///< s a suspicion (or a recovery) must last
  double report_step = 0.02;            ///< a diagnosed efficiency is re-reported when it moves this much
  /// Throws std::invalid_argument naming the parameter when one is outside its range.
  void validate() const;
  /// The keys above (defaults for absent ones), each checked against its range with the file, key
  /// and line in the error (hov::ConfigError); `enabled` is the caller's key.
  static DiagnosisParams from_yaml(const ConfigNode& node);
};

enum class ThrusterVerdict { healthy, faulty, unknown };
const char* to_string(ThrusterVerdict verdict);

struct ThrusterDiagnosis {
  ThrusterVerdict verdict = ThrusterVerdict::unknown;
  double efficiency = 1.0;        ///< e_hat_i in [0, 1]
  double std = 1.0;               ///< sigma_i
  double reported = 1.0;          ///< the efficiency last reported (1 until a fault is diagnosed)
  double stuck_force = 0.0;       ///< s_hat_i: normalised thrust its column explains in the bias
  bool changed = false;           ///< the last step changed what is to be reported (verdict or reported)
  /// The thruster's collinear group (ThrusterDiagnoser::group(), header "Collinear groups"), -1: none.
  int group = -1;
  /// verdict and reported are its group's (the motion cannot tell the members apart); efficiency and
  /// std stay the thruster's own.
  bool group_diagnosis = false;
};

/// A collinear group's diagnosis (header "Collinear groups").
struct GroupDiagnosis {
  ThrusterVerdict verdict = ThrusterVerdict::unknown;
  double efficiency = 1.0;  ///< e_hat_G, the net efficiency
  double std = 1.0;         ///< sigma_G
  double reported = 1.0;    ///< the net efficiency last reported (1 until a fault is diagnosed)
  bool active = false;      ///< the group decides: every member is unknown on its own
};

/// Two columns are collinear when |b_i . b_j| >= (1 - kCollinearTolerance) |b_i| |b_j|.
inline constexpr double kCollinearTolerance = 1e-6;
/// The collinear groups of `effectiveness`' columns (header): each of 2 or more thrusters, 0-based
/// and ascending, the groups in the order of their first member; a zero column is in none.
std::vector<std::vector<int>> collinear_groups(const alloc::EffectivenessMatrix& effectiveness,
                                               double tolerance = kCollinearTolerance);

/// One period's data: state k and state k + 1 of the vehicle and the thrust told over it.
struct DiagnosisInput {
  BodySpeed speed_before = BodySpeed::Zero();  ///< nu_r at state k (m/s, rad/s)
  BodySpeed speed_after = BodySpeed::Zero();   ///< nu_r at state k + 1
  ThrusterVector thrust;                       ///< normalised thrust told over the period
};

class ThrusterDiagnoser {
 public:
  /// `nominal`: the model the vehicle file gives (not the truth); `effectiveness_si`: B (4 x n);
  /// `period`: T_s (s). Throws std::invalid_argument on bad parameters or sizes.
  void configure(const DiagnosisParams& params, const vehicle::VehicleParams& nominal,
                 const alloc::EffectivenessMatrix& effectiveness_si, double period);
  /// Back to the prior (all healthy, unknown), as at configure().
  void reset();
  /// Resumes a diagnosis published before (a restarted detector, issue 17): after configure() or
  /// reset() and before any step(), thruster `thruster` (0-based) starts faulty with reported =
  /// efficiency, and the estimator's prior for its efficiency is that value instead of 1 (header:
  /// theta_0,i = efficiency), so its estimate starts there and an unexcited thruster drifts back to
  /// it, not to 1. The prior returns to 1 when the thruster is found healthy again (a member of a
  /// collinear group: on its own or on its group's evidence, header). `efficiency` is
  /// clamped to [0, 1]; an out-of-range thruster or a non-finite efficiency is ignored. Never
  /// throws, never allocates.
  void resume(int thruster, double efficiency);
  /// One period. A non-finite or wrongly sized input is skipped (returns false, counted in
  /// skipped()); the estimates are unchanged. Never allocates, never throws.
  bool step(const DiagnosisInput& input);

  int num_thrusters() const { return n_; }
  const ThrusterDiagnosis& thruster(int i) const { return thrusters_[static_cast<std::size_t>(i)]; }
  /// The collinear groups (header), found at configure(): members and diagnosis.
  int num_groups() const { return static_cast<int>(groups_.size()); }
  const std::vector<int>& group_members(int g) const { return groups_[static_cast<std::size_t>(g)].members; }
  const GroupDiagnosis& group(int g) const { return groups_[static_cast<std::size_t>(g)].diagnosis; }
  /// d_hat (N, N m): what the model does not explain.
  const Vec4& bias() const { return bias_; }
  double z_alarm() const { return z_alarm_; }
  std::uint64_t steps() const { return steps_; }
  std::uint64_t skipped() const { return skipped_; }
  /// The estimator's QP failed (kept the unconstrained estimate clipped to the box).
  std::uint64_t solver_failures() const { return solver_failures_; }
  /// Times a suspected thruster's old evidence was dropped (header: "A jump").
  std::uint64_t renewals() const { return renewals_; }

 private:
  void decide();
  /// The decision of the collinear groups (header), after the members' own.
  void decide_groups();
  /// Drops what the data so far say of e_i (header: "A jump"); the prior stays.
  void forget_evidence(int i);

  /// The state of the decision rules (header "Decision") on one estimate: a thruster's own or a
  /// group's (thrusters_ holds what is reported).
  struct Decision {
    ThrusterVerdict verdict = ThrusterVerdict::unknown;
    double reported = 1.0;
    bool known = false;  // its standard error <= max_std (a group's: and it decides) at the last step
    int suspect_steps = 0, recover_steps = 0;
    bool renewed = false;  // evidence dropped in this episode of suspicion
  };
  /// One step of the rules for an estimate `efficiency` of standard error `std` (`may_know` false:
  /// unknown whatever std). Returns true on the first suspicion of an episode: the caller drops the
  /// old evidence (header "A jump"), the decision waits for the data after it.
  bool apply_rules(Decision& decision, double efficiency, double std, bool may_know) const;
  struct Group {
    std::vector<int> members;
    Eigen::VectorXd weights;  // w (p entries, zero but for the members)
    Decision decision;
    GroupDiagnosis diagnosis;
  };

  DiagnosisParams params_;
  vehicle::HydrodynamicModel model_;
  alloc::EffectivenessMatrix b_;
  double period_ = 0.1;
  int n_ = 0, p_ = 0;  // thrusters, parameters (n + 4)
  double z_alarm_ = 0.0;
  int confirm_steps_ = 1;
  // Estimator (sizes fixed at configure).
  Eigen::MatrixXd information_, prior_information_, psi_, a_in_;
  Eigen::VectorXd information_vector_, prior_vector_, prior_mean_, theta_, unconstrained_, g_, b_in_, unit_, column_;
  /// Sets theta_0,i (prior_mean_) to `mean`, keeping r_k = R_0 theta_0 + the data's part exact.
  void set_prior_mean(int i, double mean);
  Eigen::MatrixXd a_eq_;
  Eigen::VectorXd b_eq_;
  Eigen::LDLT<Eigen::MatrixXd> factor_;
  qp::DenseQpSolver qp_;
  double variance_factor_ = 1.0;  // c
  Vec4 noise_var_ = Vec4::Ones();
  Vec4 bias_ = Vec4::Zero();
  std::array<ThrusterDiagnosis, kMaxThrusters> thrusters_{};
  std::array<Decision, kMaxThrusters> own_{};  // each thruster's own decision
  std::array<double, kMaxThrusters> mean_thrust_{};  // a_i: the mean |T_i| over the memory
  std::vector<Group> groups_;
  std::uint64_t steps_ = 0, skipped_ = 0, solver_failures_ = 0, renewals_ = 0;
};

}  // namespace hov::fdi
