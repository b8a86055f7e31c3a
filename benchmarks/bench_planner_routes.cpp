// Planner benchmarks over seeded distributions (never one route), C++ only:
//   bench_planner_routes
// 1. planner.route10_distribution: 10-waypoint routes, half street grids, half random
//    turns (seed 11), default S1000 limits, no disturbance, from scratch: median and p99
//    over the routes of each route's median of 5 plans.
// 2. planner.route<N>_per_waypoint: routes of N = 10, 100, 1000, 10 000 waypoints (one
//    planner and trajectory sized for 10 000 at construction): time per waypoint.
// Prints bench_common JSON lines (median_ns, p99_ns) for benchmarks/run.py.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <string_view>
#include <vector>

#include "bench_common.hpp"
#include "bench_routes.hpp"
#include "urbanflight/planning/planner.hpp"
#include "urbanflight/vehicle/presets.hpp"

using namespace urbanflight;
using namespace urbanflight;

namespace {

using bench::random_turns;
using bench::street_grid;

double time_plan_ns(Planner& planner, const std::vector<Vec3>& w, Trajectory* traj, int reps,
                    Status* status) {
  const StartState st = StartState::at_rest(w[0], std::atan2(w[1].y() - w[0].y(), w[1].x() - w[0].x()));
  const DisturbanceEstimate none;
  *status = planner.plan(w.data(), static_cast<int>(w.size()), st, none, nullptr, traj);  // warm-up
  std::vector<double> t;
  for (int r = 0; r < reps; ++r) {
    const auto a = std::chrono::steady_clock::now();
    planner.plan(w.data(), static_cast<int>(w.size()), st, none, nullptr, traj);
    const auto b = std::chrono::steady_clock::now();
    t.push_back(std::chrono::duration<double, std::nano>(b - a).count());
  }
  return bench::percentile(t, 0.5);
}

}  // namespace

int main(int argc, char** argv) {
  // `bench_planner_routes --once`: plan each route once (for callgrind instruction counts).
  const bool once = argc > 1 && std::string_view(argv[1]) == "--once";
  const PlannerLimits lim = PlannerLimits::from_vehicle(s1000());
  auto planner = std::make_unique<Planner>(lim);
  auto traj = std::make_unique<Trajectory>();
  std::mt19937_64 rng(11);
  const int routes = once ? 20 : 200;
  std::vector<double> per_route, grid_t, turns_t;
  int failed = 0;
  char first_failure[160] = "";
  double flight_s = 0.0;
  for (int i = 0; i < routes; ++i) {
    const bool grid = i % 2 == 0;
    const std::vector<Vec3> w = grid ? street_grid(rng, 10) : random_turns(rng, 10);
    Status s;
    const double ns = time_plan_ns(*planner, w, traj.get(), once ? 0 : 5, &s);
    if (!s.is_ok()) {
      if (failed++ == 0) std::snprintf(first_failure, sizeof first_failure, "%.150s", s.message());
      continue;
    }
    if (once) continue;
    flight_s += traj->duration();
    per_route.push_back(ns);
    (grid ? grid_t : turns_t).push_back(ns);
  }
  if (once) return 0;
  char note[400];
  const bench::Stats all = bench::stats_of(per_route), g = bench::stats_of(grid_t),
                     r = bench::stats_of(turns_t);
  std::snprintf(
      note, sizeof note,
      "%d seeded 10-waypoint routes (half street grids: median %.1f us p99 %.1f us; half random turns: "
      "median %.1f us p99 %.1f us), S1000 limits, no disturbance, from scratch; %d rejected%s%s; mean "
      "flight %.1f s; each route's median of 5 plans",
      routes, g.median_ns / 1e3, g.p99_ns / 1e3, r.median_ns / 1e3, r.p99_ns / 1e3, failed,
      failed ? ", first: " : "", first_failure,
      flight_s / static_cast<double>(std::max<size_t>(1, per_route.size())));
  bench::report_row("planner.route10_distribution", all, 50e3, note);
  // goal on p99 as its own row so that run.py's verdict covers it
  bench::report_row("planner.route10_distribution_p99_goal", {all.p99_ns, all.p99_ns}, 150e3,
                    "the p99 of the row above against the issue's 150 us p99 goal");

  // Scaling: cost per waypoint, one planner and trajectory with the capacity of the largest route.
  auto big_planner = std::make_unique<Planner>(lim, PlannerOptions{}, 10000);
  auto big_traj = std::make_unique<Trajectory>(Trajectory::for_waypoints(10000));
  for (int n : {10, 100, 1000, 10000}) {
    std::vector<double> per_wp;
    int rejected = 0;
    char msg[160] = "";
    for (int i = 0; i < 20; ++i) {
      const std::vector<Vec3> w = i % 2 == 0 ? street_grid(rng, n) : random_turns(rng, n);
      Status s;
      const double ns = time_plan_ns(*big_planner, w, big_traj.get(), n >= 1000 ? 1 : 3, &s);
      if (!s.is_ok()) {
        if (rejected++ == 0) std::snprintf(msg, sizeof msg, "%.150s", s.message());
        continue;
      }
      per_wp.push_back(ns / (n - 1));
    }
    char name[64];
    std::snprintf(name, sizeof name, "planner.route%d_per_waypoint", n);
    if (per_wp.empty()) {
      std::printf("{\"name\": \"%s\", \"skipped\": \"every route of %d waypoints rejected: %s\"}\n", name, n,
                  msg);
      continue;
    }
    std::snprintf(note, sizeof note,
                  "%d routes of %d waypoints (half grids, half random turns), time per leg; %d rejected",
                  static_cast<int>(per_wp.size()) + rejected, n, rejected);
    bench::report_row(name, bench::stats_of(per_wp), 0.0, note);
  }
  return 0;
}
