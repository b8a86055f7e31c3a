// Planner benchmarks: medians of simple chrono loops, one bench_common JSON line per
// benchmark on stdout (collected by benchmarks/run.py), a readable summary on stderr.
//   bench_planner
// 1. one straight segment with its minimum-time search and feasibility checks
// 2. a 10-waypoint urban route with turns planned from scratch
// 3. sampling 10 000 points
// 4. the 50 m rest-to-rest move with v 10, a 5, j 20 (ruckig: 7.25 s)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <vector>

#include "bench_common.hpp"
#include "urbanflight/planning/planner.hpp"
#include "urbanflight/vehicle/presets.hpp"

using namespace urbanflight;
using namespace urbanflight;

namespace {

template <class F>
double median_us(F&& f, int reps, int inner = 1) {
  std::vector<double> t(static_cast<size_t>(reps));
  for (int i = 0; i < reps; ++i) {
    const auto a = std::chrono::steady_clock::now();
    for (int k = 0; k < inner; ++k) f();
    const auto b = std::chrono::steady_clock::now();
    t[static_cast<size_t>(i)] = std::chrono::duration<double, std::micro>(b - a).count() / inner;
  }
  std::nth_element(t.begin(), t.begin() + reps / 2, t.end());
  return t[static_cast<size_t>(reps / 2)];
}

volatile double g_sink = 0.0;

}  // namespace

int main() {
  const PlannerLimits lim = PlannerLimits::from_vehicle(s1000(9.5));
  DisturbanceEstimate dist;
  dist.drag_accel_mps2 = Vec3(0.4, -0.2, 0.0);
  dist.air_angular_velocity_radps = Vec3(0.1, 0.0, 0.3);

  // 1. One straight segment (20 m, rest to rest).
  Planner planner(lim);
  Segment seg;
  const double straight_us = median_us(
      [&] {
        planner.plan_straight(Vec3::Zero(), Vec3::UnitX(), 20.0, 0.0, 0.0, 0.0, 0.0, dist, &seg);
        g_sink = g_sink + seg.t1_s;
      },
      2001, 20);
  PlannerOptions quintic_only;
  quintic_only.use_scurve = false;
  Planner planner_q(lim, quintic_only);
  const double straight_q_us = median_us(
      [&] {
        planner_q.plan_straight(Vec3::Zero(), Vec3::UnitX(), 20.0, 0.0, 0.0, 0.0, 0.0, dist, &seg);
        g_sink = g_sink + seg.t1_s;
      },
      2001, 20);

  // 2. A 10-waypoint urban route (blocks, a climb, a reversal-free street grid).
  const Vec3 route[10] = {{0, 0, 20},    {60, 0, 20},   {60, 45, 20}, {120, 45, 25}, {120, 110, 25},
                          {70, 140, 25}, {20, 140, 30}, {20, 90, 30}, {-30, 90, 30}, {-30, 20, 20}};
  auto traj = std::make_unique<Trajectory>();
  const StartState st = StartState::at_rest(route[0], 0.0);
  Status s = planner.plan(route, 10, st, dist, nullptr, traj.get());
  if (!s.is_ok()) {
    std::fprintf(stderr, "route failed: %s\n", s.message());
    return 1;
  }
  int turns = 0;
  for (int i = 0; i < traj->segment_count(); ++i) turns += traj->segment(i).kind == SegmentKind::kTurn;
  const double route_us = median_us([&] { planner.plan(route, 10, st, dist, nullptr, traj.get()); }, 501);

  // 3. Sampling 10 000 points.
  std::vector<TrajectorySample> out(10000);
  std::vector<double> times(10000);
  for (int i = 0; i < 10000; ++i) times[static_cast<size_t>(i)] = traj->duration() * i / 9999.0;
  const double sample_us = median_us([&] { traj->sample(times.data(), 10000, out.data()); }, 101);

  // 4. 50 m rest to rest, v 10, a 5, j 20; generous vehicle limits so the
  // kinematic caps are the active ones.
  PlannerLimits k = lim;
  k.max_thrust_mps2 = 40.0;
  k.max_tilt_rad = deg_to_rad(80.0);
  k.max_body_rate_radps = 20.0;
  k.max_speed_mps = 10.0;
  k.max_accel_mps2 = 5.0;
  k.max_jerk_mps3 = 20.0;
  Planner p50(k);
  p50.plan_straight(Vec3::Zero(), Vec3::UnitX(), 50.0, 0, 0, 0, 0, DisturbanceEstimate{}, &seg);
  const double t50 = seg.duration();
  PlannerOptions qo;
  qo.use_scurve = false;
  Planner p50q(k, qo);
  p50q.plan_straight(Vec3::Zero(), Vec3::UnitX(), 50.0, 0, 0, 0, 0, DisturbanceEstimate{}, &seg);
  const double t50q = seg.duration();

  using bench::report;
  using bench::report_reference;
  char note[200];
  report_reference("planner.straight_segment_20m", straight_us * 1e3,
                   "one move only (the distribution against ruckig: bench_planner_peers); 20 m rest to rest, "
                   "S1000, drag + vorticity: min-time search (S-curve + quintic candidates) and checks");
  report_reference("planner.straight_segment_20m_quintic_only", straight_q_us * 1e3,
                   "the paper's single quintic: bisection on T with sampled checks");
  std::snprintf(note, sizeof note,
                "one route only (the distribution: bench_planner_routes); 10 waypoints, %d turns, %.2f s "
                "trajectory, from scratch",
                turns, traj->duration());
  report_reference("planner.route10_from_scratch", route_us * 1e3, note);
  report("planner.sample_10k_points", sample_us * 1e3, 1e6, "Trajectory::sample over 10 000 sorted times");
  std::snprintf(note, sizeof note,
                "50 m rest to rest v10 a5 j20: %.4f s (single quintic %.4f s); value is the duration; "
                "ruckig: bench_planner_peers",
                t50, t50q);
  report_reference("planner.move50_duration", t50 * 1e9, note);
  std::fprintf(stderr, "straight segment (S-curve + quintic candidates): median %.3f us\n", straight_us);
  std::fprintf(stderr, "straight segment (quintic only, the paper):       median %.3f us\n", straight_q_us);
  std::fprintf(stderr, "10-waypoint route (%d turns, %.2f s): median %.2f us\n", turns, traj->duration(),
               route_us);
  std::fprintf(stderr, "sampling 10 000 points: median %.1f us\n", sample_us);
  std::fprintf(stderr, "50 m rest-to-rest v10 a5 j20: %.4f s (quintic only %.4f s; ruckig 7.25 s)\n", t50,
               t50q);
  return static_cast<int>(g_sink * 0.0);
}
