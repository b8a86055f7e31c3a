// Straight leg against ruckig's C++ library, same moves and limits, same process:
//   bench_planner_peers          (built only when CMake finds ruckig: -DURBANFLIGHT_RUCKIG_DIR=<src>)
// Moves: one horizontal straight leg rest to rest, heading uniform, length log-uniform over
// 0.5-500 m (seed 7, 300 moves). Ours: Planner::plan_straight with every check, no
// disturbance. Ruckig: Ruckig<3>::calculate on the same 3-D displacement with per-axis
// limits equal to our norm limits projected on the leg (so its time-optimal synchronised
// answer is the same straight-line move), and Ruckig<1> along the leg.
// Limit sets: (a) v10 a5 j20 with a generous vehicle, so the kinematic caps are the active
// limits and ruckig is the exact time-optimal reference; (b) the S1000 defaults: its speed
// cap, and for ruckig a = g tan(max tilt) and j = g * max body rate (the kinematic
// relaxation of the tilt and body-rate limits ours enforces; ours also checks thrust,
// so ours can only be slower there).
// Per move: median of 5 calls each, interleaved; rows: median and p99 over the moves.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <ruckig/ruckig.hpp>

#include "bench_common.hpp"
#include "urbanflight/planning/planner.hpp"
#include "urbanflight/vehicle/presets.hpp"

using namespace urbanflight;

