// Snap-limited straight-leg profiles (src/planning/snap_profile.hpp): boundary conditions,
// C3 continuity at every piece boundary, the v/a/j/snap limits at dense samples (snap by a
// numerical difference of the jerk, not from the pieces' coefficients), the distance
// formula, and the limit S -> infinity against the classical jerk-limited optimum.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "../../src/planning/snap_profile.hpp"

using namespace urbanflight;

namespace {

// Classical 7-phase jerk-limited rest-to-rest minimum time (as in test_planning_limits.cpp,
// Biagiotti & Melchiorri sec. 3.4), independent of the planner.
double jerk_limited_rest_to_rest(double d, double v, double a, double j) {
  double tj, ta;
  if (v * j >= a * a) {
    tj = a / j;
    ta = v / a - tj;
  } else {
    tj = std::sqrt(v / j);
    ta = 0.0;
  }
  const double d_acc = v * (2.0 * tj + ta);
  if (d_acc <= d) return 2.0 * (2.0 * tj + ta) + (d - d_acc) / v;
  tj = std::cbrt(d / (2.0 * j));
  if (j * tj <= a) return 4.0 * tj;
  tj = a / j;
  const double B = 3.0 * tj, C = 2.0 * tj * tj - d / a;
  ta = (-B + std::sqrt(B * B - 4.0 * C)) / 2.0;
  return 4.0 * tj + 2.0 * ta;
}

struct Extremes {
  double v = 0, a = 0, j = 0, snap = 0, min_v = 1e300;
  double jump[4] = {0, 0, 0, 0};  // largest jump of s, v, a, j at a piece boundary
};

Extremes scan(const Profile1D& p, int n = 20000) {
  Extremes e;
  const double T = p.duration();
  const double h = T / n;
  double prev_j = 0.0;
  for (int i = 0; i <= n; ++i) {
    double x[4];
    p.eval(h * i, x);
    e.v = std::max(e.v, std::abs(x[1]));
    e.min_v = std::min(e.min_v, x[1]);
    e.a = std::max(e.a, std::abs(x[2]));
    e.j = std::max(e.j, std::abs(x[3]));
    if (i > 0) e.snap = std::max(e.snap, std::abs(x[3] - prev_j) / h);  // mean snap over the step
    prev_j = x[3];
  }
  // Continuity: the end state of piece k against the start of piece k + 1.
  for (int k = 0; k + 1 < p.count; ++k) {
    double a[4], b[4];
    p.pieces[k].eval(p.pieces[k].duration_s, a);
    p.pieces[k + 1].eval(0.0, b);
    for (int m = 0; m < 4; ++m) e.jump[m] = std::max(e.jump[m], std::abs(a[m] - b[m]));
  }
  return e;
}

}  // namespace

TEST(SnapProfile, SpeedChangeMeetsBoundaryConditionsAndLimits) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 300; ++trial) {
    const double va = 15.0 * u(rng), vb = 15.0 * u(rng);
    const double A = 0.5 + 8.0 * u(rng), J = 1.0 + 40.0 * u(rng), S = 2.0 + 200.0 * u(rng);
    const SnapVelocityChange c = snap_velocity_change(va, vb, A, J, S);
    Profile1D p;
    ASSERT_TRUE(append_snap_velocity_change(&p, c, 0.0, va));
    double x[4];
    p.eval(p.duration(), x);
    EXPECT_NEAR(x[1], vb, 1e-9 * (1 + vb));
    EXPECT_NEAR(x[2], 0.0, 1e-9);
    EXPECT_NEAR(x[3], 0.0, 1e-9);
    EXPECT_NEAR(x[0], snap_velocity_change_distance(va, vb, A, J, S), 1e-9 * (1 + x[0]));
    p.eval(0.0, x);
    EXPECT_EQ(x[2], 0.0);
    EXPECT_EQ(x[3], 0.0);
    const Extremes e = scan(p);
    EXPECT_LE(e.a, A * (1 + 1e-9));
    EXPECT_LE(e.j, J * (1 + 1e-9));
    EXPECT_LE(e.snap, S * (1 + 1e-6));
    for (double jump : e.jump) EXPECT_LE(jump, 1e-9);
    // Monotone speed (no overshoot) between va and vb.
    EXPECT_GE(e.min_v, std::min(va, vb) - 1e-9);
    EXPECT_LE(e.v, std::max(va, vb) + 1e-9);
  }
}

// With a snap limit far above J^2 / A... the profile tends to the jerk-limited optimum;
// with any snap limit it is never faster than it.
TEST(SnapProfile, RestToRestTendsToJerkLimitedOptimum) {
  for (double d : {0.5, 5.0, 20.0, 50.0, 300.0}) {
    const double t_jerk = jerk_limited_rest_to_rest(d, 10.0, 5.0, 20.0);
    Profile1D p;
    ASSERT_TRUE(snap_scurve_profile(d, 0.0, 0.0, 10.0, 5.0, 20.0, 1e7, &p));
    EXPECT_NEAR(p.duration(), t_jerk, 2e-3 * t_jerk) << d;
    for (double S : {20.0, 60.0, 200.0}) {
      ASSERT_TRUE(snap_scurve_profile(d, 0.0, 0.0, 10.0, 5.0, 20.0, S, &p));
      EXPECT_GE(p.duration(), t_jerk * (1 - 1e-12)) << d << " " << S;
      double x[4];
      p.eval(p.duration(), x);
      EXPECT_NEAR(x[0], d, 1e-9 * d);
      EXPECT_NEAR(x[1], 0.0, 1e-9);
      const Extremes e = scan(p);
      EXPECT_LE(e.v, 10.0 * (1 + 1e-9));
      EXPECT_LE(e.a, 5.0 * (1 + 1e-9));
      EXPECT_LE(e.j, 20.0 * (1 + 1e-9));
      EXPECT_LE(e.snap, S * (1 + 1e-6));
      EXPECT_GE(e.min_v, -1e-9);
      for (double jump : e.jump) EXPECT_LE(jump, 1e-9);
    }
  }
}

