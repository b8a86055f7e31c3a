// Gain identification by concurrent learning (gain_identification.hpp): convergence to the
// true gains from recorded data without persistent excitation, at the rate the Lyapunov
// bound gives; no motion in directions the data does not span; honest confidence; the
// closed loop identifies the baseline autopilot's gains at 0.4x and 2.5x nominal.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "alloc_counter.hpp"
#include "reference_fixtures.hpp"
#include "urbanflight/control/gain_identification.hpp"
#include "urbanflight/sim/closed_loop.hpp"
#include "urbanflight/vehicle/presets.hpp"

namespace urbanflight {
namespace {

const Vec3 kNominal(4.0, 1.0, 3.0);

// y = -k . phi for the true gains k: the baseline loop's output.
double baseline_output(const Vec3& k, const Vec3& phi) { return -k.dot(phi); }

}  // namespace

TEST(GainIdentifier, ConvergesOnRecordedDataAfterTheExcitationStops) {
  // Two seconds of exciting data (three independent sinusoids), then the errors vanish
  // (phi = 0: nothing new to learn, the regime where a gradient law on current data
  // stops). The recorded stack keeps the estimate converging to the truth, with
  // |theta_tilde| decaying at least like exp(-gamma (1 - 1e-6) t) once the stack has rank 3.
  const double dt = 0.001;
  for (double scale : {0.3, 0.4, 2.5, 3.0}) {
    GainIdentifier id;
    GainIdentifierParams p;
    ASSERT_TRUE(id.configure(kNominal, p, dt).is_ok());
    const Vec3 k_true = scale * kNominal;
    testing::AllocationScope scope;
    double t_rank = -1.0, err_at_rank = 0.0;
    for (int k = 0; k < 20000; ++k) {
      const double t = k * dt;
      const Vec3 phi =
          t < 2.0 ? Vec3(0.1 * std::sin(3.1 * t), 0.05 * std::sin(1.3 * t + 0.4), 0.2 * std::cos(5.3 * t))
                  : Vec3::Zero();
      id.record(phi, baseline_output(k_true, phi));
      const GainIdentification& g = id.update();
      const double err = (g.gains - k_true).cwiseQuotient(kNominal).norm();
      if (t_rank < 0.0 && g.identified) {
        t_rank = t;
        err_at_rank = err;
      }
      if (t_rank >= 0.0 && t > t_rank + 0.1) {
        // The Lyapunov bound (1e-9 slack for round-off; the 20 ms confidence refresh can
        // report the rank up to 20 steps late).
        const double bound =
            err_at_rank * std::exp(-p.learning_rate_per_s * (1.0 - 1e-6) * (t - t_rank - 0.02));
        ASSERT_LE(err, bound + 1e-9) << "scale " << scale << " t " << t;
      }
    }
    EXPECT_EQ(scope.allocations(), 0u);
    ASSERT_GE(t_rank, 0.0) << "scale " << scale;
    EXPECT_LT(t_rank, 2.0);
    const GainIdentification& g = id.last();
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(g.gains(i), k_true(i), 1e-6 * k_true(i)) << "scale " << scale;
    EXPECT_TRUE(g.identified);
    EXPECT_LT(g.gains_std.maxCoeff(), 1e-6);
  }
}

TEST(GainIdentifier, DirectionsTheDataDoesNotSpanDoNotMove) {
  // phi always along (1, 0, 1): only k_p + k_d is observable. The estimate moves only in
  // that direction (k_i stays nominal, k_p - k_d keeps its nominal value), the rank
  // condition is never met and the confidence says so (std = projection width).
  GainIdentifier id;
  GainIdentifierParams p;
  ASSERT_TRUE(id.configure(kNominal, p, 0.001).is_ok());
  const Vec3 k_true = 2.0 * kNominal;
  for (int k = 0; k < 10000; ++k) {
    const double a = 0.1 * std::sin(0.002 * k * 7.0);
    const Vec3 phi(a, 0.0, a);
    id.record(phi, baseline_output(k_true, phi));
    id.update();
  }
  const GainIdentification& g = id.last();
  EXPECT_FALSE(g.identified);
  EXPECT_NEAR(g.gains(1), kNominal(1), 1e-9);
  // In theta: theta_p k0_p phi + theta_d k0_d phi matches 2 (k0_p + k0_d) phi; the component
  // of theta along (k0_p, 0, k0_d) moved, the orthogonal one (k0_d, 0, -k0_p) did not.
  const Vec3 theta = g.gains.cwiseQuotient(kNominal);
  EXPECT_NEAR(theta(0) * kNominal(0) + theta(2) * kNominal(2), 2.0 * (kNominal(0) + kNominal(2)), 1e-6);
  EXPECT_NEAR(theta(0) * kNominal(2) - theta(2) * kNominal(0), kNominal(2) - kNominal(0), 1e-4);
  EXPECT_NEAR(g.gains_std(0), (p.max_scale - p.min_scale) * kNominal(0), 1e-12);
}

TEST(GainIdentifier, ConfidenceCoversTheTruthWithNoisyOutputs) {
  // Output noise of 2 % of the signal: the estimate is within a few standard deviations of
  // the truth and the standard deviation is small but not zero.
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, 1.0);
  GainIdentifier id;
  ASSERT_TRUE(id.configure(kNominal, GainIdentifierParams{}, 0.001).is_ok());
  const Vec3 k_true = 0.4 * kNominal;
  for (int k = 0; k < 20000; ++k) {
    const double t = k * 0.001;
    const Vec3 phi(0.1 * std::sin(3.1 * t), 0.05 * std::sin(1.3 * t + 0.4), 0.2 * std::cos(5.3 * t));
    const double y = baseline_output(k_true, phi);
    id.record(phi, y + 0.02 * std::abs(y) * noise(rng));
    id.update();
  }
  const GainIdentification& g = id.last();
  ASSERT_TRUE(g.identified);
  for (int i = 0; i < 3; ++i) {
    EXPECT_GT(g.gains_std(i), 0.0);
    EXPECT_LT(std::abs(g.gains(i) - k_true(i)), 4.0 * g.gains_std(i) + 1e-9) << i;
    EXPECT_LT(std::abs(g.gains(i) - k_true(i)), 0.1 * k_true(i)) << i;
  }
}

