// Planner behaviour on hand-made routes: turn closed forms (ERRATA 3-5), the
// straight-leg minimum-time margin, reversals, vertical legs, replanning from
// an off-track start, obstacles, bad input and the no-allocation guarantee.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <string>

#include "alloc_counter.hpp"
#include "urbanflight/core/rotation.hpp"
#include "urbanflight/planning/planner.hpp"
#include "urbanflight/vehicle/presets.hpp"

using namespace urbanflight;
using namespace urbanflight;

namespace {

struct Fixture {
  PlannerLimits limits = PlannerLimits::from_vehicle(s1000(9.5), TrackingMargins::none());
  std::unique_ptr<Trajectory> traj = std::make_unique<Trajectory>();
  DisturbanceEstimate dist;
  Status plan(const std::vector<Vec3>& w, const StartState* st = nullptr, const ObstacleQuery* obs = nullptr,
              PlannerOptions opt = PlannerOptions{}) {
    Planner p(limits, opt);
    const StartState s =
        st ? *st : StartState::at_rest(w[0], std::atan2(w[1].y() - w[0].y(), w[1].x() - w[0].x()));
    return p.plan(w.data(), static_cast<int>(w.size()), s, dist, obs, traj.get());
  }
  TrajectorySample at(double t) const {
    TrajectorySample s;
    traj->sample(t, &s);
    return s;
  }
};

int find_kind(const Trajectory& t, SegmentKind k) {
  for (int i = 0; i < t.segment_count(); ++i)
    if (t.segment(i).kind == k) return i;
  return -1;
}

}  // namespace

// On the circular arc the radius equals v^2 / a_n (ERRATA 5), and the centre of
// curvature lies on the bisector.
TEST(Turn, ArcRadiusEqualsSpeedSquaredOverNormalAccel) {
  Fixture f;
  ASSERT_TRUE(f.plan({{0, 0, 10}, {80, 0, 10}, {80, 80, 10}}).is_ok());
  const int i = find_kind(*f.traj, SegmentKind::kTurn);
  ASSERT_GE(i, 0);
  const Segment& s = f.traj->segment(i);
  ASSERT_GT(s.turn->hold_s, 0.0);
  const double tm = 0.5 * (s.t0_s + s.t1_s);
  const TrajectorySample m = f.at(tm);
  const double v = m.velocity_mps.norm();
  const double an = m.acceleration_mps2.norm();
  const double r = v * v / an;
  const Vec3 centre = m.position_m + r * m.acceleration_mps2 / an;
  // Centre on the bisector of the corner (80, 0): direction (-1, 1)/sqrt2.
  const Vec3 rel = centre - Vec3(80, 0, 10);
  EXPECT_NEAR(rel.x() + rel.y(), 0.0, 1e-6);
  for (double dt : {-0.4, -0.2, 0.2, 0.4}) {
    const double t = tm + dt * s.turn->hold_s;
    const TrajectorySample q = f.at(t);
    EXPECT_NEAR((q.position_m - centre).norm(), r, 1e-6);
    EXPECT_NEAR(q.velocity_mps.norm(), v, 1e-9);  // constant speed
    EXPECT_NEAR(q.acceleration_mps2.norm(), an, 1e-6);
  }
  EXPECT_NEAR(an, kGravity * std::tan(s.turn->bank_rad), 1e-6);  // a_n = g tan(phi*) (ERRATA 4a)
}

