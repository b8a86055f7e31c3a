// Helpers shared by the planner tests: status assertion, the S1000 limits, planning a route
// from rest, and the pieces of the seeded random-route generators (route count, random
// directions, the paper's urban disturbance range).
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <random>
#include <vector>

#include "urbanflight/planning/planner.hpp"
#include "urbanflight/vehicle/presets.hpp"

namespace urbanflight::test_support {

inline ::testing::AssertionResult ok(const Status& s) {
  if (s.is_ok()) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << s.message();
}

// The vehicle's own limits (no tracking margins): the planner's guarantees are tested at them.
inline PlannerLimits s1000_limits() {
  return PlannerLimits::from_vehicle(s1000(9.5), TrackingMargins::none());
}

// From rest at w[0], facing the first leg.
inline Status plan_route(const std::vector<Vec3>& w, const PlannerLimits& l, Trajectory* out,
                         const DisturbanceEstimate& d = DisturbanceEstimate{}) {
  Planner p(l);
  const StartState s = StartState::at_rest(w[0], std::atan2(w[1].y() - w[0].y(), w[1].x() - w[0].x()));
  return p.plan(w.data(), static_cast<int>(w.size()), s, d, nullptr, out);
}

// Routes of a property test: 20 000 by default, 2 000 in the sanitizer build;
// UF_PROPERTY_ROUTES overrides both.
inline int property_route_count() {
#if defined(__SANITIZE_ADDRESS__)
  constexpr int kDefaultRoutes = 2000;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
  constexpr int kDefaultRoutes = 2000;
#else
  constexpr int kDefaultRoutes = 20000;
#endif
#else
  constexpr int kDefaultRoutes = 20000;
#endif
  const char* env = std::getenv("UF_PROPERTY_ROUTES");
  return env ? std::max(1, std::atoi(env)) : kDefaultRoutes;
}

inline Vec3 random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Vec3(n(rng), n(rng), n(rng)).normalized();
}

struct RandomRoute {
  std::vector<Vec3> w;
  DisturbanceEstimate d;
  PlannerLimits limits;
};

// Wind up to 6 m/s with a quadratic drag estimate k |w| w (k <= 0.05 1/m: <= 1.8 m/s^2),
// drag rate up to 0.01 m/s^3, vorticity up to 1.7 rad/s (at most half the rate limit): the
// paper's urban range.
inline DisturbanceEstimate random_urban_disturbance(std::mt19937_64& rng, const PlannerLimits& l) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  DisturbanceEstimate d;
  const Vec3 wind = 6.0 * u(rng) * random_unit(rng);
  const double k = 0.05 * u(rng);
  d.wind_mps = wind;
  d.drag_accel_mps2 = k * wind.norm() * wind;
  d.drag_accel_rate_mps3 = 0.01 * u(rng) * random_unit(rng);
  d.wind_rate_mps2 = 0.05 * u(rng) * random_unit(rng);
  const double vort = std::min(1.7, 0.5 * l.max_body_rate_radps) * u(rng);
  d.air_angular_velocity_radps = vort * random_unit(rng);
  d.air_angular_velocity_rate_radps2 = 0.002 * u(rng) * random_unit(rng);
  d.time_s = 100.0 * u(rng);
  return d;
}

}  // namespace urbanflight::test_support
