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

}  // namespace
}  // namespace hov::dyn