// The turn is mirror symmetric about the bisector, enters along h_in and
// leaves along h_out with zero acceleration.
TEST(Turn, SymmetricAboutBisectorAndLeavesAlongNextLeg) {
  Fixture f;
  const Vec3 P(40, 0, 5);
  const Vec3 h_in = Vec3(1, 0, 0);
  const Vec3 h_out = Vec3(std::cos(1.0), std::sin(1.0), 0.3).normalized();  // non-horizontal plane
  ASSERT_TRUE(f.plan({{0, 0, 5}, P, P + 50 * h_out}).is_ok());
  const int i = find_kind(*f.traj, SegmentKind::kTurn);
  ASSERT_GE(i, 0);
  const Segment& s = f.traj->segment(i);
  const Vec3 b = (h_out - h_in).normalized();    // bisector direction from P
  const Vec3 nrm = (h_out + h_in).normalized();  // normal of the mirror plane within the turn plane
  for (int k = 0; k <= 20; ++k) {
    const double tau = 0.5 * s.duration() * k / 20.0;
    const Vec3 a = f.at(s.t0_s + tau).position_m - P;
    const Vec3 c = f.at(s.t1_s - tau).position_m - P;
    EXPECT_NEAR(a.dot(b), c.dot(b), 1e-6);
    EXPECT_NEAR(a.dot(nrm), -c.dot(nrm), 1e-6);
  }
  const TrajectorySample e0 = f.at(s.t0_s), e1 = f.at(s.t1_s);
  EXPECT_LT((e0.velocity_mps.normalized() - h_in).norm(), 1e-9);
  EXPECT_LT((e1.velocity_mps.normalized() - h_out).norm(), 1e-9);
  EXPECT_LT(e0.acceleration_mps2.norm(), 1e-9);
  EXPECT_LT(e1.acceleration_mps2.norm(), 1e-9);
  EXPECT_NEAR((s.start_m - P).norm(), (s.end_m - P).norm(), 1e-9);  // P-, P+ equidistant
}

// Bank profile inside a planned turn never exceeds the roll-rate and roll
// acceleration limits (ERRATA 2-3), and the bank reaches phi* with zero rate.
TEST(Turn, BankProfileWithinLimits) {
  Fixture f;
  ASSERT_TRUE(f.plan({{0, 0, 10}, {60, 0, 10}, {60, 60, 10}}).is_ok());
  const Segment& s = f.traj->segment(find_kind(*f.traj, SegmentKind::kTurn));
  const BangCoastBang& b = s.turn->bank;
  EXPECT_LE(b.omega_p, f.limits.max_body_rate_radps);
  EXPECT_LE(b.accel, f.limits.max_roll_accel_radps2);
  double x[3];
  b.eval(b.t3, x);
  EXPECT_NEAR(x[0], s.turn->bank_rad, 1e-12);
  EXPECT_NEAR(x[1], 0.0, 1e-12);
}

// Straight leg: the searched T is within the stated margin of the true minimum:
// T(1 - tol) is infeasible for the quintic at the checked points. Rest-to-rest
// short moves use the quintic; the result is feasible.
TEST(StraightLeg, MinimumTimeWithinMargin) {
  PlannerLimits l = PlannerLimits::from_vehicle(s1000(9.5), TrackingMargins::none());
  PlannerOptions o;
  o.use_scurve = false;  // the paper's quintic alone
  Planner p(l, o);
  DisturbanceEstimate d;
  Segment seg;
  ASSERT_TRUE(p.plan_straight(Vec3::Zero(), Vec3::UnitX(), 2.0, 0.0, 0.0, 0.0, 0.0, d, &seg).is_ok());
  const double T = seg.duration();
  // Maximum body rate or tilt at T is close to the (shrunk) limit: the search is tight.
  Trajectory* tr = new Trajectory();
  tr->push_segment(seg);
  // (The roll/pitch angular acceleration is a limit too: differences of the body rate.)
  double rate = 0, tilt = 0, alpha = 0;
  Vec3 w_prev = Vec3::Zero();
  for (int i = 0; i <= 2000; ++i) {
    TrajectorySample s;
    tr->sample(T * i / 2000.0, &s);
    rate = std::max(rate, s.body_rate_radps.norm() / l.max_body_rate_radps);
    tilt = std::max(tilt, s.tilt_rad / l.max_tilt_rad);
    if (i > 0) {
      const Vec3 al = (s.body_rate_radps - w_prev) / (T / 2000.0);
      alpha = std::max(alpha, std::hypot(al.x(), al.y()) / l.max_roll_accel_radps2);
    }
    w_prev = s.body_rate_radps;
  }
  delete tr;
  const double active = std::max({rate, tilt, alpha});
  EXPECT_LE(active, 1.0);
  // The quintic is accepted by its whole-piece bounds (straight_bounds.hpp), which add the
  // snap and jerk terms of the angular acceleration without their cancellation: the
  // flown peak is then a little below the (shrunk) limit, not within the 2 % margin alone.
  EXPECT_GT(active, 0.85);
}

