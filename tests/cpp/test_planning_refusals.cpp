// Every refusal of plan() names the PlannerLimits field that caused it, the segment and
// the value (issue 11). The expected values are computed here from the inputs (closed
// forms of the hover thrust vector q = -g - s_v, eq. 17), not taken from the planner.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "planning_test_support.hpp"
#include "urbanflight/planning/planner.hpp"

using namespace urbanflight;
using namespace urbanflight;

namespace {

Status plan_two(const PlannerLimits& l, const DisturbanceEstimate& d, double length_m = 40.0) {
  const std::vector<Vec3> w = {Vec3(0, 0, 20), Vec3(length_m, 0, 20)};
  auto tr = std::make_unique<Trajectory>();
  return test_support::plan_route(w, l, tr.get(), d);
}

std::string fmt4(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", x);
  return b;
}

// The message starts with the field and contains every fragment.
void expect_refusal(const Status& s, const char* field, const std::vector<std::string>& parts) {
  ASSERT_EQ(s.code(), StatusCode::kInfeasible) << s.message();
  const std::string m = s.message();
  EXPECT_EQ(m.rfind(std::string(field) + ": ", 0), 0u) << m;
  for (const auto& p : parts) EXPECT_NE(m.find(p), std::string::npos) << "'" << p << "' not in: " << m;
}

constexpr double kMargin = 0.02;  // PlannerOptions::limit_margin default

}  // namespace

TEST(PlannerRefusal, HoverBeyondMaxThrustNamesTheThrust) {
  PlannerLimits l = test_support::s1000_limits();
  DisturbanceEstimate d;
  d.drag_accel_mps2 = Vec3(0, 0, -(l.max_thrust_mps2 - kGravity) - 2.0);  // pushes down
  const double need = kGravity - d.drag_accel_mps2.z();                   // |q|
  expect_refusal(plan_two(l, d), "max_thrust_mps2",
                 {"hover", "needs " + fmt4(need) + " m/s^2 > " + fmt4(l.max_thrust_mps2 * (1 - kMargin))});
}

TEST(PlannerRefusal, HoverBelowMinThrustNamesTheThrustFloor) {
  PlannerLimits l = test_support::s1000_limits();
  l.min_thrust_mps2 = 9.0;
  DisturbanceEstimate d;
  d.drag_accel_mps2 = Vec3(0, 0, 2.0);  // lifts: q_z = g - 2
  expect_refusal(plan_two(l, d), "min_thrust_mps2",
                 {"hover", "needs " + fmt4(kGravity - 2.0) + " m/s^2 < " + fmt4(9.0 * (1 + kMargin))});
}

TEST(PlannerRefusal, HoverBeyondTiltNamesTheTilt) {
  PlannerLimits l = test_support::s1000_limits();
  l.max_tilt_rad = 0.4;
  DisturbanceEstimate d;
  d.drag_accel_mps2 = Vec3(6.0, 0, 0);
  expect_refusal(
      plan_two(l, d), "max_tilt_rad",
      {"hover", "needs " + fmt4(std::atan2(6.0, kGravity)) + " rad > " + fmt4(0.4 * (1 - kMargin))});
}

TEST(PlannerRefusal, NoAccelerationAuthorityNamesMaxAccel) {
  PlannerLimits l = test_support::s1000_limits();
  l.max_accel_mps2 = 1e-3;  // the smallest valid cap; a_lim = 0.95 of the thrust bound or the cap
  expect_refusal(plan_two(l, DisturbanceEstimate{}), "max_accel_mps2",
                 {"leg waypoints[0] -> waypoints[1]", "acceleration authority"});
}

TEST(PlannerRefusal, NoJerkAuthorityNamesMaxJerk) {
  PlannerLimits l = test_support::s1000_limits();
  l.max_jerk_mps3 = 1e-3;
  expect_refusal(plan_two(l, DisturbanceEstimate{}), "max_jerk_mps3",
                 {"leg waypoints[0] -> waypoints[1]", "jerk authority"});
}

