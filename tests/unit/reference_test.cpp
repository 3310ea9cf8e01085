// Reference trajectories: the paper's polygon (NOTES item 1), helix, waypoint files.
#include "reference/reference.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <string>

#include "alloc_counter.hpp"
#include "core/angles.hpp"
#include "core/config.hpp"

namespace hov::ref {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTol = 1e-12;

void expect_point(const ReferencePoint& p, const Pose& pose, const Vec4& rate, double t) {
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(p.pose(i), pose(i), kTol) << "pose(" << i << ") at t = " << t;
    EXPECT_NEAR(p.pose_rate(i), rate(i), kTol) << "rate(" << i << ") at t = " << t;
  }
}

TEST(Reference, PolygonValues) {
  ReferenceGenerator gen;
  gen.configure(ReferenceParams{});  // the paper's polygon
  EXPECT_DOUBLE_EQ(gen.duration(), 200.0);
  const double v = 0.3;
  expect_point(gen.at(0.0), Pose(0, 0, 0, 0), Vec4(0, 0, v, 0), 0.0);
  expect_point(gen.at(25.0), Pose(0, 0, 7.5, 0), Vec4(0, 0, v, 0), 25.0);
  expect_point(gen.at(49.9), Pose(0, 0, 0.3 * 49.9, 0), Vec4(0, 0, v, 0), 49.9);
  expect_point(gen.at(50.0), Pose(0, 0, 15, 0), Vec4(v, 0, 0, 0), 50.0);
  expect_point(gen.at(75.0), Pose(7.5, 0, 15, 0), Vec4(v, 0, 0, 0), 75.0);
  expect_point(gen.at(100.0), Pose(15, 0, 15, kPi / 2), Vec4(0, v, 0, 0), 100.0);
  expect_point(gen.at(125.0), Pose(15, 7.5, 15, kPi / 2), Vec4(0, v, 0, 0), 125.0);
  expect_point(gen.at(150.0), Pose(15, 15, 15, kPi), Vec4(-v, 0, 0, 0), 150.0);
  expect_point(gen.at(175.0), Pose(7.5, 15, 15, kPi), Vec4(-v, 0, 0, 0), 175.0);
  expect_point(gen.at(200.0), Pose(0, 15, 15, kPi), Vec4::Zero(), 200.0);  // end: hold
  expect_point(gen.at(1e6), Pose(0, 15, 15, kPi), Vec4::Zero(), 1e6);
  expect_point(gen.at(-5.0), Pose(0, 0, 0, 0), Vec4::Zero(), -5.0);
  expect_point(gen.at(std::nan("")), Pose(0, 0, 0, 0), Vec4::Zero(), NAN);
}

TEST(Reference, PolygonContinuityAndRates) {
  ReferenceGenerator gen;
  for (double tb : {50.0, 100.0, 150.0, 200.0}) {
    const ReferencePoint before = gen.at(std::nextafter(tb, 0.0));
    const ReferencePoint after = gen.at(tb);
    EXPECT_LT((before.pose.head<3>() - after.pose.head<3>()).norm(), 1e-9) << "position jump at " << tb;
  }
  // Heading steps only at 100 and 150; psi' = 0 everywhere.
  EXPECT_NEAR(gen.at(99.999).pose(3), 0.0, kTol);
  EXPECT_NEAR(gen.at(149.999).pose(3), kPi / 2, kTol);
  // Rates are the derivative of the pose (central differences inside legs).
  for (double t = 0.5; t < 200.0; t += 3.7) {
    const double h = 1e-4;
    const Vec4 fd = (gen.at(t + h).pose - gen.at(t - h).pose) / (2 * h);
    const bool at_heading_step = std::abs(t - 100.0) < h || std::abs(t - 150.0) < h;
    if (!at_heading_step) {
      EXPECT_LT((fd - gen.at(t).pose_rate).norm(), 1e-7) << "t = " << t;
    }
  }
  // Body-frame reference speed J(psi_d)^-1 eta_d': surge 0.3 on legs 2-4, heave 0.3 on leg 1.
  EXPECT_LT((body_speed(gen.at(25.0)) - BodySpeed(0, 0, 0.3, 0)).norm(), kTol);
  EXPECT_LT((body_speed(gen.at(75.0)) - BodySpeed(0.3, 0, 0, 0)).norm(), kTol);
  EXPECT_LT((body_speed(gen.at(125.0)) - BodySpeed(0.3, 0, 0, 0)).norm(), kTol);
  EXPECT_LT((body_speed(gen.at(175.0)) - BodySpeed(0.3, 0, 0, 0)).norm(), kTol);
}

