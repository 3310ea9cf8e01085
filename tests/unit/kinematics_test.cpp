// Kinematics controllers: QPSO-MPC and exact QP-MPC respect the speed limits and increment bounds,
// the exact solution is never worse than QPSO's, both converge, zero allocation, determinism.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "alloc_counter.hpp"
#include "config_error.hpp"
#include "core/angles.hpp"
#include "kinematics/kinematics_controller.hpp"
#include "kinematics/speed_envelope.hpp"
#include "vehicle/hydrodynamics.hpp"

namespace hov::kin {
namespace {

constexpr double kDt = 0.1;

/// A straight-line reference at `speed` along heading `heading`, with a heading step at t_step;
/// points `spacing` apart.
void spaced_preview(double t, int count, double spacing, double speed, double heading, double t_step,
                    double heading_after, ref::ReferencePreview& out) {
  out.count = count;
  for (int i = 0; i < count; ++i) {
    const double ti = t + i * spacing;
    auto& p = out.points[static_cast<std::size_t>(i)];
    p.pose << speed * ti, 0.0, 0.05 * ti, ti < t_step ? heading : heading_after;
    p.pose_rate << speed, 0.0, 0.05, 0.0;
  }
}

/// The same with the paper's spacing, the control period.
void line_preview(double t, int count, double speed, double heading, double t_step, double heading_after,
                  ref::ReferencePreview& out) {
  spaced_preview(t, count, kDt, speed, heading, t_step, heading_after, out);
}

/// Kinematic plant: the vehicle follows the commanded speed through the water exactly.
Pose integrate(const Pose& pose, const BodySpeed& v, const Vec3& current) {
  Pose next = pose + kDt * (kinematic_jacobian(pose(3)) * v);
  next.head<3>() += kDt * current;
  return next;
}

KinematicsParams mpc_params(KinematicsType type) {
  KinematicsParams p;
  p.type = type;
  return p;
}

void check_limits(const KinematicsParams& p, const BodySpeed& previous, const BodySpeed& command) {
  for (int d = 0; d < 4; ++d) {
    ASSERT_GE(command(d), p.speed_min(d) - 1e-9);
    ASSERT_LE(command(d), p.speed_max(d) + 1e-9);
    ASSERT_LE(std::abs(command(d) - previous(d)), p.increment_max(d) + 1e-9);
  }
}

class MpcLimits : public ::testing::TestWithParam<KinematicsType> {};

TEST_P(MpcLimits, EveryCommandRespectsSpeedAndIncrementBounds) {
  const KinematicsParams p = mpc_params(GetParam());
  KinematicsController controller;
  controller.configure(p, kDt);
  ref::ReferencePreview preview;
  const Vec3 current(0.2, 0.2, 0.2);
  // Start far off the track and with a heading step mid-run: the unconstrained law would jump.
  Pose pose(5.0, -4.0, 3.0, 2.5);
  BodySpeed previous = BodySpeed::Zero();
  for (int k = 0; k < 600; ++k) {
    line_preview(k * kDt, controller.preview_points_needed(), 0.3, 0.0, 30.0, std::numbers::pi / 2, preview);
    KinematicsInput in{pose, current, &preview};
    const KinematicsOutput& out = controller.step(in);
    check_limits(p, previous, out.speed_command);
    previous = out.speed_command;
    pose = integrate(pose, out.speed_command, current);
  }
  // And it has converged onto the reference.
  line_preview(600 * kDt, controller.preview_points_needed(), 0.3, 0.0, 30.0, std::numbers::pi / 2, preview);
  EXPECT_LT((pose.head<3>() - preview.points[0].pose.head<3>()).norm(), 0.05);
  EXPECT_LT(std::abs(wrap_angle(pose(3) - preview.points[0].pose(3))), 0.02);
}

// Issue 20: the command derivative the dynamics controller gets is the MPC's own increment / T
// (eq. 20-21), on every step, and 0 when the command is held.
TEST_P(MpcLimits, TheCommandDerivativeIsTheIncrementOverT) {
  KinematicsController controller;
  controller.configure(mpc_params(GetParam()), kDt);
  ref::ReferencePreview preview;
  const Vec3 current(0.2, 0.2, 0.2);
  Pose pose(2.0, -1.0, 1.0, 1.0);
  BodySpeed previous = controller.previous_command();
  int moving = 0;
  for (int k = 0; k < 400; ++k) {
    line_preview(k * kDt, controller.preview_points_needed(), 0.3, 0.0, 20.0, std::numbers::pi / 2, preview);
    const KinematicsOutput& out = controller.step({pose, current, &preview});
    const BodySpeed increment = controller.last_increments().head<4>();
    for (int d = 0; d < 4; ++d) {
      ASSERT_EQ(out.command_rate(d), increment(d) / kDt) << "step " << k << " axis " << d;
      ASSERT_NEAR(out.command_rate(d), (out.speed_command(d) - previous(d)) / kDt, 1e-12) << "step " << k;
    }
    moving += out.command_rate.cwiseAbs().maxCoeff() > 1e-3 ? 1 : 0;
    previous = out.speed_command;
    pose = integrate(pose, out.speed_command, current);
  }
  EXPECT_GT(moving, 50);  // the test saw real increments, not only zeros
  // A held command (too short a preview) has no derivative.
  preview.count = 1;
  const KinematicsOutput& held = controller.step({pose, current, &preview});
  EXPECT_EQ(held.speed_command, previous);
  EXPECT_EQ(held.command_rate, BodySpeed::Zero());
}

INSTANTIATE_TEST_SUITE_P(BothSolvers, MpcLimits, ::testing::Values(KinematicsType::kQpsoMpc, KinematicsType::kQpMpc));

TEST(Mpc, ExactCostNeverExceedsQpsoCost) {
  KinematicsController controller;
  controller.configure(mpc_params(KinematicsType::kQpsoMpc), kDt);
  ref::ReferencePreview preview;
  const Vec3 current(0.2, 0.2, 0.2);
  Pose pose(3.0, -2.0, 1.0, 1.0);
  std::vector<double> gaps;
  Eigen::VectorXd exact(40), qpso(40);
  int worse = 0;
  for (int k = 0; k < 300; ++k) {
    line_preview(k * kDt, controller.preview_points_needed(), 0.3, 0.0, 15.0, std::numbers::pi, preview);
    KinematicsInput in{pose, current, &preview};
    const KinematicsOutput& out = controller.step(in);  // QPSO step: builds the problem of this k
    const double qpso_cost = out.cost;
    const double exact_cost = controller.solve_exact_last(exact);
    EXPECT_TRUE(std::isfinite(exact_cost));
    if (exact_cost > qpso_cost + 1e-9 * (1.0 + std::abs(qpso_cost))) ++worse;
    gaps.push_back((qpso_cost - exact_cost) / std::max(1e-12, std::abs(exact_cost)));
    pose = integrate(pose, out.speed_command, current);
  }
  EXPECT_EQ(worse, 0);
  std::sort(gaps.begin(), gaps.end());
  const double median = gaps[gaps.size() / 2];
  RecordProperty("median_relative_gap_qpso_minus_exact", std::to_string(median));
  std::printf("[ info ] QPSO-MPC vs exact QP-MPC cost: median relative gap %.3e, max %.3e over %zu problems\n",
              median, gaps.back(), gaps.size());
  EXPECT_GE(gaps.front(), -1e-9);
}

TEST(Mpc, StepDoesNotAllocate) {
  for (KinematicsType type : {KinematicsType::kQpsoMpc, KinematicsType::kQpMpc, KinematicsType::kTraditional}) {
    KinematicsController controller;
    controller.configure(mpc_params(type), kDt);
    ref::ReferencePreview preview;
    Pose pose(1.0, 1.0, 0.0, 0.3);
    line_preview(0.0, controller.preview_points_needed(), 0.3, 0.0, 100.0, 0.0, preview);
    controller.step({pose, Vec3::Zero(), &preview});  // first step outside the scope
    test::AllocationScope scope;
    for (int k = 1; k < 50; ++k) {
      line_preview(k * kDt, controller.preview_points_needed(), 0.3, 0.0, 100.0, 0.0, preview);
      pose = integrate(pose, controller.step({pose, Vec3::Zero(), &preview}).speed_command, Vec3::Zero());
    }
    EXPECT_EQ(scope.count(), 0u) << to_string(type);
  }
}

TEST(Mpc, SameSeedSameCommandsBitForBit) {
  auto run = [](std::uint64_t seed) {
    KinematicsParams p = mpc_params(KinematicsType::kQpsoMpc);
    p.seed = seed;
    KinematicsController controller;
    controller.configure(p, kDt);
    ref::ReferencePreview preview;
    Pose pose(2.0, 1.0, 0.0, 0.0);
    std::vector<double> out;
    for (int k = 0; k < 100; ++k) {
      line_preview(k * kDt, controller.preview_points_needed(), 0.3, 0.0, 100.0, 0.0, preview);
      const BodySpeed v = controller.step({pose, Vec3(0.1, 0, 0), &preview}).speed_command;
      for (int d = 0; d < 4; ++d) out.push_back(v(d));
      pose = integrate(pose, v, Vec3(0.1, 0, 0));
    }
    return out;
  };
  EXPECT_EQ(run(5), run(5));
  EXPECT_NE(run(5), run(6));
}

TEST(Traditional, OnTrackCommandIsReferenceSpeedMinusCurrent) {
  KinematicsParams p = mpc_params(KinematicsType::kTraditional);
  KinematicsController controller;
  controller.configure(p, kDt);
  ref::ReferencePreview preview;
  line_preview(0.0, controller.preview_points_needed(), 0.3, 0.0, 100.0, 0.0, preview);
  const Vec3 current(0.2, 0.1, 0.0);
  const BodySpeed v = controller.step({preview.points[0].pose, current, &preview}).speed_command;
  EXPECT_NEAR(v(0), 0.3 - 0.2, 1e-12);
  EXPECT_NEAR(v(1), -0.1, 1e-12);
  EXPECT_NEAR(v(2), 0.05, 1e-12);
  EXPECT_NEAR(v(3), 0.0, 1e-12);
  // A heading error of pi/2 makes the unconstrained law command r = -k pi/2 at once.
  Pose off = preview.points[0].pose;
  off(3) = std::numbers::pi / 2;
  EXPECT_NEAR(controller.step({off, Vec3::Zero(), &preview}).speed_command(3), -std::numbers::pi / 2, 1e-12);
}

// The traditional law has no increment: its derivative is the stated first-order filter of the
// command's difference, a(k) = a(k-1) + T / (tau + T) ((v_c(k) - v_c(k-1)) / T - a(k-1)).
TEST(Traditional, TheCommandDerivativeIsTheStatedFilter) {
  for (double tau : {0.0, 1.0}) {
    KinematicsParams p = mpc_params(KinematicsType::kTraditional);
    p.traditional_rate_time_constant = tau;
    KinematicsController controller;
    controller.configure(p, kDt);
    ref::ReferencePreview preview;
    line_preview(0.0, controller.preview_points_needed(), 0.3, 0.0, 100.0, 0.0, preview);
    Pose pose = preview.points[0].pose;
    BodySpeed previous = controller.previous_command(), filtered = BodySpeed::Zero();
    for (int k = 0; k < 30; ++k) {
      if (k == 10) pose(3) = std::numbers::pi / 2;  // a heading step: r jumps by -k pi/2
      const KinematicsOutput& out = controller.step({pose, Vec3::Zero(), &preview});
      filtered += kDt / (tau + kDt) * ((out.speed_command - previous) / kDt - filtered);
      for (int d = 0; d < 4; ++d) ASSERT_NEAR(out.command_rate(d), filtered(d), 1e-12) << "tau " << tau << " step " << k;
      if (k == 10) {
        // tau = 0: the plain difference, -pi/2 / T = -15.7 rad/s^2; tau = 1 s: 1/11 of it.
        EXPECT_NEAR(out.command_rate(3), -std::numbers::pi / 2 / kDt * kDt / (tau + kDt), 1e-9);
      }
      previous = out.speed_command;
    }
  }
}

TEST(Traditional, ABadFilterTimeConstantIsRefusedAtConfigure) {
  KinematicsParams p = mpc_params(KinematicsType::kTraditional);
  KinematicsController controller;
  for (double tau : {-0.1, std::nan(""), 1e9}) {
    p.traditional_rate_time_constant = tau;
    EXPECT_THROW(controller.configure(p, kDt), std::invalid_argument) << tau;
  }
}

TEST(KinematicsParams, BadValuesNameTheKey) {
  try {
    KinematicsParams::from_yaml(ConfigNode::load_string("type: qpso_mpc\nincrement_max: [0.1, 0.1]\n", "k.yaml"));
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("k.yaml: increment_max"), std::string::npos) << e.what();
  }
  try {
    KinematicsParams::from_yaml(ConfigNode::load_string("type: fuzzy\n", "k.yaml"));
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("expected one of"), std::string::npos) << e.what();
  }
}

