// Thruster geometry -> effectiveness -> normalised B_bar (paper 3.1, NOTES item 6).
#include "allocation/thruster_geometry.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/config.hpp"

namespace hov::alloc {
namespace {

const std::filesystem::path kSource = HOV_SOURCE_DIR;
const std::filesystem::path kDefaultFile = kSource / "deploy/vehicles/thrusters_default.yaml";
const std::filesystem::path kPaperFile = kSource / "deploy/vehicles/thrusters_paper_bbar.yaml";

Eigen::MatrixXd paper_b_bar() {
  Eigen::MatrixXd b(6, 6);
  b << 0.5, 0.5, 0, 0, 0, 0,                          //
      0, 0, 0, 0, 1, 0,                               //
      0, 0, 0.3333, 0.3333, 0, 0.3333,                //
      0, 0, 0.1191, 0.1191, 0.3047, -0.4571,          //
      -0.113, 0.113, 0.1701, 0.1701, 0, 0.4338,       //
      0.2193, 0.2193, 0, 0, 0.5613, 0;
  return b;
}

ThrusterVector ones(int n) { return ThrusterVector::Ones(n); }

// Three thrusters, worked by hand (r x d = (ry dz - rz dy, rz dx - rx dz, rx dy - ry dx)):
//  A at (1, 2, 0.5) along +x, 100 N:  d = (1,0,0),  r x d = (0, 0.5, -2)
//      column = 100 [1 0 0 | 0 0.5 -2]   = [100 0 0 | 0 50 -200]
//  B at (-3, 0, 1) along +y, 200 N:   d = (0,1,0),  r x d = (-1, 0, -3)
//      column = 200 [0 1 0 | -1 0 -3]    = [0 200 0 | -200 0 -600]
//  C at (2, -1, 0) along (0,0,2) -> unit (0,0,1), 50 N: r x d = (-1, -2, 0)
//      column = 50 [0 0 1 | -1 -2 0]      = [0 0 50 | -50 -100 0]
// Rows X Y Z N: X = [100 0 0], Y = [0 200 0], Z = [0 0 50], N = [-200 -600 0]
// wrench_scale = [100 200 50 800]; B_bar rows: [1 0 0], [0 1 0], [0 0 1], [-0.25 -0.75 0].
std::vector<Thruster> hand_thrusters() {
  return {
      {"a", Vec3(1.0, 2.0, 0.5), Vec3(1.0, 0.0, 0.0), 100.0},
      {"b", Vec3(-3.0, 0.0, 1.0), Vec3(0.0, 1.0, 0.0), 200.0},
      {"c", Vec3(2.0, -1.0, 0.0), Vec3(0.0, 0.0, 2.0), 50.0},
  };
}

TEST(ThrusterGeometry, HandComputedEffectiveness) {
  const auto cfg = ThrusterConfiguration::from_geometry("hand", hand_thrusters());
  ASSERT_EQ(cfg.size(), 3);
  ASSERT_EQ(cfg.rows(), 4);
  Eigen::Matrix<double, 6, 3> e6;
  e6 << 100, 0, 0,      //
      0, 200, 0,        //
      0, 0, 50,         //
      0, -200, -50,     //
      50, 0, -100,      //
      -200, -600, 0;
  EXPECT_TRUE(cfg.effectiveness_6dof.isApprox(e6, 1e-12)) << cfg.effectiveness_6dof;
  Eigen::Matrix<double, 4, 3> e4;
  e4 << 100, 0, 0, 0, 200, 0, 0, 0, 50, -200, -600, 0;
  EXPECT_TRUE(cfg.effectiveness.isApprox(e4, 1e-12)) << cfg.effectiveness;
  EXPECT_DOUBLE_EQ(cfg.wrench_scale(0), 100.0);
  EXPECT_DOUBLE_EQ(cfg.wrench_scale(1), 200.0);
  EXPECT_DOUBLE_EQ(cfg.wrench_scale(2), 50.0);
  EXPECT_DOUBLE_EQ(cfg.wrench_scale(3), 800.0);
  Eigen::Matrix<double, 4, 3> bb;
  bb << 1, 0, 0, 0, 1, 0, 0, 0, 1, -0.25, -0.75, 0;
  EXPECT_TRUE(cfg.normalised.isApprox(bb, 1e-12)) << cfg.normalised;
  // The direction was normalised.
  EXPECT_DOUBLE_EQ(cfg.thrusters[2].direction.z(), 1.0);
}

TEST(ThrusterGeometry, VectoredThrusterYawTerm) {
  // 45 degree thruster at (0, 1, 0), 100*sqrt(2) N: force (100, 100, 0), N = rx Fy - ry Fx = -100.
  const double f = 100.0 * std::sqrt(2.0);
  std::vector<Thruster> t = {{"v", Vec3(0.0, 1.0, 0.0), Vec3(1.0, 1.0, 0.0), f},
                             {"z", Vec3(0.0, 0.0, 0.0), Vec3(0.0, 0.0, 1.0), 10.0}};
  const auto cfg = ThrusterConfiguration::from_geometry("vec", t);
  EXPECT_NEAR(cfg.effectiveness(0, 0), 100.0, 1e-9);
  EXPECT_NEAR(cfg.effectiveness(1, 0), 100.0, 1e-9);
  EXPECT_NEAR(cfg.effectiveness(2, 0), 0.0, 1e-12);
  EXPECT_NEAR(cfg.effectiveness(3, 0), -100.0, 1e-9);
}

TEST(ThrusterGeometry, NormaliseAndBack) {
  const auto cfg = ThrusterConfiguration::from_geometry("hand", hand_thrusters());
  const Wrench tau(50.0, -20.0, 5.0, 400.0);
  const WrenchVector tb = cfg.normalise(tau);
  ASSERT_EQ(tb.size(), 4);
  EXPECT_DOUBLE_EQ(tb(0), 0.5);
  EXPECT_DOUBLE_EQ(tb(1), -0.1);
  EXPECT_DOUBLE_EQ(tb(2), 0.1);
  EXPECT_DOUBLE_EQ(tb(3), 0.5);
  EXPECT_TRUE(cfg.to_si(tb).isApprox(tau, 1e-14));
  // wrench_si = effectiveness * diag(w) * T.
  ThrusterVector t(3);
  t << 0.5, -1.0, 0.2;
  ThrusterVector w(3);
  w << 1.0, 0.5, 1.0;
  const Wrench si = cfg.wrench_si(t, w);
  EXPECT_DOUBLE_EQ(si(0), 50.0);
  EXPECT_DOUBLE_EQ(si(1), -100.0);
  EXPECT_DOUBLE_EQ(si(2), 10.0);
  EXPECT_DOUBLE_EQ(si(3), -200.0 * 0.5 + -600.0 * 0.5 * -1.0);
  // ... and is consistent with B_bar: normalise(wrench_si) = B_bar diag(w) T.
  const WrenchVector via_bbar = cfg.normalised * w.asDiagonal() * t;
  EXPECT_TRUE(cfg.normalise(si).isApprox(via_bbar, 1e-14));
}

TEST(ThrusterGeometry, FromGeometryRejectsBadInput) {
  auto t = hand_thrusters();
  t[1].direction = Vec3::Zero();
  EXPECT_THROW(ThrusterConfiguration::from_geometry("x", t), std::invalid_argument);
  t = hand_thrusters();
  t[0].max_thrust = 0.0;
  EXPECT_THROW(ThrusterConfiguration::from_geometry("x", t), std::invalid_argument);
  t[0].max_thrust = -5.0;
  EXPECT_THROW(ThrusterConfiguration::from_geometry("x", t), std::invalid_argument);
  t = hand_thrusters();
  t[2].position.x() = std::nan("");
  EXPECT_THROW(ThrusterConfiguration::from_geometry("x", t), std::invalid_argument);
  EXPECT_THROW(ThrusterConfiguration::from_geometry("x", {}), std::invalid_argument);
  std::vector<Thruster> many(kMaxThrusters + 1, Thruster{"m", Vec3::Zero(), Vec3::UnitX(), 1.0});
  EXPECT_THROW(ThrusterConfiguration::from_geometry("x", many), std::invalid_argument);
  // Heave not actuated by anyone: the Z row would be zero.
  std::vector<Thruster> flat = {{"a", Vec3(-1, -1, 0), Vec3::UnitX(), 1.0}, {"b", Vec3(0, 0, 0), Vec3::UnitY(), 1.0}};
  EXPECT_THROW(ThrusterConfiguration::from_geometry("x", flat), std::invalid_argument);
}

// ---------------------------------------------------------------- default geometry (NOTES 6)

TEST(DefaultGeometry, LoadsWithExpectedEffectiveness) {
  // The layout (positions, directions) is fixed by NOTES item 6; the max thrusts F_i are tuned in
  // the file, so the expected matrix is written in terms of the F_i read back.
  const auto cfg = ThrusterConfiguration::load(kDefaultFile);
  EXPECT_EQ(cfg.name, "deep_sea_warrior_default");
  ASSERT_EQ(cfg.size(), 6);
  ASSERT_EQ(cfg.rows(), 4);
  EXPECT_EQ(cfg.thrusters[0].name, "main_port");
  EXPECT_EQ(cfg.thrusters[1].name, "main_stbd");
  const Vec3 pos[6] = {{-4.0, -1.2, 0.0}, {-4.0, 1.2, 0.0}, {2.5, 0.0, 0.0},
                       {-2.5, 0.0, 0.0},  {3.5, 0.0, 0.0},  {-3.5, 0.0, 0.0}};
  const Vec3 dir[6] = {Vec3::UnitX(), Vec3::UnitX(), Vec3::UnitZ(), Vec3::UnitZ(), Vec3::UnitY(), Vec3::UnitY()};
  double f[6];
  for (int i = 0; i < 6; ++i) {
    EXPECT_TRUE(cfg.thrusters[i].position.isApprox(pos[i])) << i;
    EXPECT_EQ(cfg.thrusters[i].direction, dir[i]) << i;
    f[i] = cfg.thrusters[i].max_thrust;
    EXPECT_GT(f[i], 0.0);
  }
  // By hand: mains at y = -/+1.2 along +x: N = -ry Fx = +/-1.2 F; tunnels at x = +/-3.5 along
  // +y: N = rx Fy; verticals along +z: no X Y N, pitch M = -rx Fz.
  Eigen::Matrix<double, 4, 6> e;
  e << f[0], f[1], 0, 0, 0, 0,                                 //
      0, 0, 0, 0, f[4], f[5],                                  //
      0, 0, f[2], f[3], 0, 0,                                  //
      1.2 * f[0], -1.2 * f[1], 0, 0, 3.5 * f[4], -3.5 * f[5];
  EXPECT_TRUE(cfg.effectiveness.isApprox(e, 1e-12)) << cfg.effectiveness;
  EXPECT_NEAR(cfg.effectiveness_6dof(4, 2), -2.5 * f[2], 1e-9);
  EXPECT_NEAR(cfg.effectiveness_6dof(4, 3), 2.5 * f[3], 1e-9);
  EXPECT_DOUBLE_EQ(cfg.wrench_scale(0), f[0] + f[1]);
  EXPECT_DOUBLE_EQ(cfg.wrench_scale(1), f[4] + f[5]);
  EXPECT_DOUBLE_EQ(cfg.wrench_scale(2), f[2] + f[3]);
  EXPECT_DOUBLE_EQ(cfg.wrench_scale(3), 1.2 * (f[0] + f[1]) + 3.5 * (f[4] + f[5]));
  EXPECT_EQ(numerical_rank(cfg.normalised), 4);
  EXPECT_TRUE(controllable(cfg.normalised, ones(6)));
}

TEST(DefaultGeometry, ControllableAfterLossOfAnySingleThruster) {
  const auto cfg = ThrusterConfiguration::load(kDefaultFile);
  for (int i = 0; i < cfg.size(); ++i) {
    ThrusterVector w = ones(6);
    w(i) = 0.0;
    EXPECT_TRUE(controllable(cfg.normalised, w)) << "after losing thruster " << i + 1;
  }
  ThrusterVector paper_fault(6);
  paper_fault << 0.6, 0.6, 1, 1, 1, 1;
  EXPECT_TRUE(controllable(cfg.normalised, paper_fault));
  // The check can fail: without both tunnels there is no sway.
  ThrusterVector no_tunnels = ones(6);
  no_tunnels(4) = no_tunnels(5) = 0.0;
  EXPECT_FALSE(controllable(cfg.normalised, no_tunnels));
}

// ---------------------------------------------------------------- the paper's B_bar

TEST(PaperMatrix, LoadsVerbatimWithRankFive) {
  const auto cfg = ThrusterConfiguration::load(kPaperFile);
  EXPECT_EQ(cfg.name, "paper_b_bar");
  ASSERT_EQ(cfg.rows(), 6);
  ASSERT_EQ(cfg.size(), 6);
  EXPECT_TRUE(cfg.thrusters.empty());
  EXPECT_EQ(cfg.normalised, paper_b_bar());  // bit-exact: the file holds the printed digits
  EXPECT_EQ(cfg.effectiveness_6dof, paper_b_bar());
  EXPECT_TRUE(cfg.wrench_scale.isOnes());
  EXPECT_EQ(numerical_rank(cfg.normalised), 5);
  EXPECT_FALSE(controllable(cfg.normalised, ones(6)));
  // normalise(): K and M get a zero demand, the rest passes through (wrench_scale = 1).
  const WrenchVector tb = cfg.normalise(Wrench(0.1, 0.2, 0.3, 0.4));
  EXPECT_EQ(tb.size(), 6);
  EXPECT_DOUBLE_EQ(tb(3), 0.0);
  EXPECT_DOUBLE_EQ(tb(4), 0.0);
  EXPECT_DOUBLE_EQ(tb(5), 0.4);
}

// ---------------------------------------------------------------- strict YAML

const char* kGoodYaml = R"(name: two
dofs: X Y Z N
thrusters:
  - {name: a, position: [-1.0, -1.0, 0.0], direction: [1, 0, 0], max_thrust: 10.0}
  - {name: b, position: [-1.0, 1.0, 0.0], direction: [1, 0, 0], max_thrust: 10.0}
  - {name: c, position: [1.0, 0.0, 0.0], direction: [0, 1, 0], max_thrust: 10.0}
  - {name: d, position: [0.0, 0.0, 0.0], direction: [0, 0, 1], max_thrust: 10.0}
)";

ThrusterConfiguration from_text(const std::string& text) {
  return ThrusterConfiguration::from_yaml(ConfigNode::load_string(text, "bad_vehicle.yaml"));
}

/// Expects a ConfigError whose message names the file and contains `key`.
void expect_config_error(const std::string& text, const std::string& key) {
  try {
    from_text(text);
    ADD_FAILURE() << "no error for key " << key;
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("bad_vehicle.yaml"), std::string::npos) << msg;
    EXPECT_NE(msg.find(key), std::string::npos) << "expected key '" << key << "' in: " << msg;
  }
}

