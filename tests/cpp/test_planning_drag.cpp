// Drag-aware planning (issue 11, docs/planner.md "Drag at the planned air velocity"): the
// planner models the quadratic drag at its own planned air velocity. Checked against a drag
// computed here, independently of the planner's fixed point: the position is sampled and
// differentiated numerically, the attitude R is the sampled one, and
//   s = b + R (-c o u |u|),  u = R^T (v - w),  f = a - g - s
// must be the sampled thrust vector (magnitude and body z axis) and within the tilt limit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "alloc_counter.hpp"
#include "planning_oracle.hpp"
#include "planning_test_support.hpp"
#include "urbanflight/planning/drag_model.hpp"
#include "urbanflight/planning/planner.hpp"
#include "urbanflight/vehicle/presets.hpp"

using namespace urbanflight;
using test_support::ok;

namespace {

// The test's own drag formula (not DisturbanceEstimate::drag_model_accel).
Vec3 drag_here(const Vec3& c, const Vec3& wind, const Vec3& base, const Vec3& v, const Mat3& r) {
  const Vec3 u = r.transpose() * (v - wind);
  Vec3 sb;
  for (int i = 0; i < 3; ++i) sb[i] = -c[i] * u[i] * std::abs(u[i]);
  return base + r * sb;
}

struct Flown {
  double max_tilt = 0.0;        // of f = a - g - s with the drag here
  double max_thrust_err = 0.0;  // | |f| - sampled thrust |
  double max_axis_err = 0.0;    // angle between f and the sampled body z axis [rad]
};

// Samples every dt (1 ms stencils) and evaluates the drag here at the numerical velocity.
Flown fly(const Trajectory& tr, const Vec3& c, const Vec3& wind, const Vec3& base, double dt = 0.01) {
  Flown out;
  const double h = 1e-3, T = tr.duration();
  for (double t = 2 * h; t <= T - 2 * h; t += dt) {
    TrajectorySample s[3];
    for (int k = 0; k < 3; ++k) tr.sample(t + (k - 1) * h, &s[k]);
    const Vec3 v = (s[2].position_m - s[0].position_m) / (2 * h);
    const Vec3 a = (s[2].position_m - 2 * s[1].position_m + s[0].position_m) / (h * h);
    const Mat3 r = s[1].attitude.toRotationMatrix();
    const Vec3 f = a + Vec3(0, 0, kGravity) - drag_here(c, wind, base, v, r);
    out.max_tilt = std::max(out.max_tilt, std::atan2(std::hypot(f.x(), f.y()), f.z()));
    out.max_thrust_err = std::max(out.max_thrust_err, std::abs(f.norm() - s[1].thrust_mps2));
    out.max_axis_err =
        std::max(out.max_axis_err, std::acos(std::clamp(f.normalized().dot(r.col(2)), -1.0, 1.0)));
  }
  return out;
}

PlannerLimits tracked_s1000() { return PlannerLimits::from_vehicle(s1000(9.5)); }

// The drag flown through the plan holds the tilt, thrust and axis within tolerance, and the
// oracle finds no violated limit and no junction jump.
void expect_flown_within_limits(const Trajectory& tr, const PlannerLimits& l, const Flown& f) {
  EXPECT_LE(f.max_tilt, l.max_tilt_rad + 1e-5);
  EXPECT_LT(f.max_thrust_err, 5e-4);
  EXPECT_LT(f.max_axis_err, 5e-5);
  oracle::Oracle o(tr, l);
  o.check_dense();
  EXPECT_EQ(o.report().violations, 0) << o.summary();
  EXPECT_TRUE(o.agreement_ok()) << o.summary();
  const oracle::JunctionReport jr = o.check_junctions();
  EXPECT_EQ(jr.jumps, 0) << jr.first;
}

}  // namespace

