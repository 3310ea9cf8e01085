// Kinematics controllers: QPSO-MPC and exact QP-MPC respect the speed limits and increment bounds,
// the exact solution is never worse than QPSO's, both converge, zero allocation, determinism.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "alloc_counter.hpp"
#include "core/angles.hpp"
#include "kinematics/kinematics_controller.hpp"

namespace hov::kin {
namespace {

constexpr double kDt = 0.1;

/// A straight-line reference at `speed` along heading `heading`, with a heading step at t_step.
void line_preview(double t, int count, double speed, double heading, double t_step, double heading_after,
                  ref::ReferencePreview& out) {
  out.count = count;
  for (int i = 0; i < count; ++i) {
    const double ti = t + i * kDt;
    auto& p = out.points[static_cast<std::size_t>(i)];
    p.pose << speed * ti, 0.0, 0.05 * ti, ti < t_step ? heading : heading_after;
    p.pose_rate << speed, 0.0, 0.05, 0.0;
  }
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

}  // namespace
}  // namespace hov::kin
