// PlannerLimits::from_vehicle's tracking margins (docs/planner.md, "Defaults that track"):
// the limits it gives, against the vehicle's own numbers, the margins' validation, and a
// planned route whose sampled tilt, thrust and rates stay within the reserved limits,
// computed here from the vehicle and the documented margins (not from the planner's limits).
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "planning_test_support.hpp"
#include "urbanflight/planning/planner.hpp"
#include "urbanflight/vehicle/presets.hpp"

using namespace urbanflight;
using namespace urbanflight;
using test_support::ok;
using test_support::plan_route;

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// The rotors' total thrust per unit mass [m/s^2], from the vehicle's fields.
double rotor_thrust_mps2(const VehicleParams& v) { return v.rotor_count * v.rotor_thrust_max_n / v.mass_kg; }

TEST(PlannerMargins, DefaultsReserveTheDocumentedAuthority) {
  const VehicleParams v = s1000(9.5);
  const PlannerLimits l = PlannerLimits::from_vehicle(v);
  ASSERT_TRUE(ok(l.validate()));
  // The documented defaults: 10 deg of tilt, 30 % of thrust, 20 % of every rate limit, 9 m/s.
  EXPECT_NEAR(l.max_tilt_rad, v.max_tilt_rad - 10.0 * kDeg, 1e-12);
  EXPECT_NEAR(l.max_thrust_mps2, 0.7 * rotor_thrust_mps2(v), 1e-12);
  EXPECT_NEAR(l.max_body_rate_radps, 0.8 * v.max_body_rate_radps, 1e-12);
  EXPECT_NEAR(l.max_roll_accel_radps2, 0.8 * v.max_angular_accel_radps2, 1e-12);
  EXPECT_NEAR(l.max_yaw_rate_radps, 0.8 * v.max_yaw_rate_radps, 1e-12);
  EXPECT_NEAR(l.max_yaw_accel_radps2, 0.8 * v.max_yaw_accel_radps2, 1e-12);
  EXPECT_DOUBLE_EQ(l.max_speed_mps, 9.0);
  EXPECT_DOUBLE_EQ(l.min_thrust_mps2, v.rotor_count * v.rotor_thrust_min_n / v.mass_kg);
  EXPECT_TRUE(std::isinf(l.max_accel_mps2));
  EXPECT_TRUE(std::isinf(l.max_jerk_mps3));
}

TEST(PlannerMargins, NoneGivesTheVehicleLimits) {
  const VehicleParams v = s1000(9.5);
  const PlannerLimits l = PlannerLimits::from_vehicle(v, TrackingMargins::none());
  EXPECT_DOUBLE_EQ(l.max_tilt_rad, v.max_tilt_rad);
  EXPECT_DOUBLE_EQ(l.max_thrust_mps2, rotor_thrust_mps2(v));
  EXPECT_DOUBLE_EQ(l.max_body_rate_radps, v.max_body_rate_radps);
  EXPECT_DOUBLE_EQ(l.max_roll_accel_radps2, v.max_angular_accel_radps2);
  EXPECT_DOUBLE_EQ(l.max_yaw_rate_radps, v.max_yaw_rate_radps);
  EXPECT_DOUBLE_EQ(l.max_yaw_accel_radps2, v.max_yaw_accel_radps2);
  EXPECT_DOUBLE_EQ(l.max_speed_mps, PlannerLimits{}.max_speed_mps);
}

TEST(PlannerMargins, OverridesApplyFieldByField) {
  const VehicleParams v = s1000(9.5);
  TrackingMargins m;
  m.tilt_reserve_rad = 5.0 * kDeg;
  m.thrust_fraction = 0.85;
  m.rate_fraction = 0.5;
  m.max_speed_mps = 12.0;
  ASSERT_TRUE(ok(m.validate()));
  const PlannerLimits l = PlannerLimits::from_vehicle(v, m);
  EXPECT_NEAR(l.max_tilt_rad, v.max_tilt_rad - 5.0 * kDeg, 1e-12);
  EXPECT_NEAR(l.max_thrust_mps2, 0.85 * rotor_thrust_mps2(v), 1e-12);
  EXPECT_NEAR(l.max_yaw_accel_radps2, 0.5 * v.max_yaw_accel_radps2, 1e-12);
  EXPECT_DOUBLE_EQ(l.max_speed_mps, 12.0);
}

