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
#include "urbanflight/core/random.hpp"
#include "urbanflight/core/status.hpp"
#include "urbanflight/dynamics/multirotor.hpp"
#include "urbanflight/estimation/drag_estimator.hpp"
#include "urbanflight/vehicle/vehicle_params.hpp"
#include "urbanflight/wind/wind_field.hpp"

namespace urbanflight {

struct ClosedLoopConfig {
  VehicleParams vehicle{};  // what estimator, controller and allocation know
  // The simulated (true) vehicle when it differs from `vehicle` (Monte Carlo
  // dispersions of mass, inertia, drag); ClosedLoop only. Same rotor layout.
  bool use_truth_vehicle = false;
  VehicleParams truth_vehicle{};
  double dt_s = 0.001;
  TrackingControllerParams controller{};
  DragEstimatorParams estimator{};
  int failed_rotor = -1;                          // < 0: none
  Vec3 initial_position_offset_m = Vec3::Zero();  // start = reference(0) + offset
  // Measurement noise (white, per step); the seed makes a run reproducible.
  double velocity_noise_std_mps = 0.0;
  double gyro_noise_std_radps = 0.0;
  std::uint64_t seed = 0;
  // Identify drag coefficients assuming still air (v_a = R^T v, omega_a = omega).
  bool identify_drag_in_still_air = false;
  int log_every = 1;  // log one sample per log_every steps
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
  // One standard deviation of each gain estimate (AugmentationOutput), 3 per sample, and
  // whether the identification's rank condition holds: 4 per sample (altitude, roll,
  // pitch, yaw).
  std::vector<double> altitude_gains_std, attitude_kp_std, attitude_ki_std, attitude_kd_std;
  std::vector<unsigned char> gains_identified;
  std::vector<unsigned char> saturated, wind_observable;  // wind_observable: 3 per sample
  std::vector<unsigned char> air_rate_observable;         // 3 per sample (body axes)
  void reserve(int n, int rotors);
};

struct ClosedLoopMetrics {
  double rms_position_error_m = 0.0;
  double max_position_error_m = 0.0;
  double max_tilt_rad = 0.0;
  double rms_euler_error_rad = 0.0;  // roll and pitch vs the filtered command
  double saturated_fraction = 0.0;
  double final_time_s = 0.0;
};

// Runs from t = 0 to reference.duration(), starting on the reference (plus
// config.initial_position_offset_m). wind may be null. log may be null.
Status run_closed_loop(const ClosedLoopConfig& config, const ReferenceTrajectory& reference, WindField* wind,
                       ClosedLoopLog* log, ClosedLoopMetrics* metrics) noexcept;

// The pieces of one control step, for tests and the benchmark.
struct ControlStack {
  DragEstimator estimator;
  TrackingController controller;
  ControlAllocator allocator;
  EstimatorOutput estimate;
  ControllerOutput command;
  AllocationResult allocation;
  // Estimator dropout (fault injection): while true the estimator is not updated (its
  // estimate is held). The controller's drag is the held drag plus how the drag model
  // changes from the state at the start of the dropout: held_drag_accel(). The wind
  // changes slowly, the drag with the vehicle's own air velocity: a drag held from a fast
  // headwind leg pushed a vehicle that had slowed down 3 m off its reference.
  bool estimator_dropout = false;
  Status configure(const ClosedLoopConfig& config) noexcept;
  // Estimator -> position loop, baseline, augmentation -> allocation.
  Status step(const EstimatorMeasurement& meas, const Vec3& position_m,
              const ReferenceSample& reference) noexcept;
  // The drag acceleration (ENU) the estimate's wind and coefficients give at this velocity
  // and attitude: R (-(c_hat/m) o v_a^B |v_a^B|), v_a^B = R^T (v - w_hat).
  Vec3 drag_model_accel(const Vec3& velocity_mps, const Quat& attitude) const noexcept;
  // Starts a dropout at the measured velocity and attitude (records the model there).
  void begin_dropout(const Vec3& velocity_mps, const Quat& attitude) noexcept;
  // During a dropout: held drag + drag_model_accel(v, q) - the model at the start, each
  // axis within the estimator's projection bound.
  Vec3 held_drag_accel(const Vec3& velocity_mps, const Quat& attitude) const noexcept;

