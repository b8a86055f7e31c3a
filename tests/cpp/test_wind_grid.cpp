// Grid wind: exact on linear fields (velocity and curl), accurate on smooth
// fields, clamped outside, and every bad input named.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>

#include "alloc_counter.hpp"
#include "urbanflight/core/random.hpp"
#include "urbanflight/wind/grid.hpp"

namespace urbanflight {
namespace {

using VecField = std::function<Vec3(const Vec3&)>;

GridWind make_grid(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& z,
                   const VecField& f) {
  std::vector<double> u, v, w;
  for (double xi : x)
    for (double yi : y)
      for (double zi : z) {
        const Vec3 val = f(Vec3(xi, yi, zi));
        u.push_back(val.x());
        v.push_back(val.y());
        w.push_back(val.z());
      }
  GridWind g;
  EXPECT_TRUE(GridWind::create(x, y, z, u, v, w, &g));
  return g;
}

std::vector<double> axis(double lo, double hi, int n, double stretch = 0.0) {
  std::vector<double> a;
  for (int i = 0; i < n; ++i) {
    const double s = static_cast<double>(i) / (n - 1);
    a.push_back(lo + (hi - lo) * (s + stretch * s * (1.0 - s)));  // non-uniform if stretch != 0
  }
  return a;
}

}  // namespace

TEST(GridWind, ReproducesALinearFieldAndItsCurlExactly) {
  Mat3 a;
  a << 0.1, -0.3, 0.05, 0.4, 0.02, -0.2, 0.07, 0.3, -0.1;
  const Vec3 b(2.0, -1.0, 0.5);
  const GridWind g = make_grid(axis(-10, 10, 5, 0.5), axis(0, 30, 4, -0.3), axis(0, 20, 3),
                               [&](const Vec3& p) { return Vec3(a * p + b); });
  const Vec3 half_curl = 0.5 * Vec3(a(2, 1) - a(1, 2), a(0, 2) - a(2, 0), a(1, 0) - a(0, 1));
  Rng rng(5);
  for (int i = 0; i < 1000; ++i) {
    const Vec3 p(-10 + 20 * rng.uniform(), 30 * rng.uniform(), 20 * rng.uniform());
    const WindSample s = g.sample(0.0, p);
    ASSERT_LT((s.velocity_mps - (a * p + b)).norm(), 1e-12);
    ASSERT_LT((s.angular_velocity_radps - half_curl).norm(), 1e-12);
    ASSERT_EQ(s.velocity_rate_mps2, Vec3::Zero());
  }
}

TEST(GridWind, SmoothFieldWithinStatedTolerance) {
  // w = (sin(y/20), cos(x/20), 0.1 sin(z/10)) on 2 m spacing: trilinear error
  // <= h^2/8 max|f''| = 4/8/400 = 1.25e-3; curl/2 error <= ~2e-3.
  auto f = [](const Vec3& p) {
    return Vec3(std::sin(p.y() / 20), std::cos(p.x() / 20), 0.1 * std::sin(p.z() / 10));
  };
  const GridWind g = make_grid(axis(-40, 40, 41), axis(-40, 40, 41), axis(0, 40, 21), f);
  Rng rng(6);
  for (int i = 0; i < 2000; ++i) {
    const Vec3 p(-36 + 72 * rng.uniform(), -36 + 72 * rng.uniform(), 4 + 32 * rng.uniform());
    const WindSample s = g.sample(0.0, p);
    ASSERT_LT((s.velocity_mps - f(p)).norm(), 2e-3);
    const Vec3 half_curl(0.0, 0.0, 0.5 * (-std::sin(p.x() / 20) / 20 - std::cos(p.y() / 20) / 20));
    ASSERT_LT((s.angular_velocity_radps - half_curl).norm(), 2e-3);
  }
}

TEST(GridWind, OutsideTheBoxClampsToTheBoundary) {
  const GridWind g =
      make_grid(axis(0, 10, 3), axis(0, 10, 3), axis(0, 10, 3), [](const Vec3& p) { return p; });
  EXPECT_LT((g.sample(0.0, Vec3(-5, 20, 5)).velocity_mps - Vec3(0, 10, 5)).norm(), 1e-12);
}

TEST(GridWind, SampleDoesNotAllocate) {
  const GridWind g =
      make_grid(axis(0, 10, 6), axis(0, 10, 6), axis(0, 10, 6), [](const Vec3& p) { return p; });
  testing::AllocationScope scope;
  double sink = 0.0;
  for (int i = 0; i < 1000; ++i) sink += g.sample(0.0, Vec3(0.01 * i, 3, 4)).velocity_mps.x();
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_GT(sink, 0.0);
}

TEST(GridWind, BadInputsAreNamed) {
  const std::vector<double> ok = {0, 1, 2};
  const std::vector<double> vals(27, 1.0);
  GridWind g;
  auto msg = [&](std::vector<double> x, std::vector<double> y, std::vector<double> z, std::vector<double> u,
                 std::vector<double> v, std::vector<double> w) {
    const Status s = GridWind::create(x, y, z, u, v, w, &g);
    EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
    return std::string(s.message());
  };
  EXPECT_EQ(msg({0}, ok, ok, vals, vals, vals).rfind("x:", 0), 0u);                         // too few nodes
  EXPECT_EQ(msg(ok, {0, 2, 1}, ok, vals, vals, vals).rfind("y[2]", 0), 0u);                 // not increasing
  EXPECT_EQ(msg(ok, ok, {0, NAN, 2}, vals, vals, vals).rfind("z[1]", 0), 0u);               // non-finite axis
  EXPECT_EQ(msg(ok, ok, ok, std::vector<double>(26, 1.0), vals, vals).rfind("u:", 0), 0u);  // shape
  std::vector<double> bad = vals;
  bad[5] = INFINITY;
  EXPECT_EQ(msg(ok, ok, ok, vals, vals, bad).rfind("w[flat 5]", 0), 0u);  // non-finite value
}

}  // namespace urbanflight