std::string replace(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return text.replace(pos, from.size(), to);
}

TEST(ThrusterYaml, GoodFileParses) {
  const auto cfg = from_text(kGoodYaml);
  EXPECT_EQ(cfg.size(), 4);
  EXPECT_EQ(numerical_rank(cfg.normalised), 4);
}

TEST(ThrusterYaml, TheDofsAsAYamlListEqualTheDofsAsAString) {
  const auto from_string = from_text(kGoodYaml);
  const auto from_list = from_text(replace(kGoodYaml, "dofs: X Y Z N", "dofs: [X, Y, Z, N]"));
  EXPECT_EQ(from_list.dofs, from_string.dofs);
  EXPECT_EQ(from_list.normalised, from_string.normalised);
}

TEST(ThrusterYaml, UnknownKeys) {
  expect_config_error(std::string(kGoodYaml) + "colour: red\n", "colour");
  expect_config_error(replace(kGoodYaml, "max_thrust: 10.0}", "max_thrust: 10.0, rpm: 3}"), "thrusters[0].rpm");
}

TEST(ThrusterYaml, WrongTypes) {
  expect_config_error(replace(kGoodYaml, "max_thrust: 10.0}", "max_thrust: lots}"), "thrusters[0].max_thrust");
  expect_config_error(replace(kGoodYaml, "position: [-1.0, -1.0, 0.0]", "position: 3"), "thrusters[0].position");
  expect_config_error(replace(kGoodYaml, "position: [-1.0, -1.0, 0.0]", "position: [1, 2]"), "thrusters[0].position");
  expect_config_error(replace(kGoodYaml, "direction: [1, 0, 0]", "direction: [1, x, 0]"), "thrusters[0].direction[1]");
  expect_config_error(replace(kGoodYaml, "name: two", "name: [a, b]"), "name");
  expect_config_error("name: x\ndofs: X Y Z N\nthrusters: 3\n", "thrusters");
  expect_config_error("name: x\ndofs: X Y Z N\nthrusters: [3]\n", "thrusters[0]");
  expect_config_error(replace(kGoodYaml, "dofs: X Y Z N", "dofs: [X, [Y], Z, N]"), "dofs");
  expect_config_error(replace(kGoodYaml, "dofs: X Y Z N", "dofs: [X, Y, Q, N]"), "dofs");
  expect_config_error(replace(kGoodYaml, "dofs: X Y Z N", "dofs: X Y Q N"), "dofs");
  expect_config_error(replace(kGoodYaml, "dofs: X Y Z N", "dofs: Y X Z N"), "dofs");
}

