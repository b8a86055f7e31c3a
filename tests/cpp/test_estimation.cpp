// Drag estimator: the second-order step response its gains predict, convergence
// to the true drag in steady wind, tracking of slowly varying wind, wind and
// air angular velocity recovery above 3 m/s, drag-coefficient identification,
// weak observability near zero airspeed, held output on bad input, no allocation.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "alloc_counter.hpp"
#include "reference_fixtures.hpp"
#include "urbanflight/core/rotation.hpp"
#include "urbanflight/estimation/drag_estimator.hpp"
#include "urbanflight/sim/closed_loop.hpp"
#include "urbanflight/vehicle/presets.hpp"

namespace urbanflight {
namespace {

// Wind whose speed and air angular velocity vary slowly and smoothly in time.
class SlowlyVaryingWind final : public WindField {
 public:
  WindSample sample(double t, const Vec3&) const noexcept override {
    WindSample s;
    const double w = 2.0 * kPi / 10.0;
    s.velocity_mps = Vec3(4.0 + 2.0 * std::sin(w * t), 2.0 * std::cos(w * t), 0.0);
    s.velocity_rate_mps2 = Vec3(2.0 * w * std::cos(w * t), -2.0 * w * std::sin(w * t), 0.0);
    s.angular_velocity_radps = Vec3(0.0, 0.0, 1.2 + 0.5 * std::sin(w * t));
    return s;
  }
};

ClosedLoopConfig s1000_config() {
  ClosedLoopConfig c;
  c.vehicle = s1000();
  c.controller = default_tracking_params(c.vehicle, ControlMode::kAdaptive);
  return c;
}

Vec3 row(const std::vector<double>& v, int k) { return Vec3(v[3 * k], v[3 * k + 1], v[3 * k + 2]); }

}  // namespace

TEST(DragEstimator, StepResponseMatchesPredictedSecondOrder) {
  // Hover thrust with a drag step s0 at t = 0: v(t) = s0 t exactly, and the
  // estimate must follow s0 (1 - e^{-zeta w t}(cos w_d t + zeta/sqrt(1-zeta^2) sin w_d t)).
  const VehicleParams veh = s1000();
  DragEstimatorParams p;
  p.translational_natural_freq_radps = 6.0;
  p.translational_damping = 0.7;
  const double dt = 0.001;
  DragEstimator est;
  ASSERT_TRUE(est.configure(veh, p, dt).is_ok());
  est.reset(Vec3::Zero(), Vec3::Zero());
  const Vec3 s0(1.5, -0.8, 0.4);
  const double wn = 6.0, z = 0.7, wd = wn * std::sqrt(1.0 - z * z);
  double max_err = 0.0;
  for (int k = 0; k < 3000; ++k) {
    const double t = k * dt;
    EstimatorMeasurement m;
    m.velocity_mps = s0 * t;
    m.thrust_n = veh.weight_n();
    EstimatorOutput out;
    ASSERT_TRUE(est.update(m, &out).is_ok());
    const double tn = t + dt;
    const double y =
        1.0 - std::exp(-z * wn * tn) * (std::cos(wd * tn) + z / std::sqrt(1.0 - z * z) * std::sin(wd * tn));
    max_err = std::max(max_err, (out.disturbance.drag_accel_mps2 - y * s0).norm() / s0.norm());
  }
  EXPECT_LT(max_err, 0.01) << "largest deviation from the second-order response, relative to the step";
}

TEST(DragEstimator, ConvergesToTrueDragWithinFivePercentInSteadyWind) {
  ClosedLoopConfig c = s1000_config();
  ConstantWind wind(Vec3(6.0, 0.0, 0.0), Vec3(0.0, 0.0, 1.7));
  HoverReference ref(Vec3(0, 0, 20), 0.0, 4.0);
  ClosedLoopLog log;
  ClosedLoopMetrics m;
  ASSERT_TRUE(run_closed_loop(c, ref, &wind, &log, &m).is_ok());
  for (int k = 2500; k < log.samples; k += 100) {  // after 2.5 s
    const Vec3 f = row(log.drag_force_true_n, k), fh = row(log.drag_force_hat_n, k);
    EXPECT_LT((fh - f).norm(), 0.05 * f.norm()) << "t = " << log.time_s[k];
    const Vec3 tq = row(log.drag_torque_true_nm, k), tqh = row(log.drag_torque_hat_nm, k);
    EXPECT_LT((tqh - tq).norm(), 0.05 * tq.norm()) << "t = " << log.time_s[k];
  }
}

TEST(DragEstimator, TracksSlowlyVaryingWind) {
  ClosedLoopConfig c = s1000_config();
  SlowlyVaryingWind wind;
  HoverReference ref(Vec3(0, 0, 20), 0.0, 12.0);
  ClosedLoopLog log;
  ClosedLoopMetrics m;
  ASSERT_TRUE(run_closed_loop(c, ref, &wind, &log, &m).is_ok());
  double e2 = 0.0, f2 = 0.0, w2 = 0.0;
  int n = 0;
  for (int k = 3000; k < log.samples; ++k, ++n) {
    e2 += (row(log.drag_force_hat_n, k) - row(log.drag_force_true_n, k)).squaredNorm();
    f2 += row(log.drag_force_true_n, k).squaredNorm();
    w2 += (row(log.wind_hat_mps, k) - row(log.wind_true_mps, k)).head<2>().squaredNorm();
  }
  // The estimate lags a ramp by (2 zeta / w_n) s_dot = 0.15 s: a few percent here.
  EXPECT_LT(std::sqrt(e2 / f2), 0.08) << "relative RMS drag error";
  EXPECT_LT(std::sqrt(w2 / n), 0.3) << "RMS horizontal wind error, m/s";
}

TEST(DragEstimator, RecoversWindWithinHalfMeterPerSecondAboveThreeMetersPerSecond) {
  // A slow circle in a 5 m/s wind with vorticity: the relative airspeed varies
  // along the path; wherever an axis sees more than 3 m/s the wind on it is
  // recovered to 0.5 m/s.
  ClosedLoopConfig c = s1000_config();
  const Vec3 w_true(5.0, -2.0, 0.0);
  ConstantWind wind(w_true, Vec3(0.0, 0.0, 1.7));
  testing::CircleReference ref(Vec3(0, 0, 20), 6.0, 0.35, 12.0);
  ClosedLoopLog log;
  ClosedLoopMetrics m;
  ASSERT_TRUE(run_closed_loop(c, ref, &wind, &log, &m).is_ok());
  int checked = 0;
  double max_err = 0.0;
  for (int k = 3000; k < log.samples; k += 10) {
    const Mat3 r = rotation_from_euler(row(log.euler_rad, k));
    const Vec3 va = r.transpose() * (row(log.velocity_mps, k) - w_true);
    const Vec3 err = r.transpose() * (row(log.wind_hat_mps, k) - w_true);
    for (int i = 0; i < 2; ++i) {
      if (std::abs(va(i)) <= 3.0) continue;
      max_err = std::max(max_err, std::abs(err(i)));
      ++checked;
    }
  }
  EXPECT_GT(checked, 100);
  EXPECT_LT(max_err, 0.5) << "largest body-axis wind error where |v_a,i| > 3 m/s";
  const Vec3 wc_hat = row(log.air_angular_velocity_hat_radps, log.samples - 1);
  EXPECT_NEAR(wc_hat.z(), 1.7, 0.1);
}

TEST(DragEstimator, IdentifiesDragCoefficientsInStillAir) {
  ClosedLoopConfig c = s1000_config();
  const Vec3 c_true = c.vehicle.drag_coeff_n_per_mps2;
  c.identify_drag_in_still_air = true;
  // The estimator starts from half the coefficients the vehicle really has.
  ClosedLoopConfig wrong = c;
  wrong.vehicle.drag_coeff_n_per_mps2 = 0.5 * c_true;
  DragEstimator est;
  ASSERT_TRUE(est.configure(wrong.vehicle, c.estimator, c.dt_s).is_ok());
  // Fly a fast circle in still air; the simulator has the true coefficients,
  // the estimator the prior, and it is told the air is still (v_a = R^T v).
  testing::CircleReference ref(Vec3(0, 0, 20), 8.0, 0.6, 15.0);
  ControlStack stack;
  Multirotor sim;
  ASSERT_TRUE(sim.configure(c.vehicle, c.dt_s).is_ok());
  ASSERT_TRUE(stack.configure(c).is_ok());
  stack.estimator = est;
  ReferenceSample r0;
  ref.sample(0.0, &r0);
  ASSERT_TRUE(sim.reset(r0.position_m, r0.velocity_mps, Vec3(0, 0, r0.yaw_rad)).is_ok());
  stack.estimator.reset(r0.velocity_mps, Vec3::Zero());
  const AllocationMatrix b = allocation_matrix(c.vehicle);
  for (int k = 0; k < 15000; ++k) {
    const MultirotorState& x = sim.state();
    ReferenceSample rs;
    ref.sample(x.time_s, &rs);
    EstimatorMeasurement meas;
    meas.velocity_mps = x.velocity_mps;
    meas.attitude = x.attitude;
    meas.body_rate_radps = x.body_rate_radps;
    const Vec4 wr = b * x.rotor_thrust_n;
    meas.thrust_n = wr(0);
    meas.torque_nm = wr.tail<3>();
    meas.air_velocity_known = true;
    meas.air_velocity_body_mps = x.world_R_body().transpose() * x.velocity_mps;
    ASSERT_TRUE(stack.step(meas, x.position_m, rs).is_ok());
    ASSERT_TRUE(sim.step(stack.allocation.rotor_thrust_n.data(), c.vehicle.rotor_count).is_ok());
  }
  const Vec3 c_hat = stack.estimate.drag_coeff_hat;
  EXPECT_NEAR(c_hat.x(), c_true.x(), 0.05 * c_true.x());
  // Coordinated flight (yaw along the velocity) has no lateral or vertical
  // airspeed to learn from: those coefficients are held at their prior.
  EXPECT_NEAR(c_hat.y(), 0.5 * c_true.y(), 1e-3);
  EXPECT_NEAR(c_hat.z(), 0.5 * c_true.z(), 1e-3);
}

TEST(DragEstimator, FlagsWeakObservabilityAndStaysFiniteNearZeroAirspeed) {
  ClosedLoopConfig c = s1000_config();
  HoverReference ref(Vec3(0, 0, 20), 0.0, 3.0);
  ClosedLoopLog log;
  ClosedLoopMetrics m;
  ASSERT_TRUE(run_closed_loop(c, ref, nullptr, &log, &m).is_ok());
  for (int k = 500; k < log.samples; ++k) {
    for (int i = 0; i < 3; ++i) EXPECT_EQ(log.wind_observable[3 * k + i], 0);
    EXPECT_LT(row(log.wind_hat_mps, k).norm(), 0.5) << "no spikes from the sign inversion";
  }
}

TEST(DragEstimator, RejectsNonFiniteMeasurementAndHoldsOutput) {
  const VehicleParams veh = s1000();
  DragEstimator est;
  ASSERT_TRUE(est.configure(veh, DragEstimatorParams{}, 0.001).is_ok());
  EstimatorMeasurement m;
  m.velocity_mps = Vec3(0.1, 0.0, 0.0);
  m.thrust_n = veh.weight_n();
  EstimatorOutput good, held;
  for (int k = 0; k < 100; ++k) ASSERT_TRUE(est.update(m, &good).is_ok());
  m.velocity_mps.x() = std::numeric_limits<double>::quiet_NaN();
  const Status s = est.update(m, &held);
  EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
  EXPECT_TRUE(held.input_rejected);
  EXPECT_EQ(held.disturbance.drag_accel_mps2, good.disturbance.drag_accel_mps2);
  m.velocity_mps.x() = 0.1;
  m.thrust_n = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(est.update(m, &held).is_ok());
  EXPECT_TRUE(held.disturbance.validate().is_ok());
}

TEST(DragEstimator, ProjectionBoundsTheDragEstimate) {
  const VehicleParams veh = s1000();
  DragEstimatorParams p;
  p.drag_accel_bound_mps2 = 2.0;
  DragEstimator est;
  ASSERT_TRUE(est.configure(veh, p, 0.001).is_ok());
  EstimatorMeasurement m;
  EstimatorOutput out;
  for (int k = 0; k < 3000; ++k) {
    m.velocity_mps = Vec3(10.0 * k * 0.001, 0.0, 0.0);  // 10 m/s^2 unexplained acceleration
    m.thrust_n = veh.weight_n();
    ASSERT_TRUE(est.update(m, &out).is_ok());
    EXPECT_LE(std::abs(out.disturbance.drag_accel_mps2.x()), 2.0 + 1e-12);
  }
  EXPECT_NEAR(out.disturbance.drag_accel_mps2.x(), 2.0, 1e-12);
  EXPECT_EQ(out.disturbance.drag_accel_rate_mps3.x(), 0.0) << "rate stops at the bound";
}

TEST(DragEstimator, UpdateAllocatesNothing) {
  const VehicleParams veh = s1000();
  DragEstimator est;
  ASSERT_TRUE(est.configure(veh, DragEstimatorParams{}, 0.001).is_ok());
  EstimatorMeasurement m;
  m.thrust_n = veh.weight_n();
  m.air_velocity_known = true;
  m.air_velocity_body_mps = Vec3(3.0, 0.0, 0.0);
  EstimatorOutput out;
  testing::AllocationScope scope;
  for (int k = 0; k < 1000; ++k) {
    m.velocity_mps = Vec3(0.001 * k, 0.0, 0.0);
    (void)est.update(m, &out);
  }
  m.velocity_mps.x() = std::nan("");
  (void)est.update(m, &out);
  EXPECT_EQ(scope.allocations(), 0u);
}

}  // namespace urbanflight