// Issue 13: problem data that are not finite (a preview or pose out of double's range) never reach
// a solver; the command is held, as for an infeasible problem, and the controller recovers at the
// next sane input.
TEST(Mpc, NonFiniteProblemDataHoldTheCommand) {
  for (KinematicsType type : {KinematicsType::kQpsoMpc, KinematicsType::kQpMpc}) {
    KinematicsController controller;
    controller.configure(mpc_params(type), kDt);
    ref::ReferencePreview preview;
    Pose pose(0.5, 0.5, 0.0, 0.1);
    line_preview(0.0, controller.preview_points_needed(), 0.3, 0.0, 100.0, 0.0, preview);
    const BodySpeed before = controller.step({pose, Vec3::Zero(), &preview}).speed_command;
    for (double huge : {1e200, 1e308}) {
      line_preview(0.1, controller.preview_points_needed(), 0.3, 0.0, 100.0, 0.0, preview);
      for (int i = 0; i < preview.count; ++i) preview.points[static_cast<std::size_t>(i)].pose_rate(0) = huge;
      const KinematicsOutput& held = controller.step({pose, Vec3::Zero(), &preview});
      EXPECT_FALSE(held.solver_ok) << to_string(type) << " " << huge;
      EXPECT_EQ(held.speed_command, before) << to_string(type) << " " << huge;
    }
    line_preview(0.2, controller.preview_points_needed(), 0.3, 0.0, 100.0, 0.0, preview);
    const KinematicsOutput& back = controller.step({pose, Vec3::Zero(), &preview});
    EXPECT_TRUE(back.solver_ok) << to_string(type);
    EXPECT_TRUE(back.speed_command.allFinite()) << to_string(type);
  }
}