// The headwind case of issue 11: hover in a 10 m/s wind from the north, then 150 m north
// into it. Holding the drag of the start (at rest), the plan accelerates to the 9 m/s cruise
// speed, where the air speed is 19 m/s and the drag 3.6 times the held one: flown, it needs
// far more than the 35 deg tilt limit. With the drag modelled at its planned air velocity
// the plan stays within the limit (the drag and tilt computed independently here).

TEST(PlanningDrag, HeadwindAccelerationStaysWithinTheTiltLimitOnlyWithTheModel) {
  const VehicleParams veh = s1000(9.5);
  const PlannerLimits l = tracked_s1000();
  const Vec3 c = drag_coeff_per_m(veh);
  const Vec3 wind(0, -10, 0);
  const std::vector<Vec3> w = {Vec3(0, 0, 30), Vec3(0, 150, 30)};
  // The drag at rest, level (u = -w in body axes = world axes).
  const Vec3 s_rest = drag_here(c, wind, Vec3::Zero(), Vec3::Zero(), Mat3::Identity());
  DisturbanceEstimate held;
  held.drag_accel_mps2 = s_rest;
  held.wind_mps = wind;
  auto old_plan = std::make_unique<Trajectory>();
  ASSERT_TRUE(ok(test_support::plan_route(w, l, old_plan.get(), held)));
  const Flown fo = fly(*old_plan, c, wind, Vec3::Zero());
  EXPECT_GT(fo.max_tilt, l.max_tilt_rad + 0.1) << fo.max_tilt;  // above the limit by > 5.7 deg

  DisturbanceEstimate modelled;  // the pure model: drag_accel = ref = 0
  modelled.wind_mps = wind;
  modelled.drag_coeff_per_m = c;
  auto new_plan = std::make_unique<Trajectory>();
  ASSERT_TRUE(ok(test_support::plan_route(w, l, new_plan.get(), modelled)));
  const Flown fn = fly(*new_plan, c, wind, Vec3::Zero());
  EXPECT_LE(fn.max_tilt, l.max_tilt_rad + 1e-5) << fn.max_tilt;
  // The planned thrust vector is a - g - s with this drag: magnitude and direction.
  EXPECT_LT(fn.max_thrust_err, 5e-4);
  EXPECT_LT(fn.max_axis_err, 5e-5);
  std::printf(
      "headwind: held-drag plan flown tilt %.2f deg, drag-aware %.2f deg (limit %.2f deg), %.2f s vs %.2f "
      "s\n",
      fo.max_tilt * 180.0 / kPi, fn.max_tilt * 180.0 / kPi, l.max_tilt_rad * 180.0 / kPi,
      old_plan->duration(), new_plan->duration());
  EXPECT_GT(new_plan->duration(), old_plan->duration());
}

// Turns, a climb and a crosswind with the model and a residual (a vertical mass error and a
// constant extra force): the thrust vector and tilt by the independent drag, and the oracle
// (numerical differentiation of position and attitude: body rate = derivative of the attitude,
// so the chain rule of s' is right; every limit holds) with zero violations.
TEST(PlanningDrag, RouteWithTurnsMatchesTheIndependentDragAndTheOracle) {
  const VehicleParams veh = s1000(9.5);
  const PlannerLimits l = tracked_s1000();
  const std::vector<Vec3> w = {Vec3(0, 0, 20), Vec3(80, 0, 25), Vec3(80, 70, 25), Vec3(20, 120, 35),
                               Vec3(-30, 90, 30)};
  DisturbanceEstimate d;
  d.time_s = 3.0;
  d.wind_mps = Vec3(4.0, -5.0, 0.3);
  d.drag_coeff_per_m = drag_coeff_per_m(veh);
  d.drag_accel_mps2 = Vec3(0.3, -0.2, 0.5);  // the estimate's part beyond the model ...
  d.drag_model_ref_mps2 = Vec3::Zero();      // ... with the reference at zero
  auto tr = std::make_unique<Trajectory>();
  ASSERT_TRUE(ok(test_support::plan_route(w, l, tr.get(), d)));
  const Flown f = fly(*tr, d.drag_coeff_per_m, d.wind_mps, d.drag_accel_mps2, 0.005);
  expect_flown_within_limits(*tr, l, f);
}

