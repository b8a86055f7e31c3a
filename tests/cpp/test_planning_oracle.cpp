// The independent limit oracle (planning_oracle.hpp) on the cases of issue 11:
// it agrees with closed forms, with the sampled derivatives, and every limit holds.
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

namespace {}  // namespace

// The oracle's numerical derivatives against a closed form: one constant-jerk piece
// (the sampled kinematics are then exact polynomials) and the flatness body rate.
TEST(PlanningOracle, DifferencesMatchAClosedFormPiece) {
  auto tr = std::make_unique<Trajectory>();
  Segment s;
  s.kind = SegmentKind::kStraight;
  s.heading = HeadingMode::kLegDirection;
  s.dir = Vec3(1, 0, 0);
  s.start_m = Vec3(300, -200, 40);  // rounding of |p| ~ 400 m
  s.t0_s = 0.0;
  s.t1_s = 2.0;
  // s(t) = 0.5 t + 0.4 t^2 + (3/6) t^3: v = 0.5 + 0.8 t + 1.5 t^2, a = 0.8 + 3 t, j = 3.
  s.profile.append(cubic_piece(2.0, 0.0, 0.5, 0.8, 3.0));
  s.end_m = s.start_m + Vec3(0.5 * 2 + 0.4 * 4 + 0.5 * 8, 0, 0);
  ASSERT_TRUE(tr->push_segment(s));
  PlannerLimits l;
  l.max_speed_mps = 100;
  Oracle o(*tr, l);
  o.check_times({1.5});
  const auto& r = o.report();
  // jerk 3 along x: |j| = 3 exactly, speed at 1.5 s = 0.5 + 1.2 + 3.375
  EXPECT_NEAR(r.jerk.value, 3.0, 1e-3);
  EXPECT_NEAR(r.speed.value, 0.5 + 0.8 * 1.5 + 1.5 * 2.25, 1e-6);
  EXPECT_NEAR(r.accel.value, 0.8 + 3.0 * 1.5, 1e-4);
  // Pitch rate by flatness for e_v = x: omega_y = e1 . f' / |f| with f = (a, 0, g), f' = (j, 0, 0).
  const double a15 = 0.8 + 4.5;
  const double wy = 3.0 * (kGravity / std::hypot(a15, kGravity)) / std::hypot(a15, kGravity);
  EXPECT_NEAR(r.rate.use * l.max_body_rate_radps, std::abs(wy), 1e-3);
  EXPECT_TRUE(o.agreement_ok()) << o.summary();
}

// Sampled velocity, acceleration, jerk and body rate equal the numerical derivatives of
// the sampled position and attitude on a route with turns, a wind drag and vorticity.
TEST(PlanningOracle, SampledDerivativesAgreeWithNumericalOnes) {
  auto tr = std::make_unique<Trajectory>();
  PlannerLimits l = s1000_limits();
  DisturbanceEstimate d;
  d.drag_accel_mps2 = Vec3(0.6, -0.3, 0.05);
  d.drag_accel_rate_mps3 = Vec3(0.003, 0.002, 0.0);
  d.air_angular_velocity_radps = Vec3(0.05, 0.1, -0.1);
  ASSERT_TRUE(
      ok(plan_route({{0, 0, 10}, {60, 0, 10}, {60, 50, 15}, {10, 80, 15}, {10, 80, 40}}, l, tr.get(), d)));
  oracle::OracleOptions opt;
  opt.centre_step_s = 5e-3;
  Oracle o(*tr, l, opt);
  o.check_dense();
  std::printf("[oracle] %s\n", o.summary().c_str());
  EXPECT_TRUE(o.agreement_ok()) << o.summary();
}

// Issue 11: body rates jumped by up to 3.9 rad/s at junctions (1951 of 1969 junctions by more
// than 0.1 rad/s). On a route with turns, a stop with yaw in place, a climb and a wind, every
// segment and piece boundary is now C3 (position to jerk, body rate and attitude continuous,
// none exempt), and the angular accelerations hold across them (dense 1 ms centres).
TEST(PlanningOracle, JunctionsAreContinuousInJerkAndBodyRate) {
  auto tr = std::make_unique<Trajectory>();
  PlannerLimits l = s1000_limits();
  DisturbanceEstimate d;
  d.drag_accel_mps2 = Vec3(0.5, -0.2, 0.0);
  d.air_angular_velocity_radps = Vec3(0.05, 0.02, -0.05);
  ASSERT_TRUE(ok(plan_route(
      {{0, 0, 10}, {60, 0, 10}, {60, 50, 15}, {10, 80, 15}, {30, 80, 15}, {-20, 80.5, 15}}, l, tr.get(), d)));
  int hovers = 0, turns = 0;
  for (int i = 0; i < tr->segment_count(); ++i) {
    hovers += tr->segment(i).kind == SegmentKind::kHoverYaw ? 1 : 0;
    turns += tr->segment(i).kind == SegmentKind::kTurn ? 1 : 0;
  }
  EXPECT_GE(hovers, 1);  // the near reversal stops and yaws in place
  EXPECT_GE(turns, 2);
  oracle::OracleOptions opt;
  opt.centre_step_s = 1e-3;
  Oracle o(*tr, l, opt);
  o.check_dense();
  const oracle::JunctionReport j = o.check_junctions();
  std::printf(
      "[junctions] checked %d exempt %d jumps %d | largest jump j %.1e m/s^3 omega %.1e "
      "rad/s | %s\n",
      j.checked, j.exempt, j.jumps, j.max_jump[3], j.max_jump[4], o.summary().c_str());
  EXPECT_GT(j.checked, 10);
  EXPECT_EQ(j.exempt, 0);
  EXPECT_EQ(j.jumps, 0) << j.first;
  EXPECT_EQ(o.report().violations, 0) << o.summary();
  EXPECT_EQ(o.report().max_rate_jump, 0.0);  // no stencil straddled an exempt boundary
}
