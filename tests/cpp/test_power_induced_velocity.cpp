// Induced velocity (eqs. 25-26): closed forms, the physical root, continuity, robustness.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "urbanflight/core/types.hpp"
#include "urbanflight/power/induced_velocity.hpp"

namespace urbanflight::power {
namespace {

constexpr double kRho = 1.225;
constexpr double kArea = 0.11401;  // 0.381 m disc

double residual(double lam, double mx, double mz) {
  return lam * std::sqrt(mx * mx + (mz + lam) * (mz + lam)) - 1.0;
}

TEST(InducedVelocity, HoverMatchesMomentumTheoryWorkedCase) {
  // REFERENCE_DATA: 6.8 kg on 8 rotors: T = 8.338 N (with g = 9.81), v_h = 5.4638 m/s.
  const double t = 6.8 * 9.81 / 8.0;
  EXPECT_NEAR(t, 8.338, 1e-3);
  InducedVelocity iv;
  ASSERT_TRUE(induced_velocity(t, 0.0, 0.0, kRho, kArea, &iv));
  EXPECT_NEAR(iv.induced_velocity_mps, std::sqrt(t / (2 * kRho * kArea)), 1e-12);
  EXPECT_NEAR(iv.induced_velocity_mps, 5.4638, 1e-3);
  EXPECT_EQ(iv.regime, RotorRegime::kNormal);
}

TEST(InducedVelocity, AxialClimbClosedForm) {
  for (double mz : {0.0, 0.1, 0.5, 1.0, 3.0, 10.0, 100.0, 1e5}) {
    const double expect = 1.0 / (mz / 2 + std::sqrt(mz * mz / 4 + 1));  // no cancellation
    EXPECT_NEAR(momentum_root(0.0, mz), expect, 1e-12 * std::max(1.0, expect) + 1e-15) << mz;
    EXPECT_NEAR(induced_velocity_normalized(0.0, mz).lambda, expect, 1e-12) << mz;
  }
}

TEST(InducedVelocity, WindmillBrakeClosedForm) {
  for (double mz : {-2.5, -3.0, -5.0, -10.0, -1e3}) {
    const double expect = -mz / 2 - std::sqrt(mz * mz / 4 - 1);
    const InducedVelocityResult r = induced_velocity_normalized(0.0, mz);
    EXPECT_NEAR(r.lambda, expect, 1e-10 * expect) << mz;
    EXPECT_EQ(r.regime, RotorRegime::kWindmillBrake);
  }
  // At mu_z = -2 exactly the momentum double root is 1 and the empirical curve meets it.
  EXPECT_NEAR(axial_empirical(-2.0), 1.0, 1e-12);
  EXPECT_NEAR(axial_empirical(-2.0 + 1e-12), 1.0, 1e-9);
}

TEST(InducedVelocity, GlauertForwardFlightIsAFixedPoint) {
  // v_i = v_h^2 / sqrt((V cos a)^2 + (V sin a + v_i)^2), with sin a >= 0 (rotor tilted into the flow).
  for (double v : {1.0, 5.0, 10.0, 16.0, 30.0}) {
    for (double sa : {0.0, 0.05, 0.2, 0.5}) {
      InducedVelocity iv;
      ASSERT_TRUE(induced_velocity(11.6, v, sa, kRho, kArea, &iv));
      const double vh = iv.hover_induced_velocity_mps, vi = iv.induced_velocity_mps;
      const double ca = std::sqrt(1 - sa * sa);
      const double rhs = vh * vh / std::hypot(v * ca, v * sa + vi);
      EXPECT_NEAR(vi, rhs, 1e-12 * vh) << v << " " << sa;
    }
  }
  // High-speed limit v_i -> v_h^2 / V.
  InducedVelocity iv;
  ASSERT_TRUE(induced_velocity(11.6, 300.0, 0.0, kRho, kArea, &iv));
  const double vh = iv.hover_induced_velocity_mps;
  EXPECT_NEAR(iv.induced_velocity_mps * 300.0 / (vh * vh), 1.0, 1e-3);
}

TEST(InducedVelocity, EmpiricalVrsCurveMatchesBoundariesAndIsAboveMomentumHover) {
  EXPECT_NEAR(axial_empirical(-1e-12), 1.0, 1e-9);
  EXPECT_NEAR(axial_empirical(0.0), 1.0, 1e-15);
  double peak = 0.0;
  for (int k = 1; k < 2000; ++k) {
    const double x = -2.0 * k / 2000.0;
    const double l = axial_empirical(x);
    EXPECT_GE(l, 1.0 - 1e-12);  // descent into its own wake raises inflow above hover
    peak = std::max(peak, l);
    EXPECT_EQ(induced_velocity_normalized(0.0, x).regime, RotorRegime::kVortexRing);
  }
  EXPECT_NEAR(peak, 1.93, 0.01);  // peak near mu_z = -1.45
}

TEST(InducedVelocity, MomentumRootSatisfiesQuarticOnRandomCases) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> ux(0.0, 8.0), uz(-10.0, 10.0);
  for (int i = 0; i < 200000; ++i) {
    const double mx = ux(rng), mz = uz(rng);
    const double lam = momentum_root(mx, mz);
    ASSERT_TRUE(std::isfinite(lam) && lam > 0.0) << mx << " " << mz;
    ASSERT_NEAR(residual(lam, mx, mz), 0.0, 1e-9) << mx << " " << mz;
  }
}

TEST(InducedVelocity, MomentumRootFromAGuessIsTheSameRoot) {
  // The warm start (power_profile passes the previous sample's lambda) changes only the
  // Newton start: the root satisfies the quartic and equals the unguided one to 1e-13,
  // from near, far, low and high guesses (an out-of-range guess is ignored).
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> ux(0.0, 8.0), uz(-10.0, 10.0), ug(-0.5, 3.0);
  for (int i = 0; i < 100000; ++i) {
    const double mx = ux(rng), mz = uz(rng), guess = ug(rng);
    const double ref = momentum_root(mx, mz);
    const double lam = momentum_root(mx, mz, guess);
    ASSERT_NEAR(residual(lam, mx, mz), 0.0, 1e-9) << mx << " " << mz << " " << guess;
    ASSERT_NEAR(lam, ref, 1e-13 * std::max(1.0, ref)) << mx << " " << mz << " " << guess;
    ASSERT_NEAR(induced_velocity_normalized(mx, mz, guess).lambda, induced_velocity_normalized(mx, mz).lambda,
                1e-13);
  }
}

// Largest jump of lambda between neighbours of a dense sweep of mu_z at fixed mu_x.
double max_jump(double mx, double z0, double z1, int n) {
  double worst = 0.0, prev = induced_velocity_normalized(mx, z0).lambda;
  for (int k = 1; k <= n; ++k) {
    const double z = z0 + (z1 - z0) * k / n;
    const double l = induced_velocity_normalized(mx, z).lambda;
    worst = std::max(worst, std::abs(l - prev));
    prev = l;
  }
  return worst;
}

TEST(InducedVelocity, ContinuousAcrossRegimeBoundaries) {
  // Sweeps with step 1e-5 through mu_z = 0 and the windmill blend end: the largest
  // step-to-step change of lambda stays below 1e-3 (bounded slope).
  for (double mx : {0.0, 0.1, 0.3, 0.5, 0.62, 0.65, 0.8, 0.99, 1.0, 1.5}) {
    EXPECT_LT(max_jump(mx, -0.05, 0.05, 10000), 1e-3) << "mu_z = 0, mu_x = " << mx;
    EXPECT_LT(max_jump(mx, -2.6, -2.4, 20000), 1e-3) << "windmill blend end, mu_x = " << mx;
    // At mu_z = -2 the axial windmill root has a square-root branch point
    // (lambda = 1 - sqrt(-mu_z - 2) + ...), so a step h changes lambda by ~ sqrt(h):
    // 4e-3 at h = 1e-5, and 100x finer steps give 10x smaller changes (continuity, not a jump).
    EXPECT_LT(max_jump(mx, -2.05, -1.95, 10000), 4e-3) << "mu_z = -2, mu_x = " << mx;
    EXPECT_LT(max_jump(mx, -2.0005, -1.9995, 10000), 4e-4) << "mu_z = -2 fine, mu_x = " << mx;
  }
  // Sweeps in mu_x across the end of the vortex-ring blend and the jump curve of the
  // raw momentum root (mu_x < 0.6204, -2 <= mu_z <= -1.7547).
  for (double mz : {-1.99, -1.9, -1.8, -1.76, -1.5, -0.5, -2.2}) {
    double worst = 0.0, prev = induced_velocity_normalized(0.0, mz).lambda;
    for (int k = 1; k <= 20000; ++k) {
      const double mx = 2.0 * k / 20000;
      const double l = induced_velocity_normalized(mx, mz).lambda;
      worst = std::max(worst, std::abs(l - prev));
      prev = l;
    }
    EXPECT_LT(worst, 1e-3) << "mu_z = " << mz;
  }
}

TEST(InducedVelocity, NeverNanOrInfForFiniteInput) {
  const double big = 1e300, tiny = std::numeric_limits<double>::denorm_min();
  const double thrusts[] = {0.0, tiny, 1e-300, 1e-6, 1.0, 11.6, 1e6, 1e100, big};
  const double speeds[] = {0.0, tiny, 1e-300, 1e-3, 5.0, 1e3, 1e100, big};
  const double sins[] = {-1.0, -0.9999999, -0.7, -0.3, 0.0, 1e-300, 0.3, 1.0};
  for (double t : thrusts)
    for (double v : speeds)
      for (double s : sins) {
        InducedVelocity iv;
        ASSERT_TRUE(induced_velocity(t, v, s, kRho, kArea, &iv));
        ASSERT_TRUE(std::isfinite(iv.induced_velocity_mps)) << t << " " << v << " " << s;
        ASSERT_GE(iv.induced_velocity_mps, 0.0);
      }
  InducedVelocity iv;
  ASSERT_TRUE(induced_velocity(0.0, 5.0, 0.3, kRho, kArea, &iv));
  EXPECT_EQ(iv.induced_velocity_mps, 0.0);
}

TEST(InducedVelocity, BadInputNamesTheField) {
  InducedVelocity iv;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  struct Case {
    double t, v, s, rho, a;
    const char* field;
  };
  const Case cases[] = {
      {-1.0, 0, 0, kRho, kArea, "thrust_n"},    {nan, 0, 0, kRho, kArea, "thrust_n"},
      {inf, 0, 0, kRho, kArea, "thrust_n"},     {1, -1, 0, kRho, kArea, "airspeed_mps"},
      {1, inf, 0, kRho, kArea, "airspeed_mps"}, {1, 1, 1.5, kRho, kArea, "sin_alpha"},
      {1, 1, nan, kRho, kArea, "sin_alpha"},    {1, 1, 0, 0.0, kArea, "rho_kgm3"},
      {1, 1, 0, -1.0, kArea, "rho_kgm3"},       {1, 1, 0, kRho, 0.0, "disc_area_m2"},
      {1, 1, 0, kRho, -2.0, "disc_area_m2"},
  };
  for (const Case& c : cases) {
    const Status s = induced_velocity(c.t, c.v, c.s, c.rho, c.a, &iv);
    EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
    EXPECT_NE(std::strstr(s.message(), c.field), nullptr) << s.message();
  }
}

}  // namespace
}  // namespace urbanflight::power
