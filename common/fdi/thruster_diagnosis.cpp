#include "fdi/thruster_diagnosis.hpp"

#include <boost/math/distributions/normal.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace hov::fdi {

namespace {
void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("thruster diagnosis: " + what);
}
}  // namespace

void DiagnosisParams::validate() const {
  require(forgetting > 0.5 && forgetting < 1.0, "forgetting must be in (0.5, 1), got " + std::to_string(forgetting));
  require(prior_std > 0.0 && prior_std <= 10.0, "prior_std must be in (0, 10]");
  require(bias_prior_std > 0.0 && bias_prior_std <= 1e9, "bias_prior_std must be in (0, 1e9]");
  require(residual_smoothing > 0.0 && residual_smoothing <= 1.0, "residual_smoothing must be in (0, 1]");
  require(residual_std.allFinite() && (residual_std.array() > 0.0).all(), "residual_std must be positive");
  require(thrust_noise >= 0.0 && thrust_noise <= 1.0, "thrust_noise must be in [0, 1]");
  require(model_uncertainty >= 0.0 && model_uncertainty <= 1.0, "model_uncertainty must be in [0, 1]");
  require(min_loss > 0.0 && min_loss < 1.0, "min_loss must be in (0, 1)");
  require(max_std > 0.0 && max_std <= 1.0, "max_std must be in (0, 1]");
  require(false_alarms_per_hour > 0.0 && false_alarms_per_hour <= 3600.0, "false_alarms_per_hour must be in (0, 3600]");
  require(confirm_time >= 0.0 && confirm_time <= 600.0, "confirm_time must be in [0, 600] s");
  require(report_step > 0.0 && report_step <= 1.0, "report_step must be in (0, 1]");
}

DiagnosisParams DiagnosisParams::from_yaml(const ConfigNode& node) {
  DiagnosisParams p;
  p.forgetting = node.get_double("forgetting", p.forgetting, 0.5, 0.99999);
  p.prior_std = node.get_double("prior_std", p.prior_std, 1e-3, 10.0);
  p.bias_prior_std = node.get_double("bias_prior_std", p.bias_prior_std, 1e-3, 1e9);
  p.residual_smoothing = node.get_double("residual_smoothing", p.residual_smoothing, 1e-4, 1.0);
  const std::vector<double> floor =
      node.get_doubles("residual_std", {p.residual_std(0), p.residual_std(1), p.residual_std(2), p.residual_std(3)}, 4,
                       1e-6, 1e6);
  for (int j = 0; j < 4; ++j) p.residual_std(j) = floor[static_cast<std::size_t>(j)];
  p.thrust_noise = node.get_double("thrust_noise", p.thrust_noise, 0.0, 1.0);
  p.model_uncertainty = node.get_double("model_uncertainty", p.model_uncertainty, 0.0, 1.0);
  p.min_loss = node.get_double("min_loss", p.min_loss, 0.01, 0.99);
  p.max_std = node.get_double("max_std", p.max_std, 1e-3, 1.0);
  p.false_alarms_per_hour = node.get_double("false_alarms_per_hour", p.false_alarms_per_hour, 1e-9, 3600.0);
  p.confirm_time = node.get_double("confirm_time", p.confirm_time, 0.0, 600.0);
  p.report_step = node.get_double("report_step", p.report_step, 1e-3, 1.0);
  p.validate();
  return p;
}

const char* to_string(ThrusterVerdict verdict) {
  switch (verdict) {
    case ThrusterVerdict::healthy: return "healthy";
    case ThrusterVerdict::faulty: return "faulty";
    case ThrusterVerdict::unknown: return "unknown";
  }
  return "invalid";
}

std::vector<std::vector<int>> collinear_groups(const alloc::EffectivenessMatrix& b, double tolerance) {
  const int n = static_cast<int>(b.cols());
  std::vector<int> root(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) root[static_cast<std::size_t>(i)] = i;
  auto find = [&root](int i) {
    while (root[static_cast<std::size_t>(i)] != i) i = root[static_cast<std::size_t>(i)];
    return i;
  };
  for (int i = 0; i < n; ++i) {
    const double ni = b.col(i).norm();
    if (!(ni > 0.0)) continue;
    for (int j = i + 1; j < n; ++j) {
      const double nj = b.col(j).norm();
      if (!(nj > 0.0) || std::abs(b.col(i).dot(b.col(j))) < (1.0 - tolerance) * ni * nj) continue;
      const int ri = find(i), rj = find(j);  // joined under the lower root: a set's root is its first member
      root[static_cast<std::size_t>(std::max(ri, rj))] = std::min(ri, rj);
    }
  }
  std::vector<std::vector<int>> groups;
  for (int i = 0; i < n; ++i) {
    if (find(i) != i) continue;
    std::vector<int> members;
    for (int j = i; j < n; ++j) {
      if (find(j) == i) members.push_back(j);
    }
    if (members.size() >= 2) groups.push_back(std::move(members));
  }
  return groups;
}

