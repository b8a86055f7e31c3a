#include "urbanflight/sim/closed_loop.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "urbanflight/core/rotation.hpp"

namespace urbanflight {
namespace {

inline void put3(std::vector<double>& v, int k, const Vec3& x) noexcept {
  double* d = v.data() + 3 * static_cast<std::size_t>(k);
  d[0] = x.x();
  d[1] = x.y();
  d[2] = x.z();
}

}  // namespace

void ClosedLoopLog::reserve(int n, int rotors) {
  samples = 0;
  rotor_count = rotors;
  const std::size_t n3 = 3 * static_cast<std::size_t>(n);
  time_s.assign(static_cast<std::size_t>(n), 0.0);
  for (auto* v : {&position_m, &reference_position_m, &velocity_mps, &euler_rad, &euler_com_rad,
                  &drag_force_true_n, &drag_force_hat_n, &drag_torque_true_nm, &drag_torque_hat_nm,
                  &wind_true_mps, &wind_hat_mps, &air_angular_velocity_true_radps,
                  &air_angular_velocity_hat_radps, &altitude_gains, &attitude_kp, &attitude_ki,
                  &attitude_kd})
    v->assign(n3, 0.0);
  thrust_n.assign(static_cast<std::size_t>(n), 0.0);
  rotor_thrust_n.assign(static_cast<std::size_t>(n) * static_cast<std::size_t>(rotors), 0.0);
  saturated.assign(static_cast<std::size_t>(n), 0);
  wind_observable.assign(n3, 0);
}

Status ControlStack::configure(const ClosedLoopConfig& config) noexcept {
  URBANFLIGHT_RETURN_IF_ERROR(estimator.configure(config.vehicle, config.estimator, config.dt_s));
  URBANFLIGHT_RETURN_IF_ERROR(controller.configure(config.vehicle, config.controller, config.dt_s));
  URBANFLIGHT_RETURN_IF_ERROR(allocator.configure(config.vehicle));
  if (config.failed_rotor >= 0) {
    if (config.failed_rotor >= config.vehicle.rotor_count)
      return Status::invalid("failed_rotor", config.failed_rotor, "must be < rotor_count");
    const Status s = allocator.set_rotor_failed(config.failed_rotor, true);
    if (!s.is_ok() && s.code() != StatusCode::kInfeasible) return s;
  }
  allocation = AllocationResult{};
  return Status::ok();
}

Status ControlStack::step(const EstimatorMeasurement& meas, const Vec3& position_m,
                          const ReferenceSample& reference) noexcept {
  Status s = estimator.update(meas, &estimate);
  ControllerInput ci;
  ci.position_m = position_m;
  ci.velocity_mps = meas.velocity_mps;
  ci.attitude = meas.attitude;
  ci.body_rate_radps = meas.body_rate_radps;
  ci.rotor_speed_sum_radps = meas.rotor_speed_sum_radps;
  ci.drag_accel_mps2 = estimate.disturbance.drag_accel_mps2;
  ci.drag_angular_accel_radps2 = estimate.drag_angular_accel_radps2;
  ci.reference = reference;
  ci.saturated = allocation.saturated;
  const Status sc = controller.step(ci, &command);
  if (s.is_ok()) s = sc;
  const Status sa = allocator.allocate(command.thrust_n, command.torque_nm, &allocation);
  if (s.is_ok()) s = sa;
  return s;
}

Status run_closed_loop(const ClosedLoopConfig& config, const ReferenceTrajectory& reference,
                       WindField* wind, ClosedLoopLog* log, ClosedLoopMetrics* metrics) noexcept {
  if (!(config.log_every >= 1)) return Status::invalid("log_every", config.log_every, "must be >= 1");
  const double duration = reference.duration();
  if (!std::isfinite(duration) || duration < 0.0 || duration > 3600.0)
    return Status::invalid("reference.duration", duration, "must be in [0, 3600] s");
  if (!(config.velocity_noise_std_mps >= 0.0) || !(config.gyro_noise_std_radps >= 0.0))
    return Status::make(StatusCode::kInvalidInput, "noise std: must be >= 0");
  Multirotor sim;
  URBANFLIGHT_RETURN_IF_ERROR(sim.configure(config.vehicle, config.dt_s, wind));
  ControlStack stack;
  URBANFLIGHT_RETURN_IF_ERROR(stack.configure(config));

  ReferenceSample ref0;
  reference.sample(0.0, &ref0);
  const Vec3 start = ref0.position_m + config.initial_position_offset_m;
  URBANFLIGHT_RETURN_IF_ERROR(sim.reset(start, ref0.velocity_mps, Vec3(0.0, 0.0, ref0.yaw_rad)));
  stack.estimator.reset(ref0.velocity_mps, Vec3::Zero());

  const VehicleParams& veh = config.vehicle;
  const int steps = static_cast<int>(std::floor(duration / config.dt_s + 1e-9));
  const int n_log = steps / config.log_every + 1;
  if (log != nullptr) log->reserve(n_log, veh.rotor_count);
  const AllocationMatrix b = allocation_matrix(veh);
  std::mt19937_64 rng(config.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const bool noisy = config.velocity_noise_std_mps > 0.0 || config.gyro_noise_std_radps > 0.0;

  double sum_e2 = 0.0, max_e = 0.0, max_tilt = 0.0, sum_eE2 = 0.0;
  int n_metric = 0, n_sat = 0, logged = 0;
  Status status = Status::ok();
  for (int k = 0; k <= steps; ++k) {
    const MultirotorState& x = sim.state();
    const double t = x.time_s;
    ReferenceSample ref;
    reference.sample(t, &ref);

    // Measurements: state (+ noise) and the wrench the rotors produce now.
    EstimatorMeasurement meas;
    meas.velocity_mps = x.velocity_mps;
    meas.attitude = x.attitude;
    meas.body_rate_radps = x.body_rate_radps;
    if (noisy) {
      for (int i = 0; i < 3; ++i) {
        meas.velocity_mps(i) += config.velocity_noise_std_mps * normal(rng);
        meas.body_rate_radps(i) += config.gyro_noise_std_radps * normal(rng);
      }
    }
    const Vec4 wrench = b * x.rotor_thrust_n;
    meas.thrust_n = wrench(0);
    meas.torque_nm = wrench.tail<3>();
    double omega_m = 0.0;
    for (int i = 0; i < veh.rotor_count; ++i)
      omega_m += veh.rotors[i].spin * std::sqrt(std::max(x.rotor_thrust_n(i), 0.0) / veh.thrust_coeff_n_per_radps2);
    meas.rotor_speed_sum_radps = omega_m;
    if (config.identify_drag_in_still_air) {
      meas.air_velocity_known = true;
      meas.air_velocity_body_mps = x.world_R_body().transpose() * x.velocity_mps;
      meas.air_rate_known = true;
      meas.air_rate_body_radps = x.body_rate_radps;
    }
    const Status s = stack.step(meas, x.position_m, ref);
    if (!s.is_ok() && status.is_ok()) status = s;

    // Metrics on the state at t (before the step).
    const Vec3 e = x.position_m - ref.position_m;
    const double en = e.norm();
    sum_e2 += en * en;
    max_e = std::max(max_e, en);
    const Mat3 rot = x.world_R_body();
    max_tilt = std::max(max_tilt, tilt_angle(rot));
    const Vec3 eE = stack.command.euler_rad - stack.command.euler_com_rad;
    sum_eE2 += eE.x() * eE.x() + eE.y() * eE.y();
    ++n_metric;
    if (stack.allocation.saturated) ++n_sat;

    if (log != nullptr && k % config.log_every == 0 && logged < n_log) {
      const MultirotorOutputs& o = sim.outputs();
      log->time_s[static_cast<std::size_t>(logged)] = t;
      put3(log->position_m, logged, x.position_m);
      put3(log->reference_position_m, logged, ref.position_m);
      put3(log->velocity_mps, logged, x.velocity_mps);
      put3(log->euler_rad, logged, stack.command.euler_rad);
      put3(log->euler_com_rad, logged, stack.command.euler_com_rad);
      log->thrust_n[static_cast<std::size_t>(logged)] = stack.command.thrust_n;
      for (int i = 0; i < veh.rotor_count; ++i)
        log->rotor_thrust_n[static_cast<std::size_t>(logged * veh.rotor_count + i)] = x.rotor_thrust_n(i);
      // Truth is that of the previous step (outputs() at its start): close enough at 1 kHz.
      put3(log->drag_force_true_n, logged, o.drag_force_n);
      put3(log->drag_force_hat_n, logged, stack.estimate.drag_force_n);
      put3(log->drag_torque_true_nm, logged, o.drag_torque_nm);
      put3(log->drag_torque_hat_nm, logged, stack.estimate.drag_torque_nm);
      put3(log->wind_true_mps, logged, o.wind.velocity_mps);
      put3(log->wind_hat_mps, logged, stack.estimate.disturbance.wind_mps);
      put3(log->air_angular_velocity_true_radps, logged, o.wind.angular_velocity_radps);
      put3(log->air_angular_velocity_hat_radps, logged, stack.estimate.disturbance.air_angular_velocity_radps);
      const AugmentationOutput& ao = stack.command.augmentation;
      put3(log->altitude_gains, logged, ao.altitude_gains);
      put3(log->attitude_kp, logged, ao.attitude_kp);
      put3(log->attitude_ki, logged, ao.attitude_ki);
      put3(log->attitude_kd, logged, ao.attitude_kd);
      log->saturated[static_cast<std::size_t>(logged)] = stack.allocation.saturated ? 1 : 0;
      for (int i = 0; i < 3; ++i)
        log->wind_observable[3 * static_cast<std::size_t>(logged) + static_cast<std::size_t>(i)] =
            stack.estimate.wind_observable[static_cast<std::size_t>(i)] ? 1 : 0;
      ++logged;
      log->samples = logged;
    }
    if (k == steps) break;
    const Status ss = sim.step(stack.allocation.rotor_thrust_n.data(), veh.rotor_count);
    if (!ss.is_ok()) {
      status = ss;
      break;
    }
  }
  if (metrics != nullptr) {
    metrics->rms_position_error_m = std::sqrt(sum_e2 / std::max(n_metric, 1));
    metrics->max_position_error_m = max_e;
    metrics->max_tilt_rad = max_tilt;
    metrics->rms_euler_error_rad = std::sqrt(sum_eE2 / (2.0 * std::max(n_metric, 1)));
    metrics->saturated_fraction = double(n_sat) / std::max(n_metric, 1);
    metrics->final_time_s = sim.state().time_s;
  }
  return status;
}

}  // namespace urbanflight