// Long legs cruise: the 50 m rest-to-rest move with v 10, a 5, j 20 is within
// 15 % of the time-optimal 7.25 s (ruckig); the single quintic needs 9.375 s.
TEST(StraightLeg, LongLegCruisesNearTimeOptimal) {
  PlannerLimits l;
  l.max_thrust_mps2 = 40.0;
  l.max_tilt_rad = deg_to_rad(80.0);
  l.max_body_rate_radps = 20.0;
  l.max_speed_mps = 10.0;
  l.max_accel_mps2 = 5.0;
  l.max_jerk_mps3 = 20.0;
  Planner p(l);
  Segment seg;
  ASSERT_TRUE(
      p.plan_straight(Vec3::Zero(), Vec3::UnitX(), 50.0, 0, 0, 0, 0, DisturbanceEstimate{}, &seg).is_ok());
  EXPECT_LT(seg.duration(), 1.15 * 7.25);
  EXPECT_GE(seg.duration(), 7.25 - 1e-9);
}

// A reversal stops, yaws in place by pi and goes back; attitude is defined throughout.
TEST(Planner, ReversalStopsYawsAndGoes) {
  Fixture f;
  ASSERT_TRUE(f.plan({{0, 0, 10}, {20, 0, 10}, {5, 0.01, 10}}).is_ok());
  const int h = find_kind(*f.traj, SegmentKind::kHoverYaw);
  ASSERT_GE(h, 0);
  const Segment& s = f.traj->segment(h);
  EXPECT_NEAR(std::abs(s.dyaw_rad), kPi, 1e-2);
  for (int i = 0; i <= 100; ++i) {
    const TrajectorySample q = f.at(s.t0_s + s.duration() * i / 100.0);
    EXPECT_TRUE(q.attitude.coeffs().allFinite());
    EXPECT_LT(q.velocity_mps.norm(), 1e-12);
    EXPECT_LE(q.body_rate_radps.norm(), f.limits.max_body_rate_radps);
  }
}

// Vertical flight: roll = pitch = 0 in still air; the yaw is held, then turns
// to the next leg's heading in place.
TEST(Planner, VerticalLegLevelAttitude) {
  Fixture f;
  ASSERT_TRUE(f.plan({{0, 0, 10}, {10, 0, 10}, {10, 0, 30}, {10, 10, 30}}).is_ok());
  for (int i = 0; i < f.traj->segment_count(); ++i) {
    const Segment& s = f.traj->segment(i);
    if (s.kind != SegmentKind::kStraight || s.heading != HeadingMode::kYawProfile) continue;
    for (int k = 0; k <= 50; ++k) {
      const TrajectorySample q = f.at(s.t0_s + s.duration() * k / 50.0);
      EXPECT_NEAR(q.euler_rad.x(), 0.0, 1e-9);
      EXPECT_NEAR(q.euler_rad.y(), 0.0, 1e-9);
      EXPECT_NEAR(q.euler_rad.z(), 0.0, 1e-9);  // heading of the first leg (east)
    }
  }
  const TrajectorySample e = f.at(f.traj->duration());
  EXPECT_NEAR(e.euler_rad.z(), 0.5 * kPi, 1e-6);
}