void ThrusterDiagnoser::configure(const DiagnosisParams& params, const vehicle::VehicleParams& nominal,
                                  const alloc::EffectivenessMatrix& effectiveness_si, double period) {
  params.validate();
  require(effectiveness_si.rows() == 4, "the effectiveness must have 4 rows (X Y Z N), got " +
                                            std::to_string(effectiveness_si.rows()));
  require(effectiveness_si.cols() >= 1 && effectiveness_si.cols() <= kMaxThrusters, "1 to 16 thrusters");
  require(effectiveness_si.allFinite(), "the effectiveness must be finite");
  require(std::isfinite(period) && period > 0.0 && period <= 10.0, "the period must be in (0, 10] s");
  params_ = params;
  model_.configure(nominal);
  b_ = effectiveness_si;
  period_ = period;
  n_ = static_cast<int>(b_.cols());
  p_ = n_ + 4;

  // z_alarm = Phi^-1(1 - alpha), alpha = a / (m n), m = 3600 / (N_eff T_s) decisions an hour.
  const double memory_seconds = period / (1.0 - params.forgetting);
  const double decisions_per_hour = std::max(1.0, 3600.0 / memory_seconds);
  const double alpha = std::min(0.5, params.false_alarms_per_hour / (decisions_per_hour * n_));
  z_alarm_ = boost::math::quantile(boost::math::complement(boost::math::normal(), alpha));
  confirm_steps_ = std::max(1, static_cast<int>(std::ceil(params.confirm_time / period - 1e-9)));

  prior_information_ = Eigen::MatrixXd::Zero(p_, p_);
  for (int i = 0; i < n_; ++i) prior_information_(i, i) = 1.0 / (params.prior_std * params.prior_std);
  for (int j = 0; j < 4; ++j) prior_information_(n_ + j, n_ + j) = 1.0 / (params.bias_prior_std * params.bias_prior_std);
  prior_mean_ = Eigen::VectorXd::Zero(p_);    // theta_0 (reset(): 1 for e, 0 for d)
  prior_vector_ = Eigen::VectorXd::Zero(p_);  // R_0 theta_0
  information_ = prior_information_;
  information_vector_ = prior_vector_;
  psi_ = Eigen::MatrixXd::Zero(4, p_);
  theta_ = Eigen::VectorXd::Zero(p_);
  unconstrained_ = Eigen::VectorXd::Zero(p_);
  g_ = Eigen::VectorXd::Zero(p_);
  unit_ = Eigen::VectorXd::Zero(p_);
  column_ = Eigen::VectorXd::Zero(p_);
  // 0 <= e_i <= 1 as A_in theta >= b_in: rows e_i >= 0 and -e_i >= -1.
  a_in_ = Eigen::MatrixXd::Zero(2 * n_, p_);
  b_in_ = Eigen::VectorXd::Zero(2 * n_);
  for (int i = 0; i < n_; ++i) {
    a_in_(2 * i, i) = 1.0;
    a_in_(2 * i + 1, i) = -1.0;
    b_in_(2 * i + 1) = -1.0;
  }
  a_eq_ = Eigen::MatrixXd::Zero(0, p_);
  b_eq_ = Eigen::VectorXd::Zero(0);
  qp_.configure(p_, 0, 2 * n_);
  groups_.clear();
  for (std::vector<int>& members : collinear_groups(b_)) {
    Group g;
    g.members = std::move(members);
    g.weights = Eigen::VectorXd::Zero(p_);
    groups_.push_back(std::move(g));
  }
  reset();
  // Sizes the factorisation's storage now (step() then factorises in place). Not by assigning
  // LDLT(p): that copies its uninitialised status (UBSan: an invalid ComputationInfo).
  factor_.compute(information_);
}

