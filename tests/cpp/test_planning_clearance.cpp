// Whole-trajectory clearance (planning/clearance.hpp, docs/planner.md "Obstacle
// clearance"): the swept map queries never call a blocked set free, and in the default
// city every blocked leg, turn or replanning primitive is refused while every accepted
// trajectory is clear when sampled every centimetre of path (the independent oracle:
// OccupancyMap::occupied at points), without allocating; a blocked turn becomes a stop.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <random>
#include <vector>

#include "alloc_counter.hpp"
#include "urbanflight/environment/city.hpp"
#include "urbanflight/environment/occupancy.hpp"
#include "urbanflight/environment/route_search.hpp"
#include "urbanflight/planning/clearance.hpp"
#include "urbanflight/planning/planner.hpp"
#include "urbanflight/sim/occupancy_obstacles.hpp"
#include "urbanflight/vehicle/presets.hpp"

namespace urbanflight {
namespace {

const OccupancyMap& city_map() {
  static const OccupancyMap map = [] {
    OccupancyMap m;
    const Status s = m.build(City::default_city(), OccupancyParams{});
    EXPECT_TRUE(s.is_ok()) << s.message();
    return m;
  }();
  return map;
}

PlannerLimits limits() {
  PlannerLimits l = PlannerLimits::from_vehicle(s1000(), TrackingMargins::none());
  l.max_speed_mps = 12.0;
  return l;
}

// First point of the trajectory inside the occupancy, sampled every 1 cm of path (time
// step 0.01 m / speed; speed floored at 0.05 m/s, the planner's rests are points), or
// false when there is none.
bool first_blocked_sample(const Trajectory& t, const OccupancyMap& map, Vec3* where) {
  double time = 0.0;
  TrajectorySample s;
  while (true) {
    t.sample(time, &s);
    if (map.occupied(s.position_m)) {
      *where = s.position_m;
      return true;
    }
    if (time >= t.duration()) return false;
    time = std::min(t.duration(), time + 0.01 / std::max(0.05, s.velocity_mps.norm()));
  }
}

// The chord a -> b sampled every 1 cm.
bool chord_blocked(const OccupancyMap& map, const Vec3& a, const Vec3& b) {
  const int n = std::max(1, int(std::ceil((b - a).norm() / 0.01)));
  for (int k = 0; k <= n; ++k)
    if (map.occupied(a + (b - a) * (double(k) / n))) return true;
  return false;
}

Vec3 random_free_point(std::mt19937_64& rng, const OccupancyMap& map) {
  std::uniform_real_distribution<double> xy(-215.0, 215.0), z(5.0, 70.0);
  for (;;) {
    const Vec3 p(xy(rng), xy(rng), z(rng));
    if (!map.occupied(p)) return p;
  }
}

}  // namespace

TEST(OccupancySwept, SegmentTestNeverCallsABlockedSegmentFree) {
  const OccupancyMap& map = city_map();
  std::mt19937_64 rng(12);
  int free = 0, blocked = 0, disagree = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const Vec3 a = random_free_point(rng, map);
    std::uniform_real_distribution<double> d(-40.0, 40.0);
    const Vec3 b = a + Vec3(d(rng), d(rng), 0.3 * d(rng));
    Vec3 obstacle;
    const bool swept = map.swept_segment_free(a, b, &obstacle);
    const bool sampled_blocked = chord_blocked(map, a, b);
    if (swept) {
      ++free;
      EXPECT_FALSE(sampled_blocked) << a.transpose() << " -> " << b.transpose();
    } else {
      ++blocked;
      disagree += sampled_blocked ? 0 : 1;
      // The reported obstacle is a blocked cell (its top) or a point outside the limits.
      EXPECT_TRUE(map.occupied(obstacle - Vec3(0, 0, 1e-6)) || map.occupied(obstacle));
    }
  }
  EXPECT_GT(free, 50);
  EXPECT_GT(blocked, 50);
  // Exact up to the cells the segment only grazes (a corner clip under 1 cm).
  EXPECT_LE(disagree, blocked / 20);
}