namespace urbanflight {
namespace {

// Hover of a vehicle 0.83x as heavy as the estimator's model in a steady horizontal wind;
// returns the mean estimated wind over the last 3 s of 10 s and the weight-error ratio.
void light_vehicle_hover(double weight_error_time_constant_s, Vec3* wind_hat, double* eps) {
  ClosedLoopConfig c = s1000_config();
  c.estimator.weight_error_time_constant_s = weight_error_time_constant_s;
  c.use_truth_vehicle = true;
  c.truth_vehicle = c.vehicle;
  c.truth_vehicle.mass_kg *= 0.83;
  ConstantWind wind(Vec3(6.0, 0.0, 0.0));
  ClosedLoop loop;
  ASSERT_TRUE(loop.configure(c, &wind).is_ok());
  ASSERT_TRUE(loop.reset(Vec3(0, 0, 20), Vec3::Zero(), 0.0).is_ok());
  HoverReference ref(Vec3(0, 0, 20), 0.0, 100.0);
  loop.set_reference(&ref, 0.0);
  ASSERT_TRUE(loop.run_until(7.0, nullptr).is_ok());
  Vec3 sum = Vec3::Zero();
  int n = 0;
  for (int k = 0; k < 30; ++k, ++n) {
    ASSERT_TRUE(loop.run_until(7.0 + 0.1 * (k + 1), nullptr).is_ok());
    sum += loop.estimate().disturbance.wind_mps;
  }
  *wind_hat = sum / n;
  *eps = loop.estimate().weight_error_ratio;
}

}  // namespace

// The chain of issue 15: a mass error read as body-z drag inverts to a strong vertical
// wind (the old estimator, window 0); with the weight-error estimate the vertical wind
// stays near zero, the horizontal wind is right and eps = m_model / m_true - 1.
TEST(DragEstimator, KeepsAWeightErrorOutOfTheWindEstimate) {
  Vec3 w_old, w_new;
  double eps_old = 0.0, eps_new = 0.0;
  light_vehicle_hover(0.0, &w_old, &eps_old);
  light_vehicle_hover(10.0, &w_new, &eps_new);
  EXPECT_GT(std::abs(w_old.z()), 3.0) << "without the weight estimate: a false vertical wind";
  EXPECT_EQ(eps_old, 0.0);
  EXPECT_LT(std::abs(w_new.z()), 0.5) << w_new.transpose();
  EXPECT_LT(std::hypot(w_new.x() - 6.0, w_new.y()), 0.5) << w_new.transpose();
  EXPECT_NEAR(eps_new, 1.0 / 0.83 - 1.0, 0.02);
}

}  // namespace urbanflight

