// The real-time allocation checks themselves (tests/cpp/alloc_counter.*): the counter
// must see a deliberate std::malloc, an aligned new and a dynamic Eigen matrix (each a
// test that expects a nonzero count), and the real-time paths the other tests do not
// reach must allocate nothing under all three counters: planner obstacle queries and
// moving starts, failure paths that return a Status, and the closed loop in wind.
#include <gtest/gtest.h>

#include <Eigen/Core>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <new>

#include "alloc_counter.hpp"
#include "urbanflight/allocation/control_allocator.hpp"
#include "urbanflight/control/tracking_controller.hpp"
#include "urbanflight/environment/city.hpp"
#include "urbanflight/environment/occupancy.hpp"
#include "urbanflight/planning/planner.hpp"
#include "urbanflight/sim/closed_loop.hpp"
#include "urbanflight/sim/occupancy_obstacles.hpp"
#include "urbanflight/vehicle/presets.hpp"
#include "urbanflight/wind/dryden.hpp"
#include "urbanflight/wind/sum.hpp"
#include "urbanflight/wind/urban.hpp"

namespace urbanflight {
namespace {

// Keeps the compiler from eliding a malloc/free pair (GCC removes unused ones).
void* volatile g_sink = nullptr;

struct alignas(64) Aligned64 {
  double x[8];
};

}  // namespace

TEST(AllocCounter, CountsADeliberateMalloc) {
  ASSERT_TRUE(testing::malloc_wrapped()) << "urbanflight_tests is not linked with the malloc wrappers";
  testing::AllocationScope scope;
  g_sink = std::malloc(64);
  std::free(g_sink);
  g_sink = std::calloc(4, 16);
  std::free(g_sink);
  EXPECT_EQ(scope.malloc_calls(), 2u);
  EXPECT_EQ(scope.new_calls(), 0u);
  EXPECT_EQ(scope.allocations(), 2u);
}

TEST(AllocCounter, CountsPlainAndAlignedNew) {
  testing::AllocationScope scope;
  auto* a = new double(1.0);
  g_sink = a;
  delete a;
  auto* b = new Aligned64();
  g_sink = b;
  delete b;
  EXPECT_EQ(scope.new_calls(), 2u);
  EXPECT_GE(scope.allocations(), 2u);
}

TEST(AllocCounter, CountsADynamicEigenMatrixTwice) {
  ASSERT_TRUE(testing::eigen_guard_enabled()) << "built without URBANFLIGHT_EIGEN_MALLOC_GUARD";
  testing::AllocationScope scope;
  {
    Eigen::MatrixXd m(7, 5);  // heap: Eigen's aligned malloc
    m.setConstant(2.0);
    g_sink = m.data();
  }
  EXPECT_GE(scope.malloc_calls(), 1u);     // the malloc-level counter sees it
  EXPECT_EQ(scope.eigen_forbidden(), 1u);  // and so does Eigen's own guard
  EXPECT_GE(scope.allocations(), 2u);
}

TEST(AllocCounter, FixedSizeEigenAndEmptyScopeCountNothing) {
  testing::AllocationScope scope;
  Eigen::Matrix<double, 6, 6> m = Eigen::Matrix<double, 6, 6>::Identity();
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 12, 1> v(8);  // bounded dynamic: on the stack
  v.setOnes();
  const double s = (m * m).trace() + v.sum();
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_EQ(s, 14.0);
}

TEST(AllocCounter, EigenGuardIsRestoredAfterTheScope) {
  { testing::AllocationScope scope; }
  const std::size_t before = testing::eigen_forbidden_count();
  Eigen::MatrixXd m(3, 3);
  g_sink = m.data();
  EXPECT_EQ(testing::eigen_forbidden_count(), before);
}

namespace {

PlannerLimits limits_for(const VehicleParams& v) {
  PlannerLimits l = PlannerLimits::from_vehicle(v, TrackingMargins::none());
  l.max_speed_mps = 10.0;
  return l;
}

struct CityMap {
  City city;
  OccupancyMap map;
  CityMap() {
    Building b;
    b.centre_xy_m = Vec2(30.0, 12.0);
    b.half_size_xy_m = Vec2(4.0, 4.0);
    b.height_m = 40.0;
    EXPECT_TRUE(City::create({b}, &city).is_ok());
    OccupancyParams p;
    p.map_margin_m = 80.0;
    EXPECT_TRUE(map.build(city, p).is_ok());
  }
};

}  // namespace

// Obstacle queries (OccupancyObstacles, C++ map) and a moving, off-track start.
TEST(RealtimeAlloc, PlanWithObstaclesAndMovingStartAllocatesNothing) {
  const CityMap cm;
  const OccupancyObstacles obs(&cm.map);
  const VehicleParams v = s1000();
  Planner planner(limits_for(v));
  auto traj = std::make_unique<Trajectory>();
  const Vec3 w[] = {Vec3(-20, 0, 20), Vec3(40, 0, 20), Vec3(40, 40, 20), Vec3(0, 40, 25)};
  StartState moving;
  moving.position_m = Vec3(-22, 1.5, 19.0);
  moving.velocity_mps = Vec3(3.0, -1.0, 0.5);
  moving.acceleration_mps2 = Vec3(0.5, 0.2, 0.0);
  DisturbanceEstimate dist;
  dist.drag_accel_mps2 = Vec3(0.3, -0.2, 0.0);
  planner.plan(w, 4, StartState::at_rest(w[0], 0.0), dist, &obs, traj.get());  // warm
  testing::AllocationScope scope;
  const Status a = planner.plan(w, 4, StartState::at_rest(w[0], 0.0), dist, &obs, traj.get());
  const Status b = planner.plan(w, 4, moving, dist, &obs, traj.get());
  TrajectorySample s;
  double sink = 0.0;
  for (int i = 0; i <= 500; ++i) {
    traj->sample(traj->duration() * i / 500.0, &s);
    sink += s.position_m.x() + (cm.map.occupied(s.position_m) ? 1.0 : 0.0);
  }
  const std::size_t n = scope.allocations();
  EXPECT_EQ(n, 0u);
  EXPECT_TRUE(a.is_ok()) << a.message();
  EXPECT_TRUE(b.is_ok()) << b.message();
  EXPECT_TRUE(std::isfinite(sink));
}

// Failure paths: invalid and infeasible requests return their Status without allocating.
TEST(RealtimeAlloc, FailurePathsAllocateNothing) {
  const CityMap cm;
  const OccupancyObstacles obs(&cm.map);
  const VehicleParams v = s1000();
  Planner planner(limits_for(v));
  auto traj = std::make_unique<Trajectory>();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Vec3 bad[] = {Vec3(0, 0, 20), Vec3(nan, 0, 20)};
  const Vec3 blocked[] = {Vec3(-20, 0, 20), Vec3(30, 12, 20)};  // ends inside the building
  StartState fast;
  fast.position_m = Vec3(0, 0, 20);
  fast.velocity_mps = Vec3(1e3, 0, 0);
  const Vec3 ok[] = {Vec3(0, 0, 20), Vec3(40, 0, 20)};
  ControlAllocator alloc;
  ASSERT_TRUE(alloc.configure(v).is_ok());
  AllocationResult r;
  testing::AllocationScope scope;
  const Status s1 =
      planner.plan(bad, 2, StartState::at_rest(bad[0], 0.0), DisturbanceEstimate{}, nullptr, traj.get());
  const Status s2 =
      planner.plan(blocked, 2, StartState::at_rest(blocked[0], 0.0), DisturbanceEstimate{}, &obs, traj.get());
  const Status s3 = planner.plan(ok, 2, fast, DisturbanceEstimate{}, nullptr, traj.get());
  const Status s4 = alloc.allocate(nan, Vec3::Zero(), &r);
  const Status s5 = alloc.set_rotor_failed(99, true);
  const std::size_t n = scope.allocations();
  EXPECT_EQ(n, 0u);
  EXPECT_EQ(s1.code(), StatusCode::kInvalidInput);
  EXPECT_FALSE(s2.is_ok());
  EXPECT_FALSE(s3.is_ok());
  EXPECT_EQ(s4.code(), StatusCode::kInvalidInput);
  EXPECT_EQ(s5.code(), StatusCode::kInvalidInput);
}

// The closed loop in urban wind + Dryden gusts (a Sum), with a rotor failure mid-run.
TEST(RealtimeAlloc, ClosedLoopInWindAllocatesNothing) {
  ClosedLoopConfig c;
  c.vehicle = s1000();
  c.controller = default_tracking_params(c.vehicle, ControlMode::kAdaptive, 1.0);
  c.log_every = 10;
  c.velocity_noise_std_mps = 0.01;
  DrydenWind gusts;
  UrbanWind urban;
  ASSERT_TRUE(urban.configure(City::default_city(), UrbanWindParams{}).is_ok());
  SumWind wind;
  ASSERT_TRUE(wind.add(&urban).is_ok());
  ASSERT_TRUE(wind.add(&gusts).is_ok());
  ClosedLoop loop;
  ASSERT_TRUE(loop.configure(c, &wind).is_ok());
  ASSERT_TRUE(loop.reset(Vec3(0, 0, 30), Vec3::Zero(), 0.0).is_ok());
  HoverReference a(Vec3(5, 0, 30), 0.0, 100.0);
  loop.set_reference(&a, 0.0);
  ClosedLoopLog log;
  log.reserve(200, c.vehicle.rotor_count);
  testing::AllocationScope scope;
  const Status s1 = loop.run_until(1.0, &log);
  const Status sf = loop.set_rotor_failed(2, true);
  const Status s2 = loop.run_until(2.0, &log);
  const std::size_t n = scope.allocations();
  EXPECT_EQ(n, 0u);
  EXPECT_TRUE(s1.is_ok()) << s1.message();
  EXPECT_TRUE(s2.is_ok()) << s2.message();
  EXPECT_NE(sf.code(), StatusCode::kInvalidInput);
  EXPECT_EQ(log.samples, 200);
}

}  // namespace urbanflight