TEST(OccupancySwept, BoxTestIsConservative) {
  const OccupancyMap& map = city_map();
  std::mt19937_64 rng(13);
  int free = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Vec3 c = random_free_point(rng, map);
    std::uniform_real_distribution<double> e(0.0, 3.0);
    const Vec3 lo = c - Vec3(e(rng), e(rng), e(rng)), hi = c + Vec3(e(rng), e(rng), e(rng));
    if (!map.box_free(lo, hi)) continue;
    ++free;
    for (int i = 0; i <= 12; ++i)
      for (int j = 0; j <= 12; ++j)
        for (int k = 0; k <= 4; ++k) {
          const Vec3 p(lo.x() + (hi.x() - lo.x()) * i / 12.0, lo.y() + (hi.y() - lo.y()) * j / 12.0,
                       lo.z() + (hi.z() - lo.z()) * k / 4.0);
          ASSERT_FALSE(map.occupied(p)) << p.transpose();
        }
  }
  EXPECT_GT(free, 50);
}

// Seeded random legs from rest: the trajectory is the chord, so a chord the 1 cm
// samples find blocked must be refused, and every accepted leg is clear at 1 cm.
TEST(Clearance, RandomLegsInTheDefaultCityBlockedRefusedAcceptedClear) {
  const OccupancyMap& map = city_map();
  const OccupancyObstacles obs(&map);
  Planner planner(limits());
  auto traj = std::make_unique<Trajectory>();
  std::mt19937_64 rng(2026);
  int accepted = 0, refused = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const Vec3 w[2] = {random_free_point(rng, map), random_free_point(rng, map)};
    const Status s =
        planner.plan(w, 2, StartState::at_rest(w[0], 0.3), DisturbanceEstimate{}, &obs, traj.get());
    const bool blocked = chord_blocked(map, w[0], w[1]);
    if (s.is_ok()) {
      ++accepted;
      EXPECT_FALSE(blocked) << "accepted a blocked leg " << w[0].transpose() << " -> " << w[1].transpose();
      Vec3 where;
      EXPECT_FALSE(first_blocked_sample(*traj, map, &where)) << "inside at " << where.transpose();
    } else {
      ++refused;
      EXPECT_EQ(s.code(), StatusCode::kInfeasible) << s.message();
      EXPECT_NE(std::strstr(s.message(), "clearance: leg waypoints[0] -> waypoints[1]"), nullptr)
          << s.message();
      EXPECT_NE(std::strstr(s.message(), "inflated occupancy at ("), nullptr) << s.message();
    }
    if (blocked) {
      EXPECT_FALSE(s.is_ok()) << w[0].transpose() << " -> " << w[1].transpose();
    }
  }
  EXPECT_GE(accepted, 5);
  EXPECT_GE(refused, 20);
}

// A* routes (turns at their corners) between random free points: every plan the
// planner accepts is clear at 1 cm, and without the query the same routes' turns and
// legs would not all be.
TEST(Clearance, RoutesWithTurnsAcceptedOnlyWhenClear) {
  const OccupancyMap& map = city_map();
  const OccupancyObstacles obs(&map);
  Planner planner(limits());
  auto traj = std::make_unique<Trajectory>();
  std::mt19937_64 rng(77);
  int accepted = 0, turns = 0;
  for (int trial = 0; trial < 12; ++trial) {
    const Vec3 a = random_free_point(rng, map), b = random_free_point(rng, map);
    RouteSearchResult route;
    if (!find_route(map, a, b, RouteSearchParams{}, &route).is_ok()) continue;
    const std::vector<Vec3>& w = route.waypoints_m;
    if (w.size() < 2 || w.size() > std::size_t(Planner::kDefaultMaxWaypoints)) continue;
    Status s;
    {
      testing::AllocationScope scope;  // accepted plans with turns: no allocation either
      s = planner.plan(w.data(), int(w.size()), StartState::at_rest(w[0], 0.0), DisturbanceEstimate{}, &obs,
                       traj.get());
      EXPECT_EQ(scope.allocations(), 0u);
    }
    if (!s.is_ok()) {
      EXPECT_NE(std::strstr(s.message(), "clearance: "), nullptr) << s.message();
      continue;
    }
    ++accepted;
    for (int i = 0; i < traj->segment_count(); ++i)
      turns += traj->segment(i).kind == SegmentKind::kTurn ? 1 : 0;
    Vec3 where;
    EXPECT_FALSE(first_blocked_sample(*traj, map, &where))
        << "trial " << trial << " inside at " << where.transpose();
  }
  EXPECT_GE(accepted, 6);
  EXPECT_GE(turns, 4);
}