// ---- Beyond the paper (issue 31): prediction step, offset-free drift, narrowed limits ----

/// The recommended MPC's shape: 0.5 s model step, 20 steps, exact QP, along the prediction.
KinematicsParams long_horizon() {
  KinematicsParams p = mpc_params(KinematicsType::kQpMpc);
  p.prediction_step = 0.5;
  p.prediction_horizon = 20;
  p.control_horizon = 20;
  p.terminal_weight = 0.0;
  p.linearise_along_prediction = true;
  return p;
}

// With T_p = 5 T every control period's change stays within increment_max (the ramp's first period,
// dv_0 T / T_p), v_c' = dv_0 / T_p, and the speed limits hold.
TEST(MpcPredictionStep, EveryPeriodRespectsTheLimitsAndTheRateIsTheRamp) {
  const KinematicsParams p = long_horizon();
  KinematicsController controller;
  controller.configure(p, kDt);
  EXPECT_EQ(KinematicsController::preview_spacing(p, kDt), 0.5);
  EXPECT_EQ(controller.preview_points_needed(), 21);
  ref::ReferencePreview preview;
  const Vec3 current(0.2, 0.2, 0.2);
  Pose pose(3.0, -2.0, 1.0, 1.0);
  BodySpeed previous = controller.previous_command();
  int moving = 0;
  for (int k = 0; k < 600; ++k) {
    spaced_preview(k * kDt, controller.preview_points_needed(), 0.5, 0.3, 0.0, 30.0, std::numbers::pi / 2, preview);
    const KinematicsOutput& out = controller.step({pose, current, &preview});
    ASSERT_TRUE(out.solver_ok) << k;
    check_limits(p, previous, out.speed_command);
    for (int d = 0; d < 4; ++d) {
      ASSERT_EQ(out.command_rate(d), controller.last_increments()(d) / 0.5);
      ASSERT_NEAR(out.speed_command(d) - previous(d), out.command_rate(d) * kDt, 1e-12);
    }
    moving += out.command_rate.cwiseAbs().maxCoeff() > 1e-3 ? 1 : 0;
    previous = out.speed_command;
    pose = integrate(pose, out.speed_command, current);
  }
  EXPECT_GT(moving, 50);
  spaced_preview(600 * kDt, controller.preview_points_needed(), 0.5, 0.3, 0.0, 30.0, std::numbers::pi / 2, preview);
  EXPECT_LT((pose.head<3>() - preview.points[0].pose.head<3>()).norm(), 0.01);
}