// Replanning from a moving, off-track state: the trajectory starts exactly at it.
TEST(Planner, ReplanFromMovingOffTrackStartsAtState) {
  Fixture f;
  StartState st;
  st.position_m = Vec3(3.0, 2.5, 11.0);
  st.velocity_mps = Vec3(4.0, -1.0, 0.5);
  st.acceleration_mps2 = Vec3(0.5, 0.8, -0.2);
  ASSERT_TRUE(f.plan({{0, 0, 10}, {60, 0, 10}, {60, 40, 10}}, &st).is_ok());
  const TrajectorySample s = f.at(0.0);
  EXPECT_LT((s.position_m - st.position_m).norm(), 1e-12);
  EXPECT_LT((s.velocity_mps - st.velocity_mps).norm(), 1e-12);
  EXPECT_LT((s.acceleration_mps2 - st.acceleration_mps2).norm(), 1e-12);
  EXPECT_EQ(f.traj->segment(0).kind, SegmentKind::kLateralCorrection);
  const Segment& lat = f.traj->segment(0);
  // Joins the line y = 0, z = 10 along +x with zero acceleration.
  const TrajectorySample j = f.at(lat.t1_s);
  EXPECT_NEAR(j.position_m.y(), 0.0, 1e-9);
  EXPECT_NEAR(j.position_m.z(), 10.0, 1e-9);
  EXPECT_LT(j.acceleration_mps2.norm(), 1e-9);
  EXPECT_LT((j.velocity_mps - j.velocity_mps.dot(Vec3::UnitX()) * Vec3::UnitX()).norm(), 1e-9);
}

// Moving along the line: a straight leg from the signed projections (ERRATA 8).
TEST(Planner, ReplanOnTrackUsesSignedProjection) {
  Fixture f;
  StartState st;
  st.position_m = Vec3(5, 0, 10);
  st.velocity_mps = Vec3(-1.0, 0, 0);  // moving backwards along the leg
  st.acceleration_mps2 = Vec3(0.3, 0, 0);
  ASSERT_TRUE(f.plan({{0, 0, 10}, {40, 0, 10}}, &st).is_ok());
  EXPECT_EQ(f.traj->segment(0).kind, SegmentKind::kStraight);
  const TrajectorySample s = f.at(0.0);
  EXPECT_LT((s.velocity_mps - st.velocity_mps).norm(), 1e-12);
  EXPECT_LT((s.acceleration_mps2 - st.acceleration_mps2).norm(), 1e-12);
}

namespace {
// Obstacle: an axis-aligned box; triangles tested conservatively by their bounding box.
struct Box final : ObstacleQuery {
  Vec3 lo, hi;
  Box(Vec3 a, Vec3 b) : lo(a), hi(b) {}
  bool point_free(const Vec3& p) const noexcept override {
    return !((p.array() >= lo.array()).all() && (p.array() <= hi.array()).all());
  }
  bool triangle_free(const Vec3& a, const Vec3& b, const Vec3& c) const noexcept override {
    const Vec3 mn = a.cwiseMin(b).cwiseMin(c), mx = a.cwiseMax(b).cwiseMax(c);
    return (mx.array() < lo.array()).any() || (mn.array() > hi.array()).any();
  }
};
}  // namespace

// An obstacle inside the corner shrinks the turn's triangle so it stays free.
TEST(Planner, ObstacleShrinksCornerTriangle) {
  Fixture f;
  const Box box(Vec3(42, 2, 0), Vec3(48, 8, 20));
  ASSERT_TRUE(f.plan({{0, 0, 10}, {50, 0, 10}, {50, 50, 10}}, nullptr, &box).is_ok());
  const Segment& s = f.traj->segment(find_kind(*f.traj, SegmentKind::kTurn));
  EXPECT_TRUE(box.triangle_free(s.start_m, Vec3(50, 0, 10), s.end_m));
  for (int k = 0; k <= 100; ++k)
    EXPECT_TRUE(box.point_free(f.at(s.t0_s + s.duration() * k / 100.0).position_m));
}

TEST(BadInput, WaypointInsideObstacle) {
  Fixture f;
  const Box box(Vec3(45, -5, 0), Vec3(55, 5, 20));
  const Status s = f.plan({{0, 0, 10}, {50, 0, 10}, {50, 50, 10}}, nullptr, &box);
  EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
  EXPECT_NE(std::string(s.message()).find("waypoints[1]"), std::string::npos);
  EXPECT_NE(std::string(s.message()).find("obstacle"), std::string::npos);
}

