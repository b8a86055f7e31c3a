// Route flight time against ruckig stop-and-go, C++ against C++ in the same process:
//   bench_planner_stopgo [routes]   (built only when CMake finds ruckig, as bench_planner_peers)
// Routes: the seeded 10-waypoint routes of bench_planner_routes (bench_routes.hpp, seed 11,
// half street grids, half random turns; 200 by default), S1000 limits
// (PlannerLimits::from_vehicle), no disturbance. Ours: Planner::plan from rest at the first
// waypoint, the route's duration (coordinated turns; a reversal above 150 deg is a stop and a
// yaw in place). Ruckig: each leg w_i -> w_i+1 flown as one rest-to-rest Ruckig<3> move, the
// route's duration the sum of the legs'.
// The same limits: ruckig gets the norm limits of ours, v = max_speed_mps, a = min(max_accel_mps2,
// g tan(max_tilt_rad)) and j = min(max_jerk_mps3, g max_body_rate_radps) (the kinematic
// relaxation of the tilt and body-rate limits ours also enforces, as bench_planner_peers does;
// ours also holds the thrust, roll and yaw limits, so the comparison favours ruckig). Per axis
// k of a leg with unit direction d: v |d_k|, a |d_k|, j |d_k| (an axis the leg does not move
// along keeps the full limits and stays at rest), with phase synchronisation: every axis then
// runs the same time-optimal profile s(t) scaled by d_k, the move stays on the straight line,
// |v| = |s'|, |a| = |s''| and |j| = |s'''| are the 1-D profile's, and the norm limits hold
// exactly. Checked here: the Ruckig<3> duration of each leg against Ruckig<1> along the leg
// with the norm limits (the same time-optimal move), and |v|, |a|, |j| of the Ruckig<3>
// trajectory at 201 points per leg against the norm limits.
// Rows: planner.route10_duration_vs_ruckig_stop_and_go, ours / ruckig stop-and-go route
// duration (unit x; below 1: ours faster), median and p99 over the routes; and the compute
// time of the route, Planner::plan against the legs' Ruckig<3>::calculate calls (median of 5
// each per route).
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <random>
#include <vector>

#include <ruckig/ruckig.hpp>

#include "bench_common.hpp"
#include "bench_routes.hpp"
#include "urbanflight/planning/planner.hpp"
#include "urbanflight/vehicle/presets.hpp"

using namespace urbanflight;

