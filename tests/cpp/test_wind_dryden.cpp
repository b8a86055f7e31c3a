// Dryden gusts: variance and determinism of the exact discretisation,
// airspeed floor, and the real-time contract (no allocation).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "alloc_counter.hpp"
#include "urbanflight/wind/dryden.hpp"

namespace urbanflight {
namespace {

// Per-axis sample std of a record of n grid samples at airspeed v (observer at rest, mean wind v east).
Vec3 record_std(double dt_s, std::uint64_t seed, std::int64_t n, double v_mps) {
  DrydenParams p;
  p.dt_s = dt_s;
  p.seed = seed;
  p.mean_wind_mps = Vec3(v_mps, 0.0, 0.0);
  DrydenWind d;
  EXPECT_TRUE(d.configure(p));
  Vec3 sum = Vec3::Zero(), sum2 = Vec3::Zero();
  for (std::int64_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * dt_s;
    d.advance(t, Vec3::Zero(), Vec3::Zero());
    const Vec3 w = d.sample(t, Vec3::Zero()).velocity_mps;
    sum += w;
    sum2 += w.cwiseProduct(w);
  }
  const Vec3 mean = sum / static_cast<double>(n);
  return (sum2 / static_cast<double>(n) - mean.cwiseProduct(mean)).cwiseSqrt();
}

}  // namespace

TEST(Dryden, MilSpecLowAltitudeScalesAt30m) {
  // h = 98.4 ft: L_w = h, L_u = h / (0.177 + 0.000823 h)^1.2, sigma_w = 0.1 W20.
  const double h = 30.0 / 0.3048;
  const Vec3 l = dryden_length_scale_m(30.0);
  EXPECT_NEAR(l.z(), 30.0, 1e-9);
  EXPECT_NEAR(l.x(), h / std::pow(0.177 + 0.000823 * h, 1.2) * 0.3048, 1e-9);
  const Vec3 s = dryden_sigma_mps(30.0, 10.0);
  EXPECT_NEAR(s.z(), 1.0, 1e-12);
  EXPECT_NEAR(s.x(), 1.0 / std::pow(0.177 + 0.000823 * h, 0.4), 1e-12);
  EXPECT_EQ(s.x(), s.y());
}

TEST(Dryden, StdWithin5PercentOfSigmaAtDt1msAnd10ms) {
  const Vec3 sigma = dryden_sigma_mps(30.0, 7.7167);
  // 4000 s at 100 m/s: ~2600 correlation times L_u/V of the slowest axis
  // (L_u ~ 150 m), so the sampling error of the std is ~2 % (1 sigma).
  for (double dt : {0.001, 0.01}) {
    const auto n = static_cast<std::int64_t>(4000.0 / dt);
    const Vec3 sd = record_std(dt, 42, n, 100.0);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(sd[i] / sigma[i], 1.0, 0.05) << "dt " << dt << " axis " << i;
  }
}

TEST(Dryden, SameSeedSameRecordAndReplayAfterBackwardQuery) {
  DrydenParams p;
  p.seed = 7;
  p.mean_wind_mps = Vec3(3.0, 4.0, 0.0);
  DrydenWind a, b;
  ASSERT_TRUE(a.configure(p));
  ASSERT_TRUE(b.configure(p));
  std::vector<Vec3> rec;
  for (int k = 0; k < 5000; ++k) {
    const double t = 0.0013 * k;
    a.advance(t, Vec3::Zero(), Vec3::Zero());
    b.advance(t, Vec3::Zero(), Vec3::Zero());
    rec.push_back(a.sample(t, Vec3::Zero()).velocity_mps);
    ASSERT_EQ(rec.back(), b.sample(t, Vec3::Zero()).velocity_mps);
  }
  // Backward beyond the retained window: replays from t = 0 and gives the same values.
  for (int k : {3, 100, 4000}) {
    const double t = 0.0013 * k;
    a.advance(t, Vec3::Zero(), Vec3::Zero());
    EXPECT_EQ(a.sample(t, Vec3::Zero()).velocity_mps, rec[static_cast<std::size_t>(k)]) << k;
  }
  DrydenParams other = p;
  other.seed = 8;
  ASSERT_TRUE(b.configure(other));
  b.advance(1.0, Vec3::Zero(), Vec3::Zero());
  a.advance(1.0, Vec3::Zero(), Vec3::Zero());
  EXPECT_NE(a.sample(1.0, Vec3::Zero()).velocity_mps, b.sample(1.0, Vec3::Zero()).velocity_mps);
}

TEST(Dryden, AirspeedFloorAppliedWhenObserverMovesWithTheAir) {
  DrydenParams p;
  p.mean_wind_mps = Vec3(2.0, 0.0, 0.0);
  p.airspeed_floor_mps = 1.5;
  DrydenWind d;
  ASSERT_TRUE(d.configure(p));
  d.advance(0.01, Vec3::Zero(), Vec3(2.0, 0.0, 0.0));  // zero relative airspeed
  EXPECT_DOUBLE_EQ(d.airspeed_mps(), 1.5);
  d.advance(0.02, Vec3::Zero(), Vec3(-6.0, 0.0, 0.0));
  EXPECT_DOUBLE_EQ(d.airspeed_mps(), 8.0);
}

TEST(Dryden, SampleInterpolatesGridAndRateIsTheSlope) {
  DrydenWind d;
  d.advance(0.0105, Vec3::Zero(), Vec3::Zero());
  const Vec3 a = d.sample(0.010, Vec3::Zero()).velocity_mps;
  const Vec3 b = d.sample(0.011, Vec3::Zero()).velocity_mps;
  const WindSample mid = d.sample(0.0105, Vec3::Zero());
  EXPECT_LT((mid.velocity_mps - 0.5 * (a + b)).norm(), 1e-12);
  EXPECT_LT((mid.velocity_rate_mps2 - (b - a) / 0.001).norm(), 1e-9);
  EXPECT_EQ(mid.angular_velocity_radps, Vec3::Zero());  // rotary gusts not modelled
}

TEST(Dryden, AdvanceAndSampleDoNotAllocate) {
  DrydenWind d;
  d.advance(0.5, Vec3::Zero(), Vec3::Zero());
  testing::AllocationScope scope;
  double sink = 0.0;
  for (int k = 0; k < 5000; ++k) {
    const double t = 0.5 + 0.001 * k;
    d.advance(t, Vec3::Zero(), Vec3(1.0 * (k % 7), 0.0, 0.0));
    sink += d.sample(t, Vec3::Zero()).velocity_mps.x();
  }
  d.advance(0.1, Vec3::Zero(), Vec3::Zero());  // replay path
  d.reset();
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_TRUE(std::isfinite(sink));
}

TEST(Dryden, InvalidParamsNameTheField) {
  DrydenWind d;
  DrydenParams p;
  p.dt_s = 0.0;
  EXPECT_NE(std::strstr(d.configure(p).message(), "dt_s"), nullptr);
  p = DrydenParams{};
  p.length_scale_m = Vec3(100.0, -1.0, 3.0);
  EXPECT_NE(std::strstr(d.configure(p).message(), "length_scale_m"), nullptr);
  p = DrydenParams{};
  p.airspeed_floor_mps = 0.0;
  EXPECT_NE(std::strstr(d.configure(p).message(), "airspeed_floor_mps"), nullptr);
}

}  // namespace urbanflight

namespace urbanflight {

TEST(DrydenWind, FarFutureQueryIsBoundedAndStationary) {
  // A query hours ahead must not step through every 1 ms sample (it would take
  // minutes); it restarts stationary just before t. Its statistics stay right.
  DrydenWind d;
  DrydenParams p;
  p.mean_wind_mps = Vec3(5.0, 0.0, 0.0);
  ASSERT_TRUE(d.configure(p).is_ok());
  double sum2 = 0.0;
  const int n = 400;
  for (int k = 1; k <= n; ++k) {
    const double t = 1.0e5 * k;  // 28 h apart: independent draws
    d.advance(t, Vec3::Zero(), Vec3::Zero());
    const Vec3 g = d.sample(t, Vec3::Zero()).velocity_mps;
    ASSERT_TRUE(g.allFinite());
    sum2 += g.x() * g.x();
    EXPECT_LE(d.latest_index(), static_cast<std::int64_t>(std::floor(t / p.dt_s)) + 1);
  }
  // sigma_u within 15 % from 400 independent samples (chi-square, 3 sigma).
  EXPECT_NEAR(std::sqrt(sum2 / n), d.sigma_mps().x(), 0.15 * d.sigma_mps().x());
}

}  // namespace urbanflight
