// Adaptive dynamics controller (eq. 28-31): sign convention, tracking on the true plant, tracking
// with a wrong initial model thanks to adaptation, anti-windup, zero allocation.
#include <gtest/gtest.h>

#include "alloc_counter.hpp"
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
    // The command ramps to the target over 5 s (as the MPC's bounded increments would).
    const double ramp = std::min(1.0, k * 0.1 / 5.0);
    const Wrench tau = controller.step(ramp * target, nu).wrench;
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
  const Wrench tau = c.step(BodySpeed::Zero(), nu).wrench;
  EXPECT_LT(tau(0), 0.0);
  EXPECT_GT(c.step(BodySpeed::Zero(), nu).sliding(0), 0.0);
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
  adaptive.gamma = 50.0;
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
  const BodySpeed s1 = c.step(BodySpeed::Zero(), nu, true).sliding;
  const BodySpeed s2 = c.step(BodySpeed::Zero(), nu, true).sliding;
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
  for (int k = 0; k < 100; ++k) nu += 0.001 * c.step(BodySpeed(0.3, 0.0, 0.0, 0.0), nu).wrench / 1e4;
  EXPECT_EQ(scope.count(), 0u);
}


// resume() after a pause: the integral of the speed error and the command memory restart, theta_hat
// is kept.
TEST(Adaptive, ResumeRestartsIntegralAndCommandMemoryKeepsTheta) {
  vehicle::HydrodynamicModel model;
  model.configure(vehicle::VehicleParams::load(kVehicleFile));
  const AdaptiveParams params;  // lambda 1, gamma 1, kd 100, adaptation on
  const BodySpeed command(0.5, 0.0, 0.0, 0.0);
  const BodySpeed at_rest = BodySpeed::Zero();
  // a: resume(); b: the same history and resume() at the same point; c: no resume();
  // d: resume(), then a command other than the last one before the pause.
  AdaptiveDynamicsController a, b, c, d;
  for (AdaptiveDynamicsController* k : {&a, &b, &c, &d}) {
    k->configure(params, model, 0.1);
    for (int i = 0; i < 50; ++i) k->step(command, at_rest);  // the vehicle does not move: winds up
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
  d.resume();

  // The vehicle now does what was commanded: e = 0, and after resume() the integral is 0 too.
  const BodySpeed nu = command;
  const DynamicsOutput out_a = a.step(command, nu);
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

  const DynamicsOutput out_b = b.step(command, nu);
  EXPECT_EQ(out_b.wrench, out_a.wrench);
  EXPECT_EQ(out_b.sliding, out_a.sliding);
  EXPECT_EQ(out_b.speed_error, out_a.speed_error);
  EXPECT_EQ(b.parameters(), a.parameters());

  // Without resume() the wound-up integral is still there: s = Lambda * integral = -2.5 in surge.
  const DynamicsOutput out_c = c.step(command, nu);
  EXPECT_GT(out_c.sliding.cwiseAbs().maxCoeff(), 1.0) << out_c.sliding.transpose();
  EXPECT_NEAR(out_c.sliding(0), -params.lambda * 50 * 0.1 * 0.5, 1e-9);
  EXPECT_NE(out_c.wrench, out_a.wrench);

  // No command-derivative term across the pause: a command of 0.2 after 0.5 before it is not
  // an acceleration of -3 m/s^2.
  const BodySpeed other(0.2, 0.0, 0.0, 0.0);
  const DynamicsOutput out_d = d.step(other, other);
  EXPECT_LT(out_d.sliding.cwiseAbs().maxCoeff(), 1e-12);
  model.regressor(BodySpeed::Zero(), other, phi);
  const Wrench expected_d = phi * theta;
  EXPECT_LT((out_d.wrench - expected_d).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + expected_d.cwiseAbs().maxCoeff()))
      << out_d.wrench.transpose() << " vs " << expected_d.transpose();
  // The memory restarts from that command: the next step with it has no derivative either.
  const DynamicsOutput out_d2 = d.step(other, other);
  EXPECT_EQ(out_d2.wrench, out_d.wrench);
}

}  // namespace
}  // namespace hov::dyn