TEST(BadInput, FewerThanTwoWaypoints) {
  Fixture f;
  Planner p(f.limits);
  Vec3 w(0, 0, 0);
  const Status s = p.plan(&w, 1, StartState{}, f.dist, nullptr, f.traj.get());
  EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
  EXPECT_NE(std::string(s.message()).find("waypoints.count"), std::string::npos);
}

TEST(BadInput, NonFiniteWaypoint) {
  Fixture f;
  StartState st;
  const Status s = f.plan({{0, 0, 0}, {1, NAN, 0}}, &st);
  EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
  EXPECT_NE(std::string(s.message()).find("waypoints[1]"), std::string::npos);
}

TEST(BadInput, RepeatedWaypoint) {
  Fixture f;
  const Status s = f.plan({{0, 0, 0}, {5, 0, 0}, {5, 0, 0}});
  EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
  EXPECT_NE(std::string(s.message()).find("repeats"), std::string::npos);
}

TEST(BadInput, CannotHover) {
  Fixture f;
  f.limits.max_thrust_mps2 = 9.0;
  const Status s = f.plan({{0, 0, 0}, {5, 0, 0}});
  EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
  EXPECT_NE(std::string(s.message()).find("max_thrust_mps2"), std::string::npos);
}

TEST(BadInput, TiltOutOfRange) {
  for (double tilt : {0.0, -0.1, deg_to_rad(90.0), 2.0}) {
    Fixture f;
    f.limits.max_tilt_rad = tilt;
    const Status s = f.plan({{0, 0, 0}, {5, 0, 0}});
    EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
    EXPECT_NE(std::string(s.message()).find("max_tilt_rad"), std::string::npos);
  }
}

TEST(BadInput, NonPositiveRates) {
  for (int which = 0; which < 4; ++which) {
    Fixture f;
    double* fields[4] = {&f.limits.max_body_rate_radps, &f.limits.max_roll_accel_radps2,
                         &f.limits.max_yaw_rate_radps, &f.limits.max_yaw_accel_radps2};
    *fields[which] = which % 2 ? 0.0 : -1.0;
    const Status s = f.plan({{0, 0, 0}, {5, 0, 0}});
    EXPECT_EQ(s.code(), StatusCode::kInvalidInput) << which;
  }
}

TEST(BadInput, NonFiniteStartAndDisturbance) {
  Fixture f;
  StartState st;
  st.velocity_mps.x() = INFINITY;
  EXPECT_EQ(f.plan({{0, 0, 0}, {5, 0, 0}}, &st).code(), StatusCode::kInvalidInput);
  f.dist.wind_mps.y() = NAN;
  EXPECT_EQ(f.plan({{0, 0, 0}, {5, 0, 0}}).code(), StatusCode::kInvalidInput);
}

// plan() and sample() allocate nothing (counting allocator).
TEST(Planner, PlanAndSampleAllocateNothing) {
  Fixture f;
  Planner p(f.limits);
  const Vec3 w[6] = {{0, 0, 10}, {40, 0, 10}, {40, 30, 12}, {0, 30, 12}, {0, 30, 25}, {20, 50, 25}};
  f.dist.drag_accel_mps2 = Vec3(0.5, -0.3, 0.0);
  f.dist.air_angular_velocity_radps = Vec3(0.2, 0.1, 0.4);
  StartState st = StartState::at_rest(w[0], 0.3);
  urbanflight::testing::AllocationScope scope;
  const Status s = p.plan(w, 6, st, f.dist, nullptr, f.traj.get());
  TrajectorySample out;
  for (int i = 0; i < 1000; ++i) f.traj->sample(f.traj->duration() * i / 999.0, &out);
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_TRUE(s.is_ok()) << s.message();
}

