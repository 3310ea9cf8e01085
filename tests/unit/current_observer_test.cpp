// Current observer (eq. 32, NOTES item 8): the paper's settle/overshoot claim measured for plain
// PI and adaptive PI, tracking of a time-varying current, heading decoupling, allocation, params.
#include "observer/current_observer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>
#include <string>

#include "alloc_counter.hpp"
#include "core/angles.hpp"
#include "core/config.hpp"
#include "core/random.hpp"
#include "environment/ocean_current.hpp"

namespace hov::obs {
namespace {

constexpr double kDt = 0.1;

ObserverParams plain_pi() {
  ObserverParams p;
  p.type = ObserverParams::Type::kPi;
  p.kp = 1.0;
  p.ki = 1.0;
  return p;
}
ObserverParams adaptive_pi() { return ObserverParams{}; }

/// Drifting vehicle eta' = J(psi) nu_r + [c(t); 0], integrated by RK4 with 20 sub-steps per
/// period (independent of the observer's own exact-rotation discretisation).
void advance_plant(Pose& eta, const BodySpeed& nu, const std::function<Vec3(double)>& current, double t0, double dt) {
  const int sub = 20;
  const double h = dt / sub;
  auto f = [&](const Pose& e, double t) {
    const Vec3 c = current(t);
    Vec4 rate = kinematic_jacobian(e(3)) * nu;
    rate.head<3>() += c;
    return rate;
  };
  double t = t0;
  for (int i = 0; i < sub; ++i) {
    const Vec4 k1 = f(eta, t);
    const Vec4 k2 = f(eta + 0.5 * h * k1, t + 0.5 * h);
    const Vec4 k3 = f(eta + 0.5 * h * k2, t + 0.5 * h);
    const Vec4 k4 = f(eta + h * k3, t + h);
    eta += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    t += h;
  }
  eta(3) = wrap_angle(eta(3));
}

struct StepFigures {
  double settle_time = 0.0;    ///< first sample time from which every component stays in the 2 % band
  double overshoot_pct = 0.0;  ///< max over components and time of (estimate - c) / c, in %
  double kp_max = 0.0, kp_end = 0.0;
};

/// Vehicle at rest (or at a constant speed through the water), current jumps from 0 to
/// [0.2 0.2 0.2] at t = 0. Observer reset at t = 0, then one step per period.
StepFigures current_step(const ObserverParams& params, const BodySpeed& nu, double psi0, double horizon = 40.0) {
  CurrentObserver obs;
  obs.configure(params, kDt);
  Pose eta(0.0, 0.0, 0.0, psi0);
  obs.reset(eta);
  const Vec3 c(0.2, 0.2, 0.2);
  const auto current = [&](double) { return c; };
  StepFigures fig;
  double last_out = 0.0;
  const int steps = static_cast<int>(std::lround(horizon / kDt));
  for (int k = 1; k <= steps; ++k) {
    const double t = k * kDt;
    advance_plant(eta, nu, current, t - kDt, kDt);
    const Vec3& est = obs.step(eta, nu);
    for (int i = 0; i < 3; ++i) {
      const double rel = (est(i) - c(i)) / c(i);
      if (std::abs(rel) > 0.02) last_out = t;
      fig.overshoot_pct = std::max(fig.overshoot_pct, 100.0 * rel);
    }
    fig.kp_max = std::max(fig.kp_max, obs.kp_now());
  }
  fig.settle_time = last_out + kDt;
  fig.kp_end = obs.kp_now();
  return fig;
}

void report(const char* name, const StepFigures& f) {
  std::printf("[ observer ] %-28s settle (2 %%) %.1f s, overshoot %.2f %%, max Kp %.3f, final Kp %.3f\n", name,
              f.settle_time, f.overshoot_pct, f.kp_max, f.kp_end);
}

TEST(CurrentObserver, PaperClaimAdaptiveSettlesWithin5sWithoutOvershootPlainPiDoesNot) {
  const BodySpeed rest = BodySpeed::Zero();
  const StepFigures pi = current_step(plain_pi(), rest, 0.0);
  const StepFigures api = current_step(adaptive_pi(), rest, 0.0);
  report("plain PI (Kp = Ki = 1)", pi);
  report("adaptive PI", api);
  ::testing::Test::RecordProperty("pi_settle_s", std::to_string(pi.settle_time));
  ::testing::Test::RecordProperty("pi_overshoot_pct", std::to_string(pi.overshoot_pct));
  ::testing::Test::RecordProperty("adaptive_settle_s", std::to_string(api.settle_time));
  ::testing::Test::RecordProperty("adaptive_overshoot_pct", std::to_string(api.overshoot_pct));

  EXPECT_LE(api.settle_time, 5.0);
  EXPECT_LE(api.overshoot_pct, 0.5);
  EXPECT_GT(pi.overshoot_pct, 5.0);
  EXPECT_GT(pi.settle_time, 5.0);
  // Continuous-time reference values for zeta = 0.5: 16.3 % overshoot, about 8 s to 2 %.
  EXPECT_NEAR(pi.overshoot_pct, 16.3, 0.3);
}

TEST(CurrentObserver, ClaimHoldsWhileMovingThroughTheWater) {
  // Constant body speed through the water, constant heading, and a steady turn.
  const BodySpeed cruise(0.8, -0.2, 0.1, 0.0);
  const BodySpeed turning(0.8, 0.1, 0.0, 0.05);
  for (const auto& [name, nu, psi0] :
       {std::tuple{"cruise psi0 = 2.5", cruise, 2.5}, std::tuple{"turning r = 0.05", turning, 3.0}}) {
    const StepFigures pi = current_step(plain_pi(), nu, psi0);
    const StepFigures api = current_step(adaptive_pi(), nu, psi0);
    report((std::string("plain PI, ") + name).c_str(), pi);
    report((std::string("adaptive PI, ") + name).c_str(), api);
    EXPECT_LE(api.settle_time, 5.0) << name;
    EXPECT_LE(api.overshoot_pct, 0.5) << name;
    EXPECT_GT(pi.overshoot_pct, 5.0) << name;
    EXPECT_GT(pi.settle_time, 5.0) << name;
  }
}

TEST(CurrentObserver, AdaptiveGainsStayBoundedAndRelax) {
  const ObserverParams p = adaptive_pi();
  const StepFigures f = current_step(p, BodySpeed::Zero(), 0.0, 80.0);
  EXPECT_GT(f.kp_max, p.fast_pole + p.slow_pole_min + 0.5);  // the adaptation acted
  EXPECT_LE(f.kp_max, p.fast_pole + p.slow_pole_max + 1e-12);
  EXPECT_NEAR(f.kp_end, p.fast_pole + p.slow_pole_min, 1e-3);  // leaked back to nominal
  // Frozen at the nominal gains, the same design would miss the 5 s (the adaptation matters).
  ObserverParams frozen = p;
  frozen.adaptation_rate = 0.0;
  const StepFigures ff = current_step(frozen, BodySpeed::Zero(), 0.0);
  report("adaptive PI, adaptation off", ff);
  EXPECT_GT(ff.settle_time, 5.0);
  EXPECT_LE(ff.overshoot_pct, 0.5);
}

TEST(CurrentObserver, NoOvershootForStepsOfOtherSizesAndSigns) {
  for (double size : {0.02, 0.05, -0.3, 0.5, 1.0}) {
    CurrentObserver obs;
    obs.configure(adaptive_pi(), kDt);
    Pose eta = Pose::Zero();
    obs.reset(eta);
    const Vec3 c(size, -0.5 * size, 0.25 * size);
    double worst = 0.0;
    for (int k = 1; k <= 400; ++k) {
      advance_plant(
          eta, BodySpeed::Zero(), [&](double) { return c; }, (k - 1) * kDt, kDt);
      const Vec3& est = obs.step(eta, BodySpeed::Zero());
      for (int i = 0; i < 3; ++i) worst = std::max(worst, (est(i) - c(i)) / c(i));
    }
    EXPECT_LE(100.0 * worst, 0.5) << "step " << size;
    EXPECT_LT((obs.estimate() - c).norm(), 1e-6 * std::abs(size)) << "step " << size;
  }
}

TEST(CurrentObserver, TracksSlowlyTimeVaryingCurrent) {
  const auto current = [](double t) {
    return Vec3(0.2 + 0.1 * std::sin(2 * std::numbers::pi * t / 60.0), 0.1 * std::cos(2 * std::numbers::pi * t / 90.0),
                0.05 * std::sin(2 * std::numbers::pi * t / 120.0));
  };
  const BodySpeed nu(0.6, 0.1, 0.05, 0.02);
  for (const auto& [name, params] : {std::pair{"plain PI", plain_pi()}, std::pair{"adaptive PI", adaptive_pi()}}) {
    CurrentObserver obs;
    obs.configure(params, kDt);
    Pose eta(5.0, -3.0, 10.0, 1.0);
    obs.reset(eta);
    double worst = 0.0, sum2 = 0.0;
    int n = 0;
    for (int k = 1; k <= 6000; ++k) {
      const double t = k * kDt;
      advance_plant(eta, nu, current, t - kDt, kDt);
      const Vec3& est = obs.step(eta, nu);
      if (t > 30.0) {
        const double err = (est - current(t)).norm();
        worst = std::max(worst, err);
        sum2 += err * err;
        ++n;
      }
    }
    std::printf("[ observer ] %-12s sinusoidal current (periods 60/90/120 s): max error %.4f m/s, rms %.4f m/s\n", name,
                worst, std::sqrt(sum2 / n));
    EXPECT_LT(worst, 0.03) << name;
  }
}

// The project's time-varying current (environment/ocean_current.hpp), 2000 s, vehicle cruising
// and turning slowly. Order 1 (Ornstein-Uhlenbeck) has white increments, amplified by the speed
// map in the 5 % tail, so no observer follows it closely; order 2 has differentiable paths.
TEST(CurrentObserver, TracksTheTimeVaryingCurrentModel) {
  struct Figures {
    double rms = 0.0, worst = 0.0;
  };
  auto run = [](const ObserverParams& params, int order) {
    env::OceanCurrentParams cp;
    cp.model = env::OceanCurrentParams::Model::kTimeVarying;
    cp.order = order;
    env::OceanCurrent ocean;
    ocean.configure(cp, 11);
    CurrentObserver obs;
    obs.configure(params, kDt);
    Pose eta = Pose::Zero();
    obs.reset(eta);
    const BodySpeed nu(0.5, 0.0, 0.0, 0.01);
    double sum2 = 0.0;
    int n = 0;
    Figures f;
    for (int k = 1; k <= 20000; ++k) {
      const Vec3 c = ocean.velocity();  // piecewise constant over the period
      advance_plant(
          eta, nu, [&](double) { return c; }, (k - 1) * kDt, kDt);
      ocean.step(kDt);
      const Vec3& est = obs.step(eta, nu);
      if (k * kDt > 20.0) {
        const double err = (est - c).norm();
        f.worst = std::max(f.worst, err);
        sum2 += err * err;
        ++n;
      }
    }
    f.rms = std::sqrt(sum2 / n);
    return f;
  };
  for (int order : {1, 2}) {
    const Figures pi = run(plain_pi(), order);
    const Figures api = run(adaptive_pi(), order);
    std::printf(
        "[ observer ] time-varying current order %d (2000 s): plain PI rms %.4f max %.4f m/s; "
        "adaptive PI rms %.4f max %.4f m/s\n",
        order, pi.rms, pi.worst, api.rms, api.worst);
    if (order == 1) {
      EXPECT_LT(api.rms, 0.04);
      EXPECT_LT(api.worst, 0.25);
    } else {
      EXPECT_LT(api.rms, 0.01);
      EXPECT_LT(api.worst, 0.03);
    }
  }
}

// Position-measurement noise (std 1 cm, inside the default noise floor innovation_scale = 5 cm):
// the filtered innovation keeps the noise from driving the gains up, so the steady-state noise of
// the adaptive estimate stays close to plain PI's (nominal H2 noise gain 0.225 vs 0.25).
TEST(CurrentObserver, MeasurementNoiseDoesNotDriveTheAdaptation) {
  auto steady_rms = [](const ObserverParams& params, double& kp_max) {
    CurrentObserver obs;
    obs.configure(params, kDt);
    Pose eta = Pose::Zero();
    obs.reset(eta);
    Random rng(5);
    const Vec3 c(0.2, 0.2, 0.2);
    double sum2 = 0.0;
    int n = 0;
    kp_max = 0.0;
    for (int k = 1; k <= 20000; ++k) {
      eta.head<3>() += kDt * c;
      Pose measured = eta;
      for (int i = 0; i < 3; ++i) measured(i) += 0.01 * rng.normal();
      const Vec3& est = obs.step(measured, BodySpeed::Zero());
      if (k * kDt > 30.0) {
        sum2 += (est - c).squaredNorm() / 3.0;
        ++n;
        kp_max = std::max(kp_max, obs.kp_now());
      }
    }
    return std::sqrt(sum2 / n);
  };
  double kp_pi = 0.0, kp_api = 0.0;
  const double pi = steady_rms(plain_pi(), kp_pi);
  const double api = steady_rms(adaptive_pi(), kp_api);
  std::printf(
      "[ observer ] position noise 1 cm: steady rms error per axis plain PI %.4f, adaptive PI %.4f m/s "
      "(adaptive Kp max %.2f, nominal %.2f)\n",
      pi, api, kp_api, adaptive_pi().fast_pole + adaptive_pi().slow_pole_min);
  EXPECT_LT(api, 1.3 * pi);
  EXPECT_LT(kp_api, adaptive_pi().fast_pole + adaptive_pi().slow_pole_min + 0.5);
}

TEST(CurrentObserver, HeadingChannelDoesNotPolluteXyz) {
  // Vehicle turning through +-pi many times. Run B reports a biased yaw rate (gyro bias 0.05
  // rad/s): the xyz estimates must be bit-identical to run A, and the heading channel picks up
  // the bias.
  const Vec3 c(0.2, 0.2, 0.2);
  const BodySpeed nu_true(1.0, 0.2, 0.0, 0.3);
  BodySpeed nu_biased = nu_true;
  nu_biased(3) += 0.05;
  CurrentObserver a, b;
  a.configure(adaptive_pi(), kDt);
  b.configure(adaptive_pi(), kDt);
  Pose eta(0.0, 0.0, 0.0, 3.0);
  a.reset(eta);
  b.reset(eta);
  for (int k = 1; k <= 600; ++k) {
    advance_plant(
        eta, nu_true, [&](double) { return c; }, (k - 1) * kDt, kDt);
    const Vec3 ea = a.step(eta, nu_true);
    const Vec3 eb = b.step(eta, nu_biased);
    ASSERT_EQ(ea, eb) << "step " << k;
  }
  EXPECT_LT((a.estimate() - c).cwiseAbs().maxCoeff(), 1e-5);
  EXPECT_NEAR(a.heading_rate_estimate(), 0.0, 1e-6);
  EXPECT_NEAR(b.heading_rate_estimate(), -0.05, 1e-6);
  EXPECT_LT((a.eta_hat().head<3>() - eta.head<3>()).norm(), 1e-5);
}

TEST(CurrentObserver, CallingStepAtTheResetInstantIsHarmless) {
  // Convention A: step() at the reset instant first (latches), then once per period.
  // Convention B: first step() one period after reset(). Same estimates.
  const Vec3 c(0.1, -0.2, 0.05);
  const BodySpeed nu(0.7, 0.0, 0.0, 0.0);
  CurrentObserver a, b;
  a.configure(adaptive_pi(), kDt);
  b.configure(adaptive_pi(), kDt);
  Pose eta(1.0, 2.0, 3.0, 0.4);
  a.reset(eta);
  b.reset(eta);
  EXPECT_EQ(a.step(eta, nu), Vec3::Zero());
  for (int k = 1; k <= 100; ++k) {
    advance_plant(
        eta, nu, [&](double) { return c; }, (k - 1) * kDt, kDt);
    ASSERT_EQ(a.step(eta, nu), b.step(eta, nu)) << "step " << k;
  }
}

TEST(CurrentObserver, NonFiniteMeasurementIsIgnored) {
  const Vec3 c(0.2, 0.2, 0.2);
  CurrentObserver obs;
  obs.configure(adaptive_pi(), kDt);
  Pose eta = Pose::Zero();
  obs.reset(eta);
  for (int k = 1; k <= 300; ++k) {
    advance_plant(
        eta, BodySpeed::Zero(), [&](double) { return c; }, (k - 1) * kDt, kDt);
    if (k == 100) {
      const Vec3 before = obs.estimate();
      Pose bad = eta;
      bad(1) = std::nan("");
      EXPECT_EQ(obs.step(bad, BodySpeed::Zero()), before);
      continue;
    }
    obs.step(eta, BodySpeed::Zero());
  }
  EXPECT_LT((obs.estimate() - c).norm(), 1e-6);
}

TEST(CurrentObserver, StepDoesNotAllocate) {
  for (const ObserverParams& params : {plain_pi(), adaptive_pi()}) {
    CurrentObserver obs;
    obs.configure(params, kDt);
    obs.reset(Pose(0.0, 0.0, 0.0, 3.1));
    Pose eta(0.0, 0.0, 0.0, 3.1);
    const BodySpeed nu(0.5, 0.1, 0.0, 0.2);
    test::AllocationScope scope;
    double sum = 0.0;
    for (int k = 1; k <= 2000; ++k) {
      eta += kDt * (kinematic_jacobian(eta(3)) * nu + Vec4(0.2, 0.2, 0.2, 0.0));
      eta(3) = wrap_angle(eta(3));
      sum += obs.step(eta, nu).sum() + obs.kp_now() + obs.ki_now() + obs.estimate().x();
    }
    obs.reset(eta);
    EXPECT_EQ(scope.count(), 0u);
    EXPECT_TRUE(std::isfinite(sum));
  }
}

TEST(CurrentObserver, BadParametersThrow) {
  CurrentObserver obs;
  ObserverParams p = plain_pi();
  p.kp = 0.0;
  EXPECT_THROW(obs.configure(p, kDt), std::invalid_argument);
  p = plain_pi();
  p.ki = -1.0;
  EXPECT_THROW(obs.configure(p, kDt), std::invalid_argument);
  EXPECT_THROW(obs.configure(plain_pi(), 0.0), std::invalid_argument);
  EXPECT_THROW(obs.configure(plain_pi(), std::nan("")), std::invalid_argument);
  p = adaptive_pi();
  p.slow_pole_max = p.fast_pole + 1.0;  // would allow zeta < 1
  EXPECT_THROW(obs.configure(p, kDt), std::invalid_argument);
  p = adaptive_pi();
  p.slow_pole_min = p.slow_pole_max + 0.1;
  EXPECT_THROW(obs.configure(p, kDt), std::invalid_argument);
  p = adaptive_pi();
  p.innovation_scale = 0.0;
  EXPECT_THROW(obs.configure(p, kDt), std::invalid_argument);
  p = adaptive_pi();
  p.innovation_filter = -0.1;
  EXPECT_THROW(obs.configure(p, kDt), std::invalid_argument);
  p = adaptive_pi();
  p.leakage = 0.0;
  EXPECT_THROW(obs.configure(p, kDt), std::invalid_argument);
}

ObserverParams parse(const std::string& text) {
  const ConfigNode root = ConfigNode::load_string(text, "observer.yaml");
  return ObserverParams::from_yaml(root.child("observer"));
}

std::string error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "<no error>";
}

TEST(CurrentObserverYaml, ReadsAndRejects) {
  const ObserverParams pi = parse("observer: {type: pi, kp: 2, ki: 0.5}");
  EXPECT_EQ(pi.type, ObserverParams::Type::kPi);
  EXPECT_EQ(pi.kp, 2.0);
  EXPECT_EQ(pi.ki, 0.5);
  const ObserverParams a = parse(
      "observer: {type: adaptive_pi, fast_pole: 4, slow_pole_min: 0.5, slow_pole_max: 3, innovation_scale: 0.07,"
      " innovation_filter: 0, adaptation_rate: 2, leakage: 0.1}");
  EXPECT_EQ(a.type, ObserverParams::Type::kAdaptivePi);
  EXPECT_EQ(a.fast_pole, 4.0);
  EXPECT_EQ(a.slow_pole_min, 0.5);
  EXPECT_EQ(a.slow_pole_max, 3.0);
  EXPECT_EQ(a.innovation_scale, 0.07);
  EXPECT_EQ(a.innovation_filter, 0.0);
  EXPECT_EQ(a.adaptation_rate, 2.0);
  EXPECT_EQ(a.leakage, 0.1);

  std::string e = error_of("observer: {type: kalman}");
  EXPECT_NE(e.find("observer.yaml: observer.type"), std::string::npos) << e;
  e = error_of("observer: {type: pi, kp: -1}");
  EXPECT_NE(e.find("observer.kp"), std::string::npos) << e;
  e = error_of("observer: {type: pi, kp: 1, ki: 1, fast_pole: 3}");  // key of the other type
  EXPECT_NE(e.find("observer.fast_pole"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key"), std::string::npos) << e;
  e = error_of("observer: {type: adaptive_pi, slow_pole_max: 5}");
  EXPECT_NE(e.find("observer.slow_pole_max"), std::string::npos) << e;
  e = error_of("observer: {type: adaptive_pi, innovation_filter: -1}");
  EXPECT_NE(e.find("observer.innovation_filter"), std::string::npos) << e;
  e = error_of("observer: {type: adaptive_pi, leakage: 0}");
  EXPECT_NE(e.find("observer.leakage"), std::string::npos) << e;
}


// Restarts and gaps (header: "Restarts and gaps"): warm_start(), warming(), resync().

/// One period of the drifting vehicle, exactly: constant body speed nu through the water (with a
/// constant yaw rate the heading is linear and the rotation integrates in closed form) plus the
/// constant inertial current c. (An Euler step eta + dt (R(psi) nu + c) is exact only for r = 0:
/// with r = 0.05 rad/s at 0.8 m/s it is off by O(|nu| r dt^2), which shows as 2e-3 m/s in d.)
Pose exact_next(const Pose& eta, const BodySpeed& nu, const Vec3& c, double dt) {
  Pose next = eta;
  const double psi0 = eta(3), r = nu(3), psi1 = psi0 + r * dt;
  double dx = 0.0, dy = 0.0;
  if (r == 0.0) {
    dx = dt * (std::cos(psi0) * nu(0) - std::sin(psi0) * nu(1));
    dy = dt * (std::sin(psi0) * nu(0) + std::cos(psi0) * nu(1));
  } else {
    const double int_cos = (std::sin(psi1) - std::sin(psi0)) / r, int_sin = (std::cos(psi0) - std::cos(psi1)) / r;
    dx = nu(0) * int_cos - nu(1) * int_sin;
    dy = nu(0) * int_sin + nu(1) * int_cos;
  }
  next(0) += dx + dt * c(0);
  next(1) += dy + dt * c(1);
  next(2) += dt * (nu(2) + c(2));
  next(3) = wrap_angle(psi1);
  return next;
}

TEST(CurrentObserverRestart, WarmStartTakesTheFirstPeriodsApparentCurrent) {
  const Vec3 c(0.2, 0.2, 0.2);
  struct Case {
    const char* name;
    BodySpeed nu;
    double psi0, tolerance;
  };
  for (const Case& cs : {Case{"constant heading", BodySpeed(0.8, -0.2, 0.1, 0.0), 2.5, 1e-9},
                         Case{"yaw rate 0.05", BodySpeed(0.8, 0.1, 0.0, 0.05), 3.1, 1e-9}}) {
    for (const auto& [type, params] : {std::pair{"plain PI", plain_pi()}, std::pair{"adaptive PI", adaptive_pi()}}) {
      SCOPED_TRACE(std::string(cs.name) + ", " + type);
      // The vehicle has been moving for a while when the observer joins at eta_k.
      Pose eta_k(5.0, -3.0, 10.0, cs.psi0);
      for (int k = 0; k < 37; ++k) eta_k = exact_next(eta_k, cs.nu, c, kDt);
      const Pose eta_k1 = exact_next(eta_k, cs.nu, c, kDt);

      CurrentObserver warm;
      warm.configure(params, kDt);
      EXPECT_FALSE(warm.warming());
      warm.warm_start(eta_k);
      EXPECT_TRUE(warm.warming());
      EXPECT_EQ(warm.step(eta_k, cs.nu), Vec3::Zero());  // the reset instant: only latches
      EXPECT_TRUE(warm.warming());
      const Vec3 est = warm.step(eta_k1, cs.nu);
      EXPECT_FALSE(warm.warming());
      EXPECT_LT((est - c).cwiseAbs().maxCoeff(), cs.tolerance) << est.transpose();
      EXPECT_LT(warm.innovation().cwiseAbs().maxCoeff(), 1e-15);
      EXPECT_NEAR(warm.heading_rate_estimate(), 0.0, cs.tolerance);

      // It is the steady state: further periods keep it.
      Pose eta = eta_k1;
      double worst = 0.0;
      for (int k = 0; k < 50; ++k) {
        eta = exact_next(eta, cs.nu, c, kDt);
        worst = std::max(worst, (warm.step(eta, cs.nu) - c).cwiseAbs().maxCoeff());
      }
      EXPECT_LT(worst, cs.tolerance);

      // Without the call at the reset instant the first step after warm_start is the period.
      CurrentObserver direct;
      direct.configure(params, kDt);
      direct.warm_start(eta_k);
      EXPECT_EQ(direct.step(eta_k1, cs.nu), est);
      EXPECT_FALSE(direct.warming());

      // A cold start from the same pose is still far from c after the same two steps.
      CurrentObserver cold;
      cold.configure(params, kDt);
      cold.reset(eta_k);
      EXPECT_FALSE(cold.warming());
      EXPECT_EQ(cold.step(eta_k, cs.nu), Vec3::Zero());
      const Vec3 cold_est = cold.step(eta_k1, cs.nu);
      EXPECT_GT((cold_est - c).cwiseAbs().minCoeff(), 0.05) << cold_est.transpose();
    }
  }
}

TEST(CurrentObserverRestart, ResyncLatchesAGapInsteadOfIntegratingIt) {
  const Vec3 c(0.2, 0.2, 0.2);
  const BodySpeed nu(0.8, -0.2, 0.1, 0.0);
  for (const auto& [type, params] : {std::pair{"plain PI", plain_pi()}, std::pair{"adaptive PI", adaptive_pi()}}) {
    SCOPED_TRACE(type);
    CurrentObserver with, without;
    with.configure(params, kDt);
    without.configure(params, kDt);
    Pose eta(1.0, 2.0, -4.0, 0.7);
    with.reset(eta);
    without.reset(eta);
    for (int k = 1; k <= 300; ++k) {
      eta = exact_next(eta, nu, c, kDt);
      with.step(eta, nu);
      without.step(eta, nu);
    }
    ASSERT_EQ(with.estimate(), without.estimate());
    const Vec3 before = with.estimate();
    ASSERT_LT((before - c).cwiseAbs().maxCoeff(), 1e-4);

    // 30 samples lost while the vehicle keeps moving; then the sample after the gap.
    for (int k = 0; k < 30; ++k) eta = exact_next(eta, nu, c, kDt);
    eta = exact_next(eta, nu, c, kDt);

    with.resync();
    EXPECT_FALSE(with.warming());
    const Vec3 after = with.step(eta, nu);
    EXPECT_LT((after - before).cwiseAbs().maxCoeff(), 1e-12) << after.transpose();
    EXPECT_LT((with.eta_hat() - eta).cwiseAbs().maxCoeff(), 1e-12);  // x2 = 0 at the latched sample

    const Vec3 jumped = without.step(eta, nu);
    double moved = (jumped - before).cwiseAbs().maxCoeff();

    Pose next = eta;
    double worst_with = 0.0;
    for (int k = 0; k < 100; ++k) {
      next = exact_next(next, nu, c, kDt);
      worst_with = std::max(worst_with, (with.step(next, nu) - c).cwiseAbs().maxCoeff());
      moved = std::max(moved, (without.step(next, nu) - before).cwiseAbs().maxCoeff());
    }
    EXPECT_LT(worst_with, 0.01);
    EXPECT_GT((jumped - before).cwiseAbs().maxCoeff(), 0.05) << jumped.transpose();  // on the first step already
    EXPECT_GT(moved, 0.05);
    std::printf("[ observer ] %-12s 30-sample gap: with resync max error %.2e m/s, without it moves %.3f m/s\n", type,
                worst_with, moved);
  }
}

TEST(CurrentObserverRestart, WarmStartResyncAndStepDoNotAllocate) {
  const Vec3 c(0.2, 0.2, 0.2);
  const BodySpeed nu(0.5, 0.1, 0.0, 0.2);
  for (const ObserverParams& params : {plain_pi(), adaptive_pi()}) {
    CurrentObserver obs;
    obs.configure(params, kDt);
    Pose eta(0.0, 0.0, 0.0, 3.1);
    std::size_t count = 0;
    double sum = 0.0;
    {
      test::AllocationScope scope;
      obs.warm_start(eta);
      sum += obs.step(eta, nu).sum();
      for (int k = 1; k <= 500; ++k) {
        eta = exact_next(eta, nu, c, kDt);
        if (k % 50 == 0) obs.resync();
        if (k % 170 == 0) obs.warm_start(eta);
        if (k % 7 == 3) continue;  // a lost sample
        sum += obs.step(eta, nu).sum() + (obs.warming() ? 1.0 : 0.0);
      }
      count = scope.count();
    }
    EXPECT_EQ(count, 0u);
    EXPECT_TRUE(std::isfinite(sum));
  }
}

}  // namespace
}  // namespace hov::obs