void ThrusterDiagnoser::reset() {
  prior_mean_.setZero();
  prior_mean_.head(n_).setOnes();
  prior_vector_ = prior_information_.diagonal().cwiseProduct(prior_mean_);  // R_0 is diagonal
  information_ = prior_information_;
  information_vector_ = prior_vector_;
  theta_.setZero();
  theta_.head(n_).setOnes();
  variance_factor_ = 1.0;
  bias_.setZero();
  for (int i = 0; i < kMaxThrusters; ++i) {
    thrusters_[static_cast<std::size_t>(i)] = ThrusterDiagnosis{};
    own_[static_cast<std::size_t>(i)] = Decision{};
    mean_thrust_[static_cast<std::size_t>(i)] = 0.0;
  }
  for (std::size_t g = 0; g < groups_.size(); ++g) {
    Group& group = groups_[g];
    group.decision = Decision{};
    group.diagnosis = GroupDiagnosis{};
    for (int i : group.members) thrusters_[static_cast<std::size_t>(i)].group = static_cast<int>(g);
  }
  steps_ = skipped_ = solver_failures_ = renewals_ = 0;
}

void ThrusterDiagnoser::set_prior_mean(int i, double mean) {
  // R_k = R_0 + the data's part at every k (the prior is forgotten into at the rate it is
  // forgotten: lambda R_0 + (1 - lambda) R_0), and r_k = R_0 theta_0 + the data's part likewise,
  // so moving theta_0,i moves r_k by R_0,ii times the change, exactly.
  const double shift = prior_information_(i, i) * (mean - prior_mean_(i));
  prior_mean_(i) = mean;
  prior_vector_(i) += shift;
  information_vector_(i) += shift;
}

void ThrusterDiagnoser::resume(int thruster, double efficiency) {
  if (thruster < 0 || thruster >= n_ || !std::isfinite(efficiency)) return;
  const double e = std::clamp(efficiency, 0.0, 1.0);
  set_prior_mean(thruster, e);
  theta_(thruster) = e;
  ThrusterDiagnosis& t = thrusters_[static_cast<std::size_t>(thruster)];
  Decision& own = own_[static_cast<std::size_t>(thruster)];
  own.verdict = ThrusterVerdict::faulty;
  own.reported = e;
  own.suspect_steps = own.recover_steps = 0;
  own.renewed = true;  // its evidence starts now
  t.verdict = ThrusterVerdict::faulty;
  t.efficiency = e;
  t.reported = e;
  t.group_diagnosis = false;
  t.changed = false;  // what it was published as: nothing new to report
}

void ThrusterDiagnoser::forget_evidence(int i) {
  // The data's part S = R - R_0, s = r - R_0 theta_0 (R_0 diagonal) with e_i profiled out, i.e.
  // its Schur complement: S <- S - S u u' S / S_ii, s <- s - S u s_i / S_ii (u the unit vector of
  // e_i). Row and column i of S and entry i of s become 0; what the old data say of the other
  // parameters, with e_i free, is kept.
  const double sii = information_(i, i) - prior_information_(i, i);
  if (!(sii > 0.0)) return;
  const double si = information_vector_(i) - prior_vector_(i);
  for (int r = 0; r < p_; ++r) column_(r) = information_(r, i) - (r == i ? prior_information_(i, i) : 0.0);
  for (int c = 0; c < p_; ++c) {
    const double scaled = column_(c) / sii;
    for (int r = 0; r < p_; ++r) information_(r, c) -= column_(r) * scaled;
    information_vector_(c) -= scaled * si;
  }
  // Exact zeros in row and column i (the subtraction leaves rounding there): R_ii = R_0,ii.
  for (int k = 0; k < p_; ++k) {
    if (k == i) continue;
    information_(i, k) = information_(k, i) = 0.0;
  }
  information_(i, i) = prior_information_(i, i);
  information_vector_(i) = prior_vector_(i);
  ++renewals_;
}

