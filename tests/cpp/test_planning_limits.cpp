// Regression tests of issue 11's measured limit violations, checked with the
// independent oracle (planning_oracle.hpp: numerical derivatives of the sampled
// position and attitude), and the closed-form time-optimal bound of a short leg.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "planning_oracle.hpp"
#include "planning_test_support.hpp"
#include "urbanflight/planning/planner.hpp"
#include "urbanflight/vehicle/presets.hpp"

using namespace urbanflight;
using namespace urbanflight;
using oracle::Oracle;
using test_support::ok;
using test_support::plan_route;
using test_support::s1000_limits;

namespace {

// Minimum time of a 1-D rest-to-rest move of length d under |v| <= v, |a| <= a, |j| <= j
// (the classical 7-phase jerk-limited profile, e.g. Biagiotti & Melchiorri, "Trajectory
// Planning for Automatic Machines", sec. 3.4), written independently of the planner.
double time_optimal_rest_to_rest(double d, double v, double a, double j) {
  // Phases: jerk time tj, constant-acceleration time ta, cruise tv.
  double tj, ta, tv;
  if (v * j >= a * a) {  // the acceleration limit can be reached before the speed cap
    tj = a / j;
    ta = v / a - tj;
  } else {
    tj = std::sqrt(v / j);
    ta = 0.0;
  }
  const double d_acc = v * (2.0 * tj + ta);  // distance of accelerating to v and back (both ramps)
  if (d_acc <= d) {
    tv = (d - d_acc) / v;
    return 2.0 * (2.0 * tj + ta) + tv;
  }
  // The speed cap is not reached: peak speed vp < v with d = vp (2 tj + ta).
  // Case 1: no constant-acceleration phase: vp = j tj^2, d = 2 j tj^3.
  tj = std::cbrt(d / (2.0 * j));
  if (j * tj <= a) return 4.0 * tj;
  // Case 2: tj = a / j, vp = a (tj + ta): d = a (tj + ta)(2 tj + ta), solve for ta >= 0.
  tj = a / j;
  const double A = 1.0, B = 3.0 * tj, C = 2.0 * tj * tj - d / a;
  ta = (-B + std::sqrt(B * B - 4.0 * A * C)) / (2.0 * A);
  return 4.0 * tj + 2.0 * ta;
}

Oracle run_oracle(const Trajectory& tr, const PlannerLimits& l, double step = 1e-3) {
  oracle::OracleOptions o;
  o.centre_step_s = step;
  Oracle orc(tr, l, o);
  orc.check_dense();
  return orc;
}

}  // namespace

// The closed form above against the quoted optimum and ruckig's 50 m figure.
TEST(ShortLegs, TimeOptimalClosedFormMatchesKnownValues) {
  EXPECT_NEAR(time_optimal_rest_to_rest(20.0, 10.0, 5.0, 20.0), 4.258, 5e-4);
  EXPECT_NEAR(time_optimal_rest_to_rest(50.0, 10.0, 5.0, 20.0), 7.25, 1e-9);
  // Pure jerk case: d = 2 j tj^3, T = 4 tj.
  EXPECT_NEAR(time_optimal_rest_to_rest(0.16, 10.0, 5.0, 20.0), 4.0 * std::cbrt(0.004), 1e-12);
}

// Issue 11: 20 m and 10 m legs with v 10, a 5, j 20 flew 8.24 m/s^2 and 22.9 m/s^3 (the
// quintic fallback did not check the caps) in 3.744 s, shorter than the optimum.
TEST(ShortLegs, AccelerationAndJerkCapsHoldAndTimeIsNotBelowOptimal) {
  for (double len : {20.0, 10.0, 3.0, 1.0}) {
    PlannerLimits l = s1000_limits();
    l.max_speed_mps = 10.0;
    l.max_accel_mps2 = 5.0;
    l.max_jerk_mps3 = 20.0;
    auto tr = std::make_unique<Trajectory>();
    ASSERT_TRUE(ok(plan_route({{0, 0, 20}, {len, 0, 20}}, l, tr.get()))) << len;
    const double t_opt = time_optimal_rest_to_rest(len, 10.0, 5.0, 20.0);
    EXPECT_GE(tr->duration(), t_opt * (1.0 - 1e-9)) << len;
    const Oracle o = run_oracle(*tr, l);
    std::printf("[short leg %.0f m] duration %.4f s (optimum %.4f s) %s\n", len, tr->duration(), t_opt,
                o.summary().c_str());
    EXPECT_EQ(o.report().violations, 0) << len << " m: " << o.summary();
    EXPECT_LE(o.report().accel.value, 5.0 * (1 + 1e-6) + 1e-4) << len;
    EXPECT_LE(o.report().jerk.value, 20.0 * (1 + 1e-6) + 2e-2) << len;
  }
}

