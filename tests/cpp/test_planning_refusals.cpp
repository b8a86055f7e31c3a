// Every refusal of plan() names the PlannerLimits field that caused it, the segment and
// the value (issue 11). The expected values are computed here from the inputs (closed
// forms of the hover thrust vector q = -g - s_v, eq. 17), not taken from the planner.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "../../src/planning/planner_internal.hpp"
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

namespace {

// Plans a leg of length d from a start moving along it at v0 (acceleration a0 along it).
Status plan_moving(const PlannerLimits& l, const DisturbanceEstimate& d, double length_m, double v0,
                   double a0) {
  const Vec3 w[2] = {Vec3(0, 0, 20), Vec3(length_m, 0, 20)};
  StartState s = StartState::at_rest(w[0], 0.0);
  s.velocity_mps = Vec3(v0, 0, 0);
  s.acceleration_mps2 = Vec3(a0, 0, 0);
  auto tr = std::make_unique<Trajectory>();
  Planner p(l);
  return p.plan(w, 2, s, d, nullptr, tr.get());
}

}  // namespace

// Issue 11: a straight leg refused by its exact extremes or its whole-piece bounds was
// explained by re-sampling its slowest quintic, which named a limit it did not exceed (the
// speed cap at the start speed, or "needs 9.808 m/s^2 > 19.22" of thrust). Stopping from
// v0 = 5.74 m/s within d = 1.11 m needs a deceleration of at least v0^2 / (2 d) = 14.8 m/s^2 by
// any motion (closed form), far above the 2.115 m/s^2 cap: the refusal must name the cap with
// a value at least that.
TEST(PlannerRefusal, StraightLegRefusalNamesTheLimitItsCheckExceeded) {
  PlannerLimits l = test_support::s1000_limits();
  l.max_speed_mps = 12.28;
  l.max_accel_mps2 = 2.115;
  const double d = 1.109, v0 = 5.738;
  const Status s = plan_moving(l, DisturbanceEstimate{}, d, v0, 0.0);
  expect_refusal(s, "max_accel_mps2", {"leg waypoints[0] -> waypoints[1] (straight)", "exact extreme"});
  double value = 0.0, bound = 0.0;
  const std::string m = s.message();
  ASSERT_EQ(std::sscanf(m.c_str() + m.find("needs "), "needs %lf %*s > %lf", &value, &bound), 2) << m;
  EXPECT_GE(value, v0 * v0 / (2.0 * d)) << m;
  EXPECT_NEAR(bound, 2.115, 1e-3) << m;
}

// Seeded moving starts on short legs with caps and drag: every straight-leg refusal names a
// field whose reported value is beyond its reported bound (the value of the check that
// refused, not a sampled use within the limit), and the bound is that field's checked limit.
TEST(PlannerRefusal, EveryStraightLegRefusalReportsAValueBeyondItsBound) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int refused = 0;
  for (int trial = 0; trial < 400; ++trial) {
    PlannerLimits l = test_support::s1000_limits();
    l.max_speed_mps = 4.0 + 11.0 * u(rng);
    if (u(rng) < 0.5) l.max_accel_mps2 = 1.0 + 7.0 * u(rng);
    if (u(rng) < 0.5) l.max_jerk_mps3 = 5.0 + 35.0 * u(rng);
    DisturbanceEstimate dist;
    if (u(rng) < 0.5) dist.drag_accel_mps2 = 3.0 * u(rng) * test_support::random_unit(rng);
    const double d = 0.5 + 29.5 * u(rng), v0 = -3.0 + 19.0 * u(rng);
    const double a0 = u(rng) < 0.5 ? 12.0 * u(rng) - 6.0 : 0.0;
    const Status s = plan_moving(l, dist, d, v0, a0);
    if (s.is_ok()) continue;
    ASSERT_EQ(s.code(), StatusCode::kInfeasible) << s.message();
    const std::string m = s.message();
    if (m.find("needs ") == std::string::npos) continue;  // "no feasible profile" / "authority"
    ++refused;
    const std::string field = m.substr(0, m.find(':'));
    double value = 0.0, bound = 0.0;
    char rel[4] = {};
    ASSERT_EQ(std::sscanf(m.c_str() + m.find("needs "), "needs %lf %*s %3s %lf", &value, rel, &bound), 3)
        << m;
    if (std::string(rel) == "<")
      EXPECT_LT(value, bound) << m << " (d " << d << ", v0 " << v0 << ", a0 " << a0 << ")";
    else
      EXPECT_GT(value, bound) << m << " (d " << d << ", v0 " << v0 << ", a0 " << a0 << ", accel "
                              << l.max_accel_mps2 << ", jerk " << l.max_jerk_mps3 << ", drag "
                              << dist.drag_accel_mps2.transpose() << ")";
    const internal::Checks c = internal::make_checks(l, kMargin);
    const double expected = field == "max_speed_mps"     ? std::max({l.max_speed_mps, std::abs(v0)})
                            : field == "max_accel_mps2"  ? std::max(l.max_accel_mps2, std::abs(a0))
                            : field == "max_jerk_mps3"   ? l.max_jerk_mps3
                            : field == "max_thrust_mps2" ? c.f_max
                            : field == "min_thrust_mps2" ? c.f_min
                            : field == "max_tilt_rad"    ? l.max_tilt_rad * (1 - kMargin)
                            : field.rfind("max_body_rate_radps", 0) == 0 ? c.rate
                            : field == "max_roll_accel_radps2"           ? c.roll_accel
                            : field == "max_yaw_rate_radps"              ? c.yaw_rate
                            : field == "max_yaw_accel_radps2"            ? c.yaw_accel
                                                                         : -1.0;
    EXPECT_NEAR(bound, expected, 1e-3 * std::abs(expected) + 1e-9) << m;
  }
  std::printf("[refusals] %d of 400 moving starts refused with a value\n", refused);
  EXPECT_GT(refused, 50);
}

// A start at 15.42 m/s on an 18.08 m leg (speed cap 12.01) that must stop: quintics shorter
// than about 2.5 s exceed the tilt, longer than about 2.95 s turn round, and the search's
// x1.5 steps from 2.34 s jumped over that window, so the leg was refused as infeasible. (The
// paper's single min-jerk quintic, use_scurve = false: the default C3 pair of quintics needs
// more tilt for this stop and is refused, naming max_tilt_rad.)
TEST(PlannerRefusal, AStopWhoseFeasibleDurationsFormAWindowIsPlanned) {
  PlannerLimits l = test_support::s1000_limits();
  l.max_speed_mps = 12.01;
  const double d = 18.078158840168552, v0 = 15.424170188840147;
  const Vec3 w[2] = {Vec3(0, 0, 20), Vec3(d, 0, 20)};
  StartState s = StartState::at_rest(w[0], 0.0);
  s.velocity_mps = Vec3(v0, 0, 0);
  auto tr = std::make_unique<Trajectory>();
  PlannerOptions o;
  o.use_scurve = false;
  Planner p(l, o);
  ASSERT_TRUE(test_support::ok(p.plan(w, 2, s, DisturbanceEstimate{}, nullptr, tr.get())));
  EXPECT_GE(tr->duration(), d / v0);  // never faster than the start speed all the way
  TrajectorySample x;
  for (int i = 0; i <= 1000; ++i) {
    tr->sample(tr->duration() * i / 1000.0, &x);
    EXPECT_GE(x.velocity_mps.x(), -1e-9);  // no reversal
    EXPECT_LE(x.velocity_mps.norm(), v0 * (1 + 1e-9));
  }
}
