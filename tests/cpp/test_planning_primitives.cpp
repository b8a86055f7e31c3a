// The start primitives (lateral correction / join, stop) keep every PlannerLimits field,
// checked by the independent oracle (planning_oracle.hpp: numerical derivatives of the
// sampled position and attitude). Regression tests of the fuzz findings
// tests/fuzz/corpus/planner/42072bd05d3b69d6309f5b3f8b58de0606b89420 and
// e67545ce5a91be2db67641e317daf3fb14b86776 (docs/fuzzing.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "planning_oracle.hpp"
#include "planning_test_support.hpp"
#include "urbanflight/planning/planner.hpp"

using namespace urbanflight;
using namespace urbanflight;
using oracle::Oracle;
using test_support::ok;

namespace {

PlannerLimits fuzz_limits(double max_accel_mps2) {
  PlannerLimits l;
  l.min_thrust_mps2 = 0.0;
  l.max_thrust_mps2 = 19.6133;
  l.max_tilt_rad = 0.78539816339744828;
  l.max_body_rate_radps = 3.0;
  l.max_roll_accel_radps2 = 6.0;
  l.max_yaw_rate_radps = 1.0;
  l.max_yaw_accel_radps2 = 2.0;
  l.max_speed_mps = 15.0;
  l.max_accel_mps2 = max_accel_mps2;
  l.max_jerk_mps3 = std::numeric_limits<double>::infinity();
  return l;
}

// Plans; an ok plan is checked densely with the oracle (speed limit: the cap or the start
// speed if larger). Returns the status code.
StatusCode plan_and_check(const PlannerLimits& l, const PlannerOptions& o, const DisturbanceEstimate& d,
                          const Vec3 w[2], const StartState& s) {
  auto tr = std::make_unique<Trajectory>();
  Planner p(l, o);
  const Status st = p.plan(w, 2, s, d, nullptr, tr.get());
  if (!st.is_ok()) return st.code();
  EXPECT_EQ(tr->segment(0).kind, SegmentKind::kLateralCorrection);
  oracle::OracleOptions opt;
  opt.speed_limit_mps = std::max(l.max_speed_mps, s.velocity_mps.norm());
  opt.accel_limit_mps2 = std::max(l.max_accel_mps2, s.acceleration_mps2.norm());
  Oracle orc(*tr, l, opt);
  orc.check_dense();
  const auto& r = orc.report();
  EXPECT_EQ(r.violations, 0) << orc.summary();
  EXPECT_LE(r.speed.value, l.max_speed_mps * (1.0 + 1e-6)) << orc.summary();
  EXPECT_TRUE(orc.agreement_ok()) << orc.summary();
  return StatusCode::kOk;
}

}  // namespace

// Fast start (13.9 m/s, accelerating at 5.2 m/s^2 along its velocity) 3.6 m off a nearly
// vertical 1 mm first leg: the primitive flew 15.21 m/s against the 15 m/s cap.
TEST(StartPrimitive, FastAcceleratingStartKeepsTheSpeedCap) {
  PlannerOptions o;
  o.time_tolerance = 0.019216301960784315;
  o.use_scurve = false;
  DisturbanceEstimate d;
  d.air_angular_velocity_radps = Vec3(-1.5, -1.5, -1.5);
  const Vec3 w[2] = {Vec3(-200, -200, -200), Vec3(-200, -200, -200.00099999930336)};
  StartState s = StartState::at_rest(Vec3(-202.03887975752326, -203, -203), 0.2232661983518085);
  s.velocity_mps = Vec3(-8, -8, -8);
  s.acceleration_mps2 = Vec3(-3, -3, -3);
  // With the fuzz input's vorticity of 2.6 rad/s (0.34 rad/s of the 3 rad/s body-rate
  // budget left for the planner's pitch rate) the acceleration cannot be taken out before
  // the speed passes 15 m/s: refused, not flown above the cap.
  EXPECT_EQ(plan_and_check(fuzz_limits(7.7478431372549013), o, d, w, s), StatusCode::kInfeasible);
  // Without the vorticity the stop primitive is flown, within every limit.
  d.air_angular_velocity_radps.setZero();
  EXPECT_EQ(plan_and_check(fuzz_limits(7.7478431372549013), o, d, w, s), StatusCode::kOk);
}

// Climbing start off a vertical first leg: 15.16 m/s against 15.
TEST(StartPrimitive, ClimbingStartOffAVerticalLegKeepsTheSpeedCap) {
  PlannerOptions o;
  o.time_tolerance = 4.9406564584124654e-324;  // subnormal: every bisection runs to its count
  o.corner_fraction = 4.9406564584124654e-324;
  DisturbanceEstimate d;
  d.time_s = 0.00052992254507958948;
  d.air_angular_velocity_radps = Vec3(-1.5, 1.5, 1.5);
  const Vec3 w[2] = {Vec3(55.686274509803894, 200, 200), Vec3(55.686274509803894, 200, 260)};
  StartState s = StartState::at_rest(Vec3(58.686274509803894, 202.25008149986391, 203), 4.0);
  s.velocity_mps = Vec3(8, 8, 8);
  s.acceleration_mps2 = Vec3(3, 3, 3);
  const PlannerLimits l = fuzz_limits(std::numeric_limits<double>::infinity());
  EXPECT_EQ(plan_and_check(l, o, d, w, s), StatusCode::kInfeasible);
  d.air_angular_velocity_radps.setZero();
  EXPECT_EQ(plan_and_check(l, o, d, w, s), StatusCode::kOk);
}
