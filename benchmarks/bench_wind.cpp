// Cost of one sample() of each wind field, and the default urban field's
// maxima along the reference route of tests/cpp/test_wind_urban.cpp.
//   cmake -S . -B build/bench -G Ninja -DURBANFLIGHT_BUILD_BENCHMARKS=ON && build/bench/benchmarks/bench_wind
#include <chrono>
#include <cstdio>
#include <vector>

#include "urbanflight/core/random.hpp"
#include "urbanflight/wind/dryden.hpp"
#include "urbanflight/wind/urban.hpp"

using namespace urbanflight;

namespace {

template <class F>
double ns_per_call(int n, F f) {
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < n; ++i) f(i);
  const auto t1 = std::chrono::steady_clock::now();
  return std::chrono::duration<double, std::nano>(t1 - t0).count() / n;
}

}  // namespace

int main() {
  UrbanWind urban;
  std::printf("urban: %zu lobes, %zu vortices, max %zu features per cell\n", urban.lobe_count(),
              urban.vortex_count(), urban.max_features_per_cell());
  Rng rng(1);
  std::vector<Vec3> pts(4096);
  for (auto& p : pts)
    p = Vec3(400.0 * rng.uniform() - 200.0, 400.0 * rng.uniform() - 200.0, 60.0 * rng.uniform());
  double sink = 0.0;
  const double t_urban = ns_per_call(2000000, [&](int i) {
    sink += urban.sample(0.01 * i, pts[static_cast<std::size_t>(i) & 4095]).velocity_mps.x();
  });
  std::printf("UrbanWind::sample    %.1f ns\n", t_urban);
  DrydenWind dryden;
  dryden.advance(1.0, Vec3::Zero(), Vec3::Zero());
  const double t_dryden = ns_per_call(
      2000000, [&](int i) { sink += dryden.sample(0.5 + 1e-7 * i, Vec3::Zero()).velocity_mps.x(); });
  std::printf("DrydenWind::sample   %.1f ns\n", t_dryden);
  DrydenWind dryden2;
  const double t_adv =
      ns_per_call(2000000, [&](int i) { dryden2.advance(0.001 * i, Vec3::Zero(), Vec3(5, 0, 0)); });
  std::printf("DrydenWind::advance  %.1f ns per grid step\n", t_adv);

  // Reference route (street centre lines, 15-40 m), flown at 10 m/s.
  const Vec3 wp[] = {{-200, -120, 20}, {120, -120, 20}, {120, -40, 25},
                     {-200, -40, 25},  {-200, 120, 35}, {200, 120, 40}};
  double s_m = 0.0, vmax = 0.0, wmax = 0.0;
  Vec3 at_v = Vec3::Zero(), at_w = Vec3::Zero();
  for (int leg = 0; leg + 1 < 6; ++leg) {
    const double len = (wp[leg + 1] - wp[leg]).norm();
    for (double a = 0.0; a < len; a += 0.25) {
      const Vec3 p = wp[leg] + (wp[leg + 1] - wp[leg]) * (a / len);
      const WindSample ws = urban.sample((s_m + a) / 10.0, p);
      if (ws.velocity_mps.norm() > vmax) {
        vmax = ws.velocity_mps.norm();
        at_v = p;
      }
      if (ws.angular_velocity_radps.norm() > wmax) {
        wmax = ws.angular_velocity_radps.norm();
        at_w = p;
      }
    }
    s_m += len;
  }
  std::printf("route: max |w| %.2f m/s at (%.0f %.0f %.0f), max |curl/2| %.2f rad/s at (%.0f %.0f %.0f)\n",
              vmax, at_v.x(), at_v.y(), at_v.z(), wmax, at_w.x(), at_w.y(), at_w.z());
  return sink == 12345.0 ? 1 : 0;
}