// Moving to moving legs: the cruise speed is as high as the distance allows (the distance
// is used up), or the cap; infeasible when the speed change itself needs more room.
TEST(SnapProfile, MovingLegUsesTheDistanceOrTheCap) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int capped = 0, distance_bound = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const double v0 = 12.0 * u(rng), vf = 12.0 * u(rng), cap = 4.0 + 12.0 * u(rng);
    const double A = 1.0 + 6.0 * u(rng), J = 2.0 + 30.0 * u(rng), S = 5.0 + 100.0 * u(rng);
    const double d = 0.5 + 80.0 * u(rng);
    Profile1D p;
    const double need = snap_velocity_change_distance(v0, vf, A, J, S);
    const bool ok = snap_scurve_profile(d, v0, vf, cap, A, J, S, &p);
    // The direct change to the faster end speed is the shortest way (vc = max(v0, vf)).
    EXPECT_EQ(ok, need <= d * (1 + 1e-12) + 1e-12) << trial;
    if (!ok) continue;
    double x[4];
    p.eval(p.duration(), x);
    EXPECT_NEAR(x[0], d, 1e-9 * d);
    EXPECT_NEAR(x[1], vf, 1e-9 * (1 + vf));
    const Extremes e = scan(p);
    const double vc = e.v;
    if (vc >= std::max(cap, std::max(v0, vf)) * (1 - 1e-9)) {
      ++capped;
    } else {
      ++distance_bound;
      // No cruise piece: the two changes use the whole distance.
      const double used =
          snap_velocity_change_distance(v0, vc, A, J, S) + snap_velocity_change_distance(vc, vf, A, J, S);
      EXPECT_NEAR(used, d, 1e-6 * d) << trial;
    }
    EXPECT_LE(e.a, A * (1 + 1e-9));
    EXPECT_LE(e.j, J * (1 + 1e-9));
    EXPECT_LE(e.snap, S * (1 + 1e-6));
    for (double jump : e.jump) EXPECT_LE(jump, 1e-9);
  }
  EXPECT_GT(capped, 10);
  EXPECT_GT(distance_bound, 10);
}

TEST(SnapProfile, ReachSpeedInvertsDistance) {
  for (double v : {0.0, 0.5, 4.0})
    for (double d : {0.01, 0.5, 3.0, 40.0, 400.0}) {
      const double vr = snap_reach_speed(v, d, 5.0, 20.0, 40.0);
      EXPECT_GT(vr, v);
      EXPECT_NEAR(snap_velocity_change_distance(v, vr, 5.0, 20.0, 40.0), d, 1e-9 * (1 + d)) << v << " " << d;
      EXPECT_LE(snap_velocity_change_distance(v, vr, 5.0, 20.0, 40.0), d * (1 + 1e-15));
    }
}

// The C3 fallback pair of quintics: the end conditions (0, v0, a0, 0) -> (d, vf, 0, 0) and s to
// s''' continuous at the junction T / 2, checked by evaluating the pieces (Profile1D::eval at
// both sides of the junction) and against a numerical derivative of the position.
TEST(C3QuinticProfile, MeetsItsEndConditionsAndIsC3AtTheJunction) {
  const double cases[][5] = {{2.0, 5.0, 0.0, 20.0, 0.0},
                             {0.8, 12.0, -3.0, 6.0, 4.0},
                             {3.5, 0.0, 0.0, 10.0, 2.0},
                             {1.3, -2.0, 4.0, 3.0, 1.0}};
  for (const auto& c : cases) {
    const double T = c[0], v0 = c[1], a0 = c[2], d = c[3], vf = c[4];
    Profile1D p;
    ASSERT_TRUE(c3_quintic_profile(T, v0, a0, d, vf, &p));
    ASSERT_EQ(p.count, 2);
    EXPECT_NEAR(p.duration(), T, 1e-12);
    double x[4];
    p.pieces[0].eval(0.0, x);
    EXPECT_NEAR(x[0], 0.0, 1e-12);
    EXPECT_NEAR(x[1], v0, 1e-12);
    EXPECT_NEAR(x[2], a0, 1e-12);
    EXPECT_NEAR(x[3], 0.0, 1e-9);
    p.pieces[1].eval(p.pieces[1].duration_s, x);
    EXPECT_NEAR(x[0], d, 1e-9);
    EXPECT_NEAR(x[1], vf, 1e-9);
    EXPECT_NEAR(x[2], 0.0, 1e-9);
    EXPECT_NEAR(x[3], 0.0, 1e-8);
    double l[4], r[4];
    p.pieces[0].eval(p.pieces[0].duration_s, l);
    p.pieces[1].eval(0.0, r);
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(l[k], r[k], 1e-9 * (1.0 + std::abs(l[k]))) << "derivative " << k;
    // The velocity is the derivative of the position (central difference) across the junction.
    const double t = 0.5 * T, dt = 1e-5;
    double xp[4], xm[4], xc[4];
    p.eval(t + dt, xp);
    p.eval(t - dt, xm);
    p.eval(t, xc);
    EXPECT_NEAR((xp[0] - xm[0]) / (2 * dt), xc[1], 1e-6 * (1.0 + std::abs(xc[1])));
    EXPECT_NEAR((xp[2] - xm[2]) / (2 * dt), xc[3], 1e-4 * (1.0 + std::abs(xc[3])));
  }
}
