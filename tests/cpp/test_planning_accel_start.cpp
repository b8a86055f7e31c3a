// A straight leg from an accelerating start (issue 11; the safe hold's brake from a vehicle
// still accelerating when a rotor fails). Under a jerk cap j the acceleration a0 cannot vanish
// before the speed has risen by a0^2 / (2 j); the planner brings a0 to zero first under its jerk
// and snap limits, then decelerates. The expectations are closed forms of that kinematics
// evaluated on the flown trajectory's own numerical derivatives, not values of the planner.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "planning_test_support.hpp"
#include "urbanflight/planning/planner.hpp"

using namespace urbanflight;

namespace {

struct Flown {
  double v_peak = 0.0;     // the largest speed, from central differences of the position
  double t_settle = 0.0;   // the first time the acceleration along x reaches zero
  double j_peak = 0.0;     // the largest |jerk| and |snap| before t_settle (differences of
  double s_peak = 0.0;     // the sampled acceleration)
  double j_all = 0.0;      // the largest |jerk| over the whole trajectory
  double speed_err = 0.0;  // |differenced speed - reported speed|
};

Flown fly(const Trajectory& tr) {
  Flown f;
  const double h = 1e-3, T = tr.duration();
  TrajectorySample a, b, m;
  bool settled = false;
  double prev_j = 0.0;
  for (double t = h; t + h <= T; t += h) {
    tr.sample(t - h, &a);
    tr.sample(t + h, &b);
    tr.sample(t, &m);
    const Vec3 v = (b.position_m - a.position_m) / (2.0 * h);
    f.v_peak = std::max(f.v_peak, v.norm());
    f.speed_err = std::max(f.speed_err, (v - m.velocity_mps).norm());
    const Vec3 jv = (b.acceleration_mps2 - a.acceleration_mps2) / (2.0 * h);
    f.j_all = std::max(f.j_all, jv.norm());
    if (!settled) {
      if (m.acceleration_mps2.x() <= 0.0) {
        settled = true;
        f.t_settle = t;
      } else {
        f.j_peak = std::max(f.j_peak, std::abs(jv.x()));
        if (t > 2 * h) f.s_peak = std::max(f.s_peak, std::abs(jv.x() - prev_j) / h);
      }
    }
    prev_j = jv.x();
  }
  return f;
}

// The brake lines of the mission's safe hold: along the velocity, from the braking distance at
// half the tilt's acceleration up, the shortest that plans.
Status plan_brake(const PlannerLimits& l, double v0, double a0, Trajectory* tr) {
  const double a_brake = std::max(0.5 * kGravity * std::tan(l.max_tilt_rad), 0.5);
  const double d_min = v0 * v0 / (2.0 * a_brake) + 1.0;
  Status st;
  for (double k : {1.0, 1.3, 1.7, 2.2, 3.0, 4.0}) {
    const Vec3 w[2] = {Vec3(0, 0, 20), Vec3(k * d_min, 0, 20)};
    StartState s = StartState::at_rest(w[0], 0.0);
    s.velocity_mps = Vec3(v0, 0, 0);
    s.acceleration_mps2 = Vec3(a0, 0, 0);
    Planner p(l);
    st = p.plan(w, 2, s, DisturbanceEstimate{}, nullptr, tr);
    if (st.is_ok()) return st;
  }
  return st;
}

}  // namespace

// The state of tests/python/test_supervisor.py's rotor failure (8.86 m/s, +1.49 m/s^2) braked
// to a 1 m/s cap: refused before (the quintic overshoots the start speed while accelerating).
// Flown, the speed rises by at least a0^2 / (2 max_jerk) (any jerk-limited motion) and by the
// minimum rise of a settle under the flown peak jerk J and snap S, a0^2 / (2 J) + a0 J / (2 S)
// (time-optimal: equality within the differencing error), never more; jerk within its cap.
TEST(PlanningAccelStart, BrakeFromAnAcceleratingStartSettlesThenSlowsDown) {
  PlannerLimits l = test_support::s1000_limits();
  l.max_speed_mps = 1.0;
  for (const auto& [v0, a0] : {std::pair{8.86, 1.49}, std::pair{5.0, 3.0}, std::pair{12.0, 0.4}}) {
    SCOPED_TRACE("v0 " + std::to_string(v0) + " a0 " + std::to_string(a0));
    auto tr = std::make_unique<Trajectory>();
    ASSERT_TRUE(test_support::ok(plan_brake(l, v0, a0, tr.get())));
    const Flown f = fly(*tr);
    EXPECT_LT(f.speed_err, 1e-4);
    const double rise_min = a0 * a0 / (2.0 * l.max_jerk_mps3);
    EXPECT_GE(f.v_peak, v0 + rise_min - 1e-3);
    ASSERT_GT(f.j_peak, 0.0);
    ASSERT_GT(f.s_peak, 0.0);
    const double rise_settle = a0 * a0 / (2.0 * f.j_peak) + a0 * f.j_peak / (2.0 * f.s_peak);
    EXPECT_LE(f.v_peak, v0 + rise_settle + 2e-3);
    EXPECT_LE(f.j_all, l.max_jerk_mps3 * (1.0 + 1e-3));
    // It ends at rest.
    TrajectorySample e;
    tr->sample(tr->duration(), &e);
    EXPECT_LT(e.velocity_mps.norm(), 1e-6);
  }
}

// A start within the speed cap that the forced rise would take beyond it: refused naming
// max_speed_mps, with a value of at least v0 + a0^2 / (2 max_jerk) (closed form).
TEST(PlanningAccelStart, ARiseBeyondTheSpeedCapIsRefusedNamingIt) {
  PlannerLimits l = test_support::s1000_limits();
  l.max_speed_mps = 10.0;
  l.max_jerk_mps3 = 20.0;
  const double v0 = 9.9, a0 = 3.0;  // rise 0.225 m/s: 10.125 > 10
  const Vec3 w[2] = {Vec3(0, 0, 20), Vec3(80, 0, 20)};
  StartState s = StartState::at_rest(w[0], 0.0);
  s.velocity_mps = Vec3(v0, 0, 0);
  s.acceleration_mps2 = Vec3(a0, 0, 0);
  auto tr = std::make_unique<Trajectory>();
  Planner p(l);
  const Status st = p.plan(w, 2, s, DisturbanceEstimate{}, nullptr, tr.get());
  ASSERT_EQ(st.code(), StatusCode::kInfeasible) << st.message();
  const std::string m = st.message();
  ASSERT_EQ(m.rfind("max_speed_mps:", 0), 0u) << m;
  double value = 0.0;
  ASSERT_EQ(std::sscanf(m.c_str() + m.find("needs "), "needs %lf", &value), 1) << m;
  EXPECT_GE(value, v0 + a0 * a0 / (2.0 * l.max_jerk_mps3) - 1e-3) << m;
  EXPECT_NE(m.find("10 m/s"), std::string::npos) << m;
  // The same start accelerating gently (rise 0.0225 m/s, within the cap's 0.1 m/s) plans.
  s.acceleration_mps2 = Vec3(0.3, 0, 0);
  ASSERT_TRUE(test_support::ok(p.plan(w, 2, s, DisturbanceEstimate{}, nullptr, tr.get())));
  EXPECT_LE(fly(*tr).v_peak, l.max_speed_mps * (1.0 + 1e-4));
}
