// The NMPC baseline (common/nmpc, issue 14): its prediction equals the vehicle simulator, its
// sensitivities are the derivatives of that prediction, every QP subproblem meets its KKT
// conditions, and in closed loop it keeps |T_i| <= 1, allocates nothing per step, is
// deterministic, and holds a safe output on data it cannot use.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "alloc_counter.hpp"
#include "core/angles.hpp"
#include "nmpc/nmpc_controller.hpp"
#include "sim/closed_loop.hpp"
#include "vehicle/vehicle_simulator.hpp"

namespace {

using namespace hov;
using nmpc::NmpcController;
using nmpc::NmpcParams;
using nmpc::PredictionModel;
constexpr double kDt = 0.1;

sim::Scenario scenario(const std::string& name) {
  return sim::Scenario::load(std::string(HOV_SOURCE_DIR) + "/deploy/scenarios/" + name + ".yaml");
}

/// A thrust sequence inside the bounds that exercises every thruster in both directions.
ThrusterVector thrust_at(int k, int n) {
  ThrusterVector t(n);
  for (int i = 0; i < n; ++i) t(i) = 0.9 * std::sin(0.37 * k + 1.3 * i);
  return t;
}

PredictionModel::State state_of(const vehicle::VehicleState& s) {
  PredictionModel::State x;
  x << s.pose, s.speed_through_water;
  return x;
}

// With the simulator's parameters and integrator settings, the prediction of every period, and
// of a whole horizon, equals the simulated state (faulty thrusters and a current included).
TEST(NmpcPrediction, EqualsTheVehicleSimulatorForTheSameThrustAndCurrent) {
  const sim::Scenario s = scenario("i_nmpc");
  const int n = s.thrusters.size();
  vehicle::VehicleSimulator simulator;
  simulator.configure(s.vehicle, s.thrusters.effectiveness, s.simulator);
  const Vec3 current(0.2, -0.1, 0.15);
  ThrusterVector efficiency = ThrusterVector::Ones(n);
  efficiency(0) = 0.6;
  efficiency(1) = 0.6;
  simulator.set_efficiency(efficiency);
  simulator.reset(Pose(1.0, -2.0, 3.0, 0.4), BodySpeed(0.3, -0.1, 0.05, 0.02), current);
  PredictionModel model;
  model.configure(s.vehicle, s.thrusters.effectiveness, kDt, s.simulator.substeps);
  model.set_conditions(efficiency, current);

  PredictionModel::State one_step = state_of(simulator.state());
  PredictionModel::State horizon = one_step;
  double worst = 0.0;
  for (int k = 0; k < 50; ++k) {
    const PredictionModel::State from = state_of(simulator.state());
    one_step = model.step(from, thrust_at(k, n));
    horizon = model.step(horizon, thrust_at(k, n));  // open loop from the start
    const PredictionModel::State truth = state_of(simulator.step(thrust_at(k, n), current, kDt));
    worst = std::max({worst, (one_step - truth).cwiseAbs().maxCoeff(), (horizon - truth).cwiseAbs().maxCoeff()});
  }
  EXPECT_LT(worst, 1e-9);
}

// A = dF/dx and B = dF/dT are the derivatives of the discrete map: central differences of F agree
// to their own truncation error (here, away from the model's kinks at zero speed).
TEST(NmpcPrediction, SensitivitiesAreTheDerivativesOfTheDiscreteMap) {
  const sim::Scenario s = scenario("i_nmpc");
  const int n = s.thrusters.size();
  PredictionModel model;
  model.configure(s.vehicle, s.thrusters.effectiveness, kDt, 3);
  ThrusterVector efficiency = ThrusterVector::Ones(n);
  efficiency(2) = 0.3;
  model.set_conditions(efficiency, Vec3(0.2, 0.2, 0.2));
  PredictionModel::State x;
  x << 1.0, 2.0, 3.0, 0.7, 0.6, -0.4, 0.3, 0.05;
  const ThrusterVector thrust = thrust_at(3, n);
  PredictionModel::StateJacobian a;
  PredictionModel::InputJacobian b;
  model.step(x, thrust, &a, &b);
  const double h = 1e-6;
  for (int j = 0; j < 8; ++j) {
    PredictionModel::State plus = x, minus = x;
    plus(j) += h;
    minus(j) -= h;
    const PredictionModel::State column = (model.step(plus, thrust) - model.step(minus, thrust)) / (2 * h);
    EXPECT_LT((column - a.col(j)).cwiseAbs().maxCoeff(), 1e-7 * std::max(1.0, column.cwiseAbs().maxCoeff())) << "state " << j;
  }
  for (int i = 0; i < n; ++i) {
    ThrusterVector plus = thrust, minus = thrust;
    plus(i) += h;
    minus(i) -= h;
    const PredictionModel::State column = (model.step(x, plus) - model.step(x, minus)) / (2 * h);
    EXPECT_LT((column - b.col(i)).cwiseAbs().maxCoeff(), 1e-7 * std::max(1.0, column.cwiseAbs().maxCoeff())) << "thruster " << i;
  }
}

struct NmpcRun {
  double rms_position = 0.0, max_abs_thrust = 0.0;
  std::uint64_t failures = 0;
  int steps = 0;
  std::vector<double> thrust_trace;
};

NmpcRun run_closed_loop(double duration) {
  sim::Scenario s = scenario("i_nmpc");
  s.duration = duration;
  sim::ClosedLoop loop;
  loop.configure(s);
  NmpcRun run;
  double sq = 0.0;
  while (!loop.done()) {
    const sim::StepRecord& r = loop.step();
    sq += r.position_error * r.position_error;
    run.max_abs_thrust = std::max(run.max_abs_thrust, r.thrust.cwiseAbs().maxCoeff());
    for (int i = 0; i < r.thrust.size(); ++i) run.thrust_trace.push_back(r.thrust(i));
    ++run.steps;
  }
  run.rms_position = std::sqrt(sq / run.steps);
  run.failures = loop.nmpc().failures();
  return run;
}

// Scenario i_nmpc through the fault at 50 s: every thrust within [-1, 1], no solver failure, the
// vehicle on its track (RMS position error of the whole run well below the cascade's 0.35 m).
TEST(NmpcClosedLoop, ThrustWithinBoundsAtEveryStepAndTheVehicleTracks) {
  const NmpcRun run = run_closed_loop(80.0);
  EXPECT_EQ(run.steps, 800);
  EXPECT_LE(run.max_abs_thrust, 1.0);
  EXPECT_GT(run.max_abs_thrust, 0.5);  // the bound is reached for, not trivially met
  EXPECT_EQ(run.failures, 0u);
  EXPECT_LT(run.rms_position, 0.2);
}

TEST(NmpcClosedLoop, SameInputsSameThrustsBitForBit) {
  const NmpcRun a = run_closed_loop(20.0), b = run_closed_loop(20.0);
  ASSERT_EQ(a.thrust_trace.size(), b.thrust_trace.size());
  for (std::size_t i = 0; i < a.thrust_trace.size(); ++i) ASSERT_EQ(a.thrust_trace[i], b.thrust_trace[i]) << i;
}

/// A controller on scenario i_nmpc's vehicle, and a straight-line preview at 0.3 m/s along x.
struct Fixture {
  sim::Scenario s = scenario("i_nmpc");
  NmpcController controller;
  ref::ReferencePreview preview;
  Fixture(int sqp_iterations = 1) {
    NmpcParams p = s.nmpc;
    p.sqp_iterations = sqp_iterations;
    controller.configure(p, s.nominal_vehicle(), s.thrusters.effectiveness, kDt);
  }
  void line(double t) {
    preview.count = controller.preview_points_needed();
    for (int i = 0; i < preview.count; ++i) {
      preview.points[static_cast<std::size_t>(i)].pose = Pose(0.3 * (t + i * kDt), 0.0, 0.0, 0.0);
      preview.points[static_cast<std::size_t>(i)].pose_rate = Vec4(0.3, 0.0, 0.0, 0.0);
    }
  }
  nmpc::NmpcInput input(const Pose& pose, const BodySpeed& speed) {
    nmpc::NmpcInput in;
    in.pose = pose;
    in.speed_through_water = speed;
    in.current_estimate = Vec3(0.2, 0.2, 0.2);
    in.efficiency = ThrusterVector::Ones(s.thrusters.size());
    in.preview = &preview;
    return in;
  }
};

// Each QP subproblem min 1/2 U'HU + g'U, -1 <= U <= 1: stationarity, primal and dual feasibility
// and complementarity at the returned U, with the solver's multipliers, from a start 2 m off the
// track (bounds active) and on it; with one and with three SQP iterations.
TEST(NmpcQp, EverySubproblemMeetsItsKktConditions) {
  for (int iterations : {1, 3}) {
    Fixture f(iterations);
    Pose pose(-2.0, 1.5, 1.0, 0.5);
    BodySpeed speed = BodySpeed::Zero();
    for (int k = 0; k < 30; ++k) {
      f.line(k * kDt);
      const nmpc::NmpcOutput& out = f.controller.step(f.input(pose, speed));
      ASSERT_TRUE(out.solver_ok) << "step " << k;
      const Eigen::MatrixXd& h = f.controller.hessian();
      const Eigen::VectorXd& u = f.controller.solution();
      const Eigen::MatrixXd& a = f.controller.constraint_matrix();
      const Eigen::VectorXd& b = f.controller.constraint_bound();
      const Eigen::VectorXd lambda = f.controller.qp().multipliers_in().head(a.rows());
      const Eigen::VectorXd stationarity = h * u + f.controller.gradient() - a.transpose() * lambda;
      const double scale = 1.0 + h.cwiseAbs().maxCoeff() + f.controller.gradient().cwiseAbs().maxCoeff();
      EXPECT_LT(stationarity.cwiseAbs().maxCoeff(), 1e-9 * scale) << "step " << k;
      const Eigen::VectorXd slack = a * u - b;
      EXPECT_GE(slack.minCoeff(), -1e-9) << "step " << k;
      EXPECT_GE(lambda.minCoeff(), 0.0) << "step " << k;
      EXPECT_LT((lambda.array() * slack.array()).abs().maxCoeff(), 1e-9 * scale) << "step " << k;
      // The state moves as the model says (the plant is the model here).
      PredictionModel::State x;
      x << pose, speed;
      x = f.controller.model().step(x, out.thrust);
      pose = x.head<4>();
      speed = x.tail<4>();
    }
  }
}

TEST(NmpcController, StepNeverAllocates) {
  Fixture f(3);
  Pose pose(-1.0, 0.5, 0.0, 0.2);
  BodySpeed speed = BodySpeed::Zero();
  f.line(0.0);
  f.controller.step(f.input(pose, speed));  // the first step outside the scope
  test::AllocationScope scope;
  for (int k = 1; k < 40; ++k) {
    f.line(k * kDt);
    const nmpc::NmpcOutput& out = f.controller.step(f.input(pose, speed));
    PredictionModel::State x;
    x << pose, speed;
    x = f.controller.model().step(x, out.thrust);
    pose = x.head<4>();
    speed = x.tail<4>();
  }
  EXPECT_EQ(scope.count(), 0u);
}

// Data it cannot use (a NaN pose, a missing preview) hold the shifted previous plan, within the
// bounds and finite, and are counted; the next good step solves again.
TEST(NmpcController, UnusableDataHoldASafeOutputAndAreCounted) {
  Fixture f;
  f.line(0.0);
  const nmpc::NmpcOutput& first = f.controller.step(f.input(Pose(-1.0, 0.0, 0.0, 0.0), BodySpeed::Zero()));
  ASSERT_TRUE(first.solver_ok);
  const ThrusterVector planned_next = f.controller.solution().segment(f.s.thrusters.size(), f.s.thrusters.size());
  nmpc::NmpcInput bad = f.input(Pose(std::nan(""), 0.0, 0.0, 0.0), BodySpeed::Zero());
  const nmpc::NmpcOutput& held = f.controller.step(bad);
  EXPECT_FALSE(held.solver_ok);
  EXPECT_EQ(f.controller.failures(), 1u);
  ASSERT_TRUE(held.thrust.allFinite());
  EXPECT_LE(held.thrust.cwiseAbs().maxCoeff(), 1.0);
  // The plan's second period, shifted to now (within the bounds: the QP's bound may be met to rounding).
  EXPECT_LT((held.thrust - planned_next).cwiseAbs().maxCoeff(), 1e-12);
  nmpc::NmpcInput no_preview = f.input(Pose(-1.0, 0.0, 0.0, 0.0), BodySpeed::Zero());
  no_preview.preview = nullptr;
  EXPECT_FALSE(f.controller.step(no_preview).solver_ok);
  EXPECT_EQ(f.controller.failures(), 2u);
  f.line(0.2);
  EXPECT_TRUE(f.controller.step(f.input(Pose(-1.0, 0.0, 0.0, 0.0), BodySpeed::Zero())).solver_ok);
}

TEST(NmpcParams, OutOfRangeValuesNameTheKey) {
  auto error_of = [](const std::string& yaml) {
    try {
      NmpcParams::from_yaml(ConfigNode::load_string(yaml, "nmpc.yaml"));
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error_of("thrust_weight: 0").find("thrust_weight"), std::string::npos);
  EXPECT_NE(error_of("prediction_horizon: 41").find("prediction_horizon"), std::string::npos);
  EXPECT_NE(error_of("pose_weight: [1, 1, 1e7, 1]").find("pose_weight"), std::string::npos);
  EXPECT_NE(error_of("substeps: 0").find("substeps"), std::string::npos);
  EXPECT_NE(error_of("horizon: 10").find("horizon"), std::string::npos);  // unknown key
  EXPECT_EQ(error_of("prediction_horizon: 12\nsqp_iterations: 2"), "");
}

}  // namespace
