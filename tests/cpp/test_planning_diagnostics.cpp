// PlannerDiagnostics (Trajectory::diagnostics) and the per-segment binding limit.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "alloc_counter.hpp"
#include "planning_test_support.hpp"
#include "urbanflight/planning/planner.hpp"

using namespace urbanflight;
using namespace urbanflight;
using test_support::ok;

TEST(PlannerDiagnostics, AttemptsCountTheRetriesAndTimeIsMeasured) {
  const std::vector<Vec3> w = {Vec3(0, 0, 20), Vec3(60, 0, 20), Vec3(60, 50, 20), Vec3(10, 50, 25)};
  auto tr = std::make_unique<Trajectory>();
  ASSERT_TRUE(ok(test_support::plan_route(w, test_support::s1000_limits(), tr.get())));
  const PlannerDiagnostics& g = tr->diagnostics();
  EXPECT_GE(g.attempts, 1);
  EXPECT_EQ(g.attempts, 1 + g.turn_retries + g.leg_retries + g.clearance_retries);
  EXPECT_GT(g.compute_time_s, 0.0);
  EXPECT_LT(g.compute_time_s, 1.0);
  EXPECT_FALSE(g.bindings);  // off by default
  for (int i = 0; i < tr->segment_count(); ++i) EXPECT_EQ(tr->segment(i).binding, LimitId::kNone);
}

// A long leg under a low speed cap cruises at the cap (the S-curve's closed form): speed
// binds it, at full use; every binding use of an accepted plan is at most 1.
TEST(PlannerDiagnostics, BindingOfACruiseAtTheSpeedCapIsTheSpeed) {
  PlannerLimits l = test_support::s1000_limits();
  l.max_speed_mps = 5.0;
  PlannerOptions o;
  o.explain_bindings = true;
  const Vec3 w[2] = {Vec3(0, 0, 20), Vec3(200, 0, 20)};
  auto tr = std::make_unique<Trajectory>();
  Planner p(l, o);
  ASSERT_TRUE(ok(p.plan(w, 2, StartState::at_rest(w[0], 0.0), DisturbanceEstimate{}, nullptr, tr.get())));
  ASSERT_TRUE(tr->diagnostics().bindings);
  ASSERT_EQ(tr->segment_count(), 1);
  EXPECT_EQ(tr->segment(0).binding, LimitId::kSpeed);
  EXPECT_NEAR(tr->segment(0).binding_use, 1.0, 1e-6);
  EXPECT_STREQ(to_string(tr->segment(0).binding), "max_speed_mps");
}

TEST(PlannerDiagnostics, BindingsOfARouteAreWithinTheLimitsAndAllocateNothing) {
  PlannerOptions o;
  o.explain_bindings = true;
  Planner p(test_support::s1000_limits(), o);
  const Vec3 w[] = {Vec3(0, 0, 20), Vec3(60, 0, 20), Vec3(60, 50, 20), Vec3(10, 50, 25), Vec3(10, 50, 40)};
  auto tr = std::make_unique<Trajectory>();
  DisturbanceEstimate d;
  d.drag_accel_mps2 = Vec3(0.4, -0.3, 0.0);
  const StartState s = StartState::at_rest(w[0], 0.0);
  ASSERT_TRUE(ok(p.plan(w, 5, s, d, nullptr, tr.get())));  // warm
  Status st;
  {
    urbanflight::testing::AllocationScope scope;
    st = p.plan(w, 5, s, d, nullptr, tr.get());
    EXPECT_EQ(scope.allocations(), 0u);
  }
  ASSERT_TRUE(ok(st));
  int turns = 0;
  for (int i = 0; i < tr->segment_count(); ++i) {
    const Segment& g = tr->segment(i);
    EXPECT_NE(g.binding, LimitId::kNone) << i;
    EXPECT_GT(g.binding_use, 0.0) << i;
    EXPECT_LE(g.binding_use, 1.0 + 1e-9) << i << " " << to_string(g.binding) << " " << to_string(g.kind)
                                         << " T " << g.duration() << " pieces " << g.profile.count;
    turns += g.kind == SegmentKind::kTurn;
  }
  EXPECT_GE(turns, 2);
}