TEST(Reference, PolygonParameters) {
  ReferenceParams p;
  p.speed = 0.5;
  p.leg_duration = 20.0;
  p.origin = Vec3(1, 2, 3);
  ReferenceGenerator gen;
  gen.configure(p);
  EXPECT_DOUBLE_EQ(gen.duration(), 80.0);
  expect_point(gen.at(30.0), Pose(1 + 5, 2, 3 + 10, 0), Vec4(0.5, 0, 0, 0), 30.0);
  expect_point(gen.at(80.0), Pose(1, 12, 13, kPi), Vec4::Zero(), 80.0);
}

TEST(Reference, PreviewMatchesAt) {
  ReferenceGenerator gen;
  ReferencePreview out;
  gen.preview(45.0, 0.1, 10, out);
  ASSERT_EQ(out.count, 10);
  for (int k = 0; k < out.count; ++k) {
    const ReferencePoint p = gen.at(45.0 + k * 0.1);
    EXPECT_EQ(out.points[k].pose, p.pose);
    EXPECT_EQ(out.points[k].pose_rate, p.pose_rate);
  }
  gen.preview(0.0, 0.1, 1000, out);
  EXPECT_EQ(out.count, kMaxPreview);
  EXPECT_EQ(out.points[kMaxPreview - 1].pose, gen.at((kMaxPreview - 1) * 0.1).pose);
  gen.preview(0.0, 0.1, -3, out);
  EXPECT_EQ(out.count, 0);
}

TEST(Reference, PreviewAndAtDoNotAllocate) {
  ReferenceParams wp = ReferenceParams::from_yaml(
      ConfigNode::load_string("{type: waypoints, file: waypoints_square.yaml}", HOV_SOURCE_DIR "/tests/data/x.yaml"));
  ReferenceParams helix;
  helix.type = ReferenceParams::Type::kHelix;
  for (const ReferenceParams& p : {ReferenceParams{}, helix, wp}) {
    ReferenceGenerator gen;
    gen.configure(p);
    ReferencePreview out;
    test::AllocationScope scope;
    double sum = 0.0;
    for (double t = -10.0; t < 300.0; t += 0.7) {
      gen.preview(t, 0.1, kMaxPreview, out);
      sum += out.points[5].pose.sum() + gen.at(t).pose_rate.sum() + gen.duration();
    }
    EXPECT_EQ(scope.count(), 0u);
    EXPECT_TRUE(std::isfinite(sum));
  }
}

/// A helix of radius 10 m, 0.02 rad/s, 0.1 m/s down, centred on [-10 0 5].
ReferenceParams test_helix() {
  ReferenceParams p;
  p.type = ReferenceParams::Type::kHelix;
  p.radius = 10.0;
  p.angular_rate = 0.02;
  p.descent_rate = 0.1;
  p.centre = Vec3(-10.0, 0.0, 5.0);
  return p;
}

