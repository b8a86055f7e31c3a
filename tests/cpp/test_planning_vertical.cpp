// Steep legs and the 5-degree vertical cone (docs/planner.md, "Vertical flight"): a leg more
// than PlannerOptions::vertical_cone_rad (5 deg) from the vertical is flown with the
// side-slip-free attitude (body x axis in the plane of the velocity and the thrust), with
// coordinated turns at its corners; a leg inside the cone is flown with a fixed yaw. Checked
// with the independent oracle (numerical derivatives of the sampled position and attitude:
// every limit, the yaw rate and yaw acceleration included) and with the side slip computed
// from the sampled attitude and the numerical velocity.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <memory>
#include <string>
#include <vector>

#include "planning_oracle.hpp"
#include "planning_test_support.hpp"
#include "urbanflight/planning/planner.hpp"

using namespace urbanflight;
using namespace urbanflight;
using oracle::Oracle;
using test_support::ok;
using test_support::plan_route;
using test_support::s1000_limits;

namespace {

constexpr double kDeg = kPi / 180.0;

// Level leg, a climb at beta from the vertical, level leg off to the side.
std::vector<Vec3> steep_route(double beta_rad, double climb_m = 30.0) {
  const Vec3 a(0, 0, 10), b(40, 0, 10);
  const Vec3 c = b + climb_m * Vec3(std::sin(beta_rad), 0.0, std::cos(beta_rad));
  return {a, b, c, c + Vec3(0, 40, 0)};
}

DisturbanceEstimate crosswind() {
  DisturbanceEstimate d;
  d.wind_mps = Vec3(2.0, 4.0, 0.0);
  d.drag_accel_mps2 = 0.03 * d.wind_mps.norm() * d.wind_mps;  // quadratic drag of that wind
  return d;
}

// Largest side slip |e2 . v| / |v| over the samples of segments on steep legs or turns
// (speed > 0.5 m/s), with v by central differences of the sampled position and e2 from the
// sampled attitude.
struct SlipReport {
  double slip = 0.0;
  int samples = 0;
};
SlipReport side_slip(const Trajectory& tr, double beta_rad) {
  SlipReport r;
  const double h = 1e-4;
  TrajectorySample s, sm, sp;
  for (double t = 2 * h; t < tr.duration() - 2 * h; t += 2e-3) {
    tr.sample(t, &s);
    const Segment& seg = tr.segment(s.segment_index);
    if (seg.kind != SegmentKind::kStraight && seg.kind != SegmentKind::kTurn) continue;
    tr.sample(t - h, &sm);
    tr.sample(t + h, &sp);
    const Vec3 v = (sp.position_m - sm.position_m) / (2 * h);
    if (v.norm() < 0.5) continue;
    // Only the steep leg and the turns next to it (level legs are covered elsewhere).
    const Vec3 dir = v.normalized();
    if (seg.kind == SegmentKind::kStraight && std::abs(dir.z()) < 0.5 * std::cos(beta_rad)) continue;
    const Vec3 e2 = s.attitude.toRotationMatrix().col(1);
    r.slip = std::max(r.slip, std::abs(e2.dot(v)) / v.norm());
    ++r.samples;
  }
  return r;
}

int count_kind(const Trajectory& tr, SegmentKind k) {
  int n = 0;
  for (int i = 0; i < tr.segment_count(); ++i) n += tr.segment(i).kind == k;
  return n;
}

TEST(PlannerVertical, DefaultConeIsFiveDegrees) {
  EXPECT_NEAR(PlannerOptions{}.vertical_cone_rad, 5.0 * kDeg, 1e-15);
}

// Legs at 6, 10, 20 and 29 deg from the vertical (all inside the former 30-degree cone):
// no side slip, coordinated turns onto the steep leg (still air), every limit held (the oracle's yaw rate
// and yaw acceleration among them), in still air and with a crosswind drag.
TEST(PlannerVertical, SteepLegsOutsideTheConeHaveNoSideSlip) {
  const PlannerLimits l = s1000_limits();
  for (const double beta_deg : {6.0, 10.0, 20.0, 29.0}) {
    for (const bool wind : {false, true}) {
      const std::string what = std::to_string(beta_deg) + " deg" + (wind ? ", crosswind" : "");
      auto tr = std::make_unique<Trajectory>();
      ASSERT_TRUE(ok(
          plan_route(steep_route(beta_deg * kDeg), l, tr.get(), wind ? crosswind() : DisturbanceEstimate{})))
          << what;
      // In still air the corner onto the steep leg is a coordinated turn (with the crosswind at
      // 6 deg its turn checks may fail and it stops instead: also side-slip free).
      if (!wind) {
        EXPECT_GE(count_kind(*tr, SegmentKind::kTurn), 1) << what << ": the corner turns";
      }
      // The steep leg is flown with the leg-direction heading (not the cone's fixed yaw).
      int steep_free = 0;
      for (int i = 0; i < tr->segment_count(); ++i) {
        const Segment& g = tr->segment(i);
        const Vec3 d = g.end_m - g.start_m;
        steep_free += g.kind == SegmentKind::kStraight && g.heading == HeadingMode::kLegDirection &&
                      d.z() > 0.5 * d.norm();
      }
      EXPECT_EQ(steep_free, 1) << what;
      const SlipReport sr = side_slip(*tr, beta_deg * kDeg);
      EXPECT_GT(sr.samples, 100) << what;
      // Numerical velocity: O(h^2) truncation, far below this.
      EXPECT_LT(sr.slip, 1e-5) << what;
      Oracle orc(*tr, l);
      orc.check_dense();
      EXPECT_EQ(orc.report().violations, 0) << what << ": " << orc.report().first_violation;
      EXPECT_TRUE(orc.agreement_ok()) << what << ": " << orc.summary();
      EXPECT_LE(orc.report().yaw_rate.use, 1.0) << what;
      EXPECT_LE(orc.report().yaw_accel.use, 1.0) << what;
    }
  }
}

// Inside the cone (3 deg from the vertical, climbing and descending): the leg is flown with
// the heading of the leg before held (the yaw is constant on it), the vehicle stops at both
// ends, and the limits hold.
TEST(PlannerVertical, LegsInsideTheConeHoldTheYaw) {
  const PlannerLimits l = s1000_limits();
  for (const double climb : {30.0, -8.0}) {
    auto tr = std::make_unique<Trajectory>();
    ASSERT_TRUE(ok(plan_route(steep_route(3.0 * kDeg, climb), l, tr.get()))) << climb;
    EXPECT_EQ(count_kind(*tr, SegmentKind::kTurn), 0) << climb;
    int steep_segments = 0;
    for (int i = 0; i < tr->segment_count(); ++i) {
      const Segment& seg = tr->segment(i);
      if (seg.kind != SegmentKind::kStraight) continue;
      const Vec3 d = seg.end_m - seg.start_m;
      if (std::abs(d.z()) < std::cos(5.0 * kDeg) * d.norm()) continue;
      ++steep_segments;
      TrajectorySample s0, s;
      tr->sample(seg.t0_s, &s0);
      for (int k = 1; k <= 200; ++k) {
        tr->sample(seg.t0_s + (seg.t1_s - seg.t0_s) * k / 200.0, &s);
        const Vec3 x0 = s0.attitude.toRotationMatrix().col(0), x = s.attitude.toRotationMatrix().col(0);
        // The yaw (heading of the body x axis) equals the yaw at the leg's start.
        EXPECT_NEAR(std::atan2(x.y(), x.x()), std::atan2(x0.y(), x0.x()), 1e-9) << climb;
      }
    }
    EXPECT_EQ(steep_segments, 1) << climb;
    Oracle orc(*tr, l);
    orc.check_dense();
    EXPECT_EQ(orc.report().violations, 0) << orc.report().first_violation;
  }
}

// Seeded random routes whose legs lie 5.5-30 deg from the vertical (climbs and descents,
// random corners between them and level legs), in the paper's urban disturbance range: every
// limit held by the oracle's measure, no side slip on any leg-direction or turn segment.
// Regression (issue 11): a stop between steep legs yaws in place about a thrust axis that
// turns (a drag rate). The straight legs at rest have omega_z = (e_v.e3) omega_x / |e3 x e_v|
// with e_v the steep leg direction; the hover yaw must start and end with that same body rate,
// or the rate jumps at the junction (an unbounded yaw acceleration). Checked from the sampled
// attitude only: the body rate by central differences on each side of every hover junction
// (one-sided stencils that stay inside one segment), and the oracle across the junctions.
TEST(PlannerVertical, HoverYawBetweenSteepLegsHasContinuousBodyRateInDriftingDrag) {
  const PlannerLimits l = s1000_limits();
  const double beta = 6.0 * kDeg;
  const Vec3 a(0, 0, 20);
  const Vec3 b = a + 25.0 * Vec3(std::sin(beta), 0.0, std::cos(beta));   // steep climb
  const Vec3 c = b + 25.0 * Vec3(-std::sin(beta), 0.0, std::cos(beta));  // reverse its tilt
  const Vec3 e = c + 25.0 * Vec3(0.0, std::sin(beta), -std::cos(beta));  // steep descent
  DisturbanceEstimate d = crosswind();
  d.drag_accel_rate_mps3 = Vec3(0.0, 0.01, 0.0);
  auto tr = std::make_unique<Trajectory>();
  ASSERT_TRUE(ok(plan_route({a, b, c, e}, l, tr.get(), d)));
  int hover_junctions = 0;
  double worst_jump = 0.0;
  const double h = 1e-4;
  // Body rate from the sampled attitude: log(q(t0)^-1 q(t1)) / (t1 - t0).
  auto rate = [&](double t0, double t1) {
    TrajectorySample s0, s1;
    tr->sample(t0, &s0);
    tr->sample(t1, &s1);
    const Eigen::AngleAxisd aa(s0.attitude.conjugate() * s1.attitude);
    return Vec3(aa.angle() * aa.axis() / (t1 - t0));
  };
  for (int i = 0; i < tr->segment_count(); ++i) {
    const Segment& g = tr->segment(i);
    if (g.kind != SegmentKind::kHoverYaw || g.duration() < 10 * h) continue;
    for (double tj : {g.t0_s, g.t1_s}) {
      if (tj < 4 * h || tj > tr->duration() - 4 * h) continue;
      ++hover_junctions;
      // Second-order one-sided differences: w(tj-) ~ 2 w[tj-h, tj] - w[tj-2h, tj-h], and so on.
      const Vec3 wl = 1.5 * rate(tj - h, tj) - 0.5 * rate(tj - 2 * h, tj - h);
      const Vec3 wr = 1.5 * rate(tj, tj + h) - 0.5 * rate(tj + h, tj + 2 * h);
      worst_jump = std::max(worst_jump, (wr - wl).norm());
    }
  }
  std::printf("[hover junctions] %d junctions, largest body-rate jump %.3e rad/s\n", hover_junctions,
              worst_jump);
  EXPECT_GE(hover_junctions, 2);
  // Before the fix the jump was about 5e-3 rad/s (cot(6 deg) times omega_x ~ 5e-4 rad/s).
  EXPECT_LT(worst_jump, 1e-5);
  oracle::OracleOptions o;
  o.centre_step_s = 1e-3;
  Oracle orc(*tr, l, o);
  orc.check_dense();
  EXPECT_EQ(orc.report().violations, 0) << orc.report().first_violation;
}

TEST(PlannerVertical, RandomSteepRoutesHoldEveryLimitWithoutSideSlip) {
  std::mt19937_64 rng(20261218);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int routes = 150;
  int planned = 0, steep_legs = 0, steep_segments = 0, steep_fixed_yaw = 0;
  double worst_slip = 0.0;
  auto tr = std::make_unique<Trajectory>();
  for (int r = 0; r < routes; ++r) {
    const PlannerLimits l = s1000_limits();
    std::vector<Vec3> w = {Vec3(0, 0, 50)};
    const int n = 3 + static_cast<int>(4 * u(rng));
    for (int i = 1; i < n; ++i) {
      const double az = 2 * kPi * u(rng);
      Vec3 h;
      if (u(rng) < 0.6) {
        const double beta = (5.5 + 24.5 * u(rng)) * kDeg;  // from the vertical
        h = Vec3(std::sin(beta) * std::cos(az), std::sin(beta) * std::sin(az),
                 (u(rng) < 0.5 ? 1.0 : -1.0) * std::cos(beta));
        ++steep_legs;
      } else {
        h = Vec3(std::cos(az), std::sin(az), 0.0);
      }
      w.push_back(w.back() + (8.0 + 30.0 * u(rng)) * h);
    }
    const DisturbanceEstimate d =
        u(rng) < 0.5 ? test_support::random_urban_disturbance(rng, l) : DisturbanceEstimate{};
    const Status st = plan_route(w, l, tr.get(), d);
    if (!st.is_ok()) {
      EXPECT_EQ(st.code(), StatusCode::kInfeasible) << "route " << r << ": " << st.message();
      continue;
    }
    ++planned;
    oracle::OracleOptions o;
    o.centre_step_s = 5e-3;
    Oracle orc(*tr, l, o);
    orc.check_dense();
    EXPECT_EQ(orc.report().violations, 0) << "route " << r << ": " << orc.report().first_violation;
    EXPECT_TRUE(orc.agreement_ok()) << "route " << r << ": " << orc.summary();
    for (int i = 0; i < tr->segment_count(); ++i) {
      const Segment& g = tr->segment(i);
      const Vec3 dv = g.end_m - g.start_m;
      if (g.kind != SegmentKind::kStraight || std::abs(dv.z()) < std::cos(30.0 * kDeg) * dv.norm()) continue;
      ++steep_segments;
      steep_fixed_yaw += g.heading == HeadingMode::kYawProfile;
    }
    TrajectorySample q;
    for (double t = 0.0; t <= tr->duration(); t += 5e-3) {
      tr->sample(t, &q);
      const Segment& g = tr->segment(q.segment_index);
      const double speed = q.velocity_mps.norm();
      if (speed > 0.1 && g.heading != HeadingMode::kYawProfile) {
        const Vec3 e2 = q.attitude.toRotationMatrix().col(1);
        worst_slip = std::max(worst_slip, std::abs(e2.dot(q.velocity_mps)) / speed);
      }
    }
  }
  std::printf(
      "[steep routes] %d routes, %d planned, %d steep legs, %d steep straight segments (%d with the "
      "fixed-yaw fallback), worst slip %.2e\n",
      routes, planned, steep_legs, steep_segments, steep_fixed_yaw, worst_slip);
  EXPECT_GE(planned, routes * 9 / 10);
  // The fallback is the exception: most steep legs fly side-slip free.
  EXPECT_LE(steep_fixed_yaw, steep_segments / 10);
  EXPECT_LE(worst_slip, 1e-6);
}

}  // namespace