bool ThrusterDiagnoser::step(const DiagnosisInput& input) {
  for (int i = 0; i < n_; ++i) thrusters_[static_cast<std::size_t>(i)].changed = false;
  if (input.thrust.size() != n_ || !input.thrust.allFinite() || !input.speed_before.allFinite() ||
      !input.speed_after.allFinite()) {
    ++skipped_;
    return false;
  }
  // y_k = M (nu_r,k+1 - nu_r,k) / T_s + (n(nu_r,k) + n(nu_r,k+1)) / 2.
  const vehicle::ParameterVector& nominal = model_.parameters();
  const Wrench inertial = model_.mass_matrix() * (input.speed_after - input.speed_before) / period_;
  const Wrench velocity_before = model_.velocity_wrench(nominal, input.speed_before);
  const Wrench velocity = 0.5 * (velocity_before + model_.velocity_wrench(nominal, input.speed_after));
  const Wrench y = inertial + velocity;
  if (!y.allFinite()) {
    ++skipped_;
    return false;
  }
  // Psi_k = [B diag(T_k)  I_4].
  for (int i = 0; i < n_; ++i) psi_.col(i) = b_.col(i) * input.thrust(i);
  psi_.rightCols(4).setIdentity();

  // R_k = lambda R + (1 - lambda) R_0 + Psi' W Psi;  r_k likewise.
  const double lambda = params_.forgetting;
  for (int i = 0; i < n_; ++i) {  // a_i of the collinear groups' weights (header)
    double& mean = mean_thrust_[static_cast<std::size_t>(i)];
    mean = lambda * mean + (1.0 - lambda) * std::abs(input.thrust(i));
  }
  information_ *= lambda;
  information_ += (1.0 - lambda) * prior_information_;
  information_vector_ *= lambda;
  information_vector_ += (1.0 - lambda) * prior_vector_;
  // W_k: the noise model's variance of y_j this period (header: floor, thrust noise, model error).
  // Only what is known before the period enters (state k, the thrust told): a variance that
  // depended on y would weight the data by their own noise (a bias toward small |y|).
  for (int j = 0; j < 4; ++j) {
    double thrust_force2 = 0.0, thrust_force = 0.0;
    for (int i = 0; i < n_; ++i) {
      thrust_force2 += psi_(j, i) * psi_(j, i);
      thrust_force += psi_(j, i);
    }
    const double inertial_expected = thrust_force - velocity_before(j);  // M nu' of a healthy vehicle
    noise_var_(j) = params_.residual_std(j) * params_.residual_std(j) +
                    params_.thrust_noise * params_.thrust_noise * thrust_force2 +
                    params_.model_uncertainty * params_.model_uncertainty *
                        (inertial_expected * inertial_expected + velocity_before(j) * velocity_before(j));
  }
  for (int j = 0; j < 4; ++j) {
    const double w = 1.0 / noise_var_(j);
    for (int c = 0; c < p_; ++c) {
      const double wc = w * psi_(j, c);
      if (wc == 0.0) continue;
      for (int r = 0; r < p_; ++r) information_(r, c) += wc * psi_(j, r);
      information_vector_(c) += wc * y(j);
    }
  }

  // theta_hat: the box-constrained minimiser of 1/2 (theta - R^-1 r)' R (theta - R^-1 r),
  // i.e. 1/2 theta' R theta - r' theta.
  factor_.compute(information_);
  unconstrained_ = factor_.solve(information_vector_);
  g_ = -information_vector_;
  theta_ = unconstrained_;
  const qp::QpResult result = qp_.solve(information_, g_, a_eq_, b_eq_, a_in_, b_in_, theta_);
  if (result.status != qp::QpStatus::kOptimal || !theta_.allFinite()) {
    ++solver_failures_;
    theta_ = unconstrained_;
    for (int i = 0; i < n_; ++i) theta_(i) = std::clamp(theta_(i), 0.0, 1.0);
  }
  bias_ = theta_.tail(4);
  // Variance factor from the whitened a-posteriori residuals (loops: no temporaries).
  const double beta = params_.residual_smoothing;
  double whitened = 0.0;
  for (int j = 0; j < 4; ++j) {
    double residual = y(j);
    for (int c = 0; c < p_; ++c) residual -= psi_(j, c) * theta_(c);
    whitened += residual * residual / noise_var_(j);
  }
  variance_factor_ = std::max(1.0, (1.0 - beta) * variance_factor_ + beta * whitened / 4.0);
  ++steps_;
  decide();
  return true;
}

bool ThrusterDiagnoser::apply_rules(Decision& d, double efficiency, double std, bool may_know) const {
  const double loss = 1.0 - efficiency;
  d.known = may_know && std <= params_.max_std;
  const bool suspicious = d.known && loss >= params_.min_loss && loss >= z_alarm_ * std;
  const bool recovered = d.known && loss < 0.5 * params_.min_loss;
  d.suspect_steps = suspicious ? d.suspect_steps + 1 : 0;
  d.recover_steps = recovered ? d.recover_steps + 1 : 0;
  if (recovered) d.renewed = false;  // an episode ends when the estimate reads healthy again
  if (d.verdict == ThrusterVerdict::faulty) {
    if (d.recover_steps >= confirm_steps_) {
      d.verdict = ThrusterVerdict::healthy;
      d.reported = 1.0;
    } else if (suspicious && std::abs(efficiency - d.reported) >= params_.report_step) {
      d.reported = efficiency;
    }
  } else if (suspicious && !d.renewed) {
    // A change suspected: the efficiency may have jumped, so the evidence from before it (the
    // whole memory, mostly "healthy") is to be dropped and the decision made on the data from now
    // on (header: "A jump").
    d.renewed = true;
    d.suspect_steps = 0;
    return true;
  } else if (d.suspect_steps >= confirm_steps_) {
    d.verdict = ThrusterVerdict::faulty;
    d.reported = efficiency;
  } else if (!d.known) {
    d.verdict = ThrusterVerdict::unknown;
  } else if (!suspicious) {
    d.verdict = ThrusterVerdict::healthy;
  }
  return false;
}

