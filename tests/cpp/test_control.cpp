// Tracking control: altitude error dynamics equal the designed ones for
// baseline gains from 0.3x to 3x; the adaptive controller halves the RMS
// position error of the baseline in the paper's wind with roll/pitch within
// 45 deg; an octocopter with any one rotor failed hovers and tracks; adaptation
// frozen under saturation; reset; held output on bad input; no allocation.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "alloc_counter.hpp"
#include "reference_fixtures.hpp"
#include "urbanflight/sim/closed_loop.hpp"
#include "urbanflight/vehicle/presets.hpp"

namespace urbanflight {
namespace {

// Altitude square wave +-0.5 m about z0 with half-period T (no feedforward possible).
class AltitudeSquareWave final : public ReferenceTrajectory {
 public:
  AltitudeSquareWave(double half_period_s, double duration_s) : t_(half_period_s), d_(duration_s) {}
  double duration() const override { return d_; }
  void sample(double t, ReferenceSample* o) const noexcept override {
    *o = ReferenceSample{};
    const int k = static_cast<int>(t / t_);
    o->position_m = Vec3(0.0, 0.0, 20.0 + ((k % 2) ? 0.5 : -0.5));
  }

 private:
  double t_, d_;
};

// Wind gusting in time around the paper's levels: up to 6 m/s, vorticity up to 1.7 rad/s.
class GustingWind final : public WindField {
 public:
  WindSample sample(double t, const Vec3&) const noexcept override {
    WindSample s;
    s.velocity_mps =
        Vec3(4.5 + 1.5 * std::sin(0.7 * t), 1.5 * std::sin(0.45 * t + 1.0), 0.5 * std::sin(0.9 * t));
    s.velocity_rate_mps2 =
        Vec3(1.05 * std::cos(0.7 * t), 0.675 * std::cos(0.45 * t + 1.0), 0.45 * std::cos(0.9 * t));
    s.angular_velocity_radps =
        Vec3(0.2 * std::sin(0.5 * t), 0.2 * std::cos(0.5 * t), 1.2 + 0.5 * std::sin(0.3 * t));
    return s;
  }
};

ClosedLoopConfig config(ControlMode mode, double scale = 1.0) {
  ClosedLoopConfig c;
  c.vehicle = s1000();
  c.controller = default_tracking_params(c.vehicle, mode, scale);
  return c;
}

// Relative RMS difference between the altitude error after the last step of
// the square wave and the designed response s^3 + k_d* s^2 + k_p* s + k_i*
// started from the same state.
double last_step_mismatch(const ClosedLoopLog& log, const AugmentationParams& p, double step_time_s) {
  const int k0 = static_cast<int>(std::lround(step_time_s / 0.001)) + 1;
  auto ez_at = [&](int k) { return log.position_m[3 * k + 2] - log.reference_position_m[3 * k + 2]; };
  double ei = 0.0;
  for (int k = 0; k < k0; ++k) ei += 0.001 * ez_at(k);
  double ez = ez_at(k0), ev = log.velocity_mps[3 * k0 + 2];
  double d2 = 0.0, r2 = 0.0;
  for (int k = k0; k < k0 + 3000 && k < log.samples; ++k) {
    const double e = ez_at(k);
    d2 += (e - ez) * (e - ez);
    r2 += e * e;
    const double a = -(p.desired_kp_per_s2 * ez + p.desired_ki_per_s3 * ei + p.desired_kd_per_s * ev);
    ei += 0.001 * ez;
    ez += 0.001 * ev;
    ev += 0.001 * a;
  }
  return std::sqrt(d2 / r2);
}

}  // namespace

TEST(AdaptiveAugmentation, AltitudeErrorDynamicsMatchDesignForBaselineGainsFromPoint3To3) {
  // Seven altitude steps; the response to the last one is compared with the
  // designed third-order error dynamics. The baseline alone, for contrast,
  // responds very differently at 0.3x and 3x.
  AltitudeSquareWave ref(3.0, 24.0);
  for (double scale : {0.3, 0.6, 1.0, 2.0, 3.0}) {
    ClosedLoopConfig c = config(ControlMode::kAdaptive, scale);
    ClosedLoopLog log;
    ClosedLoopMetrics m;
    ASSERT_TRUE(run_closed_loop(c, ref, nullptr, &log, &m).is_ok());
    EXPECT_LT(last_step_mismatch(log, c.controller.augmentation, 21.0), 0.12) << "scale " << scale;
  }
  ClosedLoopLog lo, hi;
  ClosedLoopMetrics m;
  ASSERT_TRUE(run_closed_loop(config(ControlMode::kBaseline, 0.3), ref, nullptr, &lo, &m).is_ok());
  ASSERT_TRUE(run_closed_loop(config(ControlMode::kBaseline, 3.0), ref, nullptr, &hi, &m).is_ok());
  const AugmentationParams p;
  EXPECT_GT(last_step_mismatch(lo, p, 21.0), 0.3);
  EXPECT_GT(last_step_mismatch(hi, p, 21.0), 0.3);
}

TEST(AdaptiveAugmentation, HalvesRmsPositionErrorOfBaselineInPaperWind) {
  // Figure-eight (24 m x 8 m, up to ~4.5 m/s) in a 6 m/s wind with 1.7 rad/s
  // vorticity and in a gusting field; same position gains in both modes.
  testing::FigureEightReference ref(Vec3(0, 0, 20), 12.0, 8.0, 0.35, 18.0);
  ConstantWind steady(Vec3(6.0, 0.0, 0.0), Vec3(0.0, 0.0, 1.7));
  GustingWind gusts;
  for (WindField* wind : {static_cast<WindField*>(&steady), static_cast<WindField*>(&gusts)}) {
    for (double scale : {0.5, 1.0, 2.0}) {
      ClosedLoopMetrics base, adapt;
      ASSERT_TRUE(run_closed_loop(config(ControlMode::kBaseline, scale), ref, wind, nullptr, &base).is_ok());
      ASSERT_TRUE(run_closed_loop(config(ControlMode::kAdaptive, scale), ref, wind, nullptr, &adapt).is_ok());
      EXPECT_LE(adapt.rms_position_error_m, 0.5 * base.rms_position_error_m)
          << "scale " << scale << ": adaptive " << adapt.rms_position_error_m << " m, baseline "
          << base.rms_position_error_m << " m";
      EXPECT_LT(adapt.max_tilt_rad, deg_to_rad(45.0));
      EXPECT_LT(base.max_tilt_rad, deg_to_rad(45.0));
    }
  }
}

TEST(TrackingController, OctocopterWithAnyOneRotorFailedHoversAndTracks) {
  HoverReference hover(Vec3(0, 0, 20), 0.0, 6.0);
  testing::CircleReference circle(Vec3(0, 0, 20), 4.0, 0.25, 12.0);
  for (int failed = 0; failed < 8; ++failed) {
    ClosedLoopConfig c = config(ControlMode::kAdaptive);
    c.failed_rotor = failed;
    ClosedLoopLog log;
    ClosedLoopMetrics m;
    ASSERT_TRUE(run_closed_loop(c, hover, nullptr, &log, &m).is_ok()) << "rotor " << failed;
    const int n = log.samples - 1;
    const Vec3 p(log.position_m[3 * n], log.position_m[3 * n + 1], log.position_m[3 * n + 2]);
    EXPECT_LT((p - Vec3(0, 0, 20)).norm(), 0.3) << "hover, rotor " << failed << " failed";
    EXPECT_LT(log.rotor_thrust_n[static_cast<std::size_t>(n * 8 + failed)], 1e-6) << "failed rotor spun down";
    ASSERT_TRUE(run_closed_loop(c, circle, nullptr, nullptr, &m).is_ok());
    EXPECT_LT(m.rms_position_error_m, 0.3) << "circle, rotor " << failed << " failed";
    EXPECT_LT(m.max_tilt_rad, deg_to_rad(30.0));
  }
}

TEST(AdaptiveAugmentation, AdaptationFrozenWhileSaturatedAndResetRestoresNominal) {
  const VehicleParams veh = s1000();
  const BaselineGains nominal = nominal_baseline_gains(veh);
  AdaptiveAugmentation aug;
  ASSERT_TRUE(aug.configure(veh, nominal, AugmentationParams{}, 0.001).is_ok());
  AugmentationInput in;
  AugmentationOutput out;
  in.saturated = true;
  for (int k = 0; k < 500; ++k) {
    in.altitude_error_m = 0.5 * std::sin(0.01 * k);
    in.vertical_speed_error_mps = 0.3;
    in.euler_error_rad = Vec3(0.1, -0.1, 0.05);
    in.body_rate_radps = Vec3(0.3, 0.2, -0.1);
    ASSERT_TRUE(aug.step(in, &out).is_ok());
  }
  EXPECT_TRUE(out.adaptation_frozen);
  EXPECT_EQ(out.altitude_gains,
            Vec3(nominal.altitude_kp_per_s2, nominal.altitude_ki_per_s3, nominal.altitude_kd_per_s));
  EXPECT_EQ(out.attitude_kp, nominal.attitude_kp_nm_per_rad);
  in.saturated = false;
  for (int k = 0; k < 500; ++k) ASSERT_TRUE(aug.step(in, &out).is_ok());
  EXPECT_NE(out.attitude_kp, nominal.attitude_kp_nm_per_rad);
  EXPECT_NE(out.altitude_gains.x(), nominal.altitude_kp_per_s2);
  // Projection: every estimate inside [0.1, 5] x nominal.
  for (int i = 0; i < 3; ++i) {
    EXPECT_GE(out.attitude_kp(i), 0.1 * nominal.attitude_kp_nm_per_rad(i) - 1e-12);
    EXPECT_LE(out.attitude_kp(i), 5.0 * nominal.attitude_kp_nm_per_rad(i) + 1e-12);
  }
  aug.reset();
  EXPECT_EQ(aug.last().attitude_kp, nominal.attitude_kp_nm_per_rad);
  EXPECT_EQ(aug.last().altitude_gains.x(), nominal.altitude_kp_per_s2);
}

TEST(BaselineController, NegativeFeedbackAndConditionalIntegration) {
  BaselineController bl;
  ASSERT_TRUE(bl.configure(BaselineGains{}, 0.001).is_ok());
  BaselineInput in;
  in.altitude_error_m = 1.0;  // above the command: thrust must go down (ERRATA 13)
  BaselineOutput out;
  ASSERT_TRUE(bl.step(in, &out).is_ok());
  EXPECT_LT(out.thrust_accel_mps2, 0.0);
  in.saturated = true;
  for (int k = 0; k < 100; ++k) ASSERT_TRUE(bl.step(in, &out).is_ok());
  EXPECT_NEAR(out.altitude_integral_m_s, 0.001, 1e-15) << "integrator held while saturated";
  in.saturated = false;
  for (int k = 0; k < 100000; ++k) ASSERT_TRUE(bl.step(in, &out).is_ok());
  EXPECT_DOUBLE_EQ(out.altitude_integral_m_s, BaselineGains{}.altitude_integral_limit_m_s);
}

TEST(TrackingController, RejectsNonFiniteInputAndHoldsOutput) {
  ClosedLoopConfig c = config(ControlMode::kAdaptive);
  ControlStack stack;
  ASSERT_TRUE(stack.configure(c).is_ok());
  EstimatorMeasurement meas;
  meas.thrust_n = c.vehicle.weight_n();
  ReferenceSample ref;
  ref.position_m = Vec3(0, 0, 20.5);
  for (int k = 0; k < 10; ++k) ASSERT_TRUE(stack.step(meas, Vec3(0, 0, 20), ref).is_ok());
  const ControllerOutput good = stack.command;
  const AllocationResult good_alloc = stack.allocation;
  ref.position_m.x() = std::numeric_limits<double>::quiet_NaN();
  const Status s = stack.step(meas, Vec3(0, 0, 20), ref);
  EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
  EXPECT_TRUE(stack.command.input_rejected);
  EXPECT_EQ(stack.command.thrust_n, good.thrust_n);
  EXPECT_EQ(stack.command.torque_nm, good.torque_nm);
  EXPECT_EQ(stack.allocation.rotor_thrust_n, good_alloc.rotor_thrust_n);
}

TEST(TrackingController, FullControlStepAllocatesNothing) {
  for (int failed : {-1, 3}) {
    ClosedLoopConfig c = config(ControlMode::kAdaptive);
    c.failed_rotor = failed;
    ControlStack stack;
    ASSERT_TRUE(stack.configure(c).is_ok());
    testing::FigureEightReference f8(Vec3(0, 0, 20), 12.0, 8.0, 0.35, 10.0);
    EstimatorMeasurement meas;
    meas.thrust_n = c.vehicle.weight_n();
    meas.air_velocity_known = true;
    meas.air_velocity_body_mps = Vec3(2.0, 0.0, 0.0);
    ReferenceSample ref;
    testing::AllocationScope scope;
    for (int k = 0; k < 2000; ++k) {
      f8.sample(0.001 * k, &ref);
      meas.velocity_mps = ref.velocity_mps;
      (void)stack.step(meas, ref.position_m + Vec3(0.1, 0.0, 0.0), ref);
    }
    ref.yaw_rad = std::nan("");
    (void)stack.step(meas, Vec3::Zero(), ref);
    EXPECT_EQ(scope.allocations(), 0u);
  }
}

TEST(TabulatedReference, InterpolatesLinearlyAndUnwrapsYaw) {
  const double p[6] = {0, 0, 0, 1, 2, 3};
  const double z[6] = {0, 0, 0, 0, 0, 0};
  const double yaw[2] = {3.1, -3.1};
  const double yr[2] = {0.0, 0.0};
  TabulatedReference r;
  ASSERT_TRUE(r.assign(0.5, 2, p, z, z, z, yaw, yr).is_ok());
  EXPECT_DOUBLE_EQ(r.duration(), 0.5);
  ReferenceSample s;
  r.sample(0.25, &s);
  EXPECT_TRUE(s.position_m.isApprox(Vec3(0.5, 1.0, 1.5)));
  EXPECT_NEAR(std::abs(s.yaw_rad), kPi, 1e-9) << "interpolated across the cut the short way";
  r.sample(10.0, &s);
  EXPECT_TRUE(s.position_m.isApprox(Vec3(1, 2, 3)));
  const double bad[6] = {0, 0, std::nan(""), 1, 2, 3};
  EXPECT_FALSE(r.assign(0.5, 2, bad, z, z, z, yaw, yr).is_ok());
}

}  // namespace urbanflight
