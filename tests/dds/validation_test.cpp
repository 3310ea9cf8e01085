// Input validation at the nodes' boundary (common/middleware/validation.hpp): each check names
// what is wrong, and the sequence guard rejects the past and absurd jumps. No DDS traffic.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "middleware/validation.hpp"

namespace {

using namespace hov;
const double kNan = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

mw::NodeLimits limits() {
  mw::NodeLimits l;
  l.num_thrusters = 6;
  return l;
}

msg::VehicleState good_state() {
  msg::VehicleState s;
  s.header().source_sequence(10);
  s.header().source_time(1.0);
  s.pose({1, 2, 3, 0.5});
  s.thrust_applied(std::vector<double>(6, 0.25));
  return s;
}

TEST(Validation, StateChecks) {
  EXPECT_EQ(mw::check_sample(good_state(), limits()), nullptr);
  auto s = good_state();
  s.pose()[0] = kNan;
  EXPECT_STREQ(mw::check_sample(s, limits()), "pose not finite or out of range");
  s = good_state();
  s.pose()[2] = 1e30;
  EXPECT_STREQ(mw::check_sample(s, limits()), "pose not finite or out of range");
  s = good_state();
  s.speed_through_water()[3] = kInf;
  EXPECT_STREQ(mw::check_sample(s, limits()), "speed through the water not finite or out of range");
  // What the thrusters were told (the fault detector's regressor): a command's thrust or zero.
  s = good_state();
  s.thrust_applied().resize(3);
  EXPECT_STREQ(mw::check_sample(s, limits()), "wrong number of thrusters in thrust_applied");
  s = good_state();
  s.thrust_applied()[5] = 1e6;
  EXPECT_STREQ(mw::check_sample(s, limits()), "thrust_applied not finite or outside [-1, 1]");
  s.thrust_applied()[5] = kNan;
  EXPECT_STREQ(mw::check_sample(s, limits()), "thrust_applied not finite or outside [-1, 1]");
  s = good_state();
  s.header().source_time(-1.0);
  EXPECT_STREQ(mw::check_sample(s, limits()), "source time not finite or out of range");
  s = good_state();
  s.header().source_sequence(std::uint64_t{1} << 60);
  EXPECT_STREQ(mw::check_sample(s, limits()), "sequence number out of range");
}

TEST(Validation, ThrusterCommandAndHealthChecks) {
  msg::ThrusterCommand c;
  c.thrust(std::vector<double>(6, 0.5));
  EXPECT_EQ(mw::check_sample(c, limits()), nullptr);
  c.thrust()[2] = 1.0000001;
  EXPECT_STREQ(mw::check_sample(c, limits()), "thrust not finite or outside [-1, 1]");
  c.thrust()[2] = kNan;
  EXPECT_STREQ(mw::check_sample(c, limits()), "thrust not finite or outside [-1, 1]");
  c.thrust(std::vector<double>(3, 0.0));
  EXPECT_STREQ(mw::check_sample(c, limits()), "wrong number of thrusters");

  msg::ThrusterHealth h;
  h.thruster(5);
  h.efficiency(0.6);
  EXPECT_EQ(mw::check_sample(h, limits()), nullptr);
  h.thruster(6);
  EXPECT_STREQ(mw::check_sample(h, limits()), "unknown thruster");
  h.thruster(0);
  h.efficiency(1.5);
  EXPECT_STREQ(mw::check_sample(h, limits()), "efficiency outside [0, 1]");
  h.efficiency(1.0);
  h.stuck(true);
  h.stuck_value(-2.0);
  EXPECT_STREQ(mw::check_sample(h, limits()), "stuck value outside [-1, 1]");
  h.stuck(false);
  h.source(static_cast<msg::HealthSource>(7));  // CDR carries any 32-bit value
  EXPECT_STREQ(mw::check_sample(h, limits()), "unknown source");
  h.source(msg::HEALTH_DETECTOR);
  EXPECT_EQ(mw::check_sample(h, limits()), nullptr);
}

// Issue 20: the speed command carries its derivative v_c'; garbage there never reaches the
// dynamics controller (a NaN acceleration would make a NaN wrench).
TEST(Validation, SpeedCommandAndItsDerivativeChecks) {
  msg::SpeedCommand c;
  c.speed({0.3, 0.0, 0.1, 0.0});
  c.acceleration({0.1, -0.05, 0.0, 0.01});
  EXPECT_EQ(mw::check_sample(c, limits()), nullptr);
  c.acceleration()[2] = kNan;
  EXPECT_STREQ(mw::check_sample(c, limits()), "speed command's derivative not finite or out of range");
  c.acceleration()[2] = 1e4;  // beyond max_acceleration (1e3 m/s^2 by default)
  EXPECT_STREQ(mw::check_sample(c, limits()), "speed command's derivative not finite or out of range");
  c.acceleration()[2] = -kInf;
  EXPECT_STREQ(mw::check_sample(c, limits()), "speed command's derivative not finite or out of range");
  c.acceleration()[2] = 0.0;
  c.speed()[0] = kNan;
  EXPECT_STREQ(mw::check_sample(c, limits()), "speed command not finite or out of range");
}

TEST(Validation, WrenchReferenceAndStatusChecks) {
  msg::Wrench w;
  w.tau({1e3, 0, 0, 0});
  EXPECT_EQ(mw::check_sample(w, limits()), nullptr);
  w.tau()[3] = 1e8;
  EXPECT_STREQ(mw::check_sample(w, limits()), "wrench not finite or out of range");

  msg::Reference r;
  r.step_period(0.1);
  EXPECT_STREQ(mw::check_sample(r, limits()), "no reference points");
  r.points().resize(3);
  EXPECT_EQ(mw::check_sample(r, limits()), nullptr);
  r.points()[1].pose_rate()[0] = kInf;
  EXPECT_STREQ(mw::check_sample(r, limits()), "reference rate not finite or out of range");

  msg::AllocationStatus a;
  a.handled_efficiency(std::vector<double>(6, 1.0));
  a.reported_efficiency(std::vector<double>(6, 1.0));
  a.diagnosed_efficiency(std::vector<double>(6, 0.6));
  EXPECT_EQ(mw::check_sample(a, limits()), nullptr);
  a.handled_efficiency(std::vector<double>(2, 1.0));
  EXPECT_STREQ(mw::check_sample(a, limits()), "wrong number of thrusters");
  a.handled_efficiency(std::vector<double>(6, 1.0));
  a.diagnosed_efficiency()[1] = 1.5;
  EXPECT_STREQ(mw::check_sample(a, limits()), "handled, reported or diagnosed efficiency outside [0, 1]");
  a.diagnosed_efficiency()[1] = kNan;
  EXPECT_STREQ(mw::check_sample(a, limits()), "handled, reported or diagnosed efficiency outside [0, 1]");
  a.diagnosed_efficiency(std::vector<double>(6, 1.0));
  a.reported_efficiency().clear();
  EXPECT_STREQ(mw::check_sample(a, limits()), "wrong number of thrusters");

  // The fault detector's diagnosis.
  msg::FaultDiagnosis d;
  d.estimated_efficiency(std::vector<double>(6, 0.9));
  d.standard_error(std::vector<double>(6, 0.05));
  d.verdict(std::vector<msg::ThrusterVerdict>(6, msg::VERDICT_HEALTHY));
  d.diagnosed_efficiency(std::vector<double>(6, 1.0));
  EXPECT_EQ(mw::check_sample(d, limits()), nullptr);
  auto bad = d;
  bad.verdict().pop_back();
  EXPECT_STREQ(mw::check_sample(bad, limits()), "wrong number of thrusters");
  bad = d;
  bad.estimated_efficiency()[0] = -0.1;
  EXPECT_STREQ(mw::check_sample(bad, limits()), "estimated or diagnosed efficiency outside [0, 1]");
  bad = d;
  bad.diagnosed_efficiency()[0] = kInf;
  EXPECT_STREQ(mw::check_sample(bad, limits()), "estimated or diagnosed efficiency outside [0, 1]");
  bad = d;
  bad.standard_error()[2] = kNan;
  EXPECT_STREQ(mw::check_sample(bad, limits()), "standard error not finite or negative");
  bad = d;
  bad.verdict()[3] = static_cast<msg::ThrusterVerdict>(7);
  EXPECT_STREQ(mw::check_sample(bad, limits()), "unknown verdict");
  bad = d;
  bad.bias()[1] = 1e30;
  EXPECT_STREQ(mw::check_sample(bad, limits()), "bias not finite or out of range");
}


}  // namespace
