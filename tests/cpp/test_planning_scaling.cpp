// No waypoint cap: a planner built for 10 000 waypoints plans a 10 000-waypoint route,
// refuses longer routes by name, and its work grows linearly with the route (the number
// of route builds and corner designs per waypoint does not grow with N). Timing is a
// benchmark (benchmarks/bench_planner_routes.cpp), not a test.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "alloc_counter.hpp"
#include "planning_test_support.hpp"
#include "urbanflight/planning/planner.hpp"

using namespace urbanflight;
using namespace urbanflight;
using test_support::ok;

namespace {

// Street grid: 40-120 m blocks along x or y, turning +-90 deg or straight, 15-40 m altitude.
std::vector<Vec3> street_grid(std::mt19937_64& rng, int n) {
  std::uniform_real_distribution<double> block(40.0, 120.0), alt(15.0, 40.0);
  std::uniform_int_distribution<int> turn(-1, 1), step(0, 3);
  std::vector<Vec3> w;
  Vec3 p(0.0, 0.0, alt(rng));
  int heading = 0;
  w.push_back(p);
  for (int i = 1; i < n; ++i) {
    heading = (heading + 4 + turn(rng)) % 4;
    const double L = block(rng);
    p += L * Vec3(heading == 0   ? 1.0
                  : heading == 2 ? -1.0
                                 : 0.0,
                  heading == 1   ? 1.0
                  : heading == 3 ? -1.0
                                 : 0.0,
                  0.0);
    if (step(rng) == 0) p.z() = std::clamp(p.z() + 5.0 * turn(rng), 15.0, 40.0);
    w.push_back(p);
  }
  return w;
}

// Random turns: headings change by up to +-150 deg, legs log-uniform over 5-200 m, climbs of
// up to +-5 m per leg (benchmarks/bench_planner_routes.cpp): many of its corners and legs are
// retried (lower bank, stop, lower acceleration), unlike the street grid's.
std::vector<Vec3> random_turns(std::mt19937_64& rng, int n) {
  std::uniform_real_distribution<double> dpsi(-150.0 * kPi / 180.0, 150.0 * kPi / 180.0), u(0.0, 1.0),
      dz(-5.0, 5.0);
  std::vector<Vec3> w;
  Vec3 p(0.0, 0.0, 30.0);
  double psi = 0.0;
  w.push_back(p);
  for (int i = 1; i < n; ++i) {
    psi += dpsi(rng);
    const double L = 5.0 * std::pow(40.0, u(rng));
    p += Vec3(L * std::cos(psi), L * std::sin(psi), 0.0);
    p.z() = std::clamp(p.z() + dz(rng), 10.0, 60.0);
    w.push_back(p);
  }
  return w;
}

struct PlanRun {
  Status status;
  PlannerDiagnostics diag;
  int passed = 0, skipped = 0;
  double duration = 0.0;
};

PlanRun plan_route(Planner& p, Trajectory* tr, const std::vector<Vec3>& w) {
  PlanRun r;
  const StartState s = StartState::at_rest(w[0], std::atan2(w[1].y() - w[0].y(), w[1].x() - w[0].x()));
  r.status = p.plan(w.data(), static_cast<int>(w.size()), s, DisturbanceEstimate{}, nullptr, tr);
  r.diag = tr->diagnostics();
  r.passed = tr->passed_count();
  r.skipped = tr->skipped_count();
  r.duration = tr->duration();
  return r;
}

}  // namespace

TEST(PlannerScaling, TenThousandWaypointRoutePlansAndItsBuildsDoNotGrowWithN) {
  constexpr int kN = 10000;
  auto planner = std::make_unique<Planner>(test_support::s1000_limits(), PlannerOptions{}, kN);
  auto tr = std::make_unique<Trajectory>(Trajectory::for_waypoints(kN));
  std::mt19937_64 rng(5);
  const std::vector<Vec3> big = street_grid(rng, kN);
  const PlanRun r = plan_route(*planner, tr.get(), big);
  ASSERT_TRUE(ok(r.status));
  // Every input waypoint is accounted for (passed, or a corner a turn cuts).
  int sources = 0;
  std::vector<bool> seen(kN, false);
  for (int i = 0; i < tr->passed_count(); ++i)
    if (tr->passed(i).source_index >= 0) seen[tr->passed(i).source_index] = true;
  for (int i = 0; i < tr->skipped_count(); ++i)
    if (tr->skipped(i).source_index >= 0) seen[tr->skipped(i).source_index] = true;
  for (bool b : seen) sources += b;
  EXPECT_EQ(sources, kN);
  // Planning it again allocates nothing (the storage was sized at construction).
  {
    urbanflight::testing::AllocationScope scope;
    const Status again = plan_route(*planner, tr.get(), big).status;
    EXPECT_EQ(scope.allocations(), 0u);
    EXPECT_TRUE(again.is_ok());
  }
  // The end is at rest at the last waypoint.
  TrajectorySample s;
  tr->sample(tr->duration(), &s);
  EXPECT_LT((s.position_m - big.back()).norm(), 1e-6);
  EXPECT_LT(s.velocity_mps.norm(), 1e-6);

  // The same kind of route, 10 waypoints at a time: the 10 000-waypoint route needs no more
  // attempts, leg solves and corner designs per waypoint than the short ones.
  int short_attempts = 0, short_routes = 0, short_legs = 0, short_corners = 0;
  for (int i = 0; i < 50; ++i) {
    const std::vector<Vec3> w = street_grid(rng, 10);
    const PlanRun q = plan_route(*planner, tr.get(), w);
    if (!q.status.is_ok()) continue;
    short_attempts += q.diag.attempts;
    short_legs += q.diag.legs_solved;
    short_corners += q.diag.corners_designed;
    ++short_routes;
  }
  ASSERT_GT(short_routes, 40);
  const double per_wp_short = static_cast<double>(short_attempts) / (10.0 * short_routes);
  // The work: straight-leg solves and corner designs per waypoint within 1.5x of the short
  // routes' (a retry that rebuilt the route would make them grow with N).
  const double per = 10.0 * short_routes;
  EXPECT_LE(r.diag.legs_solved / double(kN), 1.5 * short_legs / per) << r.diag.legs_solved << " leg solves";
  EXPECT_LE(r.diag.corners_designed / double(kN), 1.5 * short_corners / per)
      << r.diag.corners_designed << " corner designs";
  EXPECT_LE(static_cast<double>(r.diag.attempts) / kN, 1.5 * per_wp_short + 1e-3)
      << "attempts " << r.diag.attempts << " on 10 000 waypoints, " << short_attempts << " on "
      << short_routes << " routes of 10";
}