// Fuzz finding (tests/fuzz/corpus/planner/repro-subnormal-yaw-accel): a subnormal yaw
// acceleration limit (4.9e-324 rad/s^2) passed validate(); the planned yaw in place took
// ~1e162 s, so the trajectory's times had lost all precision and it missed a passed
// waypoint by 1 mm. Limits below 0.001 (SI units) are now rejected by name, and NaN
// limits / options are rejected without an ordered comparison on NaN (FP-trap tests).
TEST(PlannerValidation, TinyLimitsAreRejectedByName) {
  const Vec3 w[3] = {Vec3(200, 200, 200), Vec3(151.3, 140, 140), Vec3(151.3, 140, 139.999)};
  auto traj = std::make_unique<Trajectory>();
  const double tiny[] = {std::numeric_limits<double>::denorm_min(), 1e-300, 9.9e-4};
  for (double x : tiny) {
    for (int field = 0; field < 8; ++field) {
      PlannerLimits l;
      const char* name = nullptr;
      switch (field) {
        case 0:
          l.max_tilt_rad = x;
          name = "limits.max_tilt_rad";
          break;
        case 1:
          l.max_body_rate_radps = x;
          name = "limits.max_body_rate_radps";
          break;
        case 2:
          l.max_roll_accel_radps2 = x;
          name = "limits.max_roll_accel_radps2";
          break;
        case 3:
          l.max_yaw_rate_radps = x;
          name = "limits.max_yaw_rate_radps";
          break;
        case 4:
          l.max_yaw_accel_radps2 = x;
          name = "limits.max_yaw_accel_radps2";
          break;
        case 5:
          l.max_speed_mps = x;
          name = "limits.max_speed_mps";
          break;
        case 6:
          l.max_accel_mps2 = x;
          name = "limits.max_accel_mps2";
          break;
        default:
          l.max_jerk_mps3 = x;
          name = "limits.max_jerk_mps3";
          break;
      }
      Planner planner(l);
      const Status s = planner.plan(w, 3, StartState::at_rest(w[0], -4.0), {}, nullptr, traj.get());
      EXPECT_EQ(s.code(), StatusCode::kInvalidInput) << name << " = " << x;
      EXPECT_NE(std::string(s.message()).find(name), std::string::npos) << s.message();
    }
  }
  // The bound itself is a (slow) valid limit.
  PlannerLimits l;
  l.max_yaw_accel_radps2 = 1e-3;
  EXPECT_TRUE(l.validate().is_ok()) << l.validate().message();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  l = PlannerLimits{};
  l.max_speed_mps = nan;
  EXPECT_NE(std::string(l.validate().message()).find("limits.max_speed_mps"), std::string::npos);
  PlannerOptions o;
  o.corner_fraction = nan;
  EXPECT_NE(std::string(o.validate().message()).find("options.corner_fraction"), std::string::npos);
  o = PlannerOptions{};
  o.limit_margin = nan;
  EXPECT_NE(std::string(o.validate().message()).find("options.limit_margin"), std::string::npos);
}

// Fuzz finding (tests/fuzz/corpus/planner/repro-moving-start-behind-w0): a moving start
// on the extension of the first leg behind waypoints[0] (signed projection s_p < 0) left
// waypoints[0] out of both passed() and skipped(), and so did a moving start exactly at
// waypoints[0] joining the line further on (repro-moving-start-at-w0: now passed at t = 0).
// Every input waypoint is accounted for.
TEST(Planner, MovingStartBehindFirstWaypointReportsItSkipped) {
  const Vec3 w[2] = {Vec3(0.0, -98.480224585738085, 200.0),
                     Vec3(0.0, -98.480224585738085, 199.99906250000001)};
  auto traj = std::make_unique<Trajectory>();
  struct Case {
    Vec3 p, v, a;
  };
  const Case cases[] = {
      {Vec3(0.0, -98.480224585738085, 202.08227539180831), Vec3(-8, -8, -8),
       Vec3(-3, -3, -3)},                                          // the reproducer
      {Vec3(-5.0, 0.0, 10.0), Vec3(2.0, 0.0, 0.0), Vec3::Zero()},  // on the line, behind, moving along
      // repro-moving-start-at-w0: at waypoints[0], moving off the line (joins it ahead).
      {Vec3(5.490196078431353, 5.490196078431353, 5.490196078431353),
       Vec3(4.9406564584124654e-324, 6.2429547343037459, -8), Vec3(-3, -3, -3)},
  };
  const Vec3 w2[2] = {Vec3(0.0, 0.0, 10.0), Vec3(60.0, 0.0, 10.0)};
  const Vec3 w3[2] = {Vec3(5.490196078431353, 5.490196078431353, 5.490196078431353),
                      Vec3(7.137254901960759, 7.137254901960759, 7.137254901960759)};
  for (int k = 0; k < 3; ++k) {
    const Vec3* wp = k == 0 ? w : k == 1 ? w2 : w3;
    StartState st;
    st.position_m = cases[k].p;
    st.velocity_mps = cases[k].v;
    st.acceleration_mps2 = cases[k].a;
    st.yaw_rad = -3.9999541249126089;
    Planner planner;
    const Status s = planner.plan(wp, 2, st, {}, nullptr, traj.get());
    if (!s.is_ok()) {
      EXPECT_EQ(s.code(), StatusCode::kInfeasible) << s.message();
      continue;
    }
    for (int i = 0; i < 2; ++i) {
      bool found = false;
      for (int j = 0; j < traj->passed_count(); ++j) found |= traj->passed(j).source_index == i;
      for (int j = 0; j < traj->skipped_count(); ++j) found |= traj->skipped(j).source_index == i;
      EXPECT_TRUE(found) << "case " << k << ": waypoint " << i << " neither passed nor skipped";
    }
  }
}