// A step the scenario cannot divide is refused.
TEST(MpcPredictionStep, AStepThatIsNoMultipleOfThePeriodIsRefused) {
  KinematicsParams p = long_horizon();
  p.prediction_step = 0.25;
  KinematicsController controller;
  EXPECT_THROW(controller.configure(p, 0.1), std::invalid_argument);
  p.prediction_step = 0.05;
  EXPECT_THROW(controller.configure(p, 0.1), std::invalid_argument);
}

// A drift the model does not know (the plant moves 0.05 m/s faster in x and y than commanded, and
// turns 0.01 rad/s, as a speed loop with a steady error would): without the drift estimate a steady
// pose error remains, with it the error goes to zero.
TEST(MpcDisturbance, AnUnknownDriftLeavesNoSteadyError) {
  auto settled_error = [](bool enabled) {
    KinematicsParams p = long_horizon();
    p.disturbance.enabled = enabled;
    KinematicsController controller;
    controller.configure(p, kDt);
    ref::ReferencePreview preview;
    const Vec3 current(0.1, 0.0, 0.0);
    const Vec4 drift(0.05, 0.05, 0.0, 0.01);
    Pose pose = Pose::Zero();
    for (int k = 0; k < 1500; ++k) {
      spaced_preview(k * kDt, controller.preview_points_needed(), 0.5, 0.2, 0.0, 1e9, 0.0, preview);
      const KinematicsOutput& out = controller.step({pose, current, &preview});
      pose = integrate(pose, out.speed_command, current) + kDt * drift;
    }
    spaced_preview(1500 * kDt, controller.preview_points_needed(), 0.5, 0.2, 0.0, 1e9, 0.0, preview);
    Vec4 error = pose - preview.points[0].pose;
    error(3) = wrap_angle(error(3));
    return std::make_pair(error.cwiseAbs().maxCoeff(), controller.disturbance());
  };
  const auto [without, none] = settled_error(false);
  const auto [with, estimate] = settled_error(true);
  EXPECT_GT(without, 0.005);
  EXPECT_LT(with, 1e-4);
  EXPECT_EQ(none, Vec4::Zero());
  EXPECT_NEAR(estimate(0), 0.05, 1e-3);  // the drift itself (heading 0: body = inertial)
  EXPECT_NEAR(estimate(3), 0.01, 1e-3);
}

