// Ocean current models: none / constant values, the long-run speed shares of the time-varying
// process (paper 2.6, NOTES item 9), determinism per seed, no allocation in step(), strict YAML.
#include "environment/ocean_current.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "alloc_counter.hpp"
#include "core/config.hpp"

namespace hov::env {
namespace {

OceanCurrentParams time_varying() {
  OceanCurrentParams p;
  p.model = OceanCurrentParams::Model::kTimeVarying;
  return p;
}

TEST(OceanCurrent, NoneIsZero) {
  OceanCurrent current;
  current.configure(OceanCurrentParams{}, 7);
  EXPECT_EQ(current.velocity(), Vec3::Zero());
  for (int k = 0; k < 100; ++k) EXPECT_EQ(current.step(0.1), Vec3::Zero());
  EXPECT_EQ(current.speed(), 0.0);
}

TEST(OceanCurrent, ConstantReturnsVelocity) {
  OceanCurrentParams p;
  p.model = OceanCurrentParams::Model::kConstant;
  p.velocity = Vec3(0.2, 0.2, 0.2);
  OceanCurrent current;
  current.configure(p, 7);
  EXPECT_EQ(current.velocity(), p.velocity);
  for (int k = 0; k < 100; ++k) EXPECT_EQ(current.step(0.1), p.velocity);
  EXPECT_DOUBLE_EQ(current.speed(), std::sqrt(3 * 0.04));
}

TEST(OceanCurrent, QuantileAndCdf) {
  OceanCurrent current;
  current.configure(time_varying(), 1);
  EXPECT_NEAR(OceanCurrent::normal_cdf(0.0), 0.5, 1e-15);
  EXPECT_NEAR(OceanCurrent::normal_cdf(1.0), 0.8413447460685429, 1e-14);
  EXPECT_NEAR(OceanCurrent::normal_cdf(-3.0), 0.0013498980316301, 1e-15);
  EXPECT_DOUBLE_EQ(current.speed_quantile(0.0), 0.0);
  EXPECT_NEAR(current.speed_quantile(0.30), 0.1, 1e-12);
  EXPECT_NEAR(current.speed_quantile(0.60), 0.2, 1e-12);
  EXPECT_NEAR(current.speed_quantile(0.95), 0.5, 1e-12);
  EXPECT_NEAR(current.speed_quantile(0.975), 0.65, 1e-12);
  EXPECT_DOUBLE_EQ(current.speed_quantile(1.0), 0.8);
}

// Long run: shares of time below 0.2, in [0.2, 0.5), at 0.5 and above; 2e6 steps of 1 s with the
// default 120 s speed time constant (about 8000 correlation times: the standard error of the
// 60 % share is about 0.5 percentage points, so the 3-point tolerance is about 5 sigma).
TEST(OceanCurrent, TimeVaryingLongRunShares) {
  OceanCurrent current;
  current.configure(time_varying(), 20240601);
  const int steps = 2'000'000;
  long low = 0, mid = 0, high = 0;
  double max_speed = 0.0, sum_w = 0.0, sum_cos = 0.0, sum_sin = 0.0;
  for (int k = 0; k < steps; ++k) {
    const Vec3& c = current.step(1.0);
    const double s = current.speed();
    ASSERT_NEAR(s, c.norm(), 1e-12);
    if (s < 0.2) {
      ++low;
    } else if (s < 0.5) {
      ++mid;
    } else {
      ++high;
    }
    max_speed = std::max(max_speed, s);
    sum_w += c.z() / std::max(std::hypot(c.x(), c.y()), 1e-12);
    const double beta = std::atan2(c.y(), c.x());
    sum_cos += std::cos(beta);
    sum_sin += std::sin(beta);
  }
  const double p_low = 100.0 * low / steps, p_mid = 100.0 * mid / steps, p_high = 100.0 * high / steps;
  std::printf("[ shares   ] below 0.2: %.2f %%, [0.2, 0.5): %.2f %%, >= 0.5: %.2f %% (targets 60/35/5), max %.3f m/s\n",
              p_low, p_mid, p_high, max_speed);
  ::testing::Test::RecordProperty("share_below_0_2_pct", std::to_string(p_low));
  ::testing::Test::RecordProperty("share_0_2_to_0_5_pct", std::to_string(p_mid));
  ::testing::Test::RecordProperty("share_above_0_5_pct", std::to_string(p_high));
  EXPECT_NEAR(p_low, 60.0, 3.0);
  EXPECT_NEAR(p_mid, 35.0, 3.0);
  EXPECT_NEAR(p_high, 5.0, 3.0);
  EXPECT_LE(max_speed, 0.8 + 1e-12);
  // Mean vertical ratio about 0 (default), mean direction about 0 (default).
  EXPECT_NEAR(sum_w / steps, 0.0, 0.02);
  EXPECT_NEAR(std::atan2(sum_sin, sum_cos), 0.0, 0.05);
}

// The shares also hold with other bins and with a small step (the OU discretisation is exact).
TEST(OceanCurrent, CustomBinsAndSmallStep) {
  OceanCurrentParams p = time_varying();
  p.speed_time_constant = 10.0;
  p.speed_edges = {0.1, 0.3, 1.0};
  p.speed_shares = {0.25, 0.75};
  p.mean_direction = 2.0;
  OceanCurrent current;
  current.configure(p, 3);
  const int steps = 2'000'000;
  long below = 0;
  double min_speed = 1e9;
  for (int k = 0; k < steps; ++k) {
    current.step(0.1);  // 20000 time constants
    if (current.speed() < 0.3) ++below;
    min_speed = std::min(min_speed, current.speed());
  }
  const double share = 100.0 * below / steps;
  std::printf("[ shares   ] custom bins: below 0.3: %.2f %% (target 25)\n", share);
  EXPECT_NEAR(share, 25.0, 3.0);
  EXPECT_GE(min_speed, 0.1 - 1e-12);
}

TEST(OceanCurrent, SecondOrderLongRunShares) {
  OceanCurrentParams p = time_varying();
  p.order = 2;
  OceanCurrent current;
  current.configure(p, 77);
  const int steps = 2'000'000;
  long low = 0, mid = 0, high = 0;
  for (int k = 0; k < steps; ++k) {
    current.step(1.0);
    const double s = current.speed();
    if (s < 0.2) {
      ++low;
    } else if (s < 0.5) {
      ++mid;
    } else {
      ++high;
    }
  }
  const double p_low = 100.0 * low / steps, p_mid = 100.0 * mid / steps, p_high = 100.0 * high / steps;
  std::printf("[ shares   ] order 2: below 0.2: %.2f %%, [0.2, 0.5): %.2f %%, >= 0.5: %.2f %%\n", p_low, p_mid, p_high);
  ::testing::Test::RecordProperty("order2_share_below_0_2_pct", std::to_string(p_low));
  ::testing::Test::RecordProperty("order2_share_0_2_to_0_5_pct", std::to_string(p_mid));
  ::testing::Test::RecordProperty("order2_share_above_0_5_pct", std::to_string(p_high));
  EXPECT_NEAR(p_low, 60.0, 3.0);
  EXPECT_NEAR(p_mid, 35.0, 3.0);
  EXPECT_NEAR(p_high, 5.0, 3.0);
}

// The direction latent is recoverable exactly, x_d = (beta - beta_mean) / sigma_beta (no wrap for
// a small sigma): its variance and autocorrelation check the exact discretisation of both
// orders, in the closed-form branch (h = dt/tau = 0.05) and the series branch (h = 0.005).
TEST(OceanCurrent, LatentProcessIsExactlyDiscretised) {
  struct Case {
    int order;
    double dt;
  };
  for (const Case c : {Case{1, 1.0}, Case{2, 1.0}, Case{2, 0.1}}) {
    OceanCurrentParams p = time_varying();
    p.order = c.order;
    p.mean_direction = 0.3;
    p.direction_std = 0.1;
    p.direction_time_constant = 20.0;
    p.speed_edges = {0.1, 0.5};  // speed never 0: the direction is always defined
    p.speed_shares = {1.0};
    OceanCurrent current;
    current.configure(p, 1234);
    const int lag = static_cast<int>(std::lround(20.0 / c.dt));  // one time constant
    const int steps = static_cast<int>(std::lround(1.0e6 * (c.dt < 1.0 ? 0.5 : 1.0)));
    std::vector<double> x(static_cast<std::size_t>(steps));
    for (int k = 0; k < steps; ++k) {
      const Vec3& v = current.step(c.dt);
      x[static_cast<std::size_t>(k)] = (std::atan2(v.y(), v.x()) - 0.3) / 0.1;
    }
    double mean = 0.0, var = 0.0, c1 = 0.0, ctau = 0.0;
    for (double xi : x) mean += xi;
    mean /= steps;
    for (int k = 0; k < steps; ++k) {
      const double a = x[static_cast<std::size_t>(k)] - mean;
      var += a * a;
      if (k + 1 < steps) c1 += a * (x[static_cast<std::size_t>(k + 1)] - mean);
      if (k + lag < steps) ctau += a * (x[static_cast<std::size_t>(k + lag)] - mean);
    }
    c1 /= var;
    ctau /= var;
    var /= steps;
    const double h = c.dt / 20.0;
    const double expect_1 = c.order == 1 ? std::exp(-h) : (1.0 + h) * std::exp(-h);
    const double expect_tau = c.order == 1 ? std::exp(-1.0) : 2.0 * std::exp(-1.0);
    std::printf("[ latent   ] order %d dt %.1f: var %.4f, corr(dt) %.5f (exact %.5f), corr(tau) %.4f (exact %.4f)\n",
                c.order, c.dt, var, c1, expect_1, ctau, expect_tau);
    EXPECT_NEAR(var, 1.0, 0.05) << "order " << c.order << " dt " << c.dt;
    EXPECT_NEAR(c1, expect_1, 0.002) << "order " << c.order << " dt " << c.dt;
    EXPECT_NEAR(ctau, expect_tau, 0.03) << "order " << c.order << " dt " << c.dt;
  }
}

TEST(OceanCurrent, StartsInStationaryDistribution) {
  // The first value over many seeds already has the long-run distribution.
  long low = 0;
  const int seeds = 20000;
  for (int seed = 1; seed <= seeds; ++seed) {
    OceanCurrent current;
    current.configure(time_varying(), static_cast<std::uint64_t>(seed));
    if (current.speed() < 0.2) ++low;
  }
  EXPECT_NEAR(100.0 * low / seeds, 60.0, 2.0);
}

TEST(OceanCurrent, SameSeedSameSequenceOtherSeedDiffers) {
  for (int order : {1, 2}) {
    OceanCurrentParams p = time_varying();
    p.order = order;
    OceanCurrent a, b, c;
    a.configure(p, 42);
    b.configure(p, 42);
    c.configure(p, 43);
    std::vector<Vec3> first;
    bool differs = false;
    for (int k = 0; k < 5000; ++k) {
      const Vec3 va = a.step(0.1);
      const Vec3 vb = b.step(0.1);
      const Vec3 vc = c.step(0.1);
      ASSERT_EQ(va, vb) << "step " << k;  // bit-identical
      differs = differs || va != vc;
      first.push_back(va);
    }
    EXPECT_TRUE(differs);
    // reset() replays the sequence.
    a.reset();
    for (int k = 0; k < 5000; ++k) ASSERT_EQ(a.step(0.1), first[static_cast<std::size_t>(k)]);
  }
}

TEST(OceanCurrent, NonPositiveOrNonFiniteDtHolds) {
  OceanCurrent current;
  current.configure(time_varying(), 5);
  const Vec3 v0 = current.velocity();
  EXPECT_EQ(current.step(0.0), v0);
  EXPECT_EQ(current.step(-1.0), v0);
  EXPECT_EQ(current.step(std::nan("")), v0);
  EXPECT_EQ(current.step(std::numeric_limits<double>::infinity()), v0);
}

TEST(OceanCurrent, StepDoesNotAllocate) {
  for (int order : {1, 2}) {
    OceanCurrentParams p = time_varying();
    p.order = order;
    OceanCurrent current;
    current.configure(p, 9);
    test::AllocationScope scope;
    double sum = 0.0;
    for (int k = 0; k < 10000; ++k)
      sum += current.step(k % 2 ? 0.1 : 3.0).x() + current.speed() + current.velocity().y();
    current.reset();
    EXPECT_EQ(scope.count(), 0u);
    EXPECT_TRUE(std::isfinite(sum));
  }
}

TEST(OceanCurrent, BadParametersThrowInvalidArgument) {
  OceanCurrent current;
  OceanCurrentParams p = time_varying();
  p.speed_time_constant = -1.0;
  EXPECT_THROW(current.configure(p, 1), std::invalid_argument);
  p = time_varying();
  p.speed_shares = {0.5, 0.3, 0.1};
  EXPECT_THROW(current.configure(p, 1), std::invalid_argument);
  p = time_varying();
  p.speed_edges = {0.0, 0.5, 0.2, 0.8};
  EXPECT_THROW(current.configure(p, 1), std::invalid_argument);
  p = OceanCurrentParams{};
  p.model = OceanCurrentParams::Model::kConstant;
  p.velocity = Vec3(0.0, std::nan(""), 0.0);
  EXPECT_THROW(current.configure(p, 1), std::invalid_argument);
}

// ---- YAML ----

OceanCurrentParams parse(const std::string& text) {
  const ConfigNode root = ConfigNode::load_string(text, "scenario.yaml");
  const ConfigNode node = root.child("current");
  return OceanCurrentParams::from_yaml(node);
}

std::string error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "<no error>";
}

TEST(OceanCurrentYaml, ReadsModels) {
  EXPECT_EQ(parse("current: {model: none}").model, OceanCurrentParams::Model::kNone);
  const OceanCurrentParams c = parse("current: {model: constant, velocity: [0.2, 0.2, 0.2]}");
  EXPECT_EQ(c.model, OceanCurrentParams::Model::kConstant);
  EXPECT_EQ(c.velocity, Vec3(0.2, 0.2, 0.2));
  const OceanCurrentParams t = parse(
      "current:\n  model: time_varying\n  speed_time_constant: 60\n  mean_direction: 0.5\n  direction_std: 0.1\n"
      "  direction_time_constant: 100\n  vertical_ratio_mean: 0.1\n  vertical_ratio_std: 0.05\n"
      "  vertical_time_constant: 50\n  order: 2\n  speed_edges: [0, 0.2, 0.5, 1.0]\n  speed_shares: [0.6, 0.35, "
      "0.05]\n");
  EXPECT_EQ(t.model, OceanCurrentParams::Model::kTimeVarying);
  EXPECT_EQ(t.speed_time_constant, 60.0);
  EXPECT_EQ(t.mean_direction, 0.5);
  EXPECT_EQ(t.direction_std, 0.1);
  EXPECT_EQ(t.direction_time_constant, 100.0);
  EXPECT_EQ(t.vertical_ratio_mean, 0.1);
  EXPECT_EQ(t.vertical_ratio_std, 0.05);
  EXPECT_EQ(t.vertical_time_constant, 50.0);
  EXPECT_EQ(t.order, 2);
  EXPECT_EQ(t.speed_edges.back(), 1.0);
  const OceanCurrentParams d = parse("current: {model: time_varying}");
  EXPECT_EQ(d.speed_time_constant, 120.0);
  EXPECT_EQ(d.speed_shares.size(), 3u);
}

TEST(OceanCurrentYaml, ErrorsNameFileAndKey) {
  std::string e = error_of("current: {model: tidal}");
  EXPECT_NE(e.find("scenario.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("current.model"), std::string::npos) << e;
  EXPECT_NE(e.find("tidal"), std::string::npos) << e;

  e = error_of("current: {model: constant, velocity: [0.2, 0.2, 0.2], speeed: 1}");
  EXPECT_NE(e.find("current.speeed"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key"), std::string::npos) << e;

  // A key of another model is not silently ignored.
  e = error_of("current: {model: constant, velocity: [0.2, 0.2, 0.2], speed_time_constant: 10}");
  EXPECT_NE(e.find("current.speed_time_constant"), std::string::npos) << e;

  e = error_of("current: {model: time_varying, speed_time_constant: -5}");
  EXPECT_NE(e.find("scenario.yaml: current.speed_time_constant"), std::string::npos) << e;

  e = error_of("current: {model: time_varying, direction_time_constant: 0}");
  EXPECT_NE(e.find("current.direction_time_constant"), std::string::npos) << e;

  e = error_of("current: {model: time_varying, order: 3}");
  EXPECT_NE(e.find("current.order"), std::string::npos) << e;

  e = error_of("current: {model: constant}");
  EXPECT_NE(e.find("current.velocity"), std::string::npos) << e;

  e = error_of("current: {model: constant, velocity: [0.2, 0.2]}");
  EXPECT_NE(e.find("current.velocity"), std::string::npos) << e;

  e = error_of("current: {model: time_varying, speed_shares: [0.5, 0.3, 0.1]}");
  EXPECT_NE(e.find("current.speed_shares"), std::string::npos) << e;

  e = error_of("current: {model: time_varying, speed_edges: [0, 0.5, 0.2, 0.8]}");
  EXPECT_NE(e.find("current.speed_edges"), std::string::npos) << e;
}

}  // namespace
}  // namespace hov::env