TEST(PlannerMargins, BadMarginsNameTheField) {
  struct Case {
    double TrackingMargins::*field;
    double value;
    const char* name;
  };
  const double nan = std::nan("");
  const double inf = INFINITY;
  const Case cases[] = {
      {&TrackingMargins::tilt_reserve_rad, -0.01, "margins.tilt_reserve_rad"},
      {&TrackingMargins::tilt_reserve_rad, nan, "margins.tilt_reserve_rad"},
      {&TrackingMargins::tilt_reserve_rad, 2.0, "margins.tilt_reserve_rad"},
      {&TrackingMargins::thrust_fraction, 0.0, "margins.thrust_fraction"},
      {&TrackingMargins::thrust_fraction, 1.01, "margins.thrust_fraction"},
      {&TrackingMargins::thrust_fraction, nan, "margins.thrust_fraction"},
      {&TrackingMargins::rate_fraction, -1.0, "margins.rate_fraction"},
      {&TrackingMargins::rate_fraction, inf, "margins.rate_fraction"},
      {&TrackingMargins::max_speed_mps, 0.0, "margins.max_speed_mps"},
      {&TrackingMargins::max_speed_mps, nan, "margins.max_speed_mps"},
  };
  for (const Case& c : cases) {
    TrackingMargins m;
    m.*(c.field) = c.value;
    const Status s = m.validate();
    ASSERT_FALSE(s.is_ok()) << c.name << " = " << c.value;
    EXPECT_NE(std::string(s.message()).find(c.name), std::string::npos) << s.message();
  }
  TrackingMargins no_cap;
  no_cap.max_speed_mps = inf;  // infinity: no speed cap
  EXPECT_TRUE(ok(no_cap.validate()));
  // Margins that leave no tilt or no hover thrust give limits that validate() refuses.
  TrackingMargins all_tilt;
  all_tilt.tilt_reserve_rad = s1000(9.5).max_tilt_rad;
  ASSERT_TRUE(ok(all_tilt.validate()));
  const Status s1 = PlannerLimits::from_vehicle(s1000(9.5), all_tilt).validate();
  EXPECT_NE(std::string(s1.message()).find("limits.max_tilt_rad"), std::string::npos) << s1.message();
  TrackingMargins weak;
  weak.thrust_fraction = 0.4;  // 0.4 x 21.05 m/s^2 < g
  const Status s2 = PlannerLimits::from_vehicle(s1000(9.5), weak).validate();
  EXPECT_NE(std::string(s2.message()).find("limits.max_thrust_mps2"), std::string::npos) << s2.message();
}

// A route planned with the default limits keeps the reserve: its sampled tilt, thrust,
// body rate and speed stay within the vehicle's limits less the documented margins.
TEST(PlannerMargins, PlannedRouteKeepsTheReserve) {
  const VehicleParams v = s1000(9.5);
  const std::vector<Vec3> w = {{0, 0, 20}, {80, 0, 20}, {80, 60, 25}, {10, 90, 25}, {-20, 20, 30}};
  auto tr = std::make_unique<Trajectory>();
  ASSERT_TRUE(ok(plan_route(w, PlannerLimits::from_vehicle(v), tr.get())));
  const double tilt_cap = v.max_tilt_rad - 10.0 * kDeg;
  const double thrust_cap = 0.7 * rotor_thrust_mps2(v);
  const double rate_cap = 0.8 * v.max_body_rate_radps;
  double tilt = 0.0, thrust = 0.0, rate = 0.0, speed = 0.0;
  TrajectorySample s;
  const int n = 20000;
  for (int i = 0; i <= n; ++i) {
    tr->sample(tr->duration() * i / n, &s);
    // Tilt from the attitude's body z axis (independent of the sample's tilt field).
    const Vec3 e3 = s.attitude.toRotationMatrix().col(2);
    tilt = std::max(tilt, std::acos(std::min(1.0, e3.z())));
    thrust = std::max(thrust, s.thrust_mps2);
    rate = std::max(rate, s.body_rate_radps.norm());
    speed = std::max(speed, s.velocity_mps.norm());
  }
  EXPECT_LE(tilt, tilt_cap * (1.0 + 1e-9));
  EXPECT_LE(thrust, thrust_cap * (1.0 + 1e-9));
  EXPECT_LE(rate, rate_cap * (1.0 + 1e-9));
  EXPECT_LE(speed, 9.0 * (1.0 + 1e-9));
  // The reserve is used up to the margin, not far below it (a turn banks close to it).
  EXPECT_GT(tilt, tilt_cap - 8.0 * kDeg);
}

}  // namespace
