#include "observer/current_observer.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/angles.hpp"

namespace hov::obs {

namespace {

bool positive_finite(double v) { return std::isfinite(v) && v > 0.0; }

void require(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument("ObserverParams: " + message);
}

/// A gain, pole or scale in (0, kMaxObserverGain]: beyond, the exact discretisation's exponentials
/// and products leave double precision (and no current observer needs a 1 ms time constant).
double read_positive(const ConfigNode& node, const std::string& key, double fallback) {
  const double v = node.get_double(key, fallback, 0.0, kMaxObserverGain);
  if (!(v > 0.0)) node.fail(key, "must be > 0, got " + std::to_string(v));
  return v;
}

}  // namespace

ObserverParams ObserverParams::from_yaml(const ConfigNode& node) {
  if (!node.is_map()) node.fail("", "expected a mapping with at least 'type'");
  ObserverParams p;
  const std::string type = node.get_choice("type", "adaptive_pi", {"pi", "adaptive_pi"});
  if (type == "pi") {
    p.type = Type::kPi;
    p.kp = read_positive(node, "kp", p.kp);
    p.ki = read_positive(node, "ki", p.ki);
  } else {
    p.type = Type::kAdaptivePi;
    p.fast_pole = read_positive(node, "fast_pole", p.fast_pole);
    p.slow_pole_min = read_positive(node, "slow_pole_min", p.slow_pole_min);
    p.slow_pole_max = read_positive(node, "slow_pole_max", p.slow_pole_max);
    p.innovation_scale = read_positive(node, "innovation_scale", p.innovation_scale);
    p.innovation_filter = node.get_double("innovation_filter", p.innovation_filter, 0.0, kMaxObserverTimeConstant);
    p.adaptation_rate = node.get_double("adaptation_rate", p.adaptation_rate, 0.0, kMaxObserverGain);
    p.leakage = read_positive(node, "leakage", p.leakage);
    if (p.slow_pole_max < p.slow_pole_min) node.fail("slow_pole_max", "must be >= slow_pole_min");
    if (p.slow_pole_max > p.fast_pole) {
      node.fail("slow_pole_max", "must be <= fast_pole (keeps the damping ratio >= 1 and the no-overshoot property)");
    }
  }
  node.finish_validated([&] { validate(p); });
  return p;
}

void validate(const ObserverParams& p) {
  if (p.type == ObserverParams::Type::kPi) {
    require(positive_finite(p.kp), "kp must be finite and > 0");
    require(positive_finite(p.ki), "ki must be finite and > 0");
    return;
  }
  require(positive_finite(p.fast_pole), "fast_pole must be finite and > 0");
  require(positive_finite(p.slow_pole_min), "slow_pole_min must be finite and > 0");
  require(positive_finite(p.slow_pole_max), "slow_pole_max must be finite and > 0");
  require(p.slow_pole_min <= p.slow_pole_max, "slow_pole_min must be <= slow_pole_max");
  require(p.slow_pole_max <= p.fast_pole, "slow_pole_max must be <= fast_pole");
  require(positive_finite(p.innovation_scale), "innovation_scale must be finite and > 0");
  require(std::isfinite(p.innovation_filter) && p.innovation_filter >= 0.0,
          "innovation_filter must be finite and >= 0");
  require(std::isfinite(p.adaptation_rate) && p.adaptation_rate >= 0.0, "adaptation_rate must be finite and >= 0");
  require(positive_finite(p.leakage), "leakage must be finite and > 0");
}

CurrentObserver::Discrete CurrentObserver::discretise(double kp, double ki, double dt) {
  // exp(A dt) for A = [-kp -1; ki 0]: eigenvalues h +- q, h = -kp/2, q^2 = kp^2/4 - ki.
  // exp(A dt) = e^{h dt} [C I + S (A - h I)], C = cosh(q dt) (cos for q^2 < 0), S = sinh(q dt)/q.
  const double h = -0.5 * kp;
  const double q2 = 0.25 * kp * kp - ki;
  double ec = 0.0, es = 0.0;  // e^{h dt} C, e^{h dt} S
  if (std::abs(q2) * dt * dt < 1e-8) {
    const double eh = std::exp(h * dt);
    ec = eh * (1.0 + 0.5 * q2 * dt * dt);
    es = eh * dt * (1.0 + q2 * dt * dt / 6.0);
  } else if (q2 > 0.0) {
    const double q = std::sqrt(q2);
    const double e1 = std::exp((h + q) * dt), e2 = std::exp((h - q) * dt);  // both decaying
    ec = 0.5 * (e1 + e2);
    es = 0.5 * (e1 - e2) / q;
  } else {
    const double q = std::sqrt(-q2);
    const double eh = std::exp(h * dt);
    ec = eh * std::cos(q * dt);
    es = eh * std::sin(q * dt) / q;
  }
  Discrete d{};
  d.phi11 = ec - 0.5 * kp * es;
  d.phi12 = -es;
  d.phi21 = ki * es;
  d.phi22 = ec + 0.5 * kp * es;
  // Gamma = A^-1 (Phi - I) [1; 0] = [-phi12; 1 - phi22]
  d.gamma1 = es;
  d.gamma2 = 1.0 - d.phi22;
  return d;
}

void CurrentObserver::set_translational_gains(double slow_pole) {
  slow_pole_ = slow_pole;
  if (params_.type == ObserverParams::Type::kPi) {
    kp_ = params_.kp;
    ki_ = params_.ki;
  } else {
    kp_ = params_.fast_pole + slow_pole;
    ki_ = params_.fast_pole * slow_pole;
  }
  trans_ = discretise(kp_, ki_, dt_);
}

void CurrentObserver::configure(const ObserverParams& params, double dt) {
  validate(params);
  if (!positive_finite(dt)) throw std::invalid_argument("CurrentObserver: dt must be finite and > 0");
  params_ = params;
  dt_ = dt;
  filter_gain_ = params.innovation_filter > 0.0 ? -std::expm1(-dt / params.innovation_filter) : 1.0;
  if (params.type == ObserverParams::Type::kPi) {
    heading_ = discretise(params.kp, params.ki, dt);
  } else {
    heading_ = discretise(params.fast_pole + params.slow_pole_min, params.fast_pole * params.slow_pole_min, dt);
  }
  reset(Pose::Zero());
}

void CurrentObserver::warm_start(const Pose& eta) {
  reset(eta);
  warm_start_ = true;
}

void CurrentObserver::resync() {
  need_latch_ = true;
  first_after_reset_ = false;
  x2_.setZero();
  innovation_filtered_.setZero();
}

void CurrentObserver::reset(const Pose& eta) {
  warm_start_ = false;
  set_translational_gains(params_.type == ObserverParams::Type::kPi ? 0.0 : params_.slow_pole_min);
  x1_.setZero();
  x2_.setZero();
  innovation_filtered_.setZero();
  estimate_.setZero();
  nu_prev_.setZero();
  have_prev_speed_ = false;
  if (eta.allFinite()) {
    eta_prev_ = eta;
    eta_prev_(3) = wrap_angle(eta(3));
    first_after_reset_ = true;
    need_latch_ = false;
  } else {
    eta_prev_.setZero();
    first_after_reset_ = false;
    need_latch_ = true;
  }
}

Pose CurrentObserver::eta_hat() const {
  Pose out = eta_prev_ - x2_;
  out(3) = wrap_angle(out(3));
  return out;
}

const Vec3& CurrentObserver::step(const Pose& eta, const BodySpeed& nu) {
  if (!eta.allFinite() || !nu.allFinite()) {
    need_latch_ = true;
    return estimate_;
  }
  const double psi = wrap_angle(eta(3));
  const bool same_instant = first_after_reset_ && eta.head<3>() == eta_prev_.head<3>() && psi == eta_prev_(3);
  first_after_reset_ = false;
  if (need_latch_ || same_instant) {
    eta_prev_ = eta;
    eta_prev_(3) = psi;
    nu_prev_ = nu;
    have_prev_speed_ = true;
    need_latch_ = false;
    return estimate_;
  }

  // Kinematic increment over the period: speeds averaged over the two samples, heading linear
  // between the two measured headings (exact rotation integral for constant u, v, r).
  const BodySpeed nu_avg = have_prev_speed_ ? BodySpeed(0.5 * (nu_prev_ + nu)) : nu;
  const double dpsi = wrap_angle(psi - eta_prev_(3));
  const double psi_mid = eta_prev_(3) + 0.5 * dpsi;
  const double half = 0.5 * dpsi;
  const double sinc = std::abs(half) < 1e-4 ? 1.0 - half * half / 6.0 : std::sin(half) / half;
  const double c = std::cos(psi_mid), s = std::sin(psi_mid);
  Vec4 kin;
  kin << dt_ * sinc * (c * nu_avg(0) - s * nu_avg(1)), dt_ * sinc * (s * nu_avg(0) + c * nu_avg(1)), dt_ * nu_avg(2),
      dt_ * nu_avg(3);
  Vec4 delta;
  delta << eta(0) - eta_prev_(0), eta(1) - eta_prev_(1), eta(2) - eta_prev_(2), dpsi;
  const Vec4 d = (delta - kin) / dt_;  // apparent current over the period
  if (warm_start_) {
    // Warm start: the estimate is the apparent current of this first measured period.
    x1_ = d;
    x2_.setZero();
    warm_start_ = false;
    return finish_step(eta, psi, nu);
  }

  // Exact flow of eq. 32 over the period with d held.
  for (int i = 0; i < 4; ++i) {
    const Discrete& m = i < 3 ? trans_ : heading_;
    const double x2 = m.phi11 * x2_(i) + m.phi12 * x1_(i) + m.gamma1 * d(i);
    const double x1 = m.phi21 * x2_(i) + m.phi22 * x1_(i) + m.gamma2 * d(i);
    x2_(i) = x2;
    x1_(i) = x1;
  }
  x2_(3) = wrap_angle(x2_(3));

  if (params_.type == ObserverParams::Type::kAdaptivePi) {
    // lambda_s' = gamma g (lambda_max - lambda_s) - sigma (lambda_s - lambda_min), rho frozen:
    // lambda_s -> lambda_inf + (lambda_s - lambda_inf) exp(-(gamma g + sigma) dt).
    innovation_filtered_ += filter_gain_ * (x2_.head<3>() - innovation_filtered_);
    const double rho = innovation_filtered_.norm() / params_.innovation_scale;
    const double g = rho * rho / (1.0 + rho * rho);
    const double rate = params_.adaptation_rate * g + params_.leakage;
    const double target =
        (params_.adaptation_rate * g * params_.slow_pole_max + params_.leakage * params_.slow_pole_min) / rate;
    double next = target + (slow_pole_ - target) * std::exp(-rate * dt_);
    next = std::clamp(next, params_.slow_pole_min, params_.slow_pole_max);
    if (next != slow_pole_) set_translational_gains(next);
  }
  return finish_step(eta, psi, nu);
}

const Vec3& CurrentObserver::finish_step(const Pose& eta, double psi, const BodySpeed& nu) {
  estimate_ = x1_.head<3>();
  eta_prev_ = eta;
  eta_prev_(3) = psi;
  nu_prev_ = nu;
  have_prev_speed_ = true;
  return estimate_;
}

}  // namespace hov::obs
