// ClosedLoop keeps its state across reference changes (the mission's replanning)
// and steps without allocating.
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>

#include "alloc_counter.hpp"
#include "urbanflight/control/tracking_controller.hpp"
#include "urbanflight/sim/closed_loop.hpp"
#include "urbanflight/vehicle/presets.hpp"

namespace urbanflight {

TEST(ClosedLoop, SwitchesReferenceWithoutResettingTheVehicle) {
  ClosedLoopConfig c;
  c.vehicle = s1000();
  c.controller = default_tracking_params(c.vehicle, ControlMode::kAdaptive, 1.0);
  ConstantWind wind(Vec3(3.0, -2.0, 0.0));
  ClosedLoop loop;
  ASSERT_TRUE(loop.configure(c, &wind).is_ok());
  ASSERT_TRUE(loop.reset(Vec3(0, 0, 20), Vec3::Zero(), 0.0).is_ok());
  HoverReference a(Vec3(0, 0, 20), 0.0, 100.0), b(Vec3(2, 1, 21), 0.0, 100.0);
  loop.set_reference(&a, 0.0);
  ASSERT_TRUE(loop.run_until(5.0, nullptr).is_ok());
  EXPECT_NEAR(loop.time_s(), 5.0, 1e-9);
  EXPECT_LT((loop.state().position_m - Vec3(0, 0, 20)).norm(), 0.3);
  // The estimator has converged on the wind's drag; switching keeps it.
  const Vec3 drag_before = loop.estimate().disturbance.drag_accel_mps2;
  EXPECT_GT(drag_before.norm(), 0.05);
  loop.set_reference(&b, 5.0);
  ASSERT_TRUE(loop.run_until(5.001, nullptr).is_ok());
  EXPECT_LT((loop.estimate().disturbance.drag_accel_mps2 - drag_before).norm(), 0.02);
  ASSERT_TRUE(loop.run_until(15.0, nullptr).is_ok());
  EXPECT_LT((loop.state().position_m - Vec3(2, 1, 21)).norm(), 0.3);
}

TEST(ClosedLoop, RunUntilAllocatesNothingAndLogsWithinCapacity) {
  ClosedLoopConfig c;
  c.vehicle = s1000();
  c.controller = default_tracking_params(c.vehicle, ControlMode::kAdaptive, 1.0);
  c.log_every = 10;
  ClosedLoop loop;
  ASSERT_TRUE(loop.configure(c, nullptr).is_ok());
  ASSERT_TRUE(loop.reset(Vec3(0, 0, 20), Vec3::Zero(), 0.0).is_ok());
  HoverReference a(Vec3(0, 0, 20), 0.0, 100.0);
  loop.set_reference(&a, 0.0);
  ClosedLoopLog log;
  log.reserve(50, c.vehicle.rotor_count);
  testing::AllocationScope scope;
  ASSERT_TRUE(loop.run_until(1.0, &log).is_ok());  // 100 samples wanted, 50 kept
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_EQ(log.samples, 50);
  EXPECT_NEAR(log.time_s[49], 0.49, 1e-9);
}

// Monte Carlo hooks: the simulated vehicle may differ from the one the controller
// knows; estimator dropout holds the estimate; a sensor bias moves the estimate.
TEST(ClosedLoop, TruthVehicleDropoutAndSensorFault) {
  ClosedLoopConfig c;
  c.vehicle = s1000();
  c.controller = default_tracking_params(c.vehicle, ControlMode::kAdaptive, 1.0);
  c.use_truth_vehicle = true;
  c.truth_vehicle = c.vehicle;
  c.truth_vehicle.mass_kg *= 1.2;  // heavier than the controller thinks
  ConstantWind wind(Vec3(3.0, -2.0, 0.0));
  ClosedLoop loop;
  ASSERT_TRUE(loop.configure(c, &wind).is_ok());
  ASSERT_TRUE(loop.reset(Vec3(0, 0, 20), Vec3::Zero(), 0.0).is_ok());
  HoverReference a(Vec3(0, 0, 20), 0.0, 100.0);
  loop.set_reference(&a, 0.0);
  ASSERT_TRUE(loop.run_until(5.0, nullptr).is_ok());
  EXPECT_LT((loop.state().position_m - Vec3(0, 0, 20)).norm(), 0.5);  // the loop absorbs the extra mass
  loop.set_estimator_dropout(true);
  const Vec3 held = loop.estimate().disturbance.drag_accel_mps2;
  ASSERT_TRUE(loop.run_until(6.0, nullptr).is_ok());
  EXPECT_EQ(loop.estimate().disturbance.drag_accel_mps2, held);
  loop.set_estimator_dropout(false);
  ASSERT_TRUE(loop.set_sensor_fault(0.0, 0.0, Vec3(1.0, 0.0, 0.0), Vec3::Zero()).is_ok());
  ASSERT_TRUE(loop.run_until(8.0, nullptr).is_ok());
  EXPECT_GT((loop.estimate().disturbance.drag_accel_mps2 - held).norm(), 1e-3);
  EXPECT_FALSE(loop.set_sensor_fault(-1.0, 0.0, Vec3::Zero(), Vec3::Zero()).is_ok());

  ClosedLoopConfig bad = c;
  bad.truth_vehicle = quadrotor();
  ClosedLoop other;
  EXPECT_FALSE(other.configure(bad, nullptr).is_ok());
}

// The failure flag the mission reads follows set_rotor_failed; out-of-range indices
// read as healthy.
TEST(ClosedLoop, RotorFailedFlagFollowsTheAllocator) {
  ClosedLoopConfig c;
  c.vehicle = s1000();
  c.controller = default_tracking_params(c.vehicle, ControlMode::kAdaptive, 1.0);
  ClosedLoop loop;
  ASSERT_TRUE(loop.configure(c, nullptr).is_ok());
  for (int i = 0; i < c.vehicle.rotor_count; ++i) EXPECT_FALSE(loop.rotor_failed(i));
  ASSERT_TRUE(loop.set_rotor_failed(5, true).is_ok());
  for (int i = 0; i < c.vehicle.rotor_count; ++i) EXPECT_EQ(loop.rotor_failed(i), i == 5);
  EXPECT_FALSE(loop.rotor_failed(-1));
  EXPECT_FALSE(loop.rotor_failed(c.vehicle.rotor_count));
  ASSERT_TRUE(loop.set_rotor_failed(5, false).is_ok());
  EXPECT_FALSE(loop.rotor_failed(5));
}

// Dropout recovery restarts the predictor at the measured state: the held drag estimate
// does not jump when the estimator resumes after the vehicle has moved on.
TEST(ClosedLoop, DropoutRecoveryDoesNotSpikeTheEstimate) {
  ClosedLoopConfig c;
  c.vehicle = s1000();
  c.controller = default_tracking_params(c.vehicle, ControlMode::kAdaptive, 1.0);
  ConstantWind wind(Vec3(4.0, 0.0, 0.0));
  ClosedLoop loop;
  ASSERT_TRUE(loop.configure(c, &wind).is_ok());
  ASSERT_TRUE(loop.reset(Vec3(0, 0, 20), Vec3::Zero(), 0.0).is_ok());
  HoverReference a(Vec3(0, 0, 20), 0.0, 100.0), b(Vec3(6, 0, 20), 0.0, 100.0);
  loop.set_reference(&a, 0.0);
  ASSERT_TRUE(loop.run_until(4.0, nullptr).is_ok());
  loop.set_estimator_dropout(true);
  loop.set_reference(&b, 4.0);  // move while the estimator is out: the frozen predictor lags
  ASSERT_TRUE(loop.run_until(6.0, nullptr).is_ok());
  const Vec3 held = loop.estimate().disturbance.drag_accel_mps2;
  loop.set_estimator_dropout(false);
  double max_jump = 0.0;
  for (int k = 1; k <= 50; ++k) {  // the first 50 ms after recovery
    ASSERT_TRUE(loop.run_until(6.0 + 0.001 * k, nullptr).is_ok());
    max_jump = std::max(max_jump, (loop.estimate().disturbance.drag_accel_mps2 - held).norm());
  }
  // The drag itself changes little in 50 ms (the vehicle moves slowly); a predictor
  // restarted off by the 2 s of motion would swing the estimate by several m/s^2.
  EXPECT_LT(max_jump, 1.0);
}

// During an estimator dropout the controller's drag follows the drag model from the held
// wind at the vehicle's current velocity (the held drag at the dropout's start, plus the
// model's change since), instead of the drag of the air velocity at the start.
TEST(ControlStack, DropoutDragFollowsTheHeldWindAtTheCurrentVelocity) {
  ClosedLoopConfig c;
  c.vehicle = s1000();
  c.controller = default_tracking_params(c.vehicle, ControlMode::kAdaptive, 1.0);
  ControlStack stack;
  ASSERT_TRUE(stack.configure(c).is_ok());
  const Vec3 wind(4.0, 0.0, 0.0);
  stack.estimate.disturbance.wind_mps = wind;
  stack.estimate.drag_coeff_hat = c.vehicle.drag_coeff_n_per_mps2;
  const Quat level = Quat::Identity();
  const Vec3 s0 = stack.drag_model_accel(Vec3::Zero(), level);
  EXPECT_GT(s0.x(), 0.0);  // the wind pushes east
  EXPECT_NEAR(s0.x(), c.vehicle.drag_coeff_n_per_mps2.x() * 16.0 / c.vehicle.mass_kg, 1e-12);
  stack.estimate.disturbance.drag_accel_mps2 = s0 + Vec3(0.0, 0.0, -1.5);  // + a mass error
  stack.begin_dropout(Vec3::Zero(), level);
  EXPECT_TRUE(stack.estimator_dropout);
  // At the start: the held estimate, unchanged.
  EXPECT_LT((stack.held_drag_accel(Vec3::Zero(), level) - stack.estimate.disturbance.drag_accel_mps2).norm(),
            1e-12);
  // Drifting with the wind: no horizontal drag left; the vertical part (mass error) kept.
  const Vec3 with_wind = stack.held_drag_accel(wind, level);
  EXPECT_NEAR(with_wind.x(), 0.0, 1e-9);
  EXPECT_NEAR(with_wind.z(), -1.5, 1e-9);
  // 4 m/s into the wind: air speed 8 m/s, four times the drag at rest.
  EXPECT_NEAR(stack.held_drag_accel(Vec3(-4.0, 0.0, 0.0), level).x(), 4.0 * s0.x(), 1e-9);
  // Bounded by the estimator's projection bound, finite for any input.
  const Vec3 fast = stack.held_drag_accel(Vec3(-200.0, 0.0, 0.0), level);
  EXPECT_LE(fast.x(), c.estimator.drag_accel_bound_mps2 + 1e-12);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(stack.held_drag_accel(Vec3(nan, 0.0, 0.0), level).allFinite());
}

// The tilt command stays kTiltCommandMargin inside the vehicle's limit.
TEST(TrackingParams, TiltCommandLimitHasAMarginBelowTheVehicleLimit) {
  const VehicleParams v = s1000();
  const TrackingControllerParams p = default_tracking_params(v, ControlMode::kAdaptive, 1.0);
  EXPECT_NEAR(p.position.max_tilt_rad, v.max_tilt_rad - kTiltCommandMargin, 1e-12);
  EXPECT_TRUE(p.position.validate().is_ok());
}

}  // namespace urbanflight
