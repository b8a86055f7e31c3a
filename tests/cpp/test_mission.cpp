// The mission's C++ pieces: PlannedReference samples exactly what the planner's
// Trajectory samples (and allocates nothing), the closed loop follows a planned
// trajectory through it, and OccupancyObstacles makes the planner keep corner
// triangles clear of the inflated buildings.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "alloc_counter.hpp"
#include "urbanflight/control/tracking_controller.hpp"
#include "urbanflight/environment/city.hpp"
#include "urbanflight/environment/occupancy.hpp"
#include "urbanflight/planning/planner.hpp"
#include "urbanflight/sim/closed_loop.hpp"
#include "urbanflight/sim/occupancy_obstacles.hpp"
#include "urbanflight/sim/planned_reference.hpp"
#include "urbanflight/vehicle/presets.hpp"

namespace urbanflight {
namespace {

PlannerLimits mission_limits(const VehicleParams& v) {
  PlannerLimits l = PlannerLimits::from_vehicle(v, TrackingMargins::none());
  l.max_tilt_rad = 35.0 * kPi / 180.0;
  l.max_speed_mps = 10.0;
  l.max_thrust_mps2 *= 0.7;
  return l;
}

}  // namespace

TEST(PlannedReference, MatchesTrajectorySamplingAndAllocatesNothing) {
  const VehicleParams v = s1000();
  Planner planner(mission_limits(v));
  auto traj = std::make_unique<Trajectory>();
  const Vec3 w[] = {Vec3(0, 0, 20), Vec3(40, 0, 20), Vec3(40, 30, 25)};
  ASSERT_TRUE(
      planner.plan(w, 3, StartState::at_rest(w[0], 0.0), DisturbanceEstimate{}, nullptr, traj.get()).is_ok());
  PlannedReference ref;
  ASSERT_TRUE(ref.assign(*traj).is_ok());
  EXPECT_DOUBLE_EQ(ref.duration(), traj->duration());
  testing::AllocationScope scope;
  for (int i = 0; i <= 200; ++i) {
    const double t = traj->duration() * i / 200.0;
    TrajectorySample s;
    traj->sample(t, &s);
    ReferenceSample r;
    ref.sample(t, &r);
    EXPECT_LT((r.position_m - s.position_m).norm(), 1e-12);
    EXPECT_LT((r.velocity_mps - s.velocity_mps).norm(), 1e-12);
    EXPECT_LT((r.acceleration_mps2 - s.acceleration_mps2).norm(), 1e-12);
    EXPECT_DOUBLE_EQ(r.yaw_rad, s.euler_rad.z());
    EXPECT_TRUE(std::isfinite(r.yaw_rate_radps));
    EXPECT_LT(std::abs(r.yaw_rate_radps), 2.0);
  }
  EXPECT_EQ(scope.allocations(), 0u);
}

TEST(PlannedReference, ClosedLoopFollowsAPlannedTrajectory) {
  const VehicleParams v = s1000();
  Planner planner(mission_limits(v));
  auto traj = std::make_unique<Trajectory>();
  const Vec3 w[] = {Vec3(0, 0, 20), Vec3(60, 0, 20), Vec3(60, 50, 20)};
  ASSERT_TRUE(
      planner.plan(w, 3, StartState::at_rest(w[0], 0.0), DisturbanceEstimate{}, nullptr, traj.get()).is_ok());
  PlannedReference ref;
  ASSERT_TRUE(ref.assign(*traj).is_ok());
  ClosedLoopConfig c;
  c.vehicle = v;
  c.controller = default_tracking_params(v, ControlMode::kAdaptive, 1.0);
  ConstantWind wind(Vec3(3.0, 2.0, 0.0));
  ClosedLoop loop;
  ASSERT_TRUE(loop.configure(c, &wind).is_ok());
  ASSERT_TRUE(loop.reset(w[0], Vec3::Zero(), 0.0).is_ok());
  loop.set_reference(&ref, 0.0);
  ASSERT_TRUE(loop.run_until(ref.duration() + 3.0, nullptr).is_ok());
  EXPECT_LT((loop.state().position_m - w[2]).norm(), 0.5);
  EXPECT_LT(loop.metrics().rms_position_error_m, 0.5);
  EXPECT_LT(loop.metrics().max_tilt_rad, 40.0 * kPi / 180.0);
}

TEST(OccupancyObstacles, AgreesWithTheMapAndKeepsTurnsOffBuildings) {
  // One building inside the corner of an L route: the corner triangle would cut it.
  Building b;
  b.centre_xy_m = Vec2(30.0, 12.0);
  b.half_size_xy_m = Vec2(4.0, 4.0);
  b.height_m = 40.0;
  City city;
  ASSERT_TRUE(City::create({b}, &city).is_ok());
  OccupancyMap map;
  OccupancyParams p;
  p.map_margin_m = 80.0;  // the route must lie inside the map (outside counts as blocked)
  ASSERT_TRUE(map.build(city, p).is_ok());
  const OccupancyObstacles obs(&map);
  EXPECT_FALSE(obs.point_free(Vec3(30, 12, 20)));
  EXPECT_TRUE(obs.point_free(Vec3(0, -20, 20)));
  EXPECT_FALSE(obs.triangle_free(Vec3(20, 0, 20), Vec3(40, 0, 20), Vec3(40, 20, 20)));
  EXPECT_TRUE(obs.triangle_free(Vec3(0, -20, 20), Vec3(10, -20, 20), Vec3(10, -10, 20)));

  const VehicleParams v = s1000();
  Planner planner(mission_limits(v));
  auto traj = std::make_unique<Trajectory>();
  const Vec3 w[] = {Vec3(-20, 0, 20), Vec3(40, 0, 20), Vec3(40, 40, 20)};
  ASSERT_TRUE(
      planner.plan(w, 3, StartState::at_rest(w[0], 0.0), DisturbanceEstimate{}, &obs, traj.get()).is_ok());
  // Without the query the turn cuts through the inflated building.
  auto cut = std::make_unique<Trajectory>();
  ASSERT_TRUE(
      planner.plan(w, 3, StartState::at_rest(w[0], 0.0), DisturbanceEstimate{}, nullptr, cut.get()).is_ok());
  int blocked = 0;
  for (int i = 0; i <= 400; ++i) {
    TrajectorySample s;
    cut->sample(cut->duration() * i / 400.0, &s);
    blocked += map.occupied(s.position_m) ? 1 : 0;
  }
  EXPECT_GT(blocked, 0);
  for (int i = 0; i <= 400; ++i) {
    TrajectorySample s;
    traj->sample(traj->duration() * i / 400.0, &s);
    EXPECT_FALSE(map.occupied(s.position_m)) << "t index " << i << " at " << s.position_m.transpose();
  }
}

}  // namespace urbanflight