// Narrowed limits: a command outside them comes back at the increment limit with the QP feasible,
// then stays inside; the limits are never widened beyond the configured ones; NaN keeps them.
TEST(MpcLimitsInEffect, ACommandOutsideNarrowedLimitsReturnsAtTheIncrementLimit) {
  KinematicsParams p = long_horizon();
  KinematicsController controller;
  controller.configure(p, kDt);
  controller.reset(BodySpeed(0.5, 0.0, 0.0, 0.0));
  controller.set_limits(Vec4(0.1, 5.0, 5.0, std::nan("")), Vec4(0.004, 1.0, 0.01, 0.01));
  EXPECT_EQ(controller.speed_max(), Vec4(0.1, 1.6, 2.0, 1.0));
  EXPECT_EQ(controller.speed_min(), Vec4(-0.1, -1.6, -2.0, -1.0));
  EXPECT_EQ(controller.increment_max(), Vec4(0.004, 0.005, 0.01, 0.01));
  ref::ReferencePreview preview;
  Pose pose = Pose::Zero();
  BodySpeed previous = controller.previous_command();
  int outside = 0;
  for (int k = 0; k < 300; ++k) {
    spaced_preview(k * kDt, controller.preview_points_needed(), 0.5, 0.3, 0.0, 1e9, 0.0, preview);
    const KinematicsOutput& out = controller.step({pose, Vec3::Zero(), &preview});
    ASSERT_TRUE(out.solver_ok) << k;
    ASSERT_LE(std::abs(out.speed_command(0) - previous(0)), 0.004 + 1e-12) << k;
    if (out.speed_command(0) > 0.1 + 1e-9) {
      ++outside;
      ASSERT_NEAR(out.speed_command(0), std::max(0.1, previous(0) - 0.004), 1e-9) << "returns at full rate, step " << k;
    }
    previous = out.speed_command;
    pose = integrate(pose, out.speed_command, Vec3::Zero());
  }
  EXPECT_EQ(outside, 99);  // (0.5 - 0.1) / 0.004 = 100 periods to come back inside
  EXPECT_LE(previous(0), 0.1 + 1e-9);
}

