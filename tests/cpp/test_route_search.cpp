// Occupancy map and A* route search: the map is conservative, routes go around
// walls, blocked or enclosed goals give clear errors.
#include <gtest/gtest.h>

#include <random>
#include <string>

#include "urbanflight/environment/occupancy.hpp"
#include "urbanflight/environment/route_search.hpp"

namespace urbanflight {
namespace {

City city_of(std::vector<Building> b) {
  City c;
  EXPECT_TRUE(City::create(std::move(b), &c).is_ok());
  return c;
}

Building box(double cx, double cy, double hx, double hy, double h) {
  Building b;
  b.centre_xy_m = Vec2(cx, cy);
  b.half_size_xy_m = Vec2(hx, hy);
  b.height_m = h;
  return b;
}

void expect_route_free(const OccupancyMap& map, const std::vector<Vec3>& w) {
  for (std::size_t i = 1; i < w.size(); ++i) EXPECT_TRUE(map.segment_free(w[i - 1], w[i])) << i;
}

}  // namespace

TEST(OccupancyMap, FreePointsKeepTheInflationFromEveryBuilding) {
  const City city = City::default_city();
  OccupancyMap map;
  OccupancyParams p;
  p.inflation_m = 3.0;
  ASSERT_TRUE(map.build(city, p).is_ok());
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> xy(-200, 200), z(0, 80);
  int free_points = 0;
  for (int k = 0; k < 20000; ++k) {
    const Vec3 q(xy(rng), xy(rng), z(rng));
    if (map.occupied(q)) continue;
    ++free_points;
    EXPECT_GE(city.distance_to_nearest_building(q), p.inflation_m - 1e-9) << q.transpose();
    EXPECT_GE(q.z(), p.ground_clearance_m);
  }
  EXPECT_GT(free_points, 5000);
}

TEST(OccupancyMap, BlocksInflatedBuildingsGroundCeilingAndOffMap) {
  const City city = city_of({box(0, 0, 10, 10, 30)});
  OccupancyMap map;
  OccupancyParams p;
  p.inflation_m = 2.0;
  p.resolution_m = 1.0;
  ASSERT_TRUE(map.build(city, p).is_ok());
  EXPECT_TRUE(map.occupied(Vec3(0, 0, 10)));      // inside
  EXPECT_TRUE(map.occupied(Vec3(11.5, 0, 10)));   // within the inflation
  EXPECT_TRUE(map.occupied(Vec3(0, 0, 31.5)));    // just over the roof
  EXPECT_FALSE(map.occupied(Vec3(0, 0, 34.0)));   // well over the roof
  EXPECT_FALSE(map.occupied(Vec3(15.0, 0, 10)));  // in the street
  EXPECT_TRUE(map.occupied(Vec3(15.0, 0, 1.0)));  // below the ground clearance
  EXPECT_TRUE(map.occupied(Vec3(15.0, 0, 500)));  // above the ceiling
  EXPECT_TRUE(map.occupied(Vec3(5000, 0, 10)));   // off the map
  EXPECT_TRUE(map.occupied(Vec3(0, std::numeric_limits<double>::quiet_NaN(), 10)));
  EXPECT_FALSE(map.segment_free(Vec3(-20, 0, 10), Vec3(20, 0, 10)));
  EXPECT_TRUE(map.segment_free(Vec3(-20, 20, 10), Vec3(20, 20, 10)));
  // A corner triangle whose interior cuts the building is not free even though
  // its edges are.
  EXPECT_FALSE(map.triangle_free(Vec3(-20, 15, 10), Vec3(20, 15, 10), Vec3(0, -40, 10)));
  EXPECT_TRUE(map.triangle_free(Vec3(-20, 15, 10), Vec3(20, 15, 10), Vec3(0, 30, 10)));
}

TEST(OccupancyMap, RejectsBadParameters) {
  OccupancyMap map;
  OccupancyParams p;
  p.resolution_m = 0.0;
  Status s = map.build(City::default_city(), p);
  EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
  EXPECT_NE(std::string(s.message()).find("resolution_m"), std::string::npos);
  p = OccupancyParams{};
  p.ceiling_m = 1.0;
  EXPECT_NE(std::string(map.build(City::default_city(), p).message()).find("ceiling_m"), std::string::npos);
}

TEST(RouteSearch, GoesAroundAWall) {
  // A wall taller than the ceiling from y = -60 to y = 60 between start and goal.
  const City city = city_of({box(0, 0, 2, 60, 200), box(-100, -100, 1, 1, 1), box(100, 100, 1, 1, 1)});
  OccupancyMap map;
  ASSERT_TRUE(map.build(city, OccupancyParams{}).is_ok());
  const Vec3 start(-40, 0, 20), goal(40, 0, 20);
  RouteSearchResult r;
  const Status s = find_route(map, start, goal, RouteSearchParams{}, &r);
  ASSERT_TRUE(s.is_ok()) << s.message();
  ASSERT_GE(r.waypoints_m.size(), 3u);
  EXPECT_EQ(r.waypoints_m.front(), start);
  EXPECT_EQ(r.waypoints_m.back(), goal);
  expect_route_free(map, r.waypoints_m);
  // It must pass the end of the wall: the shortest detour is 2 sqrt(40^2 + 63^2) ~ 149 m.
  double max_abs_y = 0;
  for (const Vec3& w : r.waypoints_m) max_abs_y = std::max(max_abs_y, std::abs(w.y()));
  EXPECT_GT(max_abs_y, 60.0);
  EXPECT_GT(r.pruned_length_m, 2 * std::hypot(40.0, 63.0) - 1.0);
  EXPECT_LT(r.pruned_length_m, 1.35 * 2 * std::hypot(40.0, 63.0));
  EXPECT_LE(r.pruned_length_m, r.raw_length_m + 1e-9);
}

TEST(RouteSearch, StraightLineWhenVisible) {
  const City city = city_of({box(0, 0, 5, 5, 20)});
  OccupancyMap map;
  ASSERT_TRUE(map.build(city, OccupancyParams{}).is_ok());
  RouteSearchResult r;
  ASSERT_TRUE(find_route(map, Vec3(-30, 20, 15), Vec3(30, 20, 15), RouteSearchParams{}, &r).is_ok());
  EXPECT_EQ(r.waypoints_m.size(), 2u);
}

TEST(RouteSearch, EnclosedGoalIsInfeasible) {
  // Four tall walls around the goal.
  const City city = city_of({box(0, 20, 22, 2, 200), box(0, -20, 22, 2, 200), box(20, 0, 2, 22, 200),
                             box(-20, 0, 2, 22, 200), box(-80, -80, 1, 1, 1), box(80, 80, 1, 1, 1)});
  OccupancyMap map;
  ASSERT_TRUE(map.build(city, OccupancyParams{}).is_ok());
  RouteSearchResult r;
  const Status s = find_route(map, Vec3(-60, -60, 20), Vec3(0, 0, 20), RouteSearchParams{}, &r);
  EXPECT_EQ(s.code(), StatusCode::kInfeasible);
  EXPECT_NE(std::string(s.message()).find("unreachable"), std::string::npos) << s.message();
}

TEST(RouteSearch, GoalInsideBuildingIsInvalidInput) {
  const City city = City::default_city();
  OccupancyMap map;
  ASSERT_TRUE(map.build(city, OccupancyParams{}).is_ok());
  const Building& b = city.buildings().front();
  RouteSearchResult r;
  const Vec3 inside(b.centre_xy_m.x(), b.centre_xy_m.y(), 0.5 * b.height_m);
  Status s = find_route(map, Vec3(-195, -195, 20), inside, RouteSearchParams{}, &r);
  EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
  EXPECT_NE(std::string(s.message()).find("goal"), std::string::npos);
  s = find_route(map, inside, Vec3(-195, -195, 20), RouteSearchParams{}, &r);
  EXPECT_NE(std::string(s.message()).find("start"), std::string::npos);
}

TEST(RouteSearch, CrossesTheDefaultCity) {
  const City city = City::default_city();
  OccupancyMap map;
  ASSERT_TRUE(map.build(city, OccupancyParams{}).is_ok());
  RouteSearchResult r;
  const Vec3 start(-200, -200, 20), goal(195, 190, 30);
  const Status s = find_route(map, start, goal, RouteSearchParams{}, &r);
  ASSERT_TRUE(s.is_ok()) << s.message();
  expect_route_free(map, r.waypoints_m);
  EXPECT_LE(r.waypoints_m.size(), 20u);
  EXPECT_GE(r.pruned_length_m, (goal - start).norm() - 1e-9);
  for (const Vec3& w : r.waypoints_m) EXPECT_GE(city.distance_to_nearest_building(w), 3.0 - 1e-9);
}

}  // namespace urbanflight
