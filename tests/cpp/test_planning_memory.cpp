// Trajectory storage: turn shapes live in a pool of their own (Trajectory::turn_count), so a
// trajectory's size scales with its turns, not with its segments; copies (compact(), copy
// construction) carry their own pool and sample exactly as the original.
#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include "planning_test_support.hpp"
#include "urbanflight/planning/planner.hpp"

namespace urbanflight {
namespace {

using test_support::ok;
using test_support::plan_route;
using test_support::s1000_limits;

int count_turns(const Trajectory& t) {
  int n = 0;
  for (int i = 0; i < t.segment_count(); ++i) n += t.segment(i).kind == SegmentKind::kTurn;
  return n;
}

// Bytes of a trajectory holding exactly these entries, at least one slot of each (the storage
// memory_bytes counts).
std::size_t exact_bytes(int segments, int turns, int passed, int skipped) {
  const auto n = [](int k) { return static_cast<std::size_t>(std::max(1, k)); };
  return sizeof(Trajectory) + n(segments) * sizeof(Segment) + n(turns) * sizeof(TurnShape) +
         (n(passed) + n(skipped)) * sizeof(PassedWaypoint);
}

void expect_same_samples(const Trajectory& a, const Trajectory& b) {
  ASSERT_EQ(a.segment_count(), b.segment_count());
  ASSERT_DOUBLE_EQ(a.duration(), b.duration());
  TrajectorySample sa, sb;
  for (int k = 0; k <= 400; ++k) {
    const double t = a.duration() * k / 400.0;
    a.sample(t, &sa);
    b.sample(t, &sb);
    EXPECT_EQ(sa.segment_index, sb.segment_index);
    EXPECT_EQ((sa.position_m - sb.position_m).norm(), 0.0) << t;
    EXPECT_EQ((sa.body_rate_radps - sb.body_rate_radps).norm(), 0.0) << t;
  }
}

TEST(PlannerMemory, SegmentHeaderCarriesNoTurnShape) {
  // The turn shape is reached through a pointer into the pool: a segment (of any kind) is
  // smaller than one turn shape, which the old layout embedded in every segment.
  EXPECT_LT(sizeof(Segment), sizeof(TurnShape));
  Segment s;
  EXPECT_EQ(s.turn, nullptr);
}

TEST(PlannerMemory, TurnFreeRouteHoldsNoTurnShapes) {
  // Reversals (> 150 deg) are flown stop, yaw, go: no turn segments.
  const std::vector<Vec3> w = {Vec3(0, 0, 20), Vec3(60, 0, 20), Vec3(5, 4, 20), Vec3(70, 8, 20)};
  auto traj = std::make_unique<Trajectory>(Trajectory::for_waypoints(static_cast<int>(w.size())));
  ASSERT_TRUE(ok(plan_route(w, s1000_limits(), traj.get())));
  ASSERT_EQ(count_turns(*traj), 0);
  EXPECT_EQ(traj->turn_count(), 0);
  const Trajectory c = traj->compact();
  EXPECT_EQ(c.memory_bytes(), exact_bytes(c.segment_count(), 0, c.passed_count(), c.skipped_count()));
  // Below the bound of its segments and points alone (at least one slot each).
  EXPECT_LE(c.memory_bytes(),
            exact_bytes(traj->segment_count(), 1, traj->passed_count() + 1, traj->skipped_count() + 1));
  expect_same_samples(*traj, c);
}

TEST(PlannerMemory, PoolHoldsOneShapePerTurn) {
  const std::vector<Vec3> w = {Vec3(0, 0, 20),     Vec3(80, 0, 20),  Vec3(80, 70, 20),  Vec3(160, 70, 25),
                               Vec3(160, 0, 25),   Vec3(240, 0, 25), Vec3(240, 90, 20), Vec3(150, 90, 20),
                               Vec3(150, 160, 20), Vec3(40, 160, 20)};
  const int n = static_cast<int>(w.size());
  auto traj = std::make_unique<Trajectory>(Trajectory::for_waypoints(n));
  ASSERT_TRUE(ok(plan_route(w, s1000_limits(), traj.get())));
  const int turns = count_turns(*traj);
  ASSERT_GT(turns, 0);
  EXPECT_EQ(traj->turn_count(), turns);
  // Capacity: the pool is sized by turns (at most one per waypoint), not by segments.
  EXPECT_EQ(traj->memory_bytes(), exact_bytes(traj->segment_capacity(), traj->turn_capacity(),
                                              traj->passed_capacity(), traj->skipped_capacity()));
  EXPECT_LT(traj->turn_capacity(), traj->segment_capacity());
  for (int i = 0; i < traj->segment_count(); ++i) {
    const Segment& s = traj->segment(i);
    EXPECT_EQ(s.turn != nullptr, s.kind == SegmentKind::kTurn) << i;
  }
  const Trajectory c = traj->compact();
  EXPECT_EQ(c.turn_count(), turns);
  EXPECT_EQ(c.memory_bytes(), exact_bytes(c.segment_count(), turns, c.passed_count(), c.skipped_count()));
  expect_same_samples(*traj, c);
  // A copy has its own pool: re-planning the original leaves it intact.
  const Trajectory copy(*traj);
  TrajectorySample before, after;
  copy.sample(0.5 * copy.duration(), &before);
  ASSERT_TRUE(
      ok(plan_route({Vec3(0, 0, 10), Vec3(30, 0, 10), Vec3(30, 30, 10)}, s1000_limits(), traj.get())));
  copy.sample(0.5 * copy.duration(), &after);
  EXPECT_EQ((before.position_m - after.position_m).norm(), 0.0);
  for (int i = 0; i < copy.segment_count(); ++i)
    if (copy.segment(i).kind == SegmentKind::kTurn) {
      EXPECT_GE(copy.segment(i).turn, copy.turn(0));
      EXPECT_LE(copy.segment(i).turn, copy.turn(copy.turn_count() - 1));
    }
}

TEST(PlannerMemory, FullTurnPoolIsRefusedByName) {
  const std::vector<Vec3> w = {Vec3(0, 0, 20), Vec3(80, 0, 20), Vec3(80, 70, 20), Vec3(160, 70, 20)};
  auto traj = std::make_unique<Trajectory>(64, 64, 64, 1);  // room for one turn only
  const Status s = plan_route(w, s1000_limits(), traj.get());
  ASSERT_FALSE(s.is_ok());
  EXPECT_NE(std::string(s.message()).find("capacity"), std::string::npos) << s.message();
}

}  // namespace
}  // namespace urbanflight