namespace {

void run_set(const char* tag, const PlannerLimits& lim, double v, double a, double j, int moves) {
  Planner planner(lim);
  ruckig::Ruckig<3> otg3;
  ruckig::Ruckig<1> otg1;
  ruckig::InputParameter<3> in3;
  ruckig::InputParameter<1> in1;
  ruckig::Trajectory<3> tr3;
  ruckig::Trajectory<1> tr1;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> ours, peer3, peer1, dur_ratio, ratio_short, ratio_mid, ratio_long;
  int failed = 0, peer_failed = 0, over_limit = 0, faster_than_optimal = 0;
  double worst_a = 0.0, worst_j = 0.0, worst_v = 0.0;
  char failure[160] = "";
  double worst_ratio_len = 0.0;
  const DisturbanceEstimate none;
  Segment seg;
  for (int i = 0; i < moves; ++i) {
    const double L = 0.5 * std::pow(1000.0, u(rng));  // log-uniform 0.5-500 m
    const double psi = 2.0 * kPi * u(rng);
    const Vec3 dir(std::cos(psi), std::sin(psi), 0.0);
    for (int k = 0; k < 3; ++k) {
      const double s = k < 2 ? std::abs(dir[k]) : 1.0;  // z: no displacement, full limits
      in3.current_position[k] = 0.0;
      in3.target_position[k] = L * dir[k];
      in3.max_velocity[k] = v * s;
      in3.max_acceleration[k] = a * s;
      in3.max_jerk[k] = j * s;
    }
    in1.target_position[0] = L;
    in1.max_velocity[0] = v;
    in1.max_acceleration[0] = a;
    in1.max_jerk[0] = j;
    Status st;
    const double t_ours = bench::median_of(
        [&] { st = planner.plan_straight(Vec3::Zero(), dir, L, 0, 0, 0, 0, none, &seg); }, 5);
    if (!st.is_ok()) {
      if (failed++ == 0) std::snprintf(failure, sizeof failure, "%.150s", st.message());
      continue;
    }
    ruckig::Result r3 = ruckig::Result::Working, r1 = ruckig::Result::Working;
    const double t3 = bench::median_of([&] { r3 = otg3.calculate(in3, tr3); }, 5);
    const double t1 = bench::median_of([&] { r1 = otg1.calculate(in1, tr1); }, 5);
    if (r3 != ruckig::Result::Working || r1 != ruckig::Result::Working) {
      ++peer_failed;
      continue;
    }
    ours.push_back(t_ours);
    peer3.push_back(t3);
    peer1.push_back(t1);
    // Independent check of our profile s(t) at 2001 points against the limits given to ruckig.
    double vm = 0.0, am = 0.0, jm = 0.0, e[4];
    for (int k = 0; k <= 2000; ++k) {
      seg.profile.eval(seg.profile.duration() * k / 2000.0, e);
      vm = std::max(vm, std::abs(e[1]));
      am = std::max(am, std::abs(e[2]));
      jm = std::max(jm, std::abs(e[3]));
    }
    if (vm > v * 1.001 || am > a * 1.001 || jm > j * 1.001) {
      ++over_limit;
      worst_v = std::max(worst_v, vm / v);
      worst_a = std::max(worst_a, am / a);
      worst_j = std::max(worst_j, jm / j);
    }
    const double q = seg.duration() / tr1.get_duration();
    faster_than_optimal += q < 1.0 - 1e-6;
    dur_ratio.push_back(q);
    (L < 5.0 ? ratio_short : L < 50.0 ? ratio_mid : ratio_long).push_back(t_ours / t3);
    if (q >= *std::max_element(dur_ratio.begin(), dur_ratio.end())) worst_ratio_len = L;
  }
  const bench::Stats so = bench::stats_of(ours), s3 = bench::stats_of(peer3), s1 = bench::stats_of(peer1),
                     sd = bench::stats_of(dur_ratio);
  char name[96], note[640];
  std::snprintf(name, sizeof name, "planner.straight_leg_%s_vs_ruckig3", tag);
  std::snprintf(
      note, sizeof note,
      "%zu seeded horizontal legs 0.5-500 m log-uniform; ours plan_straight with every check vs ruckig "
      "Ruckig<3>::calculate (C++, same process); ratio = ruckig / ours (<1: ours slower); ours/ruckig time "
      "median by length: 0.5-5 m %.1fx, 5-50 m %.1fx, 50-500 m %.1fx; %d rejected by ours%s%s, %d by ruckig",
      ours.size(), bench::percentile(ratio_short, 0.5), bench::percentile(ratio_mid, 0.5),
      bench::percentile(ratio_long, 0.5), failed, failed ? ": " : "", failure, peer_failed);
  bench::report_row(name, so, 0.0, note, "ruckig Ruckig<3> C++", s3);
  std::snprintf(name, sizeof name, "planner.straight_leg_%s_vs_ruckig1", tag);
  bench::report_row(name, so, 0.0, "same moves; peer: ruckig Ruckig<1> along the leg (C++)",
                    "ruckig Ruckig<1> C++", s1);
  std::snprintf(name, sizeof name, "planner.straight_leg_%s_duration_ratio", tag);
  std::snprintf(
      note, sizeof note,
      "flight time ours / ruckig time-optimal (1-DoF along the leg; 1.00 = time-optimal), median and p99 "
      "over "
      "the same moves; max %.4f at %.1f m; %d moves shorter than time-optimal; sampled check of ours "
      "against ruckig's v/a/j: %d moves over a limit (worst v %.2fx, a %.2fx, j %.2fx of the limit)",
      dur_ratio.empty() ? 0.0 : *std::max_element(dur_ratio.begin(), dur_ratio.end()), worst_ratio_len,
      faster_than_optimal, over_limit, worst_v, worst_a, worst_j);
  std::printf("{\"name\": \"%s\", \"median\": %.4f, \"p99\": %.4f, \"unit\": \"x\", \"note\": \"%s\"}\n",
              name, sd.median_ns, sd.p99_ns, note);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  const int moves = argc > 1 ? std::max(1, std::atoi(argv[1])) : 300;
  // (a) v10 a5 j20, generous vehicle: the kinematic caps are the active limits.
  PlannerLimits k = PlannerLimits::from_vehicle(s1000());
  k.max_thrust_mps2 = 40.0;
  k.max_tilt_rad = deg_to_rad(80.0);
  k.max_body_rate_radps = 20.0;
  k.max_speed_mps = 10.0;
  k.max_accel_mps2 = 5.0;
  k.max_jerk_mps3 = 20.0;
  run_set("v10a5j20", k, 10.0, 5.0, 20.0, moves);
  // (b) the S1000 defaults.
  const PlannerLimits s = PlannerLimits::from_vehicle(s1000());
  const double a = std::min(s.max_accel_mps2, kGravity * std::tan(s.max_tilt_rad));
  const double j = std::min(s.max_jerk_mps3, kGravity * s.max_body_rate_radps);
  std::fprintf(stderr, "S1000: v %.3f, ruckig a %.3f, j %.3f\n", s.max_speed_mps, a, j);
  run_set("s1000", s, s.max_speed_mps, a, j, moves);
  return 0;
}