// with_drag_model: at the state the estimate was made at, the planned drag is the estimate
// (a moving, accelerating start; the residual beyond the model is kept).
TEST(PlanningDrag, WithDragModelReproducesTheEstimateAtItsState) {
  const VehicleParams veh = s1000(9.5);
  DisturbanceEstimate est;
  est.time_s = 12.0;
  est.wind_mps = Vec3(-3, 6, 0);
  est.drag_accel_mps2 = Vec3(0.8, -1.1, 0.35);
  const Vec3 v0(4, 1, 0.5), a0(0.5, -0.3, 0.1);
  const double yaw = 0.4;
  const DisturbanceEstimate d = with_drag_model(est, drag_coeff_per_m(veh), v0, a0, yaw);
  ASSERT_TRUE(ok(d.validate()));
  EXPECT_TRUE(d.has_drag_model());
  // Flatness at that state with the estimate held (no model) gives the attitude R0; the model
  // through d at (v0, R0) is then the estimate.
  Kinematics k{Vec3::Zero(), v0, a0, Vec3::Zero(), Vec3(std::cos(yaw), std::sin(yaw), 0), Vec3::Zero()};
  TrajectorySample s;
  flatness(k, est, est.time_s, &s);
  const Mat3 r0 = s.attitude.toRotationMatrix();
  const Vec3 at_state = d.drag_accel_at(est.time_s, v0, r0);
  EXPECT_LT((at_state - est.drag_accel_mps2).norm(), 1e-12);
  // And flatness with the model at that state has the same attitude (the fixed point is there).
  TrajectorySample sm;
  flatness(k, d, est.time_s, &sm);
  EXPECT_LT((sm.attitude.toRotationMatrix() - r0).norm(), 1e-9);
  EXPECT_NEAR(sm.thrust_mps2, s.thrust_mps2, 1e-9);
  // Elsewhere the independent drag at the sampled attitude is what flatness used.
  const Vec3 v1(9, -2, 1);
  Kinematics k1{Vec3::Zero(), v1, a0, Vec3::Zero(), Vec3(1, 0, 0), Vec3::Zero()};
  flatness(k1, d, est.time_s, &sm);
  const Mat3 r1 = sm.attitude.toRotationMatrix();
  const Vec3 s1 =
      drag_here(d.drag_coeff_per_m, d.wind_mps, d.drag_accel_mps2 - d.drag_model_ref_mps2, v1, r1);
  const Vec3 f1 = a0 + Vec3(0, 0, kGravity) - s1;
  EXPECT_NEAR(f1.norm(), sm.thrust_mps2, 1e-9);
  EXPECT_LT((f1.normalized() - r1.col(2)).norm(), 1e-9);
}

// Bad coefficients are refused by name; planning with the model allocates nothing.
TEST(PlanningDrag, BadCoefficientsAreRefusedAndPlanningAllocatesNothing) {
  DisturbanceEstimate d;
  d.drag_coeff_per_m = Vec3(0.02, -0.01, 0.03);
  Status s = d.validate();
  EXPECT_FALSE(s.is_ok());
  EXPECT_NE(std::string(s.message()).find("disturbance.drag_coeff_per_m"), std::string::npos) << s.message();
  d.drag_coeff_per_m = Vec3(0.02, std::nan(""), 0.03);
  EXPECT_FALSE(d.validate().is_ok());
  d.drag_coeff_per_m = Vec3(0.02, 0.02, 0.04);
  d.drag_model_ref_mps2 = Vec3(0, std::numeric_limits<double>::infinity(), 0);
  s = d.validate();
  EXPECT_NE(std::string(s.message()).find("disturbance.drag_model_ref_mps2"), std::string::npos)
      << s.message();

  const PlannerLimits l = tracked_s1000();
  d = DisturbanceEstimate{};
  d.wind_mps = Vec3(3, -6, 0);
  d.drag_coeff_per_m = drag_coeff_per_m(s1000(9.5));
  Planner planner(l);
  auto tr = std::make_unique<Trajectory>();
  const Vec3 w[4] = {Vec3(0, 0, 20), Vec3(60, 0, 20), Vec3(60, 50, 25), Vec3(0, 80, 20)};
  ASSERT_TRUE(ok(planner.plan(w, 4, StartState::at_rest(w[0], 0.0), d, nullptr, tr.get())));  // warm
  std::size_t n = 0;
  {
    urbanflight::testing::AllocationScope scope;
    const Status st = planner.plan(w, 4, StartState::at_rest(w[0], 0.0), d, nullptr, tr.get());
    TrajectorySample smp;
    tr->sample(0.5 * tr->duration(), &smp);
    n = scope.allocations();
    EXPECT_TRUE(st.is_ok());
  }
  EXPECT_EQ(n, 0u);
}