TEST(Reference, Helix) {
  ReferenceParams p = test_helix();
  ReferenceGenerator gen;
  gen.configure(p);
  EXPECT_NEAR(gen.duration(), 2 * kPi / 0.02, 1e-9);  // default: one revolution
  expect_point(gen.at(0.0), Pose(0.0, 0.0, 5.0, kPi / 2), Vec4(0.0, 0.2, 0.1, 0.02), 0.0);
  for (double t = 0.0; t < gen.duration(); t += 7.3) {
    const ReferencePoint r = gen.at(t);
    EXPECT_NEAR(std::hypot(r.pose(0) + 10.0, r.pose(1)), 10.0, 1e-9) << "radius at " << t;
    EXPECT_NEAR(r.pose(2), 5.0 + 0.1 * t, 1e-9);
    EXPECT_NEAR(std::hypot(r.pose_rate(0), r.pose_rate(1)), 10.0 * 0.02, 1e-12);  // R |omega|
    EXPECT_NEAR(r.pose_rate(3), 0.02, 1e-15);
    // Heading is the tangent of the horizontal path: the body speed is pure surge (+ heave).
    const BodySpeed nu = body_speed(r);
    EXPECT_NEAR(nu(0), 0.2, 1e-12);
    EXPECT_NEAR(nu(1), 0.0, 1e-12);
    EXPECT_NEAR(nu(2), 0.1, 1e-12);
  }
  const ReferencePoint end = gen.at(1e5);
  EXPECT_EQ(end.pose_rate, Vec4::Zero());
  EXPECT_NEAR(end.pose(2), 5.0 + 0.1 * gen.duration(), 1e-9);
  // Counter-clockwise, explicit duration.
  p.angular_rate = -0.05;
  p.duration = 30.0;
  gen.configure(p);
  EXPECT_DOUBLE_EQ(gen.duration(), 30.0);
  const BodySpeed nu = body_speed(gen.at(12.0));
  EXPECT_NEAR(nu(0), 0.5, 1e-12);
  EXPECT_NEAR(nu(1), 0.0, 1e-12);
  EXPECT_NEAR(gen.at(12.0).pose_rate(3), -0.05, 1e-15);
}

// distance_to_path: the distance to the path as a curve, not to the point of the same time. The
// polygon's legs (origin o, L = 15 m): o -> o+[0 0 L] -> o+[L 0 L] -> o+[L L L] -> o+[0 L L].
TEST(Reference, DistanceToThePolygonIsExactPerSegment) {
  ReferenceParams p;
  p.origin = Vec3(1.0, 2.0, 3.0);
  ReferenceGenerator gen;
  gen.configure(p);
  const Vec3 o = p.origin;
  const double l = 15.0;
  for (double t = -5.0; t < 260.0; t += 3.7) {  // every point of the path (held ends too) is on it
    EXPECT_NEAR(gen.distance_to_path(gen.at(t).pose.head<3>()), 0.0, 1e-12) << "t = " << t;
  }
  EXPECT_NEAR(gen.distance_to_path(o + Vec3(0.0, 0.0, 7.0) + Vec3(0.3, 0.4, 0.0)), 0.5, 1e-12);  // beside the descent
  EXPECT_NEAR(gen.distance_to_path(o + Vec3(6.0, 0.0, l) + Vec3(0.0, 0.0, -2.0)), 2.0, 1e-12);   // above leg 2
  EXPECT_NEAR(gen.distance_to_path(o + Vec3(0.0, 0.0, -3.0)), 3.0, 1e-12);                       // before the start
  EXPECT_NEAR(gen.distance_to_path(o + Vec3(-4.0, l, l) + Vec3(0.0, 3.0, 0.0)), 5.0, 1e-12);     // past the end
  // The square's centre at depth L: 7.5 m from each of the three horizontal legs (the closest),
  // whatever the time; the time-indexed error at t = 0 would be |[7.5 7.5 15]|.
  EXPECT_NEAR(gen.distance_to_path(o + Vec3(7.5, 7.5, l)), 7.5, 1e-12);
  EXPECT_TRUE(std::isnan(gen.distance_to_path(Vec3(std::nan(""), 0.0, 0.0))));
}

