// Seeded 10-waypoint (or longer) routes shared by the route benchmarks
// (bench_planner_routes.cpp, bench_planner_stopgo.cpp): half street grids, half random turns.
#pragma once

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "urbanflight/core/types.hpp"

namespace urbanflight::bench {

// A street grid: legs of 40-120 m along x or y, turning +-90 deg or going straight
// (never reversing), altitude 15-40 m with occasional 5 m steps.
inline std::vector<Vec3> street_grid(std::mt19937_64& rng, int n) {
  std::uniform_real_distribution<double> block(40.0, 120.0), alt(15.0, 40.0);
  std::uniform_int_distribution<int> turn(-1, 1), step(0, 3);
  std::vector<Vec3> w;
  Vec3 p(0.0, 0.0, alt(rng));
  int heading = 0;  // 0 +x, 1 +y, 2 -x, 3 -y
  w.push_back(p);
  for (int i = 1; i < n; ++i) {
    heading = (heading + 4 + turn(rng)) % 4;
    const double L = block(rng);
    const Vec3 d(heading == 0   ? 1.0
                 : heading == 2 ? -1.0
                                : 0.0,
                 heading == 1   ? 1.0
                 : heading == 3 ? -1.0
                                : 0.0,
                 0.0);
    p += L * d;
    if (step(rng) == 0) p.z() = std::clamp(p.z() + (turn(rng) * 5.0), 15.0, 40.0);
    w.push_back(p);
  }
  return w;
}

// Random turns: headings change by up to +-150 deg (the planner's coordinated-turn
// range), legs log-uniform over 5-200 m, climbs of up to +-5 m per leg.
inline std::vector<Vec3> random_turns(std::mt19937_64& rng, int n) {
  std::uniform_real_distribution<double> dpsi(-150.0 * kPi / 180.0, 150.0 * kPi / 180.0), u(0.0, 1.0),
      dz(-5.0, 5.0);
  std::vector<Vec3> w;
  Vec3 p(0.0, 0.0, 30.0);
  double psi = 0.0;
  w.push_back(p);
  for (int i = 1; i < n; ++i) {
    psi += dpsi(rng);
    const double L = 5.0 * std::pow(40.0, u(rng));
    p += Vec3(L * std::cos(psi), L * std::sin(psi), 0.0);
    p.z() = std::clamp(p.z() + dz(rng), 10.0, 60.0);
    w.push_back(p);
  }
  return w;
}

}  // namespace urbanflight::bench