// A strong air vorticity with a large drag: the mission's first plan of Monte Carlo run 431
// (seed 1: true drag 1.48x nominal in an 8.9 m/s wind; the planner's coefficients 1.5x the
// S1000's, the wind re-derived around the measured drag, the vorticity at the planning cap of
// half the body-rate limit). The drag model's rate at a leg's full acceleration,
// 2 max(c) (v + |w|) a, is more than the jerk budget 0.8 (omega - |vorticity|) f the rate limit
// leaves, so the legs were refused ("leaves -0.3 m/s^3 of jerk authority") and the mission flew a
// plan without the model into the headwind (6.9 m behind). The leg now accelerates less instead:
// it plans, holds every limit by the oracle and the tilt limit with the independent drag.
TEST(PlanningDrag, StrongVorticityLowersTheAccelerationInsteadOfRefusingTheLeg) {
  const PlannerLimits l = tracked_s1000();
  const std::vector<Vec3> w = {Vec3(-190, -125, 25),     Vec3(-205.96, -65.71, 29), Vec3(-149.96, 10.29, 29),
                               Vec3(-101.96, 42.29, 29), Vec3(34.04, 46.29, 29),    Vec3(82.04, 82.29, 37),
                               Vec3(142.04, 122.29, 37), Vec3(190, 120, 35)};
  DisturbanceEstimate d;
  d.time_s = 2.0;
  d.wind_mps = Vec3(4.739, -6.811, -0.665);
  d.air_angular_velocity_radps = Vec3(1.087, 0.506, -0.040);
  d.drag_coeff_per_m = 1.5 * drag_coeff_per_m(s1000(9.5));
  d.drag_accel_mps2 = Vec3(0.900, -2.153, 0.890);
  d.drag_model_ref_mps2 = Vec3(0.890, -2.127, 0.047);
  ASSERT_TRUE(ok(d.validate()));
  // The case: the drag rate at the full acceleration authority exceeds the rate-derived jerk
  // budget (4 m/s^2 is below every leg's thrust/tilt acceleration limit here).
  const double budget = 0.98 * l.max_body_rate_radps - d.air_angular_velocity_radps.norm();
  const double rate_per_accel = 2.0 * d.drag_coeff_per_m.maxCoeff() * (l.max_speed_mps + d.wind_mps.norm());
  EXPECT_GT(rate_per_accel * 4.0, 0.8 * budget * kGravity);
  auto tr = std::make_unique<Trajectory>();
  const Status st = test_support::plan_route(w, l, tr.get(), d);
  ASSERT_TRUE(ok(st)) << st.message();
  const Flown f = fly(*tr, d.drag_coeff_per_m, d.wind_mps, d.drag_accel_mps2 - d.drag_model_ref_mps2, 0.005);
  expect_flown_within_limits(*tr, l, f);
  std::printf("strong vorticity: %.2f s over %d segments\n", tr->duration(), tr->segment_count());
}