 private:
  double mass_kg_ = 1.0;
  double drag_accel_bound_mps2_ = 25.0;
  Vec3 dropout_model0_mps2_ = Vec3::Zero();
};

// A running closed loop that keeps its state (vehicle, estimator, controller,
// gain estimates) across reference changes: the mission replans by handing it
// a new reference every few seconds. Reference time is t - reference_t0.
// Thread safety: not safe to share; every step changes the vehicle, estimator, controller
// and log. One ClosedLoop per thread, or a lock around every call (the Python binding holds a
// per-object lock).
class ClosedLoop {
 public:
  ClosedLoop() = default;
  ClosedLoop(const ClosedLoop&) = delete;
  ClosedLoop& operator=(const ClosedLoop&) = delete;

  // wind may be null; it is not owned.
  Status configure(const ClosedLoopConfig& config, WindField* wind) noexcept;
  // Places the vehicle at rest-relative state and resets estimator and controller.
  Status reset(const Vec3& position_m, const Vec3& velocity_mps, double yaw_rad) noexcept;
  // The reference to follow from now on; not owned, must outlive its use.
  void set_reference(const ReferenceTrajectory* reference, double reference_t0_s) noexcept;
  // Marks a rotor failed (or healthy) from now on.
  Status set_rotor_failed(int rotor, bool failed) noexcept;
  // Sensor fault from now on: white noise (std, per step) and a constant bias on the
  // measured velocity (world) and body rates. All zero: the configured noise, no bias.
  Status set_sensor_fault(double velocity_noise_std_mps, double gyro_noise_std_radps,
                          const Vec3& velocity_bias_mps, const Vec3& gyro_bias_radps) noexcept;
  // Estimator dropout from now on (true) or recovered (false): the estimate is held;
  // on recovery the predictors restart at the measured state (DragEstimator::resync).
  void set_estimator_dropout(bool dropout) noexcept;
  // Control and step until the simulation time reaches t_end_s (to the
  // nearest step), logging every config.log_every steps into log (if not
  // null, within its capacity). Allocation-free. Each step: measure, control
  // at t, integrate to t + dt.
  Status run_until(double t_end_s, ClosedLoopLog* log) noexcept;
  // One last control evaluation and log sample at the current time, without
  // stepping (closes a run so its log and metrics include the final state).
  Status finish(ClosedLoopLog* log) noexcept;

  const MultirotorState& state() const noexcept;
  // Truth at the start of the last step (wind at the vehicle, acceleration, drag).
  const MultirotorOutputs& outputs() const noexcept;
  const EstimatorOutput& estimate() const noexcept;
  const ControllerOutput& command() const noexcept;
  const AllocationResult& allocation() const noexcept;
  // The allocator's failure flag of a rotor (false for an index out of range): what a
  // mission reads to detect a failure (ESC telemetry sets the flag on a real vehicle).
  bool rotor_failed(int rotor) const noexcept;
  // Metrics accumulated since reset().
  ClosedLoopMetrics metrics() const noexcept;
  double time_s() const noexcept;

 private:
  Status control_step(ReferenceSample* ref) noexcept;
  void log_sample(double t, const ReferenceSample& ref, ClosedLoopLog* log) noexcept;

  ClosedLoopConfig config_{};
  Multirotor sim_;
  ControlStack stack_;
  AllocationMatrix b_;
  const ReferenceTrajectory* reference_ = nullptr;
  double reference_t0_ = 0.0;
  Rng rng_{0};
  Vec3 velocity_bias_ = Vec3::Zero(), gyro_bias_ = Vec3::Zero();
  bool configured_ = false;
  int step_count_ = 0;
  double sum_e2_ = 0.0, max_e_ = 0.0, max_tilt_ = 0.0, sum_eE2_ = 0.0;
  int n_metric_ = 0, n_sat_ = 0;
};

}  // namespace urbanflight
