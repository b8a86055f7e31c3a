// Power profile of 10 000 samples along a rest-to-rest move in wind (issue 4 target:
// median <= 0.5 ms). Prints one JSON line (bench_common.hpp) with the median over
// repeated runs; the human-readable summary goes to stderr.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "bench_common.hpp"
#include "urbanflight/power/power_model.hpp"
#include "urbanflight/vehicle/presets.hpp"

using namespace urbanflight;

int main(int argc, char** argv) {
  const int n = 10000;
  const int reps = argc > 1 ? std::atoi(argv[1]) : 300;
  // Same fixture as benchmarks/bench_power.py: quintic move of 80 m in 16 s along x.
  const double len = 80.0, dur = 16.0;
  std::vector<double> t(n), p(n), pi(n), pp(n), th(n), vi(n), va(n), sa(n);
  std::vector<std::int8_t> reg(n);
  std::vector<Vec3> vel(n), acc(n);
  for (int k = 0; k < n; ++k) {
    t[k] = dur * k / (n - 1);
    const double u = t[k] / dur;
    vel[k] = Vec3(len / dur * (30 * u * u - 60 * u * u * u + 30 * u * u * u * u), 0, 0);
    acc[k] = Vec3(len / (dur * dur) * (60 * u - 180 * u * u + 120 * u * u * u), 0, 0);
  }
  const VehicleParams v = s1000(9.5);
  const PowerModel m = s1000_power_model();
  DisturbanceEstimate d;
  d.wind_mps = Vec3(-2.0, 1.0, 0.0);
  d.drag_accel_mps2 = Vec3(0.3, -0.1, 0.0);
  PowerProfileView out;
  out.electrical_power_w = p.data();
  out.ideal_power_w = pi.data();
  out.profile_power_w = pp.data();
  out.thrust_n = th.data();
  out.induced_velocity_mps = vi.data();
  out.airspeed_mps = va.data();
  out.sin_alpha = sa.data();
  out.regime = reg.data();
  PowerSummary sum;
  std::vector<double> ms(reps);
  for (int r = 0; r < reps; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    const Status s = power_profile(v, m, d, t.data(), vel.data(), acc.data(), n, out, &sum);
    const auto t1 = std::chrono::steady_clock::now();
    if (!s) {
      std::fprintf(stderr, "%s\n", s.message());
      return 1;
    }
    ms[r] = std::chrono::duration<double, std::milli>(t1 - t0).count();
  }
  std::sort(ms.begin(), ms.end());
  std::fprintf(stderr,
               "bench_power: power_profile n=%d  median %.4f ms  (min %.4f, p90 %.4f)  "
               "energy %.4f Wh\n",
               n, ms[reps / 2], ms[0], ms[reps * 9 / 10], sum.energy_wh);
  char note[160];
  std::snprintf(note, sizeof note, "10 000 samples of an 80 m quintic move in wind; energy %.4f Wh",
                sum.energy_wh);
  bench::report("power.profile_10k_samples", ms[reps / 2] * 1e6, 0.5e6, note);
  return 0;
}