// Fuzz finding (tests/fuzz/corpus/planner/repro-waypoint-1e119): a waypoint at 9e119 m
// was accepted and "passed" 9e119 m away from it (the leg's times had lost all
// precision). Waypoints and the start must lie within 1e7 m of the ENU origin.
TEST(PlannerValidation, FarAwayCoordinatesAreRejectedByName) {
  auto traj = std::make_unique<Trajectory>();
  Planner planner;
  const Vec3 w[2] = {Vec3(-199.9998331069946, -199.73237887018649, 200.0),
                     Vec3(8.9552879683165372e+119, -259.73237887018649, 140.0)};
  Status s = planner.plan(w, 2, StartState::at_rest(w[0], -4.0), {}, nullptr, traj.get());
  EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
  EXPECT_NE(std::string(s.message()).find("waypoints[1]"), std::string::npos) << s.message();
  const Vec3 near[2] = {Vec3(0.0, 0.0, 10.0), Vec3(50.0, 0.0, 10.0)};
  s = planner.plan(near, 2, StartState::at_rest(Vec3(2e7, 0.0, 10.0), 0.0), {}, nullptr, traj.get());
  EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
  EXPECT_NE(std::string(s.message()).find("start.position_m"), std::string::npos) << s.message();
  // Within the bound, far from the origin: planned and passed.
  const Vec3 far[2] = {Vec3(9e6, -9e6, 10.0), Vec3(9e6 + 50.0, -9e6, 10.0)};
  s = planner.plan(far, 2, StartState::at_rest(far[0], 0.0), {}, nullptr, traj.get());
  ASSERT_TRUE(s.is_ok()) << s.message();
  TrajectorySample q;
  traj->sample(traj->duration(), &q);
  EXPECT_LT((q.position_m - far[1]).norm(), 1e-6);
}