// Replanning primitives: a moving start off the line joins it with a lateral
// correction (or stops first). The trajectory with the query equals the one without
// unless blocked, so: blocked without the query -> refused with it; accepted -> clear.
// Random starts that put the primitive into a building are rare (3 in the first 80 draws
// on x86-64), and which draws they are depends on the last bits of libm and of fused
// multiply-adds (GCC contracts a*b+c into one on aarch64; x86-64 without -mfma has none), so a fixed number of draws
// proved the refusal on one platform and not on another. The test draws at least 80
// starts and then goes on until it has seen every case the required number of times
// (capped, so it ends), which holds on any platform that plans correctly.
TEST(Clearance, ReplanningPrimitivesBlockedRefusedAcceptedClear) {
  const OccupancyMap& map = city_map();
  const OccupancyObstacles obs(&map);
  Planner planner(limits());
  auto traj = std::make_unique<Trajectory>();
  auto bare = std::make_unique<Trajectory>();
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n01(0.0, 1.0);
  int accepted = 0, refused = 0, lateral = 0, blocked = 0;
  constexpr int kMinTrials = 80, kMaxTrials = 2000;
  constexpr int kMinAccepted = 20, kMinLateral = 10, kMinRefused = 3;
  int trial = 0;
  for (; trial < kMaxTrials; ++trial) {
    if (trial >= kMinTrials && accepted >= kMinAccepted && lateral >= kMinLateral && refused >= kMinRefused &&
        blocked >= kMinRefused)
      break;
    const Vec3 w0 = random_free_point(rng, map);
    const Vec3 dir = Vec3(n01(rng), n01(rng), 0.1 * n01(rng)).normalized();
    const Vec3 w[2] = {w0, w0 + 30.0 * dir};
    if (map.occupied(w[1])) continue;
    StartState st;
    st.position_m = w0 + 1.5 * Vec3(n01(rng), n01(rng), 0.3 * n01(rng));
    st.velocity_mps = 4.0 * Vec3(n01(rng), n01(rng), 0.2 * n01(rng));
    st.yaw_rad = std::atan2(st.velocity_mps.y(), st.velocity_mps.x());
    if (map.occupied(st.position_m)) continue;
    const Status sb = planner.plan(w, 2, st, DisturbanceEstimate{}, nullptr, bare.get());
    if (!sb.is_ok()) continue;
    Vec3 where;
    const bool bare_blocked = first_blocked_sample(*bare, map, &where);
    const Status s = planner.plan(w, 2, st, DisturbanceEstimate{}, &obs, traj.get());
    if (bare_blocked) {
      ++blocked;
      EXPECT_FALSE(s.is_ok()) << "accepted a blocked primitive, inside at " << where.transpose();
    }
    if (s.is_ok()) {
      ++accepted;
      lateral += traj->segment(0).kind == SegmentKind::kLateralCorrection ? 1 : 0;
      EXPECT_FALSE(first_blocked_sample(*traj, map, &where)) << "inside at " << where.transpose();
    } else {
      ++refused;
      EXPECT_NE(std::strstr(s.message(), "clearance: "), nullptr) << s.message();
    }
  }
  EXPECT_GE(accepted, kMinAccepted) << trial << " draws";
  EXPECT_GE(lateral, kMinLateral) << trial << " draws";
  EXPECT_GE(refused, kMinRefused) << trial << " draws";
  // Refusals of primitives the oracle finds blocked, not only conservative ones.
  EXPECT_GE(blocked, kMinRefused) << trial << " draws";
}

TEST(Clearance, ReportNamesTheLegAndTheObstacleAndAllocatesNothing) {
  const OccupancyMap& map = city_map();
  const OccupancyObstacles obs(&map);
  Planner planner(limits());
  auto traj = std::make_unique<Trajectory>();
  // The route straight across the city.
  const Vec3 w[2] = {Vec3(-190, -125, 25), Vec3(190, 120, 35)};
  Status s;
  {
    testing::AllocationScope scope;
    s = planner.plan(w, 2, StartState::at_rest(w[0], 0.0), DisturbanceEstimate{}, &obs, traj.get());
    EXPECT_EQ(scope.allocations(), 0u);
  }
  ASSERT_FALSE(s.is_ok());
  EXPECT_EQ(s.code(), StatusCode::kInfeasible);
  EXPECT_NE(std::strstr(s.message(), "leg waypoints[0] -> waypoints[1]"), nullptr) << s.message();
  ClearanceReport r;
  // Without the query the plan exists; the report locates the first blocked cell.
  ASSERT_TRUE(
      planner.plan(w, 2, StartState::at_rest(w[0], 0.0), DisturbanceEstimate{}, nullptr, traj.get()).is_ok());
  EXPECT_FALSE(check_clearance(*traj, &obs, &r).is_ok());
  EXPECT_FALSE(r.clear);
  EXPECT_TRUE(map.occupied(r.obstacle_m - Vec3(0, 0, 1e-6)));
  // The blocked cell is within a cell diagonal of the reported path point (horizontally).
  EXPECT_LT((r.obstacle_m - r.path_m).head<2>().norm(), std::sqrt(2.0) * map.params().resolution_m + 1e-9);
  // A query without swept tests (callbacks) leaves the trajectory unchecked.
  struct PointsOnly final : ObstacleQuery {
    bool triangle_free(const Vec3&, const Vec3&, const Vec3&) const noexcept override { return true; }
    bool point_free(const Vec3&) const noexcept override { return true; }
  } points;
  EXPECT_TRUE(check_clearance(*traj, &points, &r).is_ok());
}

