// Seeded random routes checked by the independent limit oracle (planning_oracle.hpp):
// street grids, random and near-reversal turns, steep and vertical legs, short legs of
// 1-20 m, winds in the paper's range (drag, drag rate, vorticity), finite acceleration and
// jerk caps on part of the routes, and moving off-track starts. Zero violations of any
// PlannerLimits field; the sampled derivatives agree with the numerical ones; position to
// jerk, body rate and attitude continuous at every segment and piece boundary
// (Oracle::check_junctions, tolerances in JunctionOptions) except those the oracle exempts
// by construction (the replanning primitive and quintic legs: their end jerk is not zero),
// which are counted; the angular acceleration is checked across every other boundary.
//
// Centres per route (each a 5-point stencil at h = 1 ms): 16 uniform, and for every segment
// its ends, its middle, the piece boundaries of straight legs and the bank-in knots of turns
// (both sides, mirrored): where the limits peak (the polynomial pieces are checked densely in
// test_planning_limits.cpp). Routes: 20 000 by default; UF_PROPERTY_ROUTES overrides it, the
// sanitizer build defaults to 2 000.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "planning_oracle.hpp"
#include "planning_test_support.hpp"
#include "urbanflight/planning/planner.hpp"
#include "urbanflight/vehicle/presets.hpp"

using namespace urbanflight;
using namespace urbanflight;

