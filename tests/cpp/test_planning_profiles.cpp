// Closed forms of the planner's 1-D pieces: quintic boundary conditions
// (eqs. 6-7), the corrected bank profile (ERRATA 2-3) and the S-curve.
#include <gtest/gtest.h>

#include <cmath>

#include "urbanflight/planning/profiles.hpp"

using namespace urbanflight;
using namespace urbanflight;

// The quintic meets all six boundary conditions.
TEST(Quintic, MeetsBoundaryConditions) {
  const double T = 2.7;
  const PolyPiece p = quintic_min_jerk(T, 0.3, -1.2, 0.7, 12.0, 3.5, -0.4);
  double x[4];
  p.eval(0.0, x);
  EXPECT_NEAR(x[0], 0.3, 1e-12);
  EXPECT_NEAR(x[1], -1.2, 1e-12);
  EXPECT_NEAR(x[2], 0.7, 1e-12);
  p.eval(T, x);
  EXPECT_NEAR(x[0], 12.0, 1e-10);
  EXPECT_NEAR(x[1], 3.5, 1e-10);
  EXPECT_NEAR(x[2], -0.4, 1e-10);
}

// Rest to rest the quintic is the textbook min-jerk: peak speed 1.875 d/T,
// peak acceleration 5.7735 d/T^2 (the constants the planner's first guess uses).
TEST(Quintic, RestToRestPeaks) {
  const double T = 3.0, d = 10.0;
  const PolyPiece p = quintic_min_jerk(T, 0.0, 0.0, 0.0, d, 0.0, 0.0);
  double vmax = 0.0, amax = 0.0, x[4];
  for (int i = 0; i <= 3000; ++i) {
    p.eval(T * i / 3000.0, x);
    vmax = std::max(vmax, x[1]);
    amax = std::max(amax, std::abs(x[2]));
  }
  EXPECT_NEAR(vmax, 1.875 * d / T, 1e-9);
  EXPECT_NEAR(amax, 5.7735 * d / (T * T), 1e-3);
}

static void check_bank(double target, double rate, double accel, bool expect_rate_limited) {
  const BangCoastBang b = BangCoastBang::make(target, rate, accel);
  EXPECT_EQ(b.t2 > b.t1 + 1e-12, expect_rate_limited);
  double x[3];
  b.eval(b.t3, x);
  EXPECT_NEAR(x[0], target, 1e-12);  // reaches the bank limit
  EXPECT_NEAR(x[1], 0.0, 1e-12);     // with zero rate
  // Continuous, within the rate and acceleration limits; closed form of t3.
  double prev = 0.0;
  for (int i = 0; i <= 4000; ++i) {
    b.eval(b.t3 * i / 4000.0, x);
    EXPECT_LE(std::abs(x[1]), rate * (1 + 1e-12));
    EXPECT_LE(std::abs(x[2]), accel * (1 + 1e-12));
    EXPECT_LE(std::abs(x[0] - prev), rate * b.t3 / 4000.0 + 1e-12);
    prev = x[0];
  }
  const double wp = std::min(rate, std::sqrt(accel * std::abs(target)));
  EXPECT_NEAR(b.t3, wp / accel + std::abs(target) / wp, 1e-12);
}

TEST(BankProfile, ReachesMaxBankWithZeroRateRateLimited) { check_bank(0.7, 0.5, 6.0, true); }
TEST(BankProfile, ReachesMaxBankWithZeroRateUnlimited) { check_bank(0.7, 5.0, 3.0, false); }
TEST(BankProfile, NegativeTarget) { check_bank(-1.1, 0.8, 2.0, true); }

// The unlimited case equals eq. (13): t1 = t2 = sqrt(phi/tau), t3 = 2 t1.
TEST(BankProfile, UnlimitedMatchesEq13) {
  const BangCoastBang b = BangCoastBang::make(0.6, 10.0, 4.0);
  EXPECT_NEAR(b.t1, std::sqrt(0.6 / 4.0), 1e-12);
  EXPECT_NEAR(b.t2, b.t1, 1e-12);
  EXPECT_NEAR(b.t3, 2.0 * b.t1, 1e-12);
}

// S-curve speed change: end speed reached, limits held, distance (v_a+v_b)/2 T.
TEST(SCurve, VelocityChangeHoldsLimits) {
  for (double dv : {0.1, 3.0, 12.0}) {
    Profile1D p;
    const VelocityChange vc = velocity_change(1.0, 1.0 + dv, 5.0, 20.0);
    ASSERT_TRUE(append_velocity_change(&p, vc, 0.0, 1.0));
    double x[4];
    p.eval(p.duration(), x);
    EXPECT_NEAR(x[1], 1.0 + dv, 1e-9);
    EXPECT_NEAR(x[2], 0.0, 1e-9);
    EXPECT_NEAR(x[0], velocity_change_distance(1.0, 1.0 + dv, 5.0, 20.0), 1e-9);
    for (int i = 0; i <= 1000; ++i) {
      p.eval(p.duration() * i / 1000.0, x);
      EXPECT_LE(std::abs(x[2]), 5.0 + 1e-9);
      EXPECT_LE(std::abs(x[3]), 20.0 + 1e-9);
    }
  }
}

// The 50 m rest-to-rest move with v 10, a 5, j 20 takes ruckig's 7.25 s.
TEST(SCurve, RestToRestTimeOptimalCase) {
  const VelocityChange up = velocity_change(0.0, 10.0, 5.0, 20.0);
  EXPECT_NEAR(up.duration(), 2.25, 1e-12);
  const double d_acc = velocity_change_distance(0.0, 10.0, 5.0, 20.0);
  EXPECT_NEAR(2.0 * up.duration() + (50.0 - 2.0 * d_acc) / 10.0, 7.25, 1e-12);
}

namespace urbanflight {
double reach_speed_for_test(double v, double d, double a, double j) noexcept;
}

// The closed-form reachable speed inverts the S-curve distance in both cases
// (acceleration limit reached or not).
TEST(SCurve, ReachSpeedInvertsDistance) {
  for (double v : {0.0, 0.5, 4.0})
    for (double d : {0.01, 0.5, 3.0, 40.0}) {
      const double vr = reach_speed_for_test(v, d, 5.0, 20.0);
      EXPECT_NEAR(velocity_change_distance(v, vr, 5.0, 20.0), d, 1e-9 * (1 + d)) << v << " " << d;
    }
}
