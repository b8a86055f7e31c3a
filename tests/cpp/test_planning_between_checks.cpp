// Proven between-check bounds of turns, hover and primitives (issue 11; docs/planner.md,
// "Between check points"): the chord bound of the thrust vector holds the thrust range and
// the tilt at every instant of an accepted interval, and catches a peak between two check
// points that both pass; the per-interval bounds of a turn's acceleration, jerk and snap
// cover what the flown turn does (numerical differences of the sampled jerk, an oracle
// independent of the bound's derivation).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "../../src/planning/planner_internal.hpp"
#include "planning_test_support.hpp"

using namespace urbanflight;
using namespace urbanflight::internal;

namespace {

Checks test_checks(double f_min, double f_max, double tilt_rad) {
  Checks c{};
  c.f_min = f_min;
  c.f_max = f_max;
  c.cos_tilt = std::cos(tilt_rad);
  c.rate = c.accel = c.jerk = c.roll_accel = c.yaw_rate = c.yaw_accel = kInf;
  return c;
}

double tilt_of(const Vec3& f) { return std::atan2(std::hypot(f.x(), f.y()), f.z()); }

}  // namespace

// Random vector cubics f(t) = c0 + c1 t + c2 t^2 + c3 t^3 on [0, h]: S = max |f''| is
// bounded by |2 c2| + |6 c3| h. Whenever the chord bound accepts, 2 000 dense points hold
// the thrust range and the tilt.
TEST(BetweenChecks, ChordBoundHoldsTheThrustRangeAndTiltOnRandomCurves) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Checks c = test_checks(5.0, 18.0, 0.6);
  int accepted = 0, rejected = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    const double h = 0.02 + 0.3 * std::abs(u(rng));
    const Vec3 c0 = Vec3(3.0 * u(rng), 3.0 * u(rng), 10.0 + 2.0 * u(rng));
    const Vec3 c1 = 10.0 * Vec3(u(rng), u(rng), u(rng));
    const Vec3 c2 = 30.0 * Vec3(u(rng), u(rng), u(rng));
    const Vec3 c3 = 60.0 * Vec3(u(rng), u(rng), u(rng));
    auto f = [&](double t) { return Vec3(c0 + t * (c1 + t * (c2 + t * c3))); };
    const double S = (2.0 * c2).norm() + (6.0 * c3).norm() * h;
    if (!thrust_chord_ok(f(0.0), f(h), S * h * h / 8.0, c)) {
      ++rejected;
      continue;
    }
    ++accepted;
    for (int i = 0; i <= 2000; ++i) {
      const Vec3 x = f(h * i / 2000.0);
      ASSERT_LE(x.norm(), c.f_max * (1 + 1e-12)) << trial;
      ASSERT_GE(x.norm(), c.f_min * (1 - 1e-12)) << trial;
      ASSERT_LE(tilt_of(x), 0.6 + 1e-12) << trial;
    }
  }
  EXPECT_GT(accepted, 300);
  EXPECT_GT(rejected, 300);
}

// Both check points inside the tilt limit, the peak between them outside it: f(t) = g z +
// 4 t (h - t) / h^2 * 5 x has tilt 0 at both ends and atan(5 / g) = 0.47 rad at the middle.
// The sampled ends pass a 0.3 rad limit, the chord bound (S = 40 / h^2) rejects the interval.
TEST(BetweenChecks, ChordBoundCatchesATiltPeakBetweenTheCheckPoints) {
  const double h = 0.2;
  const Checks c = test_checks(2.0, 30.0, 0.3);
  auto f = [&](double t) { return Vec3(20.0 * t * (h - t) / (h * h), 0.0, kGravity); };
  EXPECT_TRUE(thrust_ok(f(0.0), c) && thrust_ok(f(h), c));
  EXPECT_GT(tilt_of(f(0.5 * h)), 0.3);
  EXPECT_FALSE(thrust_chord_ok(f(0.0), f(h), (40.0 / (h * h)) * h * h / 8.0, c));
  // And a gentle bump the bound proves: 0.5 instead of 5 m/s^2 (0.05 rad at the middle).
  auto g = [&](double t) { return Vec3(2.0 * t * (h - t) / (h * h), 0.0, kGravity); };
  EXPECT_TRUE(thrust_chord_ok(g(0.0), g(h), (4.0 / (h * h)) * h * h / 8.0, c));
}

