// The model-error axis (issue 20): the controllers' nominal model against the truth, by stated
// factors per group and a seeded draw within bounds.
#include <gtest/gtest.h>

#include "sim/scenario.hpp"
#include "vehicle/model_error.hpp"

namespace hov::vehicle {
namespace {

const std::string kVehicleFile = std::string(HOV_SOURCE_DIR) + "/deploy/vehicles/deep_sea_warrior.yaml";
const std::string kScenarioFile = std::string(HOV_SOURCE_DIR) + "/deploy/scenarios/a_qpso_mpc_hybrid.yaml";

TEST(ModelError, StatedFactorsScaleTheirGroupsOnly) {
  const VehicleParams truth = VehicleParams::load(kVehicleFile);
  const ModelError error = ModelError::from_yaml(ConfigNode::load_string(
      "{mass: 1.1, added_mass: 0.5, damping: [2, 1, 0.5, 1], random: {mass: 0, added_mass: 0, damping: 0}}", "e.yaml"));
  ASSERT_FALSE(error.exact());
  ASSERT_FALSE(error.random());
  const VehicleParams nominal = error.apply(truth, 7);
  EXPECT_DOUBLE_EQ(nominal.mass, 1.1 * truth.mass);
  EXPECT_DOUBLE_EQ(nominal.yaw_inertia, 1.1 * truth.box_yaw_inertia());
  EXPECT_DOUBLE_EQ(nominal.X_udot, 0.5 * truth.X_udot);
  EXPECT_DOUBLE_EQ(nominal.N_rdot, 0.5 * truth.N_rdot);
  EXPECT_DOUBLE_EQ(nominal.Y_rdot, nominal.N_vdot);  // M stays symmetric
  const double factor[4] = {2.0, 1.0, 0.5, 1.0};
  for (std::size_t k = 0; k < hydro_terms().size(); ++k) {
    EXPECT_DOUBLE_EQ(nominal.velocity_coefficients[k], factor[hydro_terms()[k].dof] * truth.velocity_coefficients[k])
        << hydro_terms()[k].name;
  }
  EXPECT_EQ(error.apply(truth, 7).velocity_coefficients, error.apply(truth, 8).velocity_coefficients);  // nothing drawn
}

TEST(ModelError, TheDefaultDrawIsSeededAndWithinItsBounds) {
  const ModelError error;  // the documented default
  ASSERT_TRUE(error.random());
  double lowest_damping = 10.0, highest_damping = 0.0;
  for (std::uint64_t seed = 1; seed <= 200; ++seed) {
    const ModelError::Factors f = error.factors(seed);
    EXPECT_GE(f.mass, 1.0 - kDefaultMassError);
    EXPECT_LE(f.mass, 1.0 + kDefaultMassError);
    EXPECT_GE(f.added_mass, 1.0 - kDefaultAddedMassError);
    EXPECT_LE(f.added_mass, 1.0 + kDefaultAddedMassError);
    for (int d = 0; d < 4; ++d) {
      EXPECT_GE(f.damping(d), 1.0 - kDefaultDampingError);
      EXPECT_LE(f.damping(d), 1.0 + kDefaultDampingError);
      lowest_damping = std::min(lowest_damping, f.damping(d));
      highest_damping = std::max(highest_damping, f.damping(d));
    }
    const ModelError::Factors again = error.factors(seed);
    EXPECT_EQ(f.damping, again.damping);
    EXPECT_EQ(f.mass, again.mass);
  }
  // The draws fill the interval (uniform), and seeds differ.
  EXPECT_LT(lowest_damping, 0.55);
  EXPECT_GT(highest_damping, 1.45);
  EXPECT_NE(error.factors(1).damping, error.factors(2).damping);
}

TEST(ModelError, ScenariosDrawPerSeedAndExactIsTheTruth) {
  sim::Scenario s = sim::Scenario::load(kScenarioFile);
  EXPECT_TRUE(s.uses_randomness());
  s.seed = 3;
  const VehicleParams a = s.nominal_vehicle();
  s.seed = 4;
  const VehicleParams b = s.nominal_vehicle();
  EXPECT_NE(a.velocity_coefficients, b.velocity_coefficients);
  const sim::Scenario exact = sim::Scenario::from_yaml(
      ConfigNode::load_file(kScenarioFile).with_override("dynamics.model_error", "exact"));
  EXPECT_TRUE(exact.model_error.exact());
  EXPECT_EQ(exact.nominal_vehicle().velocity_coefficients, exact.vehicle.velocity_coefficients);
  EXPECT_EQ(exact.nominal_vehicle().mass, exact.vehicle.mass);
}

TEST(ModelError, BadValuesNameFileKeyAndLine) {
  auto message = [](const std::string& text) {
    try {
      ModelError::from_yaml(ConfigNode::load_string(text, "e.yaml"));
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("{mass: 0}").find("e.yaml: mass"), std::string::npos) << message("{mass: 0}");
  EXPECT_NE(message("{damping: [1, 1, 1]}").find("damping"), std::string::npos);
  EXPECT_NE(message("{random: {damping: 0.95}}").find("e.yaml: random.damping"), std::string::npos)
      << message("{random: {damping: 0.95}}");
  EXPECT_NE(message("{masss: 1}").find("masss"), std::string::npos);
  EXPECT_NE(message("wrong").find("expected 'exact'"), std::string::npos);
  // The replaced key says what replaced it.
  try {
    sim::Scenario::from_yaml(ConfigNode::load_file(kScenarioFile).with_override("dynamics.nominal_model_scale", "0.5"));
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("replaced by model_error"), std::string::npos) << e.what();
  }
  // The adaptive law's normalisation and per-parameter rates.
  auto scenario_error = [](const std::string& key, const std::string& value) {
    try {
      sim::Scenario::from_yaml(ConfigNode::load_file(kScenarioFile).with_override(key, value));
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  std::string e = scenario_error("dynamics.adaptation_rates", "{m99: 0.1}");
  EXPECT_NE(e.find("dynamics.adaptation_rates.m99"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown parameter; expected one of: m11, m22"), std::string::npos) << e;
  e = scenario_error("dynamics.adaptation_rates", "{X_uu: 11}");
  EXPECT_NE(e.find("dynamics.adaptation_rates.X_uu"), std::string::npos) << e;
  e = scenario_error("dynamics.characteristic_speed", "[0.3, 0, 0.3, 0.1]");
  EXPECT_NE(e.find("dynamics.characteristic_speed"), std::string::npos) << e;
  e = scenario_error("dynamics.adaptation_rate", "-0.1");
  EXPECT_NE(e.find("dynamics.adaptation_rate"), std::string::npos) << e;
  EXPECT_EQ(scenario_error("dynamics.adaptation_rates", "{m44: 0.02, Z_absw: 0}"), "no error");
  try {
    sim::Scenario::from_yaml(ConfigNode::load_file(kScenarioFile).with_override("dynamics.gamma", "1"));
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("replaced by adaptation_rate"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace hov::vehicle
