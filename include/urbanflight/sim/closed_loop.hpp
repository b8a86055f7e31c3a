// Closed-loop runner: Multirotor (truth) + DragEstimator + TrackingController +
// ControlAllocator at one rate (1 kHz by default), logging into buffers sized
// before the loop starts. The estimator sees the measured state and the thrust
// and torque the rotors actually produce (from rotor speeds, as ESC telemetry
// gives them); the controller gets the previous step's saturation flag.
#pragma once

#include <cstdint>
#include <vector>

#include "urbanflight/allocation/control_allocator.hpp"
#include "urbanflight/control/reference.hpp"
#include "urbanflight/control/tracking_controller.hpp"
#include "urbanflight/core/status.hpp"
#include "urbanflight/dynamics/multirotor.hpp"
#include "urbanflight/estimation/drag_estimator.hpp"
#include "urbanflight/vehicle/vehicle_params.hpp"
#include "urbanflight/wind/wind_field.hpp"

namespace urbanflight {

struct ClosedLoopConfig {
  VehicleParams vehicle{};
  double dt_s = 0.001;
  TrackingControllerParams controller{};
  DragEstimatorParams estimator{};
  int failed_rotor = -1;                 // < 0: none
  Vec3 initial_position_offset_m = Vec3::Zero();  // start = reference(0) + offset
  // Measurement noise (white, per step); the seed makes a run reproducible.
  double velocity_noise_std_mps = 0.0;
  double gyro_noise_std_radps = 0.0;
  std::uint64_t seed = 0;
  // Identify drag coefficients assuming still air (v_a = R^T v, omega_a = omega).
  bool identify_drag_in_still_air = false;
  int log_every = 1;                     // log one sample per log_every steps
};

// Time series, row-major: vectors hold 3 values per sample, rotor_thrust_n
// rotor_count values per sample.
struct ClosedLoopLog {
  int samples = 0;
  int rotor_count = 0;
  std::vector<double> time_s;
  std::vector<double> position_m, reference_position_m, velocity_mps;
  std::vector<double> euler_rad, euler_com_rad;
  std::vector<double> thrust_n, rotor_thrust_n;
  std::vector<double> drag_force_true_n, drag_force_hat_n;
  std::vector<double> drag_torque_true_nm, drag_torque_hat_nm;
  std::vector<double> wind_true_mps, wind_hat_mps;
  std::vector<double> air_angular_velocity_true_radps, air_angular_velocity_hat_radps;
  std::vector<double> altitude_gains, attitude_kp, attitude_ki, attitude_kd;
  std::vector<unsigned char> saturated, wind_observable;  // wind_observable: 3 per sample
  void reserve(int n, int rotors);
};

struct ClosedLoopMetrics {
  double rms_position_error_m = 0.0;
  double max_position_error_m = 0.0;
  double max_tilt_rad = 0.0;
  double rms_euler_error_rad = 0.0;    // roll and pitch vs the filtered command
  double saturated_fraction = 0.0;
  double final_time_s = 0.0;
};

// Runs from t = 0 to reference.duration(). wind may be null. log may be null.
Status run_closed_loop(const ClosedLoopConfig& config, const ReferenceTrajectory& reference,
                       WindField* wind, ClosedLoopLog* log, ClosedLoopMetrics* metrics) noexcept;

// The pieces of one control step, for tests and the benchmark.
struct ControlStack {
  DragEstimator estimator;
  TrackingController controller;
  ControlAllocator allocator;
  EstimatorOutput estimate;
  ControllerOutput command;
  AllocationResult allocation;
  Status configure(const ClosedLoopConfig& config) noexcept;
  // Estimator -> position loop, baseline, augmentation -> allocation.
  Status step(const EstimatorMeasurement& meas, const Vec3& position_m,
              const ReferenceSample& reference) noexcept;
};

}  // namespace urbanflight
