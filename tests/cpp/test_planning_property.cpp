// Seeded property test over random routes (2 to 12 waypoints, near-collinear,
// near-reversal and vertical legs, random wind, drag and vorticity): at dense
// samples the limits hold, kept waypoints are passed, position / velocity /
// acceleration and attitude are continuous at every junction, side-slip is
// zero, nothing is NaN.
//
// Routes: 20 000 by default; UF_PROPERTY_ROUTES overrides it, and the
// sanitizer build defaults to 2 000 (docs/planner.md).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <random>
#include <string>
#include <vector>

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
  const int n = 2 + static_cast<int>(u(rng) * 11.0);
  Vec3 p(100 * u(rng), 100 * u(rng), 5 + 30 * u(rng));
  Vec3 h = random_unit(rng);
  r.w.push_back(p);
  for (int i = 1; i < n; ++i) {
    const double kind = u(rng);
    if (kind < 0.15) {
      h = (h + 1e-6 * std::pow(1e3, u(rng)) * random_unit(rng)).normalized();  // near collinear
    } else if (kind < 0.27) {
      h = (-h + 1e-3 * std::pow(1e2, u(rng)) * random_unit(rng)).normalized();  // near reversal
    } else if (kind < 0.37) {
      h = Vec3(0, 0, u(rng) < 0.5 ? 1.0 : -1.0);  // vertical
    } else {
      h = random_unit(rng);
      h.z() *= 0.4;
      h.normalize();
    }
    const double len = 2.0 + 60.0 * u(rng) * u(rng);
    p = p + len * h;
    r.w.push_back(p);
  }
  r.d = test_support::random_urban_disturbance(rng, r.limits);
  return r;
}

double rotation_distance(const Quat& a, const Quat& b) { return a.angularDistance(b); }