TEST(ThrusterYaml, BadValues) {
  expect_config_error(replace(kGoodYaml, "max_thrust: 10.0}", "max_thrust: 0.0}"), "thrusters[0].max_thrust");
  expect_config_error(replace(kGoodYaml, "max_thrust: 10.0}", "max_thrust: -3}"), "thrusters[0].max_thrust");
  expect_config_error(replace(kGoodYaml, "direction: [1, 0, 0]", "direction: [1, 0, 1]"), "thrusters[0].direction");
  expect_config_error(replace(kGoodYaml, "direction: [1, 0, 0]", "direction: [0, 0, 0]"), "thrusters[0].direction");
  expect_config_error(replace(kGoodYaml, "name: b,", "name: a,"), "thrusters[1].name");
  // Heave unactuated (the vertical thruster made lateral).
  expect_config_error(replace(kGoodYaml, "direction: [0, 0, 1]", "direction: [0, 1, 0]"), "thrusters");
  // Nearly-unit directions are accepted and normalised exactly.
  const auto cfg = from_text(replace(kGoodYaml, "direction: [0, 1, 0]", "direction: [0.7071, 0.7071, 0]"));
  EXPECT_NEAR(cfg.thrusters[2].direction.norm(), 1.0, 1e-15);
}

TEST(ThrusterYaml, ThrustersXorMatrix) {
  expect_config_error("name: x\ndofs: X Y Z N\n", "thrusters");
  const std::string both = std::string(kGoodYaml) + "normalised_matrix: [[1]]\n";
  expect_config_error(both, "normalised_matrix");
  expect_config_error("name: m\ndofs: X Y\nnormalised_matrix:\n  - [1, 0]\n", "normalised_matrix");
  expect_config_error("name: m\ndofs: X Y\nnormalised_matrix:\n  - [1, 0]\n  - [0, 1, 2]\n", "normalised_matrix[1]");
  expect_config_error("name: m\ndofs: X Y\nnormalised_matrix:\n  - [1, 0]\n  - [0, z]\n", "normalised_matrix[1][1]");
  const auto m = from_text("name: m\ndofs: X Y\nnormalised_matrix:\n  - [1, 0]\n  - [0, 1]\n");
  EXPECT_EQ(m.rows(), 2);
  EXPECT_EQ(m.effectiveness_6dof.rows(), 0);
}

TEST(ThrusterYaml, FileErrorsNameTheFile) {
  const auto missing = std::filesystem::temp_directory_path() / "hov_no_such_vehicle.yaml";
  std::filesystem::remove(missing);
  try {
    ThrusterConfiguration::load(missing);
    ADD_FAILURE() << "no error for a missing file";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("hov_no_such_vehicle.yaml"), std::string::npos) << e.what();
  }
  const auto bad = std::filesystem::temp_directory_path() / "hov_bad_vehicle_test.yaml";
  {
    std::ofstream out(bad);
    out << replace(kGoodYaml, "max_thrust: 10.0}", "max_thrust: -1.0}");
  }
  try {
    ThrusterConfiguration::load(bad);
    ADD_FAILURE() << "no error for a negative max thrust";
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("hov_bad_vehicle_test.yaml"), std::string::npos) << msg;
    EXPECT_NE(msg.find("thrusters[0].max_thrust"), std::string::npos) << msg;
    EXPECT_NE(msg.find("line 4"), std::string::npos) << msg;
  }
  std::filesystem::remove(bad);
}

}  // namespace
}  // namespace hov::alloc