namespace {

struct StopAndGo {
  double duration_s = 0.0;
  double worst_leg_mismatch = 0.0;  // |Ruckig<3> - Ruckig<1>| / Ruckig<1> duration, worst leg
  double worst_v = 0.0, worst_a = 0.0, worst_j = 0.0;  // sampled norm / limit, worst
  bool ok = true;
};

// Fills the Ruckig<3> inputs of the leg a -> b; returns its length.
double leg_input(const Vec3& a, const Vec3& b, double v, double acc, double j,
                 ruckig::InputParameter<3>* in) {
  const Vec3 dv = b - a;
  const double len = dv.norm();
  const Vec3 d = dv / len;
  for (int k = 0; k < 3; ++k) {
    const double s = std::abs(d[k]) > 1e-12 ? std::abs(d[k]) : 1.0;
    in->current_position[k] = a[k];
    in->current_velocity[k] = in->current_acceleration[k] = 0.0;
    in->target_position[k] = b[k];
    in->target_velocity[k] = in->target_acceleration[k] = 0.0;
    in->max_velocity[k] = v * s;
    in->max_acceleration[k] = acc * s;
    in->max_jerk[k] = j * s;
  }
  in->synchronization = ruckig::Synchronization::Phase;
  return len;
}

StopAndGo stop_and_go(const std::vector<Vec3>& w, double v, double a, double j) {
  StopAndGo out;
  ruckig::Ruckig<3> otg3;
  ruckig::Ruckig<1> otg1;
  ruckig::InputParameter<3> in3;
  ruckig::InputParameter<1> in1;
  ruckig::Trajectory<3> tr3;
  ruckig::Trajectory<1> tr1;
  for (size_t i = 0; i + 1 < w.size(); ++i) {
    const double len = leg_input(w[i], w[i + 1], v, a, j, &in3);
    in1.current_position[0] = 0.0;
    in1.target_position[0] = len;
    in1.max_velocity[0] = v;
    in1.max_acceleration[0] = a;
    in1.max_jerk[0] = j;
    if (otg3.calculate(in3, tr3) != ruckig::Result::Working ||
        otg1.calculate(in1, tr1) != ruckig::Result::Working) {
      out.ok = false;
      return out;
    }
    const double t3 = tr3.get_duration(), t1 = tr1.get_duration();
    out.duration_s += t3;
    out.worst_leg_mismatch = std::max(out.worst_leg_mismatch, std::abs(t3 - t1) / t1);
    std::array<double, 3> p, vel, acc, jerk;
    size_t section = 0;
    for (int k = 0; k <= 200; ++k) {
      tr3.at_time(t3 * k / 200.0, p, vel, acc, jerk, section);
      const auto norm = [](const std::array<double, 3>& x) {
        return std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
      };
      out.worst_v = std::max(out.worst_v, norm(vel) / v);
      out.worst_a = std::max(out.worst_a, norm(acc) / a);
      out.worst_j = std::max(out.worst_j, norm(jerk) / j);
    }
  }
  return out;
}

// The timed part of the stop-and-go row: the legs' Ruckig<3>::calculate calls only.
double stop_and_go_duration(const std::vector<Vec3>& w, double v, double a, double j, ruckig::Ruckig<3>* otg,
                            ruckig::InputParameter<3>* in, ruckig::Trajectory<3>* tr) {
  double total = 0.0;
  for (size_t i = 0; i + 1 < w.size(); ++i) {
    leg_input(w[i], w[i + 1], v, a, j, in);
    if (otg->calculate(*in, *tr) != ruckig::Result::Working) return -1.0;
    total += tr->get_duration();
  }
  return total;
}

}  // namespace