TEST(PlannerRefusal, DragRateBeyondTheRateBudgetNamesTheBodyRate) {
  // j <= 0.8 (rate - |omega_c|) |f| - |d/dt s_v| (eq. 9, 11): a drag changing at 40 m/s^3
  // leaves no jerk within the 3 rad/s body rate (0.8 x 2.94 x ~10 = 24 < 40).
  PlannerLimits l = test_support::s1000_limits();
  DisturbanceEstimate d;
  d.drag_accel_rate_mps3 = Vec3(0, 40.0, 0);
  expect_refusal(plan_two(l, d), "max_body_rate_radps",
                 {"leg waypoints[0] -> waypoints[1]", "jerk authority"});
}

TEST(PlannerRefusal, ThrustRunningOutAlongALegNamesTheThrust) {
  // A downward drag growing at 0.1 m/s^3 needs more than the thrust cap after
  // (f_max (1 - margin) - g) / 0.1 = 108 s: a 4 km leg cannot be flown in that time.
  PlannerLimits l = test_support::s1000_limits();
  DisturbanceEstimate d;
  d.drag_accel_rate_mps3 = Vec3(0, 0, -0.1);
  expect_refusal(plan_two(l, d, 4000.0), "max_thrust_mps2",
                 {"leg waypoints[0] -> waypoints[1] (straight)", "acceleration authority"});
}

// A refused start primitive (a fast start accelerating along its velocity in a strong
// vorticity, tests/fuzz/corpus/planner/42072bd0...) is explained by its most used limit:
// "<field>: the start primitive ... needs V unit > B (<field> = L, limit_margin m)" with
// B = L (1 - m) for the named field (B = L for the kinematic caps) and V > B.
TEST(PlannerRefusal, RefusedStartPrimitiveNamesItsMostUsedLimit) {
  PlannerLimits l = test_support::s1000_limits();
  l.max_speed_mps = 15.0;
  l.max_jerk_mps3 = std::numeric_limits<double>::infinity();
  DisturbanceEstimate d;
  d.air_angular_velocity_radps = Vec3(-1.5, -1.5, -1.5);
  const Vec3 w[2] = {Vec3(-200, -200, -200), Vec3(-200, -200, -200.001)};
  StartState s = StartState::at_rest(Vec3(-202.04, -203, -203), 0.22);
  s.velocity_mps = Vec3(-8, -8, -8);
  s.acceleration_mps2 = Vec3(-3, -3, -3);
  auto tr = std::make_unique<Trajectory>();
  Planner p(l);
  const Status st = p.plan(w, 2, s, d, nullptr, tr.get());
  ASSERT_EQ(st.code(), StatusCode::kInfeasible) << st.message();
  const std::string m = st.message();
  ASSERT_NE(m.find(": the start primitive"), std::string::npos) << m;
  const std::string field = m.substr(0, m.find(':'));
  const double limit = field == "max_body_rate_radps"     ? l.max_body_rate_radps
                       : field == "max_roll_accel_radps2" ? l.max_roll_accel_radps2
                       : field == "max_yaw_rate_radps"    ? l.max_yaw_rate_radps
                       : field == "max_yaw_accel_radps2"  ? l.max_yaw_accel_radps2
                       : field == "max_tilt_rad"          ? l.max_tilt_rad
                       : field == "max_thrust_mps2"       ? l.max_thrust_mps2
                       : field == "max_accel_mps2"        ? l.max_accel_mps2
                       : field == "max_speed_mps"         ? l.max_speed_mps
                                                          : -1.0;
  // The kinematic caps are held exactly (no margin), the flatness limits less the margin.
  const bool kinematic = field == "max_speed_mps" || field == "max_accel_mps2";
  ASSERT_GT(limit, 0.0) << "unexpected field in: " << m;
  double value = 0.0, bound = 0.0;
  ASSERT_EQ(std::sscanf(m.c_str() + m.find("needs "), "needs %lf %*s > %lf", &value, &bound), 2) << m;
  EXPECT_NEAR(bound, kinematic ? limit : limit * (1 - kMargin), 1e-3 * limit) << m;
  EXPECT_GT(value, bound) << m;
  EXPECT_NE(m.find("(" + field + " = " + fmt4(limit)), std::string::npos) << m;
}