// Issue 11: 15.03 m/s against a 15.0 cap (the quintic's mid-leg speed peak fell between
// an even number of check points).
TEST(SpeedCap, HeldOnShortAndMediumLegs) {
  PlannerLimits l = s1000_limits();
  int planned = 0;
  for (double len = 10.0; len <= 80.0; len += 3.7) {
    auto tr = std::make_unique<Trajectory>();
    ASSERT_TRUE(ok(plan_route({{0, 0, 20}, {len, 0, 20}, {len, len, 20}}, l, tr.get()))) << len;
    ++planned;
    const Oracle o = run_oracle(*tr, l, 2e-3);
    EXPECT_LE(o.report().speed.value, l.max_speed_mps * (1 + 1e-9)) << len << ": " << o.summary();
  }
  EXPECT_GT(planned, 0);
}

// Issue 11: a default 90 degree turn flew 8.61 rad/s^2 of roll acceleration against
// max_roll_accel_radps2 = 8 (the heading interpolation smoothed the bank profile), and the
// jerk in turns exceeded the cap.
TEST(Turns, FlownRollAccelerationAndJerkWithinLimits) {
  for (double jerk_cap : {std::numeric_limits<double>::infinity(), 20.0}) {
    PlannerLimits l = s1000_limits();
    l.max_jerk_mps3 = jerk_cap;
    auto tr = std::make_unique<Trajectory>();
    ASSERT_TRUE(ok(plan_route({{0, 0, 10}, {80, 0, 10}, {80, 80, 10}}, l, tr.get())));
    const Oracle o = run_oracle(*tr, l);
    std::printf("[turn, jerk cap %g] %s\n", jerk_cap, o.summary().c_str());
    EXPECT_EQ(o.report().violations, 0) << o.summary();
    EXPECT_LE(o.report().roll_accel.value, l.max_roll_accel_radps2 * (1 + 1e-6) + 2e-2);
  }
}

// Issue 11: turns never banked beyond 34.02 deg (a fixed atan(0.9 * 0.75) cap). A 90 deg turn
// at 15 m/s with a 45 deg tilt limit and ample thrust must reach at least 43 deg.
TEST(Turns, BankReachesTheTiltLimit) {
  PlannerLimits l = s1000_limits();
  l.max_tilt_rad = deg_to_rad(45.0);
  l.max_speed_mps = 15.0;
  l.max_thrust_mps2 = 3.0 * kGravity;
  l.max_yaw_rate_radps = 2.0;
  l.max_body_rate_radps = 4.0;
  auto tr = std::make_unique<Trajectory>();
  ASSERT_TRUE(ok(plan_route({{0, 0, 30}, {400, 0, 30}, {400, 400, 30}}, l, tr.get())));
  double bank = 0.0, speed = 0.0;
  for (int i = 0; i < tr->segment_count(); ++i) {
    const Segment& s = tr->segment(i);
    if (s.kind != SegmentKind::kTurn) continue;
    speed = s.turn->speed_mps;
    // Flown tilt at the middle of the turn (the attitude, not the designed parameter).
    TrajectorySample q;
    tr->sample(0.5 * (s.t0_s + s.t1_s), &q);
    bank = std::max(bank, q.tilt_rad);
  }
  std::printf("[bank] speed %.3f m/s, flown bank %.3f deg\n", speed, rad_to_deg(bank));
  EXPECT_GE(speed, 14.0);
  EXPECT_GE(rad_to_deg(bank), 43.0);
  const Oracle o = run_oracle(*tr, l, 2e-3);
  EXPECT_EQ(o.report().violations, 0) << o.summary();
}