// moving: the start is a random moving, off-track state near the first waypoint
// (replanning); the trajectory must start exactly at it.
void run_property(bool moving, int routes, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unif(0.0, 1.0);
  auto traj = std::make_unique<Trajectory>();
  int planned = 0, infeasible = 0;
  double worst_thrust = 0, worst_tilt = 0, worst_rate = 0, worst_pass = 0, worst_slip = 0;
  double worst_dp = 0, worst_dv = 0, worst_da = 0, worst_datt = 0;
  double plan_time = 0.0, worst_start = 0.0;
  std::string worst_rate_where = "none";
  for (int r = 0; r < routes; ++r) {
    const Route route = random_route(rng);
    Planner planner(route.limits);
    StartState st = StartState::at_rest(route.w[0], 0.0);
    if (moving) {
      st.position_m += 3.0 * unif(rng) * random_unit(rng);
      st.velocity_mps = 5.0 * unif(rng) * random_unit(rng);
      st.acceleration_mps2 = 2.0 * unif(rng) * random_unit(rng);
      st.velocity_mps.z() *= 0.3;
      st.acceleration_mps2.z() *= 0.3;
    }
    const auto t0 = std::chrono::steady_clock::now();
    const Status s =
        planner.plan(route.w.data(), static_cast<int>(route.w.size()), st, route.d, nullptr, traj.get());
    plan_time += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!s.is_ok()) {
      ASSERT_EQ(s.code(), StatusCode::kInfeasible) << "route " << r << ": " << s.message();
      if (infeasible < 5 && std::getenv("UF_DEBUG")) std::printf("infeasible %d: %s\n", r, s.message());
      ++infeasible;
      continue;
    }
    ++planned;
    const PlannerLimits& l = route.limits;
    const Trajectory& tr = *traj;
    {
      TrajectorySample q0;
      tr.sample(0.0, &q0);
      worst_start = std::max({worst_start, (q0.position_m - st.position_m).norm(),
                              (q0.velocity_mps - st.velocity_mps).norm(),
                              (q0.acceleration_mps2 - st.acceleration_mps2).norm()});
    }
    ASSERT_TRUE(std::isfinite(tr.duration()));
    // Dense samples: uniform plus points inside every segment.
    std::vector<double> times;
    const int n_uniform = 400;
    for (int i = 0; i <= n_uniform; ++i) times.push_back(tr.duration() * i / n_uniform);
    for (int i = 0; i < tr.segment_count(); ++i) {
      const Segment& g = tr.segment(i);
      for (int k = 0; k <= 16; ++k) times.push_back(g.t0_s + g.duration() * k / 16.0);
    }
    for (double t : times) {
      TrajectorySample q;
      tr.sample(t, &q);
      ASSERT_TRUE(q.position_m.allFinite() && q.velocity_mps.allFinite() && q.acceleration_mps2.allFinite() &&
                  q.jerk_mps3.allFinite() && q.attitude.coeffs().allFinite() && q.euler_rad.allFinite() &&
                  q.body_rate_radps.allFinite() && std::isfinite(q.thrust_mps2))
          << "route " << r << " t " << t;
      worst_thrust = std::max(
          {worst_thrust, q.thrust_mps2 / l.max_thrust_mps2 - 1.0, l.min_thrust_mps2 - q.thrust_mps2});
      worst_tilt = std::max(worst_tilt, q.tilt_rad / l.max_tilt_rad - 1.0);
      const Segment& g = tr.segment(q.segment_index);
      const double rate_excess =
          std::max(q.body_rate_radps.norm(), q.air_body_rate_radps.norm()) / l.max_body_rate_radps - 1.0;
      if (rate_excess > worst_rate) {
        worst_rate = rate_excess;
        worst_rate_where = "route " + std::to_string(r) + " segment " + std::to_string(q.segment_index) +
                           " (" + to_string(g.kind) + ") t " + std::to_string(t - g.t0_s) + " of " +
                           std::to_string(g.duration());
      }
      const double speed = q.velocity_mps.norm();
      if (speed > 0.1 && g.heading != HeadingMode::kYawProfile) {
        const Vec3 e2 = q.attitude.toRotationMatrix().col(1);
        worst_slip = std::max(worst_slip, std::abs(e2.dot(q.velocity_mps)) / speed);
      }
    }
    for (int i = 0; i < tr.passed_count(); ++i) {
      TrajectorySample q;
      tr.sample(tr.passed(i).time_s, &q);
      worst_pass = std::max(worst_pass, (q.position_m - tr.passed(i).position_m).norm());
    }
    // Last waypoint reached at rest.
    {
      TrajectorySample q;
      tr.sample(tr.duration(), &q);
      worst_pass = std::max(worst_pass, (q.position_m - route.w.back()).norm());
      ASSERT_LT(q.velocity_mps.norm(), 1e-9);
    }
    // Junctions: each segment's end equals the next one's start.
    for (int i = 0; i + 1 < tr.segment_count(); ++i) {
      const Segment& a = tr.segment(i);
      const Segment& b = tr.segment(i + 1);
      ASSERT_NEAR(a.t1_s, b.t0_s, 1e-12);
      Kinematics ka, kb;
      segment_kinematics(a, a.duration(), &ka);
      segment_kinematics(b, 0.0, &kb);
      worst_dp = std::max(worst_dp, (ka.p - kb.p).norm());
      worst_dv = std::max(worst_dv, (ka.v - kb.v).norm());
      worst_da = std::max(worst_da, (ka.a - kb.a).norm());
      TrajectorySample sa, sb;
      const double tau = tr.disturbance().time_s + a.t1_s;
      flatness(ka, tr.disturbance(), tau, &sa);
      flatness(kb, tr.disturbance(), tau, &sb);
      worst_datt = std::max(worst_datt, rotation_distance(sa.attitude, sb.attitude));
    }
  }
  std::printf("[property%s] routes %d planned %d infeasible %d, mean plan %.1f us, start error %.1e\n",
              moving ? " moving start" : "", routes, planned, infeasible, 1e6 * plan_time / routes,
              worst_start);
  std::printf(
      "[property] worst: thrust %.2e tilt %.2e rate %.2e (relative excess), pass %.2e m, "
      "slip %.2e, junction dp %.2e dv %.2e da %.2e datt %.2e\n",
      worst_thrust, worst_tilt, worst_rate, worst_pass, worst_slip, worst_dp, worst_dv, worst_da, worst_datt);
  EXPECT_LE(worst_thrust, 1e-6);
  EXPECT_LE(worst_tilt, 1e-6);
  EXPECT_LE(worst_rate, 1e-6) << worst_rate_where;
  EXPECT_LE(worst_pass, 1e-6);
  EXPECT_LE(worst_slip, 1e-6);
  EXPECT_LE(worst_dp, 1e-6);
  EXPECT_LE(worst_dv, 1e-6);
  EXPECT_LE(worst_da, 1e-6);
  EXPECT_LE(worst_datt, 1e-6);
  EXPECT_LE(worst_start, 1e-6);
  EXPECT_LE(infeasible, routes / 50) << "more than 2 % of the random routes were infeasible";
}

}  // namespace

TEST(PlannerProperty, RandomRoutesHoldAllInvariants) {
  run_property(false, test_support::property_route_count(), 20240611);
}

// Replanning: a tenth as many routes, each from a random moving, off-track start.
TEST(PlannerProperty, RandomReplanningStartsHoldAllInvariants) {
  run_property(true, std::max(1, test_support::property_route_count() / 10), 777);
}
