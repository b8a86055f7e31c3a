// The whole-piece bounds of straight legs (src/planning/straight_bounds.hpp) are upper bounds
// of what the flown piece does: random quartic (snap) and quintic pieces along random
// directions with drag, drag rate and vorticity, checked by the independent oracle
// (planning_oracle.hpp: numerical derivatives of the sampled position and attitude at 1 ms
// centres). Every oracle value must lie within the piece's bounds (tolerances: the oracle's
// difference errors), and an accepted piece must hold the limits it was accepted under.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>

#include "../../src/planning/straight_bounds.hpp"
#include "planning_oracle.hpp"
#include "planning_test_support.hpp"

using namespace urbanflight;
using namespace urbanflight;

TEST(StraightBounds, BoundTheFlownPiece) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto tr = std::make_unique<Trajectory>();
  int accepted = 0, trials = 0;
  for (int trial = 0; trial < 150; ++trial) {
    Vec3 h = test_support::random_unit(rng);
    h.z() *= 0.5;
    h.normalize();
    const double D = 0.5 + 2.0 * u(rng);
    PolyPiece p;
    p.duration_s = D;
    p.c[1] = 8.0 * u(rng);
    p.c[2] = 0.5 * (4.0 * u(rng) - 2.0);
    p.c[3] = (10.0 * u(rng) - 5.0) / 6.0;
    p.c[4] = (40.0 * u(rng) - 20.0) / 24.0;
    if (trial % 2 == 1) p.c[5] = (20.0 * u(rng) - 10.0) / 120.0;  // quintic
    DisturbanceEstimate d;
    d.drag_accel_mps2 = 1.5 * u(rng) * test_support::random_unit(rng);
    d.drag_accel_rate_mps3 = 0.05 * u(rng) * test_support::random_unit(rng);
    d.air_angular_velocity_radps = 0.8 * u(rng) * test_support::random_unit(rng);
    d.air_angular_velocity_rate_radps2 = 0.05 * u(rng) * test_support::random_unit(rng);

    Segment s;
    s.kind = SegmentKind::kStraight;
    s.heading = HeadingMode::kLegDirection;
    s.dir = h;
    s.start_m = Vec3(10, 20, 30);
    s.t0_s = 0.0;
    s.t1_s = D;
    s.profile.count = 0;
    ASSERT_TRUE(s.profile.append(p));
    double x[4];
    p.eval(D, x);
    s.end_m = s.start_m + x[0] * h;
    tr->clear();
    tr->set_disturbance(d);
    ASSERT_TRUE(tr->push_segment(s));

    PieceDisturbance pd;
    pd.q0 = -gravity_enu() - d.drag_accel_at(d.time_s);
    pd.r = d.drag_accel_rate_mps3;
    pd.wc0 = d.air_angular_velocity_at(d.time_s);
    pd.wc1 = d.air_angular_velocity_at(d.time_s + D);
    PieceLimits lim;  // generous limits: the bounds are compared with the flown values
    lim.f_min = 0.5 * kGravity;
    lim.f_max = 3.0 * kGravity;
    lim.cos_tilt = std::cos(deg_to_rad(60.0));
    lim.rate = 6.0;
    lim.yaw_rate = 3.0;
    lim.roll_accel = 40.0;
    lim.yaw_accel = 20.0;
    PieceBounds b;
    const bool ok = bound_straight_piece(p, h, pd, lim, &b);
    if (!(b.f_lo > 0.0) || !(b.conditioning_lo > 0.05)) continue;  // no attitude bound
    ++trials;

    PlannerLimits pl;  // the oracle's limits: the bounds themselves
    pl.max_speed_mps = 1e3;
    pl.min_thrust_mps2 = b.f_lo;
    pl.max_thrust_mps2 = b.f_hi;
    pl.max_tilt_rad = b.in_tilt_cone ? std::acos(lim.cos_tilt) : 1.5;
    pl.max_body_rate_radps = std::max(b.rate, b.air_rate);
    pl.max_yaw_rate_radps = std::max(b.yaw_rate, 1e-9);
    pl.max_roll_accel_radps2 = b.roll_accel;
    pl.max_yaw_accel_radps2 = std::max(b.yaw_accel, 1e-9);
    oracle::OracleOptions o;
    o.centre_step_s = 2e-3;
    oracle::Oracle orc(*tr, pl, o);
    orc.check_dense();
    const oracle::OracleReport& r = orc.report();
    EXPECT_LE(r.rate.value, b.rate * (1 + 1e-6) + 1e-5) << trial;
    EXPECT_LE(r.thrust_hi.value, b.f_hi * (1 + 1e-6) + 1e-4) << trial;
    EXPECT_GE(r.thrust_lo.value, b.f_lo * (1 - 1e-6) - 1e-4) << trial;
    EXPECT_LE(r.roll_accel.value, b.roll_accel * (1 + 1e-6) + 2e-2) << trial;
    EXPECT_LE(r.yaw_rate.value, b.yaw_rate * (1 + 1e-6) + 1e-5) << trial;
    EXPECT_LE(r.yaw_accel.value, b.yaw_accel * (1 + 1e-6) + 2e-2) << trial;
    EXPECT_LE(r.air_rate.value, b.air_rate * (1 + 1e-6) + 1e-5) << trial;
    if (b.in_tilt_cone) {
      EXPECT_LE(r.tilt.value, std::acos(lim.cos_tilt) + 1e-6) << trial;
    }
    if (ok) {
      ++accepted;
      EXPECT_LE(r.rate.value, lim.rate);
      EXPECT_LE(r.roll_accel.value, lim.roll_accel + 2e-2);
      EXPECT_LE(r.thrust_hi.value, lim.f_max);
    }
  }
  EXPECT_GT(trials, 100);
  EXPECT_GT(accepted, 20);
  std::printf("[straight bounds] %d pieces, %d accepted under the generous limits\n", trials, accepted);
}

// Tightness where it matters: a level constant-jerk piece in still air from a = 0, where the
// body rate is the pitch rate j g / |f|^2, largest (j / g) at the start; the bound equals it.
TEST(StraightBounds, ExactForALevelConstantJerkPieceInStillAir) {
  PolyPiece p;
  p.duration_s = 0.5;
  p.c[1] = 3.0;
  p.c[3] = 10.0 / 6.0;  // j = 10 m/s^3
  PieceDisturbance pd;
  pd.q0 = -gravity_enu();
  PieceLimits lim;
  lim.f_min = 1.0;
  lim.f_max = 30.0;
  lim.cos_tilt = 0.5;
  lim.rate = 3.0;
  lim.yaw_rate = 1.0;
  lim.roll_accel = 20.0;
  lim.yaw_accel = 2.0;
  PieceBounds b;
  EXPECT_TRUE(bound_straight_piece(p, Vec3::UnitX(), pd, lim, &b));
  EXPECT_NEAR(b.rate, 10.0 / kGravity, 1e-12);
  EXPECT_NEAR(b.f_lo, kGravity, 1e-12);
  EXPECT_NEAR(b.f_hi, std::hypot(5.0, kGravity), 1e-12);
  EXPECT_EQ(b.yaw_rate, 0.0);
  EXPECT_EQ(b.yaw_accel, 0.0);
  // Roll/pitch acceleration bound: j^2 / g^2 (the flown one, 2 j^2 a g / |f|^4, peaks lower).
  EXPECT_NEAR(b.roll_accel, 100.0 / (kGravity * kGravity), 1e-12);
}
