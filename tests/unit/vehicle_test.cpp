// Vehicle model: passivity (NOTES item 5), regressor consistency, steady states, current drift,
// zero allocation while stepping, determinism, strict parameter files.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>

#include "alloc_counter.hpp"
#include "vehicle/hydrodynamics.hpp"
#include "vehicle/vehicle_simulator.hpp"

namespace hov::vehicle {
namespace {

const std::string kVehicleFile = std::string(HOV_SOURCE_DIR) + "/deploy/vehicles/deep_sea_warrior.yaml";

alloc::EffectivenessMatrix unit_effectiveness(double force) {
  // Four "thrusters", one per DOF, each giving `force` per unit command.
  alloc::EffectivenessMatrix b = alloc::EffectivenessMatrix::Zero(4, 4);
  for (int i = 0; i < 4; ++i) b(i, i) = force;
  return b;
}

VehicleSimulator make_simulator(double force = 1000.0) {
  VehicleSimulator sim;
  SimulatorParams params;
  params.thrust_limit = 0.0;
  sim.configure(VehicleParams::load(kVehicleFile), unit_effectiveness(force), params);
  return sim;
}

TEST(Hydrodynamics, LoadsThePaperCoefficientsAndBoxInertia) {
  const VehicleParams p = VehicleParams::load(kVehicleFile);
  EXPECT_DOUBLE_EQ(p.mass, 20000.0);
  EXPECT_NEAR(p.box_yaw_inertia(), 20000.0 * (9.3 * 9.3 + 9.0) / 12.0, 1e-6);
  HydrodynamicModel model;
  model.configure(p);
  const double half_rho_l3 = 0.5 * 1025.0 * std::pow(9.3, 3);
  // m11 = m - X_udot = 20000 + 21.12e-3 * rho/2 L^3
  EXPECT_NEAR(model.mass_matrix()(0, 0), 20000.0 + 21.12e-3 * half_rho_l3, 1e-6);
  EXPECT_NEAR(model.mass_matrix()(1, 1), 20000.0 + 132.206e-3 * half_rho_l3, 1e-6);
  EXPECT_NEAR(model.mass_matrix()(1, 3), -1.827e-3 * half_rho_l3 * 9.3, 1e-6);
  EXPECT_DOUBLE_EQ(model.mass_matrix()(1, 3), model.mass_matrix()(3, 1));
}

TEST(Hydrodynamics, EveryVelocityCoefficientOfThePaperIsInTheModel) {
  // Eq. 26 and the coefficient list of section 4, read as NOTES item 5 says (X'_uw was once missing, Z'_|w| once left out).
  const VehicleParams p = VehicleParams::load(kVehicleFile);
  const std::map<std::string, double> paper = {
      {"X_uu", -31.17}, {"X_vv", 3.44},   {"X_ww", 27.39},   {"X_uw", 8.06},    {"X_vr", 13.56},
      {"X_rr", 9.267},  {"Y_v", -251.81}, {"Y_r", 1.827},    {"Y_vv", -306.12}, {"Y_vr", -137.78},
      {"Y_rr", 1.25},   {"Y_vw", 263.41}, {"Z_w", -101.67},  {"Z_absw", 37.25}, {"Z_ww", -337.0},  {"Z_vv", -38.04},
      {"Z_vw", 73.93},  {"Z_rr", -55.75}, {"Z_vr", 93.37},   {"N_v", -65.04},   {"N_r", -39.94},
      {"N_vv", 31.72},  {"N_vr", -97.93}, {"N_rr", -6.699},  {"N_vw", -18.606}};
  ASSERT_EQ(hydro_terms().size(), paper.size());
  for (std::size_t k = 0; k < hydro_terms().size(); ++k) {
    const auto it = paper.find(hydro_terms()[k].name);
    ASSERT_NE(it, paper.end()) << hydro_terms()[k].name;
    EXPECT_DOUBLE_EQ(p.velocity_coefficients[k], it->second) << it->first;
  }
}

TEST(Hydrodynamics, RegressorTimesParametersIsTheModel) {
  HydrodynamicModel model;
  model.configure(VehicleParams::load(kVehicleFile));
  Regressor phi;
  for (int trial = 0; trial < 50; ++trial) {
    const BodySpeed a = BodySpeed::Random() * 0.3;
    const BodySpeed nu = BodySpeed::Random();
    model.regressor(a, nu, phi);
    const Wrench expected = model.mass_matrix() * a + model.velocity_wrench(model.parameters(), nu);
    EXPECT_LT((phi * model.parameters() - expected).cwiseAbs().maxCoeff(), 1e-6 * (1.0 + expected.norm()));
    // And the simulator's acceleration inverts it.
    const BodySpeed back = model.acceleration(expected, nu);
    EXPECT_LT((back - a).cwiseAbs().maxCoeff(), 1e-9);
  }
}

TEST(Vehicle, PassiveWithoutThrustOrCurrent) {
  VehicleSimulator sim = make_simulator();
  const Mat4& m = sim.model().mass_matrix();
  const ThrusterVector zero = ThrusterVector::Zero(4);
  // Many initial speeds, including reverse surge and large yaw rates.
  std::srand(7);
  for (int trial = 0; trial < 40; ++trial) {
    BodySpeed nu0 = BodySpeed::Random();
    nu0.head<3>() *= 1.5;
    nu0(3) *= 0.8;
    sim.reset(Pose::Zero(), nu0, Vec3::Zero());
    double energy = 0.5 * nu0.dot(m * nu0);
    const double energy0 = energy;
    for (int k = 0; k < 3000; ++k) {  // 300 s
      const BodySpeed& nu = sim.step(zero, Vec3::Zero(), 0.1).speed_through_water;
      const double e = 0.5 * nu.dot(m * nu);
      ASSERT_LE(e, energy * (1.0 + 1e-12) + 1e-12) << "energy grew at step " << k << " trial " << trial;
      energy = e;
    }
    // Quadratic damping only: speeds decay like 1/t; after 300 s the energy is a small fraction.
    EXPECT_LT(energy, 0.01 * energy0) << "trial " << trial;
  }
}

TEST(Vehicle, SurgeSteadyStateBalancesQuadraticDrag) {
  VehicleSimulator sim = make_simulator(1000.0);
  ThrusterVector thrust = ThrusterVector::Zero(4);
  thrust(0) = 1.0;  // 1000 N forward
  for (int k = 0; k < 6000; ++k) sim.step(thrust, Vec3::Zero(), 0.1);
  const double drag_coefficient = 31.17e-3 * 0.5 * 1025.0 * 9.3 * 9.3;  // N / (m/s)^2
  EXPECT_NEAR(sim.state().speed_through_water(0), std::sqrt(1000.0 / drag_coefficient), 1e-3);
  EXPECT_NEAR(sim.state().speed_through_water(1), 0.0, 1e-9);
}

TEST(Vehicle, DriftsWithTheCurrentWhenAtRestInTheWater) {
  VehicleSimulator sim = make_simulator();
  const Vec3 current(0.2, 0.2, 0.2);
  sim.reset(Pose::Zero(), BodySpeed::Zero(), current);
  for (int k = 0; k < 100; ++k) sim.step(ThrusterVector::Zero(4), current, 0.1);
  EXPECT_NEAR(sim.state().pose(0), 2.0, 1e-9);
  EXPECT_NEAR(sim.state().pose(1), 2.0, 1e-9);
  EXPECT_NEAR(sim.state().pose(2), 2.0, 1e-9);
  EXPECT_NEAR(sim.state().speed_over_ground(0), 0.2, 1e-12);
}

TEST(Vehicle, FaultScalesTheThrustAndSaturationClips) {
  VehicleSimulator sim;
  SimulatorParams params;
  params.thrust_limit = 1.0;
  sim.configure(VehicleParams::load(kVehicleFile), unit_effectiveness(1000.0), params);
  ThrusterVector eff = ThrusterVector::Ones(4);
  eff(0) = 0.6;
  sim.set_efficiency(eff);
  ThrusterVector thrust = ThrusterVector::Zero(4);
  thrust(0) = 3.0;  // clipped to 1, then 60 %
  thrust(1) = std::nan("");
  sim.step(thrust, Vec3::Zero(), 0.1);
  EXPECT_DOUBLE_EQ(sim.applied_wrench()(0), 600.0);
  EXPECT_DOUBLE_EQ(sim.applied_wrench()(1), 0.0);
}

TEST(Vehicle, StepDoesNotAllocateAndIsDeterministic) {
  VehicleSimulator a = make_simulator(), b = make_simulator();
  ThrusterVector thrust = ThrusterVector::Constant(4, 0.3);
  const Vec3 current(0.1, -0.2, 0.05);
  {
    test::AllocationScope scope;
    for (int k = 0; k < 200; ++k) a.step(thrust, current, 0.1);
    EXPECT_EQ(scope.count(), 0u);
  }
  for (int k = 0; k < 200; ++k) b.step(thrust, current, 0.1);
  EXPECT_EQ(a.state().pose, b.state().pose);
  EXPECT_EQ(a.state().speed_through_water, b.state().speed_through_water);
}

TEST(VehicleParams, BadFilesNameTheKey) {
  try {
    VehicleParams::from_yaml(ConfigNode::load_string("mass: 20000\ndamping: {X_uuu: 1.0}\n", "v.yaml"));
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("v.yaml: damping.X_uuu"), std::string::npos) << e.what();
  }
  try {
    VehicleParams::from_yaml(ConfigNode::load_string("mass: heavy\n", "v.yaml"));
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("v.yaml: mass"), std::string::npos) << e.what();
  }
  try {
    VehicleParams::from_yaml(ConfigNode::load_string("mass: -5\n", "v.yaml"));
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("out of range"), std::string::npos) << e.what();
  }
  EXPECT_THROW(VehicleParams::load("/nonexistent/vehicle.yaml"), ConfigError);
}

}  // namespace
}  // namespace hov::vehicle