// Turns of planned routes: on each interval of the between-check grid (subdivided 4 times),
// the flown |a|, |j| and |snap| (the snap by a central difference of the sampled jerk) stay
// within turn_interval_bounds, and the thrust vector within eps = S h^2 / 8 of its chord.
TEST(BetweenChecks, TurnIntervalBoundsCoverTheFlownTurn) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int turns = 0;
  for (int route = 0; route < 40; ++route) {
    PlannerLimits l = test_support::s1000_limits();
    l.max_speed_mps = 5.0 + 10.0 * u(rng);
    DisturbanceEstimate d;
    d.drag_accel_mps2 = 1.5 * u(rng) * test_support::random_unit(rng);
    d.drag_accel_rate_mps3 = 0.02 * u(rng) * test_support::random_unit(rng);
    std::vector<Vec3> w = {Vec3(0, 0, 20)};
    for (int k = 0; k < 4; ++k) {
      const double a = 2.0 * M_PI * u(rng);
      w.push_back(w.back() + (30.0 + 60.0 * u(rng)) * Vec3(std::cos(a), std::sin(a), 0.2 * (u(rng) - 0.5)));
    }
    auto tr = std::make_unique<Trajectory>();
    if (!test_support::plan_route(w, l, tr.get(), d).is_ok()) continue;
    for (int i = 0; i < tr->segment_count(); ++i) {
      const Segment& seg = tr->segment(i);
      if (seg.kind != SegmentKind::kTurn) continue;
      ++turns;
      const double T = seg.duration();
      double grid[kTurnBoundGrid];
      const int n = turn_bound_grid(*seg.turn, T, grid);
      ASSERT_GE(n, 2);
      for (int k = 0; k + 1 < n; ++k) {
        for (int sub = 0; sub < 16; ++sub) {
          const double ta = grid[k] + (grid[k + 1] - grid[k]) * sub / 16.0;
          const double tb = grid[k] + (grid[k + 1] - grid[k]) * (sub + 1) / 16.0;
          const TurnIntervalBounds b = turn_interval_bounds(*seg.turn, ta, tb, T);
          auto state = [&](double t) {
            Kinematics kk;
            segment_kinematics_no_position(seg, t, &kk);
            return kk;
          };
          auto thrust = [&](const Kinematics& kk, double t) {
            return Vec3(kk.a + thrust_offset(d, d.time_s + seg.t0_s + t));
          };
          const Vec3 fa = thrust(state(ta), ta), fb = thrust(state(tb), tb);
          const double eps = b.snap * (tb - ta) * (tb - ta) / 8.0;
          for (int m = 0; m <= 20; ++m) {
            const double t = ta + (tb - ta) * m / 20.0;
            const Kinematics kk = state(t);
            EXPECT_LE(kk.a.norm(), b.accel * (1 + 1e-9) + 1e-9);
            EXPECT_LE(kk.j.norm(), b.jerk * (1 + 1e-9) + 1e-9);
            const double dt = 1e-5;
            if (t - dt > ta && t + dt < tb) {
              const Vec3 snap = (state(t + dt).j - state(t - dt).j) / (2.0 * dt);
              EXPECT_LE(snap.norm(), b.snap * (1 + 1e-6) + 1e-3) << "route " << route << " t " << t;
            }
            const double s = (t - ta) / (tb - ta);
            const Vec3 chord = fa + s * (fb - fa);
            EXPECT_LE((thrust(kk, t) - chord).norm(), eps * (1 + 1e-9) + 1e-9);
          }
        }
      }
    }
  }
  EXPECT_GT(turns, 30);
}