TEST(MpcBeyondThePaper, StepDoesNotAllocateWithEveryPartOn) {
  KinematicsParams p = long_horizon();
  p.disturbance.enabled = true;
  KinematicsController controller;
  controller.configure(p, kDt);
  ref::ReferencePreview preview;
  Pose pose(1.0, 1.0, 0.0, 0.3);
  spaced_preview(0.0, controller.preview_points_needed(), 0.5, 0.3, 0.0, 5.0, 1.0, preview);
  controller.step({pose, Vec3::Zero(), &preview});
  test::AllocationScope scope;
  for (int k = 1; k < 100; ++k) {
    spaced_preview(k * kDt, controller.preview_points_needed(), 0.5, 0.3, 0.0, 5.0, 1.0, preview);
    controller.set_limits(Vec4::Constant(1.0 - 0.001 * k), Vec4::Constant(0.01));
    pose = integrate(pose, controller.step({pose, Vec3::Zero(), &preview}).speed_command, Vec3::Zero());
  }
  EXPECT_EQ(scope.count(), 0u);
}

TEST(KinematicsParams, BeyondThePaperKeysAreChecked) {
  auto message = [](const std::string& text) {
    return test::config_error_of([&] { KinematicsParams::from_yaml(ConfigNode::load_string(text, "k.yaml")); });
  };
  EXPECT_NE(message("prediction_step: 3\n").find("prediction_step"), std::string::npos);
  EXPECT_NE(message("disturbance: {time_constant: 0}\n").find("time_constant"), std::string::npos);
  EXPECT_NE(message("disturbance: {gain: 1}\n").find("gain"), std::string::npos);
  EXPECT_NE(message("fault_aware: {speed_fraction: 0}\n").find("speed_fraction"), std::string::npos);
  EXPECT_EQ(message("prediction_step: 0.5\ndisturbance: {max: 0.1}\nfault_aware: {enabled: true}\n"), "no error");
}

// ---- The speed envelope: capacity -> limits ----

const std::string kVehicle = std::string(HOV_SOURCE_DIR) + "/deploy/vehicles/deep_sea_warrior.yaml";
const std::string kThrusters = std::string(HOV_SOURCE_DIR) + "/deploy/vehicles/thrusters_default.yaml";

