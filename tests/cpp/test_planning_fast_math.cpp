// The planner's inlined trig (src/planning/fast_math.hpp) against libm.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>

#include "../../src/planning/fast_math.hpp"

namespace fast = urbanflight::fast;

namespace {

std::int64_t ulps(double a, double b) {
  std::int64_t ia, ib;
  std::memcpy(&ia, &a, sizeof a);
  std::memcpy(&ib, &b, sizeof b);
  if (ia < 0) ia = INT64_MIN - ia;
  if (ib < 0) ib = INT64_MIN - ib;
  return ia > ib ? ia - ib : ib - ia;
}

}  // namespace

TEST(FastMath, SinCosTanMatchLibm) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 400000; ++i) {
    const double x = i % 3 == 0 ? 8.5 * u(rng) : i % 3 == 1 ? 1.6 * u(rng) : 1e-6 * u(rng);
    double s, c;
    fast::sincos(x, &s, &c);
    EXPECT_NEAR(s, std::sin(x), 1.2e-16) << x;
    EXPECT_NEAR(c, std::cos(x), 1.2e-16) << x;
    if (std::abs(x) <= 0.785) {
      EXPECT_LE(ulps(s, std::sin(x)), 1) << x;
      EXPECT_LE(ulps(c, std::cos(x)), 1) << x;
    }
    if (std::abs(x) < 1.5) {
      EXPECT_LE(ulps(fast::tan(x), std::tan(x)), 3) << x;
    }
  }
  double s, c;
  fast::sincos(100.0, &s, &c);  // beyond the reduction: libm
  EXPECT_EQ(s, std::sin(100.0));
  EXPECT_EQ(c, std::cos(100.0));
}

TEST(FastMath, Atan2MatchesLibm) {
  std::mt19937_64 rng(8);
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 400000; ++i) {
    double y = n(rng), x = n(rng);
    if (i % 2) y *= std::pow(10.0, 20.0 * u(rng)), x *= std::pow(10.0, 20.0 * u(rng));
    EXPECT_LE(ulps(fast::atan2(y, x), std::atan2(y, x)), 2) << y << " " << x;
  }
  const double inf = std::numeric_limits<double>::infinity();
  const double special[][2] = {{0.0, -1.0}, {-0.0, -1.0}, {0.0, 1.0},    {-0.0, 1.0},   {1.0, 0.0},
                               {-1.0, 0.0}, {0.0, 0.0},   {-0.0, -0.0},  {1e-300, 1.0}, {1.0, 1e-300},
                               {inf, 1.0},  {1.0, -inf},  {-1e-20, -1.0}};
  for (const auto& p : special) {
    const double a = fast::atan2(p[0], p[1]), b = std::atan2(p[0], p[1]);
    EXPECT_EQ(a, b) << p[0] << " " << p[1];
    EXPECT_EQ(std::signbit(a), std::signbit(b)) << p[0] << " " << p[1];
  }
  EXPECT_TRUE(std::isnan(fast::atan2(std::nan(""), 1.0)));
  EXPECT_TRUE(std::isnan(fast::atan2(1.0, std::nan(""))));
}

TEST(FastMath, AcosMatchesLibm) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 400000; ++i) {
    double x = i % 3 == 0   ? u(rng)
               : i % 3 == 1 ? 1.0 - std::pow(10.0, -16.0 * std::abs(u(rng)))
                            : u(rng) * std::pow(10.0, -20.0 * std::abs(u(rng)));
    if (i % 2) x = -x;
    EXPECT_LE(ulps(fast::acos(x), std::acos(x)), 1) << x;
  }
  for (double x : {1.0, -1.0, 0.0, -0.0, 0.5, -0.5}) EXPECT_EQ(fast::acos(x), std::acos(x)) << x;
  EXPECT_TRUE(std::isnan(fast::acos(1.5)));
  EXPECT_TRUE(std::isnan(fast::acos(std::nan(""))));
}