// A turn whose swept boxes are blocked (here by a query whose triangle test misses a
// block inside the corner) is retried as a stop at its corner: the plan flies the legs
// to and from the corner, which stay clear, and no turn.
TEST(Clearance, BlockedTurnIsRetriedAsAStopAtItsCorner) {
  struct InnerCornerBlock final : ObstacleQuery {
    Vec3 lo{42.0, 3.0, 0.0}, hi{47.0, 8.0, 100.0};  // inside the corner, on the turn's path
    bool inside(const Vec3& p) const {
      return (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all();
    }
    bool triangle_free(const Vec3&, const Vec3&, const Vec3&) const noexcept override { return true; }
    bool point_free(const Vec3& p) const noexcept override { return !inside(p); }
    bool supports_swept() const noexcept override { return true; }
    bool swept_segment_free(const Vec3& a, const Vec3& b, Vec3* o) const noexcept override {
      for (int k = 0; k <= 2000; ++k)  // the test's legs are far from the block or cross it widely
        if (inside(a + (b - a) * (k / 2000.0))) {
          if (o != nullptr) *o = a + (b - a) * (k / 2000.0);
          return false;
        }
      return true;
    }
    bool box_free(const Vec3& bl, const Vec3& bh, Vec3* o) const noexcept override {
      const bool overlap = (bl.array() <= hi.array()).all() && (bh.array() >= lo.array()).all();
      if (overlap && o != nullptr) *o = 0.5 * (lo + hi);
      return !overlap;
    }
  } block;
  Planner planner(limits());
  auto traj = std::make_unique<Trajectory>();
  const Vec3 w[3] = {Vec3(0, 0, 10), Vec3(50, 0, 10), Vec3(50, 50, 10)};
  // Without the block the corner is a coordinated turn that cuts through it.
  ASSERT_TRUE(
      planner.plan(w, 3, StartState::at_rest(w[0], 0.0), DisturbanceEstimate{}, nullptr, traj.get()).is_ok());
  bool turn_cuts = false;
  for (int i = 0; i <= 4000; ++i) {
    TrajectorySample s;
    traj->sample(traj->duration() * i / 4000.0, &s);
    turn_cuts = turn_cuts || block.inside(s.position_m);
  }
  ASSERT_TRUE(turn_cuts);
  const Status st =
      planner.plan(w, 3, StartState::at_rest(w[0], 0.0), DisturbanceEstimate{}, &block, traj.get());
  ASSERT_TRUE(st.is_ok()) << st.message();
  int turns = 0, hovers_at_corner = 0;
  for (int i = 0; i < traj->segment_count(); ++i) {
    const Segment& seg = traj->segment(i);
    turns += seg.kind == SegmentKind::kTurn ? 1 : 0;
    hovers_at_corner += seg.kind == SegmentKind::kHoverYaw && (seg.start_m - w[1]).norm() < 1e-9 ? 1 : 0;
  }
  EXPECT_EQ(turns, 0);
  EXPECT_EQ(hovers_at_corner, 1);
  for (int i = 0; i <= 4000; ++i) {
    TrajectorySample s;
    traj->sample(traj->duration() * i / 4000.0, &s);
    ASSERT_FALSE(block.inside(s.position_m)) << s.position_m.transpose();
  }
  // A block on the first leg itself: no retry helps, the leg is named.
  block.lo = Vec3(20, -1, 0);
  block.hi = Vec3(22, 1, 100);
  const Status bad =
      planner.plan(w, 3, StartState::at_rest(w[0], 0.0), DisturbanceEstimate{}, &block, traj.get());
  ASSERT_FALSE(bad.is_ok());
  EXPECT_NE(std::strstr(bad.message(), "clearance: leg waypoints[0] -> "), nullptr) << bad.message();
}

}  // namespace urbanflight