TEST(SpeedEnvelope, HealthyThrustersKeepTheConfiguredLimitsAndALostAxisFallsToTheFloor) {
  vehicle::HydrodynamicModel model;
  model.configure(vehicle::VehicleParams::load(kVehicle));
  const alloc::ThrusterConfiguration thrusters = alloc::ThrusterConfiguration::load(kThrusters);
  const KinematicsParams p;
  FaultAwareLimits limits;
  limits.configure(FaultAwareParams{}, model, thrusters, alloc::AllocatorParams{}, p.speed_max, p.increment_max, kDt);
  // Healthy: the increments as configured; the speeds where the drag takes 60 % of the axis
  // (surge 1.6 m/s is within it; sway, heave and yaw are narrowed).
  EXPECT_EQ(limits.increment_limit(), p.increment_max);
  EXPECT_EQ(limits.speed_limit()(0), p.speed_max(0));
  EXPECT_NEAR(limits.speed_limit()(1), 0.94, 0.01);
  EXPECT_NEAR(limits.speed_limit()(2), 0.80, 0.01);
  EXPECT_NEAR(limits.speed_limit()(3), 0.46, 0.01);
  const Vec4 healthy_speed = limits.speed_limit();
  EXPECT_FALSE(limits.update(ThrusterVector::Ones(6)));  // unchanged: nothing recomputed
  // The paper's fault: surge keeps 0.6 of 12 kN, which still pushes 28.7 t at more than 0.1 m/s^2.
  ThrusterVector paper(6);
  paper << 0.6, 0.6, 1, 1, 1, 1;
  EXPECT_TRUE(limits.update(paper));
  EXPECT_NEAR(limits.capacity()(0), 0.6, 1e-9);
  EXPECT_EQ(limits.increment_limit(), p.increment_max);
  // Both mains lost: no surge left; sway, heave, yaw as before.
  ThrusterVector mains(6);
  mains << 0, 0, 1, 1, 1, 1;
  limits.update(mains);
  EXPECT_LT(limits.capacity()(0), 1e-9);
  EXPECT_EQ(limits.speed_limit()(0), kMinSpeedLimit);
  EXPECT_EQ(limits.increment_limit()(0), kMinIncrementLimit);
  EXPECT_NEAR(limits.speed_limit()(1), healthy_speed(1), 1e-9);  // the LP of another basis: rounding only
  // A tunnel lost: sway needs the mains' differential to cancel the other tunnel's moment, so the
  // sway increment falls below 0.005: f_a F_v T / M_vv with F_v from the allocator's capacity.
  ThrusterVector tunnel(6);
  tunnel << 1, 1, 1, 1, 0, 1;
  limits.update(tunnel);
  const double expected = 0.5 * limits.capacity()(1) * thrusters.wrench_scale(1) * kDt / model.mass_matrix()(1, 1);
  EXPECT_LT(expected, p.increment_max(1));
  EXPECT_DOUBLE_EQ(limits.increment_limit()(1), expected);
}

// The speed limit is where the nominal drag uses the stated share of the capacity.
TEST(SpeedEnvelope, TheSpeedLimitIsWhereTheDragMeetsTheCapacityShare) {
  vehicle::HydrodynamicModel model;
  model.configure(vehicle::VehicleParams::load(kVehicle));
  SpeedEnvelope envelope;
  FaultAwareParams params;
  params.speed_fraction = 0.5;
  envelope.configure(params, model, Vec4(1000.0, 1000.0, 1000.0, 1000.0), Vec4::Constant(3.0), Vec4::Constant(0.01), kDt);
  envelope.update(Vec4::Ones());
  for (int d = 0; d < 3; ++d) {
    const double v = envelope.speed_limit()(d);
    ASSERT_GT(v, kMinSpeedLimit);
    ASSERT_LT(v, 3.0);
    BodySpeed nu = BodySpeed::Zero();
    nu(d) = v;
    const double plus = std::abs(model.velocity_wrench(model.parameters(), nu)(d));
    nu(d) = -v;
    const double minus = std::abs(model.velocity_wrench(model.parameters(), nu)(d));
    EXPECT_NEAR(std::max(plus, minus), 500.0, 1e-6) << d;
  }
  EXPECT_THROW(envelope.configure(FaultAwareParams{0, 0.0, 0.5}, model, Vec4::Ones(), Vec4::Ones(), Vec4::Ones(), kDt),
               std::invalid_argument);
}

}  // namespace
}  // namespace hov::kin