TEST(Reference, DistanceToWaypointsHandlesAHeldLeg) {
  ReferenceParams p;
  p.type = ReferenceParams::Type::kWaypoints;
  p.waypoints.resize(4);
  p.waypoints[0].position = Vec3(0.0, 0.0, 0.0);
  p.waypoints[1].position = Vec3(10.0, 0.0, 0.0);
  p.waypoints[2].position = Vec3(10.0, 0.0, 0.0);  // a hold: same position, given a time
  p.waypoints[2].time = 100.0;
  p.waypoints[3].position = Vec3(10.0, 10.0, 5.0);
  ReferenceGenerator gen;
  gen.configure(p);
  EXPECT_NEAR(gen.distance_to_path(Vec3(5.0, -2.0, 0.0)), 2.0, 1e-12);
  EXPECT_NEAR(gen.distance_to_path(Vec3(12.0, 0.0, 0.0)), 2.0, 1e-12);
  // Beside the last leg: its direction is [0 10 5] / sqrt(125); the offset [1 0 0] is normal to it.
  EXPECT_NEAR(gen.distance_to_path(Vec3(11.0, 4.0, 2.0)), 1.0, 1e-12);
}

/// The brute-force reference: the least distance over `samples` points of the helix.
double helix_distance_sampled(const ReferenceGenerator& gen, const Vec3& p, int samples) {
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= samples; ++k) {
    best = std::min(best, (gen.at(gen.duration() * k / samples).pose.head<3>() - p).norm());
  }
  return best;
}