namespace {

using Route = test_support::RandomRoute;
using test_support::random_unit;

Route random_route(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Route r;
  r.limits = PlannerLimits::from_vehicle(s1000(6.0 + 5.0 * u(rng)), TrackingMargins::none());
  r.limits.max_tilt_rad = deg_to_rad(30.0 + 20.0 * u(rng));
  r.limits.max_body_rate_radps = 2.5 + 2.0 * u(rng);
  r.limits.max_speed_mps = 5.0 + 12.0 * u(rng);
  if (u(rng) < 0.4) {  // user caps on acceleration and jerk
    r.limits.max_accel_mps2 = 2.0 + 6.0 * u(rng);
    r.limits.max_jerk_mps3 = 5.0 + 30.0 * u(rng);
  }
  const int n = 2 + static_cast<int>(u(rng) * 11.0);
  Vec3 p(100 * u(rng), 100 * u(rng), 5 + 30 * u(rng));
  const bool grid = u(rng) < 0.25;  // street grid: axis-aligned legs, right-angle corners
  Vec3 h = grid ? Vec3(1, 0, 0) : random_unit(rng);
  r.w.push_back(p);
  for (int i = 1; i < n; ++i) {
    const double kind = u(rng);
    if (grid) {
      if (kind < 0.5)
        h = Vec3(-h.y(), h.x(), 0.0);
      else if (kind < 0.9)
        h = Vec3(h.y(), -h.x(), 0.0);
    } else if (kind < 0.12) {
      h = (h + 1e-6 * std::pow(1e3, u(rng)) * random_unit(rng)).normalized();  // near collinear
    } else if (kind < 0.24) {
      h = (-h + 1e-3 * std::pow(1e2, u(rng)) * random_unit(rng)).normalized();  // near reversal
    } else if (kind < 0.32) {
      h = Vec3(0, 0, u(rng) < 0.5 ? 1.0 : -1.0);  // vertical
    } else if (kind < 0.42) {
      h = random_unit(rng);  // steep
    } else {
      h = random_unit(rng);
      h.z() *= 0.4;
      h.normalize();
    }
    const double len = u(rng) < 0.3 ? 1.0 + 19.0 * u(rng) : 2.0 + 60.0 * u(rng) * u(rng);
    p = p + len * h;
    r.w.push_back(p);
  }
  r.d = test_support::random_urban_disturbance(rng, r.limits);
  return r;
}

std::vector<double> centres(const Trajectory& tr, double h) {
  std::vector<double> ts;
  const double T = tr.duration();
  for (int i = 0; i <= 16; ++i) ts.push_back(T * i / 16.0);
  for (int i = 0; i < tr.segment_count(); ++i) {
    const Segment& g = tr.segment(i);
    for (double t : {g.t0_s + 3 * h, g.t1_s - 3 * h, 0.5 * (g.t0_s + g.t1_s)}) ts.push_back(t);
    // Stencils across the boundary (the angular acceleration there shows a body-rate jump).
    for (double t : {g.t0_s - h, g.t0_s, g.t0_s + h}) ts.push_back(t);
    if (g.kind == SegmentKind::kStraight) {
      double t = g.t0_s;
      for (int k = 0; k < g.profile.count; ++k) {
        ts.push_back(t + 0.5 * g.profile.pieces[k].duration_s);
        t += g.profile.pieces[k].duration_s;
        ts.push_back(t - 3 * h);
        ts.push_back(t + 3 * h);
        if (k + 1 < g.profile.count) ts.push_back(t);
      }
    } else if (g.kind == SegmentKind::kTurn) {
      for (int k = 0; k <= kTurnKnots; ++k) {
        for (double side : {-3 * h, 3 * h}) {
          ts.push_back(g.t0_s + g.turn->knot_t[k] + side);
          ts.push_back(g.t1_s - g.turn->knot_t[k] - side);
        }
      }
    } else {
      for (int k = 1; k < 8; ++k) ts.push_back(g.t0_s + g.duration() * k / 8.0);
    }
  }
  return ts;
}

void run(bool moving, int routes, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unif(0.0, 1.0);
  auto traj = std::make_unique<Trajectory>();
  int planned = 0, infeasible = 0, bad_routes = 0, disagree = 0;
  long total_centres = 0;
  long junctions = 0, exempt = 0;
  int jump_routes = 0;
  double max_jump[6] = {}, max_exempt_jump = 0.0, max_rate_jump = 0.0;
  std::string first;
  double worst[11] = {};
  for (int r = 0; r < routes; ++r) {
    const Route route = random_route(rng);
    Planner planner(route.limits);
    StartState st = StartState::at_rest(route.w[0], 0.0);
    if (moving) {
      st.position_m += 3.0 * unif(rng) * random_unit(rng);
      st.velocity_mps = std::min(5.0, 0.9 * route.limits.max_speed_mps) * unif(rng) * random_unit(rng);
      st.acceleration_mps2 = 2.0 * unif(rng) * random_unit(rng);
      st.velocity_mps.z() *= 0.3;
      st.acceleration_mps2.z() *= 0.3;
    }
    const Status s =
        planner.plan(route.w.data(), static_cast<int>(route.w.size()), st, route.d, nullptr, traj.get());
    if (!s.is_ok()) {
      ASSERT_EQ(s.code(), StatusCode::kInfeasible) << "route " << r << ": " << s.message();
      ++infeasible;
      continue;
    }
    ++planned;
    oracle::OracleOptions o;
    // The start state is given: its speed and acceleration may exceed the caps.
    o.speed_limit_mps = std::max(route.limits.max_speed_mps, st.velocity_mps.norm());
    o.accel_limit_mps2 = std::max(route.limits.max_accel_mps2, st.acceleration_mps2.norm());
    oracle::Oracle orc(*traj, route.limits, o);
    orc.check_times(centres(*traj, o.h_s));
    const oracle::OracleReport& rep = orc.report();
    total_centres += rep.centres;
    const oracle::Worst* ws[11] = {&rep.speed,      &rep.accel,    &rep.jerk,     &rep.thrust_hi,
                                   &rep.thrust_lo,  &rep.tilt,     &rep.rate,     &rep.air_rate,
                                   &rep.roll_accel, &rep.yaw_rate, &rep.yaw_accel};
    for (int i = 0; i < 11; ++i) worst[i] = std::max(worst[i], ws[i]->use);
    if (rep.violations > 0) {
      ++bad_routes;
      if (first.empty()) first = "route " + std::to_string(r) + ": " + rep.first_violation;
    }
    const oracle::JunctionReport jr = orc.check_junctions();
    junctions += jr.checked;
    exempt += jr.exempt;
    for (int i = 0; i < 6; ++i) max_jump[i] = std::max(max_jump[i], jr.max_jump[i]);
    max_exempt_jump = std::max(max_exempt_jump, jr.max_exempt_rate_jump);
    max_rate_jump = std::max(max_rate_jump, rep.max_rate_jump);
    if (jr.jumps > 0) {
      ++jump_routes;
      if (first.empty()) first = "route " + std::to_string(r) + ": " + jr.first;
    }
    if (!orc.agreement_ok()) {
      ++disagree;
      if (first.empty()) first = "route " + std::to_string(r) + " disagrees: " + orc.summary();
    }
  }
  std::printf(
      "[oracle property%s] routes %d planned %d infeasible %d, centres %ld, routes with a "
      "violation %d, disagreeing %d\n",
      moving ? " moving start" : "", routes, planned, infeasible, total_centres, bad_routes, disagree);
  std::printf(
      "[oracle property] largest use: speed %.4f accel %.4f jerk %.4f thrust %.4f/%.4f tilt "
      "%.4f rate %.4f air %.4f roll_acc %.4f yaw_rate %.4f yaw_acc %.4f\n",
      worst[0], worst[1], worst[2], worst[3], worst[4], worst[5], worst[6], worst[7], worst[8], worst[9],
      worst[10]);
  std::printf(
      "[oracle property] junctions checked %ld (routes with a jump %d), exempt %ld; largest "
      "jump p %.1e v %.1e a %.1e j %.1e omega %.1e att %.1e; body-rate jump at exempt "
      "boundaries %.3f rad/s\n",
      junctions, jump_routes, exempt, max_jump[0], max_jump[1], max_jump[2], max_jump[3], max_jump[4],
      max_jump[5], std::max(max_exempt_jump, max_rate_jump));
  EXPECT_EQ(jump_routes, 0) << first;
  EXPECT_EQ(bad_routes, 0) << first;
  EXPECT_EQ(disagree, 0) << first;
  EXPECT_LE(infeasible, routes / 50) << "more than 2 % of the random routes were infeasible";
}

}  // namespace

TEST(PlannerOracleProperty, RandomRoutesHoldEveryLimit) {
  run(false, test_support::property_route_count(), 20261217);
}

// Replanning: a tenth as many routes, each from a moving, off-track start.
TEST(PlannerOracleProperty, RandomReplanningStartsHoldEveryLimit) {
  run(true, std::max(1, test_support::property_route_count() / 10), 4242);
}