void ThrusterDiagnoser::decide() {
  for (int i = 0; i < n_; ++i) {
    ThrusterDiagnosis& t = thrusters_[static_cast<std::size_t>(i)];
    // sigma_i = sqrt([R^-1]_ii).
    unit_.setZero();
    unit_(i) = 1.0;
    column_ = factor_.solve(unit_);
    t.std = std::sqrt(variance_factor_ * std::max(0.0, column_(i)));
    t.efficiency = theta_(i);
    const double column_norm2 = b_.col(i).squaredNorm();
    t.stuck_force = column_norm2 > 0.0 ? b_.col(i).dot(bias_) / column_norm2 : 0.0;
    if (apply_rules(own_[static_cast<std::size_t>(i)], t.efficiency, t.std, true)) forget_evidence(i);
  }
  decide_groups();
  // What is reported: a thruster's own decision, or its group's while the motion cannot tell it
  // apart (header "Collinear groups").
  for (int i = 0; i < n_; ++i) {
    ThrusterDiagnosis& t = thrusters_[static_cast<std::size_t>(i)];
    const Decision& own = own_[static_cast<std::size_t>(i)];
    const ThrusterVerdict before = t.verdict;
    const double reported_before = t.reported;
    const bool by_group = t.group >= 0 && own.verdict != ThrusterVerdict::faulty && !own.known;
    const Decision& d = by_group ? groups_[static_cast<std::size_t>(t.group)].decision : own;
    t.verdict = d.verdict;
    t.reported = d.verdict == ThrusterVerdict::faulty ? d.reported : 1.0;
    t.group_diagnosis = by_group;
    // The prior follows the diagnosis: a faulty thruster's is its reported efficiency (with no
    // new evidence its estimate stays at the diagnosis instead of drifting back to 1), any
    // other's is 1.
    const double prior = t.verdict == ThrusterVerdict::faulty ? t.reported : 1.0;
    if (prior_mean_(i) != prior) set_prior_mean(i, prior);
    t.changed = t.verdict != before || t.reported != reported_before;
  }
}

void ThrusterDiagnoser::decide_groups() {
  for (Group& group : groups_) {
    GroupDiagnosis& d = group.diagnosis;
    // w_i = |c_i| a_i / sum |c_l| a_l (|c_i| = |b_i|), or |c_i| / sum |c_l| before any thrust.
    double total = 0.0, norms = 0.0;
    bool active = true;
    for (int i : group.members) {
      total += b_.col(i).norm() * mean_thrust_[static_cast<std::size_t>(i)];
      norms += b_.col(i).norm();
      active = active && !own_[static_cast<std::size_t>(i)].known;
    }
    for (int i : group.members) {
      const double norm = b_.col(i).norm();
      group.weights(i) = total > 0.0 ? norm * mean_thrust_[static_cast<std::size_t>(i)] / total : norm / norms;
    }
    d.efficiency = group.weights.dot(theta_);
    column_ = factor_.solve(group.weights);
    d.std = std::sqrt(variance_factor_ * std::max(0.0, group.weights.dot(column_)));
    d.active = active;
    // The rules of a thruster's decision on (e_hat_G, sigma_G), while the group decides; its renewal
    // drops each member's evidence.
    if (apply_rules(group.decision, d.efficiency, d.std, active)) {
      for (int i : group.members) forget_evidence(i);
    }
    d.verdict = group.decision.verdict;
    d.reported = group.decision.reported;
    // A member faulty on its own but unknown on its own (resumed) is withdrawn on the group's
    // evidence of health.
    if (group.decision.recover_steps >= confirm_steps_) {
      for (int i : group.members) {
        Decision& own = own_[static_cast<std::size_t>(i)];
        if (own.verdict == ThrusterVerdict::faulty && !own.known) {
          own.verdict = ThrusterVerdict::healthy;
          own.reported = 1.0;
        }
      }
    }
  }
}

}  // namespace hov::fdi
