// Adaptive dynamics controller (eq. 28-31): sign convention, tracking on the true plant, tracking
// with a wrong initial model thanks to adaptation, anti-windup, zero allocation.
#include <gtest/gtest.h>

#include <cmath>

#include "alloc_counter.hpp"
#include "config_error.hpp"
#include "dynamics/adaptive_controller.hpp"
#include "vehicle/hydrodynamics.hpp"

namespace hov::dyn {
namespace {

const std::string kVehicleFile = std::string(HOV_SOURCE_DIR) + "/deploy/vehicles/deep_sea_warrior.yaml";

/// Closes the loop on the hydrodynamic model (Euler at 10 substeps) and returns the final speed.
BodySpeed run(AdaptiveDynamicsController& controller, const vehicle::HydrodynamicModel& plant, const BodySpeed& target,
              double seconds, double* max_error_late = nullptr) {
  BodySpeed nu = BodySpeed::Zero();
  const int steps = static_cast<int>(seconds / 0.1);
  double worst = 0;
  for (int k = 0; k < steps; ++k) {
    // The command ramps to the target over 5 s (as the MPC's bounded increments would), with its
    // exact derivative.
    const double ramp = std::min(1.0, k * 0.1 / 5.0);
    const BodySpeed rate = ramp < 1.0 ? BodySpeed(target / 5.0) : BodySpeed(BodySpeed::Zero());
    const Wrench tau = controller.step(ramp * target, rate, nu).wrench;
    for (int s = 0; s < 10; ++s) nu += 0.01 * plant.acceleration(tau, nu);
    if (k * 0.1 > seconds - 10.0) worst = std::max(worst, (nu - target).cwiseAbs().maxCoeff());
  }
  if (max_error_late) *max_error_late = worst;
  return nu;
}

TEST(Adaptive, RestoringSignConvention) {
  vehicle::HydrodynamicModel model;
  model.configure(vehicle::VehicleParams::load(kVehicleFile));
  AdaptiveParams p;
  p.adapt = false;
  AdaptiveDynamicsController c;
  c.configure(p, model, 0.1);
  // Going faster than commanded in surge must produce a braking (negative) surge force.
  BodySpeed nu = BodySpeed::Zero();
  nu(0) = 0.5;
  const Wrench tau = c.step(BodySpeed::Zero(), BodySpeed::Zero(), nu).wrench;
  EXPECT_LT(tau(0), 0.0);
  EXPECT_GT(c.step(BodySpeed::Zero(), BodySpeed::Zero(), nu).sliding(0), 0.0);
}

TEST(Adaptive, TracksASpeedCommandOnTheTruePlant) {
  vehicle::HydrodynamicModel model;
  model.configure(vehicle::VehicleParams::load(kVehicleFile));
  AdaptiveDynamicsController c;
  c.configure(AdaptiveParams{}, model, 0.1);
  const BodySpeed target(0.3, -0.2, 0.1, 0.05);
  double late = 0;
  run(c, model, target, 60.0, &late);
  EXPECT_LT(late, 2e-3);
}

TEST(Adaptive, AdaptationCompensatesAWrongInitialModel) {
  vehicle::VehicleParams truth = vehicle::VehicleParams::load(kVehicleFile);
  vehicle::HydrodynamicModel plant, wrong;
  plant.configure(truth);
  vehicle::VehicleParams guess = truth;
  for (double& coefficient : guess.velocity_coefficients) coefficient *= 0.5;  // half the drag
  wrong.configure(guess);
  const BodySpeed target(0.4, 0.2, -0.2, 0.0);
  AdaptiveParams fixed;
  fixed.adapt = false;
  fixed.lambda = 0.0;  // no integral action: the model error shows as a steady speed error
  AdaptiveParams adaptive = fixed;
  adaptive.adapt = true;
  adaptive.adaptation_rate = 1.0;
  AdaptiveDynamicsController without, with;
  without.configure(fixed, wrong, 0.1);
  with.configure(adaptive, wrong, 0.1);
  double late_without = 0, late_with = 0;
  run(without, plant, target, 200.0, &late_without);
  run(with, plant, target, 200.0, &late_with);
  EXPECT_GT(late_without, 0.01);
  EXPECT_LT(late_with, 0.5 * late_without);
}

TEST(Adaptive, SaturationFreezesIntegralAndAdaptation) {
  vehicle::HydrodynamicModel model;
  model.configure(vehicle::VehicleParams::load(kVehicleFile));
  AdaptiveDynamicsController c;
  c.configure(AdaptiveParams{}, model, 0.1);
  const vehicle::ParameterVector before = c.parameters();
  BodySpeed nu(0.1, 0.1, 0.1, 0.1);
  const BodySpeed s1 = c.step(BodySpeed::Zero(), BodySpeed::Zero(), nu, true).sliding;
  const BodySpeed s2 = c.step(BodySpeed::Zero(), BodySpeed::Zero(), nu, true).sliding;
  EXPECT_EQ(s1, s2);  // integral frozen
  EXPECT_EQ(c.parameters(), before);
}

TEST(Adaptive, StepDoesNotAllocate) {
  vehicle::HydrodynamicModel model;
  model.configure(vehicle::VehicleParams::load(kVehicleFile));
  AdaptiveDynamicsController c;
  c.configure(AdaptiveParams{}, model, 0.1);
  test::AllocationScope scope;
  BodySpeed nu(0.1, 0.0, 0.0, 0.0);
  for (int k = 0; k < 100; ++k) nu += 0.001 * c.step(BodySpeed(0.3, 0.0, 0.0, 0.0), BodySpeed(0.01, 0.0, 0.0, 0.0), nu).wrench / 1e4;
  EXPECT_EQ(scope.count(), 0u);
}


// resume() after a pause: the integral of the speed error restarts, theta_hat is kept.
TEST(Adaptive, ResumeRestartsTheIntegralAndKeepsTheta) {
  vehicle::HydrodynamicModel model;
  model.configure(vehicle::VehicleParams::load(kVehicleFile));
  AdaptiveParams params;
  params.adaptation_rate = 1.0;
  const BodySpeed command(0.5, 0.0, 0.0, 0.0);
  const BodySpeed no_rate = BodySpeed::Zero();
  const BodySpeed at_rest = BodySpeed::Zero();
  // a: resume(); b: the same history and resume() at the same point; c: no resume().
  AdaptiveDynamicsController a, b, c;
  for (AdaptiveDynamicsController* k : {&a, &b, &c}) {
    k->configure(params, model, 0.1);
    for (int i = 0; i < 50; ++i) k->step(command, no_rate, at_rest);  // the vehicle does not move: winds up
  }
  const vehicle::ParameterVector theta = a.parameters();
  ASSERT_GT((theta - model.parameters()).cwiseAbs().maxCoeff(), 0.0);  // theta has adapted
  ASSERT_EQ(b.parameters(), theta);
  ASSERT_EQ(c.parameters(), theta);

  std::size_t allocations = 0;
  {
    test::AllocationScope scope;
    a.resume();
    allocations = scope.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(a.parameters(), theta);  // what was learnt is kept
  b.resume();

  // The vehicle now does what was commanded: e = 0, and after resume() the integral is 0 too.
  const BodySpeed nu = command;
  const DynamicsOutput out_a = a.step(command, no_rate, nu);
  EXPECT_LT(out_a.sliding.cwiseAbs().maxCoeff(), 1e-12) << out_a.sliding.transpose();
  EXPECT_LT(out_a.speed_error.cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(a.parameters(), theta);  // s = 0: no adaptation on this step

  // The wrench is that of a fresh controller holding theta: Phi(nu_ref' = 0, nu_r) theta.
  vehicle::Regressor phi;
  phi.setZero(4, theta.size());
  model.regressor(BodySpeed::Zero(), nu, phi);
  const Wrench expected = phi * theta;
  EXPECT_LT((out_a.wrench - expected).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + expected.cwiseAbs().maxCoeff()))
      << out_a.wrench.transpose() << " vs " << expected.transpose();

  const DynamicsOutput out_b = b.step(command, no_rate, nu);
  EXPECT_EQ(out_b.wrench, out_a.wrench);
  EXPECT_EQ(out_b.sliding, out_a.sliding);
  EXPECT_EQ(b.parameters(), a.parameters());

  // Without resume() the wound-up integral is still there: s = Lambda * integral = -2.5 in surge.
  const DynamicsOutput out_c = c.step(command, no_rate, nu);
  EXPECT_NEAR(out_c.sliding(0), -params.lambda * 50 * 0.1 * 0.5, 1e-9);
  EXPECT_NE(out_c.wrench, out_a.wrench);
}

// The command derivative is the caller's: the wrench carries M v_c' exactly, nothing differenced.
TEST(Adaptive, TheCommandDerivativeIsUsedAsGiven) {
  vehicle::HydrodynamicModel model;
  model.configure(vehicle::VehicleParams::load(kVehicleFile));
  AdaptiveParams params;
  params.adapt = false;
  AdaptiveDynamicsController c;
  c.configure(params, model, 0.1);
  const BodySpeed command(0.3, 0.1, 0.0, 0.0);
  const BodySpeed rate(0.1, -0.05, 0.02, 0.01);
  // e = 0 on every step: tau = M v_c' + C nu - f(nu), whatever the commands before.
  c.step(BodySpeed(-1.0, 1.0, 0.5, 0.3), BodySpeed::Zero(), BodySpeed(-1.0, 1.0, 0.5, 0.3));
  c.resume();
  const Wrench tau = c.step(command, rate, command).wrench;
  const Wrench expected = model.mass_matrix() * rate + model.velocity_wrench(model.parameters(), command);
  EXPECT_LT((tau - expected).cwiseAbs().maxCoeff(), 1e-9 * expected.cwiseAbs().maxCoeff()) << tau.transpose();
  // A garbage input gives a zero wrench and touches nothing.
  const BodySpeed nan_rate(std::nan(""), 0.0, 0.0, 0.0);
  EXPECT_EQ(c.step(command, nan_rate, command).wrench, Wrench::Zero());
}

// Gamma_ii = gamma_i |theta_nom,i| / P_i with P_i = sum_d |Phi_{d,i}(a*, nu*)| s*_d (header).
TEST(Adaptive, GainsAreNormalisedPerParameter) {
  vehicle::HydrodynamicModel model;
  model.configure(vehicle::VehicleParams::load(kVehicleFile));
  AdaptiveParams params;
  params.adaptation_rate = 0.05;
  params.adaptation_rates["X_uu"] = 0.2;
  params.adaptation_rates["m44"] = 0.0;
  AdaptiveDynamicsController c;
  c.configure(params, model, 0.1);
  const auto& a = params.characteristic_acceleration;
  const auto& nu = params.characteristic_speed;
  const auto& s = params.characteristic_sliding;
  const auto& theta = model.parameters();
  const auto& scale = model.scales();
  // m11: regressor a_u * scale in surge only.
  EXPECT_NEAR(c.gains()(0), 0.05 * theta(0) / (a(0) * scale(0) * s(0)), 1e-12 * c.gains()(0));
  EXPECT_EQ(c.gains()(3), 0.0);  // m44 frozen by its own rate
  // m_rb: -v r in surge and u r in sway.
  EXPECT_NEAR(c.gains()(5), 0.05 * theta(5) / ((nu(1) * nu(3) * s(0) + nu(0) * nu(3) * s(1)) * scale(5)),
              1e-12 * c.gains()(5));
  // X_uu: u|u| in surge, its own rate.
  const int x_uu = vehicle::kInertiaParams;
  ASSERT_EQ(model.parameter_name(x_uu), "X_uu");
  EXPECT_NEAR(c.gains()(x_uu), 0.2 * std::abs(theta(x_uu)) / (nu(0) * nu(0) * scale(x_uu) * s(0)),
              1e-12 * c.gains()(x_uu));
}

// Extreme but finite inputs overflow the update to inf - inf: the step is skipped, the estimate
// stays finite and usable. A parameter with an empty interval (nominal 0) is never "on its bound".
// Bad parameters set in code are refused at configure.
TEST(Adaptive, OverflowsSkipTheUpdateAndEmptyIntervalsAreNotBounds) {
  vehicle::VehicleParams params_file = vehicle::VehicleParams::load(kVehicleFile);
  params_file.velocity_coefficients[1] = 0.0;  // X_vv = 0: an empty projection interval
  vehicle::HydrodynamicModel model;
  model.configure(params_file);
  AdaptiveDynamicsController c;
  c.configure(AdaptiveParams{}, model, 0.1);
  const int x_vv = vehicle::kInertiaParams + 1;
  ASSERT_EQ(model.parameter_name(x_vv), "X_vv");
  const vehicle::ParameterVector before = c.parameters();
  const BodySpeed huge(1e200, -1e200, 1e200, 1e200);
  c.step(BodySpeed::Zero(), BodySpeed::Zero(), huge);
  EXPECT_TRUE(c.parameters().allFinite());
  EXPECT_EQ(c.parameters(), before);
  const BodySpeed nu(0.3, 0.1, 0.0, 0.02);
  c.step(BodySpeed(0.2, 0.0, 0.0, 0.0), BodySpeed::Zero(), nu);
  EXPECT_TRUE(c.parameters().allFinite());
  EXPECT_NE(c.parameters(), before);  // it adapts again
  EXPECT_FALSE(c.at_bound(x_vv));
  EXPECT_EQ(c.parameters()(x_vv), 0.0);
  AdaptiveParams bad;
  bad.adaptation_rates["m44"] = -1.0;
  EXPECT_THROW(c.configure(bad, model, 0.1), std::invalid_argument);
  bad = AdaptiveParams{};
  bad.leakage = std::nan("");
  EXPECT_THROW(c.configure(bad, model, 0.1), std::invalid_argument);
}

// sigma-modification (leakage): with no sliding error the estimate leaks back to the nominal
// model, theta - theta_nom shrinking by (1 - sigma T) a step; leakage 0 keeps it.
TEST(Adaptive, LeakageReturnsTheEstimateToTheNominalModel) {
  vehicle::HydrodynamicModel model;
  model.configure(vehicle::VehicleParams::load(kVehicleFile));
  for (double sigma : {0.0, 0.03}) {
    AdaptiveParams params;
    params.adaptation_rate = 1.0;
    params.leakage = sigma;
    AdaptiveDynamicsController c;
    c.configure(params, model, 0.1);
    const BodySpeed command(0.4, 0.1, 0.1, 0.05);
    for (int k = 0; k < 20; ++k) c.step(command, BodySpeed::Zero(), BodySpeed::Zero());  // a large error
    c.resume();                                                                          // integral 0
    const vehicle::ParameterVector moved = c.parameters() - model.parameters();
    ASSERT_GT(moved.cwiseAbs().maxCoeff(), 0.0);
    for (int k = 0; k < 50; ++k) c.step(command, BodySpeed::Zero(), command);  // e = 0, s = 0
    const vehicle::ParameterVector left = c.parameters() - model.parameters();
    const double expected = std::pow(1.0 - sigma * 0.1, 50);
    EXPECT_LT((left - expected * moved).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + moved.cwiseAbs().maxCoeff())) << sigma;
  }
}

// The normalised law on a case with a known answer: surge alone, the drag coefficient X'_u|u| of
// the controller's model 0.7 x the truth, the command persistently exciting (a sine about 0.3 m/s).
// The estimate converges to the truth (it never touches its projection bound); the surge inertia,
// right from the start, stays right.
TEST(Adaptive, OneDofPlantWithOneWrongParameterConvergesToIt) {
  const vehicle::VehicleParams truth = vehicle::VehicleParams::load(kVehicleFile);
  vehicle::HydrodynamicModel plant, wrong;
  plant.configure(truth);
  vehicle::VehicleParams guess = truth;
  guess.velocity_coefficients[0] *= 0.7;  // X_uu (the truth inside the projection interval, 0.7 x (1 +/- 2))
  wrong.configure(guess);
  const int x_uu = vehicle::kInertiaParams;
  ASSERT_EQ(wrong.parameter_name(x_uu), "X_uu");
  AdaptiveParams params;
  // The error dynamics M s' = -Kd s + Phi theta~, theta~' = -Gamma Phi' s are an oscillator whose
  // only damping is Kd: with Table 1's Kd = 100 N s/m on m11 = 2.1e4 kg the estimate swings about
  // the truth for thousands of seconds. A feedback gain of a tuned controller damps it.
  params.kd = 2e4;
  params.adaptation_rate = 0.0;
  params.adaptation_rates["m11"] = 0.2;
  params.adaptation_rates["X_uu"] = 0.2;
  AdaptiveDynamicsController c;
  c.configure(params, wrong, 0.1);
  const double dt = 0.1, omega = 0.2, amplitude = 0.2, mean = 0.3;
  BodySpeed nu = BodySpeed::Zero();
  nu(0) = mean;
  double relative_error_at = 0.0;
  for (int k = 0; k < 6000; ++k) {  // 600 s
    const double t = k * dt;
    const BodySpeed command(mean + amplitude * std::sin(omega * t), 0.0, 0.0, 0.0);
    const BodySpeed rate(amplitude * omega * std::cos(omega * t), 0.0, 0.0, 0.0);
    const Wrench tau = c.step(command, rate, nu).wrench;
    for (int sub = 0; sub < 10; ++sub) nu += 0.01 * plant.acceleration(tau, nu);
    if (k == 1000) relative_error_at = std::abs(c.parameters()(x_uu) / plant.parameters()(x_uu) - 1.0);
    ASSERT_FALSE(c.at_bound(x_uu)) << "step " << k;
  }
  const double final_error = std::abs(c.parameters()(x_uu) / plant.parameters()(x_uu) - 1.0);
  std::printf("X_uu: nominal 0.7 x truth; after 100 s %.4f, after 600 s %.4f off the truth (relative); m11 %.4f\n",
              relative_error_at, final_error, c.parameters()(0) / plant.parameters()(0) - 1.0);
  // From 30 % off to within 5 % (measured 2.2 %: the residual is the zero-order hold of tau over
  // the 0.1 s period, which the continuous-time law does not model).
  EXPECT_LT(final_error, 0.05);
  EXPECT_LT(final_error, relative_error_at);
  EXPECT_LT(std::abs(c.parameters()(0) / plant.parameters()(0) - 1.0), 0.02);
}


// Gains from bandwidth (header): Kd_d = M_dd w (z + sqrt(z^2 - 1)), Lambda_d = w (z - sqrt(z^2 - 1)),
// and the closed loop on the true plant then has the stated speed: a step of the integral of the
// speed error decays as a double pole at -w (zeta = 1).
TEST(Adaptive, GainsFromBandwidthFollowTheInertia) {
  vehicle::HydrodynamicModel model;
  model.configure(vehicle::VehicleParams::load(kVehicleFile));
  AdaptiveParams p;
  p.bandwidth = Vec4(1.0, 0.5, 2.0, 0.8);
  p.damping = 1.0;
  AdaptiveDynamicsController c;
  c.configure(p, model, 0.1);
  for (int d = 0; d < 4; ++d) {
    EXPECT_DOUBLE_EQ(c.kd_axis()(d), model.mass_matrix()(d, d) * p.bandwidth(d));
    EXPECT_DOUBLE_EQ(c.lambda_axis()(d), p.bandwidth(d));
  }
  // Heave: about 68 t with added mass, so Kd_w = 2 rad/s x 68 t, against Table 1's 100.
  EXPECT_GT(c.kd_axis()(2), 1.3e5);
  p.damping = 2.0;
  c.configure(p, model, 0.1);
  const double root = std::sqrt(3.0);
  EXPECT_NEAR(c.kd_axis()(0) / model.mass_matrix()(0, 0), 1.0 * (2.0 + root), 1e-12);
  EXPECT_NEAR(c.lambda_axis()(0), 1.0 * (2.0 - root), 1e-12);
  // product and sum: omega_n^2 and 2 zeta omega_n
  EXPECT_NEAR(c.kd_axis()(1) / model.mass_matrix()(1, 1) * c.lambda_axis()(1), 0.25, 1e-12);
  // Without bandwidth: Table 1's scalars on every axis.
  c.configure(AdaptiveParams{}, model, 0.1);
  EXPECT_EQ(c.kd_axis(), Vec4::Constant(100.0));
  EXPECT_EQ(c.lambda_axis(), Vec4::Constant(1.0));
}

// A speed disturbance (a constant force the model does not know) is rejected at the designed speed:
// with 1 rad/s the error is below 5 % of its peak 20 s after the push; with Table 1's Kd it is above half.
TEST(Adaptive, BandwidthDesignRejectsAForceAtTheDesignedSpeed) {
  vehicle::HydrodynamicModel model;
  model.configure(vehicle::VehicleParams::load(kVehicleFile));
  auto residual = [&](const AdaptiveParams& p) {
    AdaptiveDynamicsController c;
    c.configure(p, model, 0.1);
    BodySpeed nu = BodySpeed::Zero();
    Wrench push(0.0, 0.0, 2000.0, 0.0);  // 2 kN of heave the model does not know
    double peak = 0.0, late = 0.0;
    for (int k = 0; k < 200; ++k) {
      const Wrench tau = c.step(BodySpeed::Zero(), BodySpeed::Zero(), nu).wrench;
      for (int s = 0; s < 10; ++s) nu += 0.01 * model.acceleration(tau + push, nu);
      peak = std::max(peak, std::abs(nu(2)));
      late = std::abs(nu(2));  // at the end, 20 s after the push began
    }
    return late / peak;
  };
  AdaptiveParams designed;
  designed.adapt = false;
  designed.bandwidth = Vec4::Constant(1.0);
  AdaptiveParams paper;
  paper.adapt = false;
  EXPECT_LT(residual(designed), 0.05);
  EXPECT_GT(residual(paper), 0.5);
}

TEST(Adaptive, BandwidthKeysAreCheckedWithTheKey) {
  auto load = [](const std::string& text) { return AdaptiveParams::from_yaml(ConfigNode::load_string(text, "d.yaml")); };
  EXPECT_EQ(load("bandwidth: [1, 1, 1, 0.5]\ndamping: 1.5\n").bandwidth(3), 0.5);
  auto message = [&](const std::string& text) { return test::config_error_of([&] { load(text); }); };
  EXPECT_NE(message("bandwidth: [1, 1, 1, 9]\n").find("bandwidth"), std::string::npos);
  EXPECT_NE(message("bandwidth: [1, 1, 1, 1]\nkd: 5\n").find("kd"), std::string::npos);
  EXPECT_NE(message("bandwidth: [1, 1, 1, 1]\ndamping: 0.5\n").find("damping"), std::string::npos);
  EXPECT_NE(message("damping: 2\n").find("damping"), std::string::npos);
  EXPECT_NE(message("bandwidth: [1, 1]\n").find("bandwidth"), std::string::npos);
}

// Per-axis anti-windup: only the saturated axis holds its integral and stops driving the
// adaptation; the others go on.
TEST(Adaptive, PerAxisAntiWindupFreezesOnlyTheSaturatedAxis) {
  vehicle::HydrodynamicModel model;
  model.configure(vehicle::VehicleParams::load(kVehicleFile));
  AdaptiveParams p;
  p.anti_windup_per_axis = true;
  AdaptiveDynamicsController c;
  c.configure(p, model, 0.1);
  const BodySpeed nu(0.1, 0.1, 0.1, 0.1);
  const std::array<bool, 4> heave_saturated{false, false, true, false};
  const BodySpeed s1 = c.step(BodySpeed::Zero(), BodySpeed::Zero(), nu, heave_saturated).sliding;
  const BodySpeed s2 = c.step(BodySpeed::Zero(), BodySpeed::Zero(), nu, heave_saturated).sliding;
  EXPECT_EQ(s1(2), s2(2));  // heave's integral held
  EXPECT_GT(s2(0), s1(0));  // surge's integrates on
  EXPECT_NE(c.parameters(), model.parameters());  // the delivered axes still adapt
  // Without the per-axis option one saturated axis freezes everything (the paper's anti-windup).
  p.anti_windup_per_axis = false;
  c.configure(p, model, 0.1);
  const BodySpeed t1 = c.step(BodySpeed::Zero(), BodySpeed::Zero(), nu, heave_saturated).sliding;
  const BodySpeed t2 = c.step(BodySpeed::Zero(), BodySpeed::Zero(), nu, heave_saturated).sliding;
  EXPECT_EQ(t1, t2);
  EXPECT_EQ(c.parameters(), model.parameters());
}

}  // namespace
}  // namespace hov::dyn
