// The path governor (reference/path_governor.hpp): the reference untouched while its own heading can
// carry it, re-headed and re-timed when the limits cannot, path following, no allocation.
#include "reference/path_governor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "alloc_counter.hpp"
#include "config_error.hpp"
#include "core/angles.hpp"

namespace hov::ref {
namespace {

constexpr double kDt = 0.1;
const Vec3 kCurrent(0.2, 0.2, 0.2);

struct Fixture {
  ReferenceGenerator generator;  // the paper's polygon
  PathGovernor governor;
  ReferencePreview preview;
  explicit Fixture(GovernorParams params = {}) {
    params.enabled = true;
    governor.configure(params, generator, kDt);
  }
};

// Healthy limits: the generator's preview, bit for bit, and the path time is the clock.
TEST(PathGovernor, WithinTheLimitsThePreviewIsTheGeneratorsBitForBit) {
  Fixture f;
  ReferencePreview plain;
  for (int k = 0; k < 2000; k += 7) {
    GovernorInput in;
    in.time = k * kDt;
    in.current_estimate = kCurrent;
    in.speed_limit = Vec4(1.6, 0.94, 0.8, 0.46);
    f.governor.step(in, 0.5, 21, f.preview);
    f.generator.preview(in.time, 0.5, 21, plain);
    ASSERT_FALSE(f.governor.heading_governed()) << k;
    ASSERT_EQ(f.preview.count, plain.count);
    for (int i = 0; i < plain.count; ++i) {
      ASSERT_EQ(f.preview.points[i].pose, plain.points[i].pose) << k;
      ASSERT_EQ(f.preview.points[i].pose_rate, plain.points[i].pose_rate) << k;
    }
  }
  EXPECT_EQ(f.governor.lag(), 0.0);
}

// Surge lost (u_lim at the floor): the governed heading puts the velocity the path needs through
// the water on the drivable axis (surge takes u_lim / v_lim of it); the path keeps its pace
// while sway can carry it.
TEST(PathGovernor, WithSurgeLostTheHeadingPutsTheNeededVelocityOnSway) {
  Fixture f;
  GovernorInput in;
  in.time = 60.0;  // leg 2: +x at 0.3 m/s, heading 0 needs 0.1 m/s of surge through the water
  in.current_estimate = kCurrent;
  in.speed_limit = Vec4(0.01, 0.94, 0.8, 0.46);
  in.position = f.generator.at(in.time).pose.head<3>();
  f.governor.step(in, 0.5, 21, f.preview);
  ASSERT_TRUE(f.governor.heading_governed());
  EXPECT_EQ(f.governor.speed_ratio(), 1.0);
  const ReferencePoint& p = f.preview.points[0];
  const Vec3 needed = p.pose_rate.head<3>() - kCurrent;
  const double surge = needed(0) * std::cos(p.pose(3)) + needed(1) * std::sin(p.pose(3));
  const double sway = -needed(0) * std::sin(p.pose(3)) + needed(1) * std::cos(p.pose(3));
  // The best heading loads both axes alike: |surge| / u_lim = |sway| / v_lim.
  EXPECT_NEAR(std::abs(surge) / 0.01, std::abs(sway) / 0.94, 1e-9);
  EXPECT_NEAR(std::hypot(surge, sway), std::hypot(0.1, 0.2), 1e-12);
  EXPECT_EQ(p.pose_rate(3), 0.0);
}

// Limits too small for the path's pace: the path slows to the largest ratio they carry (with the
// margin), and the lag grows by (1 - sigma) T a step.
TEST(PathGovernor, AReferenceTooFastForTheLimitsIsRetimed) {
  GovernorParams params;
  params.margin = 0.8;
  Fixture f(params);
  GovernorInput in;
  in.current_estimate = Vec3::Zero();
  in.speed_limit = Vec4(0.1, 0.1, 0.1, 0.1);  // |r_h| at best sqrt(0.02) m/s: 0.3 m/s is too fast
  double lag = 0.0;
  for (int k = 0; k < 50; ++k) {
    in.time = 60.0 + k * kDt;
    in.position = f.generator.at(in.time - lag).pose.head<3>();  // on its point: no path-following term
    f.governor.step(in, 0.5, 21, f.preview);
    const double sigma = f.governor.speed_ratio();
    EXPECT_NEAR(sigma, 0.8 * std::hypot(0.1, 0.1) / 0.3, 1e-6) << k;
    lag += (1.0 - sigma) * kDt;
    EXPECT_NEAR(f.governor.lag(), lag, 1e-12);
    EXPECT_NEAR(f.preview.points[1].pose(0) - f.preview.points[0].pose(0), 0.3 * sigma * 0.5, 1e-9);
    EXPECT_NEAR(f.preview.points[0].pose_rate(0), 0.3 * sigma, 1e-12);
  }
}

// Path following: a governed vehicle behind its point holds the path back, in proportion.
TEST(PathGovernor, AVehicleBehindItsPointHoldsTheGovernedPathBack) {
  GovernorParams params;
  params.wait_distance = 2.0;
  params.position_gain = 0.0;
  Fixture f(params);
  GovernorInput in;
  in.time = 60.0;
  in.current_estimate = kCurrent;
  in.speed_limit = Vec4(0.01, 0.94, 0.8, 0.46);
  in.position = f.generator.at(60.0).pose.head<3>() - Vec3(1.0, 0.0, 0.0);  // 1 m behind on leg 2
  f.governor.step(in, 0.5, 21, f.preview);
  EXPECT_NEAR(f.governor.speed_ratio(), 0.5, 1e-12);
  in.position = f.generator.at(60.0).pose.head<3>() - Vec3(3.0, 0.0, 0.0);  // beyond wait_distance: stopped
  f.governor.step(in, 0.5, 21, f.preview);
  EXPECT_EQ(f.governor.speed_ratio(), 0.0);
}

TEST(PathGovernor, StepDoesNotAllocateAndBadParametersAreRefused) {
  Fixture f;
  GovernorInput in;
  in.current_estimate = kCurrent;
  in.speed_limit = Vec4(0.01, 0.94, 0.8, 0.46);
  f.governor.step(in, 0.5, 21, f.preview);
  test::AllocationScope scope;
  for (int k = 0; k < 500; ++k) {
    in.time = k * 0.4;
    in.position = Vec3(0.1 * k, 0.0, 0.0);
    in.speed_limit(0) = k % 2 ? 0.01 : 1.6;
    f.governor.step(in, 0.5, 21, f.preview);
  }
  EXPECT_EQ(scope.count(), 0u);
  GovernorParams bad;
  bad.margin = 0.0;
  PathGovernor g;
  EXPECT_THROW(g.configure(bad, f.generator, kDt), std::invalid_argument);
  auto message = [](const std::string& text) {
    return test::config_error_of([&] { GovernorParams::from_yaml(ConfigNode::load_string(text, "g.yaml")); });
  };
  EXPECT_NE(message("margin: 1.5\n").find("margin"), std::string::npos);
  EXPECT_NE(message("wait_distance: 0\n").find("wait_distance"), std::string::npos);
  EXPECT_NE(message("speed: 1\n").find("speed"), std::string::npos);
  EXPECT_EQ(message("enabled: true\nmargin: 0.5\nposition_gain: 0.2\n"), "no error");
}


// Garbage in (NaN heading, position, current and limits; a far-future time): a finite preview.
TEST(PathGovernor, NonFiniteInputsGiveAFinitePreview) {
  Fixture f;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const double time : {60.0, 1e12, -5.0, nan}) {
    GovernorInput in;
    in.time = time;
    in.heading = nan;
    in.position = Vec3(nan, 1.0, 2.0);
    in.current_estimate = Vec3(nan, nan, 0.1);
    in.speed_limit = Vec4(nan, 0.01, -1.0, 0.5);
    f.governor.step(in, 0.5, 21, f.preview);
    for (int i = 0; i < f.preview.count; ++i) {
      ASSERT_TRUE(f.preview.points[i].pose.allFinite()) << time << " point " << i;
      ASSERT_TRUE(f.preview.points[i].pose_rate.allFinite()) << time << " point " << i;
    }
    ASSERT_TRUE(std::isfinite(f.governor.lag()));
    ASSERT_GE(f.governor.speed_ratio(), 0.0);
    ASSERT_LE(f.governor.speed_ratio(), 1.0);
  }
}

}  // namespace
}  // namespace hov::ref