namespace urbanflight {

TEST(DragEstimator, AirRateObserverLeavesZeroWhenTheVehicleDoesNotRotate) {
  // The vehicle hovers without rotating (omega = 0) in air turning at 0.6 rad/s about z:
  // the true drag torque -c_tau omega_a |omega_a| (omega_a = -R^T omega_c) is fed as a torque
  // the rotors do not produce. At omega_c_hat = 0 the model's slope vanishes; the observer
  // must still converge to the air rate (within 5 % in 3 s) with a torque estimate within
  // 5 % of the truth, and report the axis observable; x and y (no air rate) stay near 0.
  const VehicleParams v = s1000();
  DragEstimator est;
  ASSERT_TRUE(est.configure(v, DragEstimatorParams{}, 0.001).is_ok());
  const Vec3 wc(0.0, 0.0, 0.6);
  const Vec3 wa = -wc;  // body = world at identity attitude
  const Vec3 tau_drag = -v.rot_drag_coeff_nm_per_radps2.cwiseProduct(wa.cwiseProduct(wa.cwiseAbs()));
  EstimatorOutput out;
  for (int k = 0; k < 3000; ++k) {
    EstimatorMeasurement m;
    m.thrust_n = v.mass_kg * kGravity;
    // The rotors cancel the drag torque so that the vehicle does not rotate: the estimator
    // sees -tau_drag applied and zero rate.
    m.torque_nm = -tau_drag;
    ASSERT_TRUE(est.update(m, &out).is_ok());
  }
  EXPECT_NEAR(out.disturbance.air_angular_velocity_radps.z(), 0.6, 0.03);
  EXPECT_NEAR(out.disturbance.air_angular_velocity_radps.x(), 0.0, 0.02);
  EXPECT_NEAR(out.disturbance.air_angular_velocity_radps.y(), 0.0, 0.02);
  EXPECT_NEAR(out.drag_torque_nm.z(), tau_drag.z(), 0.05 * std::abs(tau_drag.z()));
  EXPECT_TRUE(out.air_rate_observable[2]);
  EXPECT_FALSE(out.air_rate_observable[0]);
}

}  // namespace urbanflight