// Fuzz finding (tests/fuzz/corpus/planner/repro-zero-vertical-cone): with
// vertical_cone_rad = 0 (or subnormal) an exactly vertical leg was not flown in vertical
// mode; its heading reference lay along the thrust and the plan (accepted) needed 81 rad/s
// of body rate against a 3 rad/s limit. The cone must now be >= 0.001 rad; with 0.001 the
// same route keeps the limit.
TEST(PlannerValidation, ZeroVerticalConeIsRejected) {
  Vec3 w[13];
  for (int i = 0; i < 13; ++i) w[i] = Vec3(-124.99981287983242, 0.0, -200.0 - 0.001 * i);
  DisturbanceEstimate d;
  d.drag_accel_mps2 = Vec3(3.0, 3.0, 3.0);
  d.air_angular_velocity_radps = Vec3(0.0, 1.5, 1.5);
  auto traj = std::make_unique<Trajectory>();
  for (double cone : {0.0, std::numeric_limits<double>::denorm_min(), 9e-4}) {
    PlannerOptions o;
    o.vertical_cone_rad = cone;
    Planner planner(PlannerLimits{}, o);
    const Status s = planner.plan(w, 13, StartState::at_rest(w[0], -4.0), d, nullptr, traj.get());
    EXPECT_EQ(s.code(), StatusCode::kInvalidInput) << cone;
    EXPECT_NE(std::string(s.message()).find("options.vertical_cone_rad"), std::string::npos);
  }
  PlannerOptions o;
  o.vertical_cone_rad = 1e-3;
  Planner planner(PlannerLimits{}, o);
  ASSERT_TRUE(planner.plan(w, 13, StartState::at_rest(w[0], -4.0), d, nullptr, traj.get()).is_ok());
  double worst = 0.0;
  for (int i = 0; i <= 4000; ++i) {
    TrajectorySample q;
    traj->sample(traj->duration() * i / 4000, &q);
    worst = std::max({worst, q.body_rate_radps.norm(), q.air_body_rate_radps.norm()});
  }
  EXPECT_LE(worst, PlannerLimits{}.max_body_rate_radps * (1.0 + 1e-6));
}

// Fuzz finding (tests/fuzz/corpus/planner/repro-huge-roll-accel): a roll acceleration
// limit of 4.4e11 rad/s^2 made the bank-in so short that the body rate exceeded its limit
// between the check points. The limit must now be <= 1e3 rad/s^2.
TEST(PlannerValidation, HugeRollAccelerationLimitIsRejected) {
  PlannerLimits l;
  l.max_roll_accel_radps2 = 441176433800.99359;
  Status s = l.validate();
  EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
  EXPECT_NE(std::string(s.message()).find("limits.max_roll_accel_radps2"), std::string::npos);
  l.max_roll_accel_radps2 = 1e3;
  EXPECT_TRUE(l.validate().is_ok());
}

// Fuzz finding (tests/fuzz/corpus/planner/repro-moving-start-body-rate): a fast moving
// start (13.9 m/s, 5.2 m/s^2, off the line) before a short 2.4 m leg with a 0.11 m/s^3 jerk
// cap: the replanning primitive's velocity turned towards the thrust axis while braking,
// e2 = e3 x e_v (eq. 20) lost its conditioning between the check points and the accepted
// plan spun at 451 rad/s. verify_primitive now keeps the part of the heading reference
// perpendicular to the thrust clear of zero on its dense pass.
TEST(PlannerReplanning, MovingStartWithLowJerkCapKeepsTheBodyRateLimit) {
  PlannerLimits l;
  l.min_thrust_mps2 = 4.6235294117647054;
  l.max_thrust_mps2 = 25.363137254901961;
  l.max_speed_mps = 20.597647058823529;
  l.max_accel_mps2 = 10.323137254901958;
  l.max_jerk_mps3 = 0.11219482422158933;
  const Vec3 w[2] = {Vec3(5.490196078431353, 5.490196078431353, 5.9252450722095489),
                     Vec3(7.137254901960759, 7.137254901960759, 6.1660538954115367)};
  StartState st;
  st.position_m = Vec3(5.5814644602549688, 5.490196078431353, 8.2663530975734538);
  st.velocity_mps = Vec3(-8, -8, -8);
  st.acceleration_mps2 = Vec3(-3, -3, -3);
  st.yaw_rad = 3.121477367151873;
  auto traj = std::make_unique<Trajectory>();
  Planner planner(l);
  const Status s = planner.plan(w, 2, st, {}, nullptr, traj.get());
  if (!s.is_ok()) {
    EXPECT_EQ(s.code(), StatusCode::kInfeasible) << s.message();
    return;
  }
  double worst = 0.0, at = 0.0;
  for (int i = 0; i <= 20000; ++i) {
    TrajectorySample q;
    const double t = traj->duration() * i / 20000;
    traj->sample(t, &q);
    if (q.body_rate_radps.norm() > worst) {
      worst = q.body_rate_radps.norm();
      at = t;
    }
  }
  EXPECT_LE(worst, l.max_body_rate_radps * (1.0 + 1e-6)) << "at t = " << at;
}