int main(int argc, char** argv) {
  const int routes = argc > 1 ? std::max(1, std::atoi(argv[1])) : 200;
  const PlannerLimits lim = PlannerLimits::from_vehicle(s1000());
  const double v = lim.max_speed_mps;
  const double a = std::min(lim.max_accel_mps2, kGravity * std::tan(lim.max_tilt_rad));
  const double j = std::min(lim.max_jerk_mps3, kGravity * lim.max_body_rate_radps);
  auto planner = std::make_unique<Planner>(lim);
  auto traj = std::make_unique<Trajectory>();
  std::mt19937_64 rng(11);  // bench_planner_routes' routes
  std::vector<double> ratio, ratio_grid, ratio_turns, ours_ns, peer_ns;
  int failed = 0, peer_failed = 0;
  double worst_mismatch = 0.0, worst_v = 0.0, worst_a = 0.0, worst_j = 0.0, ours_s = 0.0, peer_s = 0.0;
  char first_failure[160] = "";
  const DisturbanceEstimate none;
  ruckig::Ruckig<3> otg;
  ruckig::InputParameter<3> in;
  ruckig::Trajectory<3> tr;
  for (int i = 0; i < routes; ++i) {
    const bool grid = i % 2 == 0;
    const std::vector<Vec3> w = grid ? bench::street_grid(rng, 10) : bench::random_turns(rng, 10);
    const StartState st = StartState::at_rest(w[0], std::atan2(w[1].y() - w[0].y(), w[1].x() - w[0].x()));
    Status s;
    const double t_ours = bench::median_of(
        [&] { s = planner->plan(w.data(), static_cast<int>(w.size()), st, none, nullptr, traj.get()); }, 5);
    if (!s.is_ok()) {
      if (failed++ == 0) std::snprintf(first_failure, sizeof first_failure, "%.150s", s.message());
      continue;
    }
    const StopAndGo sg = stop_and_go(w, v, a, j);
    if (!sg.ok) {
      ++peer_failed;
      continue;
    }
    double timed_s = 0.0;
    const double t_peer =
        bench::median_of([&] { timed_s = stop_and_go_duration(w, v, a, j, &otg, &in, &tr); }, 5);
    if (timed_s != sg.duration_s) {
      std::fprintf(stderr, "stop-and-go: timed run %.9g s differs from the checked one %.9g s\n", timed_s,
                   sg.duration_s);
      return 1;
    }
    const double q = traj->duration() / sg.duration_s;
    ratio.push_back(q);
    (grid ? ratio_grid : ratio_turns).push_back(q);
    ours_ns.push_back(t_ours);
    peer_ns.push_back(t_peer);
    ours_s += traj->duration();
    peer_s += sg.duration_s;
    worst_mismatch = std::max(worst_mismatch, sg.worst_leg_mismatch);
    worst_v = std::max(worst_v, sg.worst_v);
    worst_a = std::max(worst_a, sg.worst_a);
    worst_j = std::max(worst_j, sg.worst_j);
  }
  const double n = static_cast<double>(std::max<size_t>(1, ratio.size()));
  const bench::Stats sr = bench::stats_of(ratio), sgd = bench::stats_of(ratio_grid),
                     stu = bench::stats_of(ratio_turns);
  char note[900];
  std::snprintf(
      note, sizeof note,
      "flight time ours / ruckig stop-and-go (each leg one rest-to-rest Ruckig<3> move, C++, same process) "
      "over %zu seeded 10-waypoint routes (bench_planner_routes' seed 11; street grids: median %.3f p99 "
      "%.3f, random turns: median %.3f p99 %.3f; min %.3f, max %.3f); <1: ours faster; S1000 norm limits "
      "v %.2f m/s, a %.2f m/s^2 = min(max_accel, g tan(max tilt)), j %.2f m/s^3 = min(max_jerk, g max body "
      "rate), per axis scaled by |d_k| of the leg direction, phase-synchronised (straight line, so the "
      "norms are the 1-D profile's); mean flight ours %.1f s, ruckig %.1f s; check: Ruckig<3> leg duration "
      "vs Ruckig<1> along the leg within %.1e relative, sampled |v|, |a|, |j| at most %.4f, %.4f, %.4f of "
      "the "
      "limits; %d rejected by ours%s%s, %d by ruckig",
      ratio.size(), sgd.median_ns, sgd.p99_ns, stu.median_ns, stu.p99_ns,
      ratio.empty() ? 0.0 : *std::min_element(ratio.begin(), ratio.end()),
      ratio.empty() ? 0.0 : *std::max_element(ratio.begin(), ratio.end()), v, a, j, ours_s / n, peer_s / n,
      worst_mismatch, worst_v, worst_a, worst_j, failed, failed ? ": " : "", first_failure, peer_failed);
  std::printf(
      "{\"name\": \"planner.route10_duration_vs_ruckig_stop_and_go\", \"median\": %.4f, \"p99\": %.4f, "
      "\"unit\": \"x\", \"note\": \"%s\"}\n",
      sr.median_ns, sr.p99_ns, note);
  std::fflush(stdout);
  std::snprintf(note, sizeof note,
                "compute time of the same routes: ours Planner::plan (every check) vs the route's 9 "
                "Ruckig<3>::calculate calls of the stop-and-go row (C++, same process, median of 5 each per "
                "route); ratio = ruckig / ours; the moves differ (ours turns at speed), so this is a cost "
                "reference, not a like-for-like race");
  bench::report_row("planner.route10_vs_ruckig_stop_and_go_compute", bench::stats_of(ours_ns), 0.0, note,
                    "ruckig stop-and-go Ruckig<3> C++", bench::stats_of(peer_ns));
  std::fprintf(stderr, "stop-and-go: ratio median %.4f p99 %.4f over %zu routes\n", sr.median_ns, sr.p99_ns,
               ratio.size());
  return 0;
}
