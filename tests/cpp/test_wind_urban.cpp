// Urban wind: calibration along a reference route, analytic curl and time
// derivative against finite differences, the log profile, finiteness, and
// the real-time contract.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "alloc_counter.hpp"
#include "urbanflight/core/random.hpp"
#include "urbanflight/wind/urban.hpp"

namespace urbanflight {
namespace {

// Reference route: street centre lines across the default city at 20-40 m,
// flown at 10 m/s (t = arc length / 10). Same as benchmarks/bench_wind.cpp.
template <class F>
void fly_reference_route(F visit) {
  const Vec3 wp[] = {{-200, -120, 20}, {120, -120, 20}, {120, -40, 25},
                     {-200, -40, 25},  {-200, 120, 35}, {200, 120, 40}};
  double s_m = 0.0;
  for (int leg = 0; leg + 1 < 6; ++leg) {
    const double len = (wp[leg + 1] - wp[leg]).norm();
    for (double a = 0.0; a < len; a += 0.25)
      visit((s_m + a) / 10.0, Vec3(wp[leg] + (wp[leg + 1] - wp[leg]) * (a / len)));
    s_m += len;
  }
}

// Random point in the city's air space (streets or over roofs), away from the ground kink.
Vec3 random_point(Rng& rng) {
  return Vec3(440.0 * rng.uniform() - 220.0, 440.0 * rng.uniform() - 220.0, 1.0 + 69.0 * rng.uniform());
}

}  // namespace

TEST(UrbanWind, ReferenceRouteReachesAbout6mpsAnd1p7radps) {
  const UrbanWind w;
  double vmax = 0.0, omax = 0.0;
  fly_reference_route([&](double t, const Vec3& p) {
    EXPECT_FALSE(w.city().contains(p));
    const WindSample s = w.sample(t, p);
    vmax = std::max(vmax, s.velocity_mps.norm());
    omax = std::max(omax, s.angular_velocity_radps.norm());
  });
  EXPECT_GE(vmax, 4.5);
  EXPECT_LE(vmax, 7.5);
  EXPECT_GE(omax, 1.2);
  EXPECT_LE(omax, 2.5);
  RecordProperty("route_max_wind_mps", std::to_string(vmax));
  RecordProperty("route_max_air_angular_velocity_radps", std::to_string(omax));
}

TEST(UrbanWind, AnalyticAngularVelocityIsHalfTheNumericalCurl) {
  const UrbanWind w;
  Rng rng(11);
  const double h = 1e-5;
  int tested = 0;
  for (int i = 0; i < 20000; ++i) {
    const Vec3 p = random_point(rng);
    const double t = 100.0 * rng.uniform();
    Mat3 jac;  // jac(i, j) = d w_i / d x_j
    for (int j = 0; j < 3; ++j) {
      Vec3 dp = Vec3::Zero();
      dp[j] = h;
      jac.col(j) = (w.sample(t, p + dp).velocity_mps - w.sample(t, p - dp).velocity_mps) / (2.0 * h);
    }
    const Vec3 curl(jac(2, 1) - jac(1, 2), jac(0, 2) - jac(2, 0), jac(1, 0) - jac(0, 1));
    const Vec3 analytic = w.sample(t, p).angular_velocity_radps;
    ASSERT_LT((analytic - 0.5 * curl).norm(), 1e-6 * (1.0 + curl.norm())) << p.transpose() << " t " << t;
    tested += analytic.norm() > 0.05;
  }
  EXPECT_GT(tested, 500);  // the points exercise lobes and vortices, not only the log layer
}

TEST(UrbanWind, AnalyticVelocityRateIsTheNumericalTimeDerivative) {
  const UrbanWind w;
  Rng rng(12);
  const double h = 1e-5;
  for (int i = 0; i < 20000; ++i) {
    const Vec3 p = random_point(rng);
    const double t = 100.0 * rng.uniform();
    const Vec3 num = (w.sample(t + h, p).velocity_mps - w.sample(t - h, p).velocity_mps) / (2.0 * h);
    const Vec3 analytic = w.sample(t, p).velocity_rate_mps2;
    ASSERT_LT((analytic - num).norm(), 1e-6 * (1.0 + num.norm())) << p.transpose() << " t " << t;
  }
}

TEST(UrbanWind, OpenTerrainFollowsTheLogProfile) {
  UrbanWindParams prm;
  prm.speed_modulation = 0.0;
  UrbanWind w;
  ASSERT_TRUE(w.configure(City(), prm));
  const double z0 = prm.roughness_length_m, zr = prm.reference_height_m, u = prm.reference_speed_mps;
  for (double z : {0.5, 2.0, 10.0, 50.0, 120.0}) {
    const WindSample s = w.sample(3.0, Vec3(0.0, 0.0, z));
    EXPECT_NEAR(s.velocity_mps.norm(), u * std::log1p(z / z0) / std::log1p(zr / z0), 1e-12) << z;
    EXPECT_NEAR(std::atan2(s.velocity_mps.y(), s.velocity_mps.x()), prm.wind_direction_rad, 1e-12);
    // Shear du/dz about the cross-wind axis: |curl| / 2 = U'(z) / 2.
    EXPECT_NEAR(s.angular_velocity_radps.norm(), 0.5 * u / ((z0 + z) * std::log1p(zr / z0)), 1e-12);
  }
  EXPECT_NEAR(w.sample(3.0, Vec3(0.0, 0.0, zr)).velocity_mps.norm(), u, 1e-12);
  EXPECT_EQ(w.sample(3.0, Vec3(0.0, 0.0, -5.0)).velocity_mps, Vec3::Zero());  // clamped at the ground
}

TEST(UrbanWind, FiniteEverywhereIncludingInsideBuildingsAndBelowGround) {
  const UrbanWind w;
  for (double x = -260.0; x <= 260.0; x += 2.0)
    for (double y = -260.0; y <= 260.0; y += 2.0)
      for (double z = -10.0; z <= 90.0; z += 5.0) {
        const WindSample s = w.sample(0.37 * x, Vec3(x, y, z));
        ASSERT_TRUE(s.velocity_mps.allFinite() && s.velocity_rate_mps2.allFinite() &&
                    s.angular_velocity_radps.allFinite())
            << x << " " << y << " " << z;
      }
}

TEST(UrbanWind, SampleDoesNotAllocate) {
  const UrbanWind w;
  Rng rng(3);
  testing::AllocationScope scope;
  double sink = 0.0;
  for (int i = 0; i < 10000; ++i) sink += w.sample(0.01 * i, random_point(rng)).velocity_mps.x();
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_TRUE(std::isfinite(sink));
}

TEST(UrbanWind, HashGridKeepsCellsShort) {
  const UrbanWind w;
  EXPECT_GT(w.vortex_count(), 0u);
  EXPECT_LE(w.max_features_per_cell(), 32u);
}

TEST(UrbanWind, InvalidParamsNameTheField) {
  UrbanWind w;
  UrbanWindParams p;
  p.roughness_length_m = 0.0;
  EXPECT_NE(std::strstr(w.configure(City(), p).message(), "roughness_length_m"), nullptr);
  p = UrbanWindParams{};
  p.vortex_radius_m = 1.0;
  EXPECT_NE(std::strstr(w.configure(City(), p).message(), "vortex_radius_m"), nullptr);
}

}  // namespace urbanflight