// The helix (R 10 m, 0.02 rad/s, 0.1 m/s down: 31.4 m of descent a turn; and a flat circle):
// points on it are at 0, a point on the axis at R, a point radially outside at the offset; and
// random points agree with a brute-force search over 200 000 samples of the whole path (1e-3 m
// apart), within 1e-4 m.
TEST(Reference, DistanceToTheHelixMatchesABruteForceSearch) {
  ReferenceParams p = test_helix();
  p.duration = 3.0 * 2.0 * kPi / 0.02;  // three turns
  ReferenceGenerator gen;
  gen.configure(p);
  for (double t = 0.0; t <= gen.duration(); t += 11.3) {
    const Vec3 on = gen.at(t).pose.head<3>();
    EXPECT_NEAR(gen.distance_to_path(on), 0.0, 1e-6) << "t = " << t;
    EXPECT_NEAR(gen.distance_to_path(Vec3(-10.0, 0.0, on.z())), 10.0, 1e-9) << "t = " << t;  // on the axis
    const Vec3 radial = (on - Vec3(-10.0, 0.0, on.z())).normalized();
    EXPECT_NEAR(gen.distance_to_path(on + 0.7 * radial), 0.7, 1e-9) << "t = " << t;
  }
  std::uint64_t state = 12345;
  auto uniform = [&state](double lo, double hi) {  // a fixed LCG: the same points on every run
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return lo + (hi - lo) * static_cast<double>(state >> 11) / 9007199254740992.0;
  };
  ReferenceParams flat = p;  // a circle, turning the other way
  flat.descent_rate = 0.0;
  flat.angular_rate = -0.05;
  flat.duration = 0.0;
  for (const ReferenceParams& q : {p, flat}) {
    gen.configure(q);
    for (int i = 0; i < 40; ++i) {
      const Vec3 point(uniform(-30.0, 10.0), uniform(-20.0, 20.0), uniform(-20.0, 110.0));
      EXPECT_NEAR(gen.distance_to_path(point), helix_distance_sampled(gen, point, 200'000), 1e-4) << point.transpose();
    }
  }
}

TEST(Reference, DistanceToPathDoesNotAllocate) {
  ReferenceParams helix;
  helix.type = ReferenceParams::Type::kHelix;
  for (const ReferenceParams& p : {ReferenceParams{}, helix}) {
    ReferenceGenerator gen;
    gen.configure(p);
    test::AllocationScope scope;
    double sum = 0.0;
    for (double x = -20.0; x < 20.0; x += 0.37) sum += gen.distance_to_path(Vec3(x, 0.5 * x, 3.0));
    EXPECT_EQ(scope.count(), 0u);
    EXPECT_TRUE(std::isfinite(sum));
  }
}

std::string data_dir() { return std::string(HOV_SOURCE_DIR) + "/tests/data"; }

ReferenceParams parse_file_ref(const std::string& text) {
  // The referencing "file" sits in tests/data, so relative waypoint paths resolve there.
  return ReferenceParams::from_yaml(ConfigNode::load_string(text, data_dir() + "/scenario.yaml").child("reference"));
}

TEST(Reference, WaypointsSquareFileEqualsPolygon) {
  const ReferenceParams p = parse_file_ref("reference: {type: waypoints, file: waypoints_square.yaml, speed: 0.3}");
  ASSERT_EQ(p.waypoints.size(), 5u);
  ReferenceGenerator wp, poly;
  wp.configure(p);
  EXPECT_NEAR(wp.duration(), 200.0, 1e-9);
  for (double t = -1.0; t <= 210.0; t += 0.25) {
    const ReferencePoint a = wp.at(t), b = poly.at(t);
    EXPECT_LT((a.pose - b.pose).norm(), 1e-9) << "t = " << t;
    EXPECT_LT((a.pose_rate - b.pose_rate).norm(), 1e-9) << "t = " << t;
  }
}

TEST(Reference, WaypointsTimesSpeedsAndInterpolatedHeading) {
  ReferenceParams p;
  p.type = ReferenceParams::Type::kWaypoints;
  p.speed = 0.5;
  p.heading_mode = ReferenceParams::HeadingMode::kInterpolate;
  Waypoint w0, w1, w2, w3;
  w0.position = Vec3(0, 0, 0);
  w0.heading = 3.0;
  w0.time = 10.0;  // start time
  w1.position = Vec3(10, 0, 0);
  w1.heading = -3.0;  // shorter arc goes through pi
  w2.position = Vec3(10, 0, 0);
  w2.heading = 0.0;
  w2.time = 50.0;  // turn on the spot
  w3.position = Vec3(10, 4, 3);
  w3.heading = 0.0;
  w3.speed = 1.0;
  p.waypoints = {w0, w1, w2, w3};
  ReferenceGenerator gen;
  gen.configure(p);
  EXPECT_DOUBLE_EQ(gen.start_time(), 10.0);
  EXPECT_DOUBLE_EQ(gen.duration(), 55.0);  // 10 + 10/0.5 = 30, then 50, then +5/1
  expect_point(gen.at(5.0), Pose(0, 0, 0, 3.0), Vec4::Zero(), 5.0);
  const double turn = 2 * kPi - 6.0;  // from 3.0 to -3.0 through pi
  expect_point(gen.at(25.0), Pose(7.5, 0, 0, wrap_angle(3.0 + 0.75 * turn)), Vec4(0.5, 0, 0, turn / 20.0), 25.0);
  expect_point(gen.at(40.0), Pose(10, 0, 0, -1.5), Vec4(0, 0, 0, 3.0 / 20.0), 40.0);
  expect_point(gen.at(52.5), Pose(10, 2, 1.5, 0), Vec4(0, 0.8, 0.6, 0), 52.5);
  expect_point(gen.at(60.0), Pose(10, 4, 3, 0), Vec4::Zero(), 60.0);
  // Step mode: the heading of a waypoint applies from its arrival on.
  p.heading_mode = ReferenceParams::HeadingMode::kStep;
  gen.configure(p);
  EXPECT_NEAR(gen.at(29.9).pose(3), 3.0, kTol);
  EXPECT_NEAR(gen.at(30.0).pose(3), -3.0, kTol);
  EXPECT_EQ(gen.at(35.0).pose_rate(3), 0.0);
}

TEST(Reference, BadParametersThrowInvalidArgument) {
  ReferenceGenerator gen;
  ReferenceParams p;
  p.speed = 0.0;
  EXPECT_THROW(gen.configure(p), std::invalid_argument);
  p = ReferenceParams{};
  p.type = ReferenceParams::Type::kHelix;
  p.angular_rate = 0.0;
  EXPECT_THROW(gen.configure(p), std::invalid_argument);
  p = ReferenceParams{};
  p.type = ReferenceParams::Type::kWaypoints;
  EXPECT_THROW(gen.configure(p), std::invalid_argument);  // no waypoints
  Waypoint a, b;
  b.position = Vec3(1, 0, 0);
  b.time = -1.0;
  p.waypoints = {a, b};
  EXPECT_THROW(gen.configure(p), std::invalid_argument);  // time going backwards
  // The generator is still usable (the last good configuration is kept or rebuilt).
  gen.configure(ReferenceParams{});
  EXPECT_DOUBLE_EQ(gen.duration(), 200.0);
}

// ---- YAML ----

class ReferenceYaml : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("hov_reference_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path write(const std::string& name, const std::string& text) {
    const auto path = dir_ / name;
    std::ofstream(path) << text;
    return path;
  }
  std::string error_of(const std::string& scenario_text) {
    const auto scenario = write("scenario.yaml", scenario_text);
    try {
      ReferenceParams::from_yaml(ConfigNode::load_file(scenario).child("reference"));
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "<no error>";
  }
  std::filesystem::path dir_;
};

TEST_F(ReferenceYaml, ReadsAllTypes) {
  const auto scen = write("s.yaml",
                          "a: {type: polygon}\n"
                          "b: {type: polygon, speed: 0.3, leg_duration: 50}\n"
                          "c: {type: helix, radius: 10, angular_rate: 0.02, descent_rate: 0.1}\n"
                          "d: {type: helix, radius: 5, angular_rate: -0.1, descent_rate: -0.05, centre: [1, 2, 3],"
                          " start_angle: 1.0, duration: 20}\n");
  const ConfigNode root = ConfigNode::load_file(scen);
  EXPECT_EQ(ReferenceParams::from_yaml(root.child("a")).type, ReferenceParams::Type::kPolygon);
  const ReferenceParams b = ReferenceParams::from_yaml(root.child("b"));
  EXPECT_EQ(b.speed, 0.3);
  EXPECT_EQ(b.leg_duration, 50.0);
  const ReferenceParams c = ReferenceParams::from_yaml(root.child("c"));
  EXPECT_EQ(c.type, ReferenceParams::Type::kHelix);
  EXPECT_EQ(c.radius, 10.0);
  EXPECT_EQ(c.angular_rate, 0.02);
  EXPECT_EQ(c.descent_rate, 0.1);
  const ReferenceParams d = ReferenceParams::from_yaml(root.child("d"));
  EXPECT_EQ(d.centre, Vec3(1, 2, 3));
  EXPECT_EQ(d.start_angle, 1.0);
  EXPECT_EQ(d.duration, 20.0);
}

TEST_F(ReferenceYaml, WaypointFileRelativeToReferencingFile) {
  std::filesystem::create_directories(dir_ / "paths");
  write("paths/line.yaml",
        "waypoints:\n  - {position: [0, 0, 0], heading: 0}\n  - {position: [3, 4, 0], heading: 1, speed: 1}\n"
        "  - {position: [3, 4, 2], heading: 1, time: 10}\n");
  const auto scen =
      write("scenario.yaml", "reference: {type: waypoints, file: paths/line.yaml, heading_mode: interpolate}\n");
  const ReferenceParams p = ReferenceParams::from_yaml(ConfigNode::load_file(scen).child("reference"));
  ASSERT_EQ(p.waypoints.size(), 3u);
  EXPECT_EQ(p.heading_mode, ReferenceParams::HeadingMode::kInterpolate);
  ReferenceGenerator gen;
  gen.configure(p);
  EXPECT_DOUBLE_EQ(gen.duration(), 10.0);
  expect_point(gen.at(2.5), Pose(1.5, 2.0, 0.0, 0.5), Vec4(0.6, 0.8, 0.0, 0.2), 2.5);
}

TEST_F(ReferenceYaml, ErrorsNameFileAndKey) {
  std::string e = error_of("reference: {type: spiral}\n");
  EXPECT_NE(e.find("scenario.yaml: reference.type"), std::string::npos) << e;

  e = error_of("reference: {speed: 0.3}\n");
  EXPECT_NE(e.find("reference.type"), std::string::npos) << e;

  e = error_of("reference: {type: polygon, speed: -0.3}\n");
  EXPECT_NE(e.find("scenario.yaml: reference.speed"), std::string::npos) << e;

  e = error_of("reference: {type: polygon, radius: 3}\n");  // key of another type
  EXPECT_NE(e.find("reference.radius"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key"), std::string::npos) << e;

  e = error_of("reference: {type: helix, angular_rate: 0}\n");
  EXPECT_NE(e.find("reference.angular_rate"), std::string::npos) << e;

  e = error_of("reference: {type: waypoints, file: missing.yaml}\n");
  EXPECT_NE(e.find("scenario.yaml: reference.file"), std::string::npos) << e;
  EXPECT_NE(e.find("missing.yaml"), std::string::npos) << e;

  write("wp.yaml", "waypoints:\n  - {position: [0, 0, 0], heading: 0}\n  - {position: [1, 0], heading: 0}\n");
  e = error_of("reference: {type: waypoints, file: wp.yaml}\n");
  EXPECT_NE(e.find("wp.yaml: waypoints[1].position"), std::string::npos) << e;

  write("wp.yaml",
        "waypoints:\n  - {position: [0, 0, 0], heading: 0}\n  - {position: [1, 0, 0], heading: 0, time: 5}\n"
        "  - {position: [2, 0, 0], heading: 0, time: 4}\n");
  e = error_of("reference: {type: waypoints, file: wp.yaml}\n");
  EXPECT_NE(e.find("wp.yaml: waypoints[2].time"), std::string::npos) << e;

  write("wp.yaml",
        "waypoints:\n  - {position: [0, 0, 0], heading: 0}\n  - {position: [1, 0, 0], heading: 0, sped: 1}\n");
  e = error_of("reference: {type: waypoints, file: wp.yaml}\n");
  EXPECT_NE(e.find("wp.yaml: waypoints[1].sped"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key"), std::string::npos) << e;

  write("wp.yaml", "waypoints:\n  - {position: [0, 0, 0], heading: 0}\n  - {position: [0, 0, 0], heading: 1}\n");
  e = error_of("reference: {type: waypoints, file: wp.yaml}\n");
  EXPECT_NE(e.find("wp.yaml: waypoints[1].position"), std::string::npos) << e;

  write("wp.yaml", "waypoints:\n  - {position: [0, 0, 0], heading: 0}\n  - {position: [1, 0, 0]}\n");
  e = error_of("reference: {type: waypoints, file: wp.yaml}\n");
  EXPECT_NE(e.find("wp.yaml: waypoints[1].heading"), std::string::npos) << e;

  write("wp.yaml", "waypoints:\n  - {position: [0, 0, 0], heading: 0}\n");
  e = error_of("reference: {type: waypoints, file: wp.yaml}\n");
  EXPECT_NE(e.find("wp.yaml: waypoints"), std::string::npos) << e;

  write("wp.yaml", "waypoint:\n  - {position: [0, 0, 0], heading: 0}\n");
  e = error_of("reference: {type: waypoints, file: wp.yaml}\n");
  EXPECT_NE(e.find("wp.yaml: waypoints"), std::string::npos) << e;

  write("wp.yaml", "waypoints: [\n");
  e = error_of("reference: {type: waypoints, file: wp.yaml}\n");
  EXPECT_NE(e.find("reference.file"), std::string::npos) << e;
  EXPECT_NE(e.find("YAML syntax error"), std::string::npos) << e;
}

}  // namespace
}  // namespace hov::ref