TEST(PlannerScaling, RoutesBeyondTheCapacityAreRefusedByName) {
  Planner p(test_support::s1000_limits(), PlannerOptions{}, 20);
  std::mt19937_64 rng(2);
  const std::vector<Vec3> w = street_grid(rng, 21);
  auto tr = std::make_unique<Trajectory>(Trajectory::for_waypoints(21));
  const Status s =
      p.plan(w.data(), 21, StartState::at_rest(w[0], 0.0), DisturbanceEstimate{}, nullptr, tr.get());
  ASSERT_EQ(s.code(), StatusCode::kInvalidInput);
  EXPECT_NE(std::string(s.message()).find("waypoints.count = 21"), std::string::npos) << s.message();
  EXPECT_NE(std::string(s.message()).find("capacity of 20"), std::string::npos) << s.message();
  // A trajectory too small for the route: named too.
  Planner big(test_support::s1000_limits(), PlannerOptions{}, 200);
  const std::vector<Vec3> w2 = street_grid(rng, 200);
  auto small = std::make_unique<Trajectory>();
  const Status s2 =
      big.plan(w2.data(), 200, StartState::at_rest(w2[0], 0.0), DisturbanceEstimate{}, nullptr, small.get());
  ASSERT_EQ(s2.code(), StatusCode::kInvalidInput);
  EXPECT_EQ(std::string(s2.message()).rfind("out: ", 0), 0u) << s2.message();
  auto fit = std::make_unique<Trajectory>(Trajectory::for_waypoints(200));
  EXPECT_TRUE(ok(
      big.plan(w2.data(), 200, StartState::at_rest(w2[0], 0.0), DisturbanceEstimate{}, nullptr, fit.get())));
}

// Each retry of a long route changes one corner or leg. The corner speeds (the backward and
// forward passes of snap_reach_speed, the arithmetic between the retry and the re-emission)
// are recomputed from there only as far as they change: a full pass per attempt made the
// cost per waypoint grow with N (946 attempts x 2 x 10 000 corner speeds on this kind of
// route, 8x the instructions per waypoint of a 10-waypoint route). Counted, not timed: the
// corner speeds computed per waypoint on 10 000 retried waypoints stay within 1.5x of the
// short routes'.
TEST(PlannerScaling, RetriesOfALongRouteRecomputeOnlyTheCornerSpeedsTheyChange) {
  constexpr int kN = 10000;
  auto planner = std::make_unique<Planner>(test_support::s1000_limits(), PlannerOptions{}, kN);
  auto tr = std::make_unique<Trajectory>(Trajectory::for_waypoints(kN));
  std::mt19937_64 rng(9);
  const std::vector<Vec3> big = random_turns(rng, kN);
  const PlanRun r = plan_route(*planner, tr.get(), big);
  ASSERT_TRUE(ok(r.status));
  // The route exercises retries (else the count below proves nothing).
  ASSERT_GT(r.diag.turn_retries + r.diag.leg_retries, 200) << r.diag.attempts << " attempts";
  EXPECT_GT(r.diag.speed_updates, 0);
  long short_updates = 0, short_legs = 0;
  for (int i = 0; i < 100; ++i) {
    const std::vector<Vec3> w = random_turns(rng, 10);
    const PlanRun q = plan_route(*planner, tr.get(), w);
    if (!q.status.is_ok()) continue;
    short_updates += q.diag.speed_updates;
    short_legs += 9;
  }
  ASSERT_GT(short_legs, 800);
  const double per_wp_short = static_cast<double>(short_updates) / static_cast<double>(short_legs);
  const double per_wp_long = static_cast<double>(r.diag.speed_updates) / (kN - 1);
  EXPECT_LE(per_wp_long, 1.5 * per_wp_short)
      << r.diag.speed_updates << " corner speeds over " << r.diag.attempts << " attempts on " << kN
      << " waypoints; " << short_updates << " over " << short_legs << " legs of short routes";
  // Full passes computed 2 (K - 1) corner speeds per attempt: far above this.
  EXPECT_LT(r.diag.speed_updates, 4L * kN);
}