TEST(GainIdentifier, BadParametersNameTheField) {
  GainIdentifier id;
  GainIdentifierParams p;
  p.rank_threshold = 0.0;
  Status s = id.configure(kNominal, p, 0.001);
  EXPECT_FALSE(s.is_ok());
  EXPECT_NE(std::string(s.message()).find("rank_threshold"), std::string::npos);
  p = GainIdentifierParams{};
  p.learning_rate_per_s = 5000.0;
  s = id.configure(kNominal, p, 0.001);
  EXPECT_NE(std::string(s.message()).find("learning_rate_per_s"), std::string::npos);
  s = id.configure(Vec3(1.0, -1.0, 1.0), GainIdentifierParams{}, 0.001);
  EXPECT_NE(std::string(s.message()).find("nominal_gains"), std::string::npos);
}

TEST(AdaptiveAugmentation, IdentifiesTheBaselineGainsInClosedLoopAt0p4And2p5) {
  // Figure-eight in the gusting paper wind with the autopilot's true gains at 0.4x and
  // 2.5x nominal: every altitude and attitude gain estimate ends within 10 % of the truth
  // (the truth is the configured scale x nominal, unknown to the augmentation), and the
  // truth lies within 3 standard deviations + 1 % of the estimate.
  testing::FigureEightReference ref(Vec3(0, 0, 20), 12.0, 8.0, 0.35, 15.0);
  ConstantWind wind(Vec3(6.0, 0.0, 0.0), Vec3(0.0, 0.0, 1.7));
  for (double scale : {0.4, 2.5}) {
    ClosedLoopConfig c;
    c.vehicle = s1000();
    c.controller = default_tracking_params(c.vehicle, ControlMode::kAdaptive, scale);
    ClosedLoopLog log;
    ClosedLoopMetrics m;
    ASSERT_TRUE(run_closed_loop(c, ref, &wind, &log, &m).is_ok());
    const int n = log.samples - 1;
    const BaselineGains& t = c.controller.baseline_true;
    const Vec3 alt_true(t.altitude_kp_per_s2, t.altitude_ki_per_s3, t.altitude_kd_per_s);
    const auto check = [&](const std::vector<double>& est, const std::vector<double>& std_dev,
                           const Vec3& truth, const char* what) {
      for (int i = 0; i < 3; ++i) {
        const double e = est[static_cast<std::size_t>(3 * n + i)];
        const double sd = std_dev[static_cast<std::size_t>(3 * n + i)];
        EXPECT_NEAR(e, truth(i), 0.1 * truth(i)) << what << " " << i << " scale " << scale;
        EXPECT_LE(std::abs(e - truth(i)), 3.0 * sd + 0.01 * truth(i))
            << what << " " << i << " scale " << scale;
      }
    };
    check(log.altitude_gains, log.altitude_gains_std, alt_true, "altitude");
    check(log.attitude_kp, log.attitude_kp_std, t.attitude_kp_nm_per_rad, "attitude_kp");
    check(log.attitude_ki, log.attitude_ki_std, t.attitude_ki_nm_per_rad_s, "attitude_ki");
    check(log.attitude_kd, log.attitude_kd_std, t.attitude_kd_nm_s_per_rad, "attitude_kd");
    for (int i = 0; i < 4; ++i)
      EXPECT_EQ(log.gains_identified[static_cast<std::size_t>(4 * n + i)], 1) << i << " scale " << scale;
  }
}

}  // namespace urbanflight
