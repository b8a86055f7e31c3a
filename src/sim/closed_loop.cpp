#include "urbanflight/sim/closed_loop.hpp"

#include <algorithm>
#include <cmath>

#include "urbanflight/core/drag.hpp"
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
  for (auto* v : {&position_m,
                  &reference_position_m,
                  &velocity_mps,
                  &euler_rad,
                  &euler_com_rad,
                  &drag_force_true_n,
                  &drag_force_hat_n,
                  &drag_torque_true_nm,
                  &drag_torque_hat_nm,
                  &wind_true_mps,
                  &wind_hat_mps,
                  &air_angular_velocity_true_radps,
                  &air_angular_velocity_hat_radps,
                  &altitude_gains,
                  &attitude_kp,
                  &attitude_ki,
                  &attitude_kd,
                  &altitude_gains_std,
                  &attitude_kp_std,
                  &attitude_ki_std,
                  &attitude_kd_std})
    v->assign(n3, 0.0);
  thrust_n.assign(static_cast<std::size_t>(n), 0.0);
  rotor_thrust_n.assign(static_cast<std::size_t>(n) * static_cast<std::size_t>(rotors), 0.0);
  saturated.assign(static_cast<std::size_t>(n), 0);
  wind_observable.assign(n3, 0);
  air_rate_observable.assign(n3, 0);
  gains_identified.assign(4 * static_cast<std::size_t>(n), 0);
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
  mass_kg_ = config.vehicle.mass_kg;
  drag_accel_bound_mps2_ = config.estimator.drag_accel_bound_mps2;
  dropout_model0_mps2_ = Vec3::Zero();
  return Status::ok();
}

Vec3 ControlStack::drag_model_accel(const Vec3& velocity_mps, const Quat& attitude) const noexcept {
  return body_drag_accel(estimate.drag_coeff_hat / mass_kg_, estimate.disturbance.wind_mps, velocity_mps,
                         attitude);
}

void ControlStack::begin_dropout(const Vec3& velocity_mps, const Quat& attitude) noexcept {
  dropout_model0_mps2_ = drag_model_accel(velocity_mps, attitude);
  estimator_dropout = true;
}

Vec3 ControlStack::held_drag_accel(const Vec3& velocity_mps, const Quat& attitude) const noexcept {
  Vec3 s =
      estimate.disturbance.drag_accel_mps2 + drag_model_accel(velocity_mps, attitude) - dropout_model0_mps2_;
  if (!s.allFinite()) return estimate.disturbance.drag_accel_mps2;
  const double b = drag_accel_bound_mps2_;
  return s.cwiseMax(Vec3::Constant(-b)).cwiseMin(Vec3::Constant(b));
}

Status ControlStack::step(const EstimatorMeasurement& meas, const Vec3& position_m,
                          const ReferenceSample& reference) noexcept {
  Status s = estimator_dropout ? Status::ok() : estimator.update(meas, &estimate);
  ControllerInput ci;
  ci.position_m = position_m;
  ci.velocity_mps = meas.velocity_mps;
  ci.attitude = meas.attitude;
  ci.body_rate_radps = meas.body_rate_radps;
  ci.rotor_speed_sum_radps = meas.rotor_speed_sum_radps;
  ci.drag_accel_mps2 = estimator_dropout ? held_drag_accel(meas.velocity_mps, meas.attitude)
                                         : estimate.disturbance.drag_accel_mps2;
  ci.drag_angular_accel_radps2 = estimate.drag_angular_accel_radps2;
  ci.reference = reference;
  ci.saturated = allocation.saturated;
  ci.applied_known = true;
  ci.applied_thrust_n = meas.thrust_n;
  ci.applied_torque_nm = meas.torque_nm;
  const Status sc = controller.step(ci, &command);
  if (s.is_ok()) s = sc;
  const Status sa = allocator.allocate(command.thrust_n, command.torque_nm, &allocation);
  if (s.is_ok()) s = sa;
  return s;
}

Status ClosedLoop::configure(const ClosedLoopConfig& config, WindField* wind) noexcept {
  configured_ = false;
  if (!(config.log_every >= 1)) return Status::invalid("log_every", config.log_every, "must be >= 1");
  if (!(config.velocity_noise_std_mps >= 0.0) || !(config.gyro_noise_std_radps >= 0.0))
    return Status::make(StatusCode::kInvalidInput, "noise std: must be >= 0");
  if (config.use_truth_vehicle && config.truth_vehicle.rotor_count != config.vehicle.rotor_count)
    return Status::make(StatusCode::kInvalidInput,
                        "truth_vehicle: must have the same rotor count as vehicle");
  URBANFLIGHT_RETURN_IF_ERROR(
      sim_.configure(config.use_truth_vehicle ? config.truth_vehicle : config.vehicle, config.dt_s, wind));
  URBANFLIGHT_RETURN_IF_ERROR(stack_.configure(config));
  config_ = config;
  b_ = allocation_matrix(config.vehicle);
  configured_ = true;
  return reset(Vec3::Zero(), Vec3::Zero(), 0.0);
}

Status ClosedLoop::reset(const Vec3& position_m, const Vec3& velocity_mps, double yaw_rad) noexcept {
  if (!configured_) return Status::make(StatusCode::kInvalidInput, "closed loop: not configured");
  if (!std::isfinite(yaw_rad)) return Status::invalid("yaw_rad", yaw_rad, "must be finite");
  URBANFLIGHT_RETURN_IF_ERROR(sim_.reset(position_m, velocity_mps, Vec3(0.0, 0.0, yaw_rad)));
  URBANFLIGHT_RETURN_IF_ERROR(stack_.configure(config_));
  stack_.estimator.reset(velocity_mps, Vec3::Zero());
  stack_.estimator_dropout = false;
  velocity_bias_.setZero();
  gyro_bias_.setZero();
  rng_.reseed(config_.seed);
  step_count_ = 0;
  sum_e2_ = max_e_ = max_tilt_ = sum_eE2_ = 0.0;
  n_metric_ = n_sat_ = 0;
  return Status::ok();
}

void ClosedLoop::set_reference(const ReferenceTrajectory* reference, double reference_t0_s) noexcept {
  reference_ = reference;
  reference_t0_ = reference_t0_s;
}

Status ClosedLoop::set_rotor_failed(int rotor, bool failed) noexcept {
  if (!configured_) return Status::make(StatusCode::kInvalidInput, "closed loop: not configured");
  return stack_.allocator.set_rotor_failed(rotor, failed);
}

Status ClosedLoop::set_sensor_fault(double velocity_noise_std_mps, double gyro_noise_std_radps,
                                    const Vec3& velocity_bias_mps, const Vec3& gyro_bias_radps) noexcept {
  if (!configured_) return Status::make(StatusCode::kInvalidInput, "closed loop: not configured");
  if (!(velocity_noise_std_mps >= 0.0) || !(gyro_noise_std_radps >= 0.0) ||
      !std::isfinite(velocity_noise_std_mps) || !std::isfinite(gyro_noise_std_radps))
    return Status::make(StatusCode::kInvalidInput, "sensor fault: noise std must be finite and >= 0");
  if (!all_finite(velocity_bias_mps) || !all_finite(gyro_bias_radps))
    return Status::make(StatusCode::kInvalidInput, "sensor fault: bias must be finite");
  config_.velocity_noise_std_mps = velocity_noise_std_mps;
  config_.gyro_noise_std_radps = gyro_noise_std_radps;
  velocity_bias_ = velocity_bias_mps;
  gyro_bias_ = gyro_bias_radps;
  return Status::ok();
}

void ClosedLoop::set_estimator_dropout(bool dropout) noexcept {
  if (stack_.estimator_dropout && !dropout) {
    // Recovery: restart the predictors at the measured state, keep the held drag estimate.
    const MultirotorState& x = sim_.state();
    stack_.estimator.resync(x.velocity_mps + velocity_bias_, x.body_rate_radps + gyro_bias_);
  }
  if (dropout && !stack_.estimator_dropout) {
    const MultirotorState& x = sim_.state();
    stack_.begin_dropout(x.velocity_mps + velocity_bias_, x.attitude);
  }
  stack_.estimator_dropout = dropout;
}

const MultirotorState& ClosedLoop::state() const noexcept { return sim_.state(); }
const MultirotorOutputs& ClosedLoop::outputs() const noexcept { return sim_.outputs(); }
const EstimatorOutput& ClosedLoop::estimate() const noexcept { return stack_.estimate; }
const ControllerOutput& ClosedLoop::command() const noexcept { return stack_.command; }
const AllocationResult& ClosedLoop::allocation() const noexcept { return stack_.allocation; }
bool ClosedLoop::rotor_failed(int rotor) const noexcept {
  if (!configured_ || rotor < 0 || rotor >= config_.vehicle.rotor_count) return false;
  return stack_.allocator.rotor_failed(rotor);
}
double ClosedLoop::time_s() const noexcept { return sim_.state().time_s; }

ClosedLoopMetrics ClosedLoop::metrics() const noexcept {
  ClosedLoopMetrics m;
  const int n = std::max(n_metric_, 1);
  m.rms_position_error_m = std::sqrt(sum_e2_ / n);
  m.max_position_error_m = max_e_;
  m.max_tilt_rad = max_tilt_;
  m.rms_euler_error_rad = std::sqrt(sum_eE2_ / (2.0 * n));
  m.saturated_fraction = double(n_sat_) / n;
  m.final_time_s = sim_.state().time_s;
  return m;
}

Status ClosedLoop::control_step(ReferenceSample* ref) noexcept {
  const MultirotorState& x = sim_.state();
  const VehicleParams& veh = config_.vehicle;
  if (reference_ != nullptr) {
    reference_->sample(x.time_s - reference_t0_, ref);
  } else {
    *ref = ReferenceSample{};
    ref->position_m = x.position_m;  // no reference: hold where we are
  }
  // Measurements: state (+ noise) and the wrench the rotors produce now.
  EstimatorMeasurement meas;
  meas.velocity_mps = x.velocity_mps;
  meas.attitude = x.attitude;
  meas.body_rate_radps = x.body_rate_radps;
  if (config_.velocity_noise_std_mps > 0.0 || config_.gyro_noise_std_radps > 0.0) {
    for (int i = 0; i < 3; ++i) {
      meas.velocity_mps(i) += config_.velocity_noise_std_mps * rng_.normal();
      meas.body_rate_radps(i) += config_.gyro_noise_std_radps * rng_.normal();
    }
  }
  meas.velocity_mps += velocity_bias_;
  meas.body_rate_radps += gyro_bias_;
  const Vec4 wrench = b_ * x.rotor_thrust_n;
  meas.thrust_n = wrench(0);
  meas.torque_nm = wrench.tail<3>();
  double omega_m = 0.0;
  for (int i = 0; i < veh.rotor_count; ++i)
    omega_m +=
        veh.rotors[i].spin * std::sqrt(std::max(x.rotor_thrust_n(i), 0.0) / veh.thrust_coeff_n_per_radps2);
  meas.rotor_speed_sum_radps = omega_m;
  if (config_.identify_drag_in_still_air) {
    meas.air_velocity_known = true;
    meas.air_velocity_body_mps = x.world_R_body().transpose() * x.velocity_mps;
    meas.air_rate_known = true;
    meas.air_rate_body_radps = x.body_rate_radps;
  }
  const Status s = stack_.step(meas, x.position_m, *ref);

  // Metrics on the state at t (before the step).
  const double en = (x.position_m - ref->position_m).norm();
  sum_e2_ += en * en;
  max_e_ = std::max(max_e_, en);
  max_tilt_ = std::max(max_tilt_, tilt_angle(x.world_R_body()));
  const Vec3 eE = stack_.command.euler_rad - stack_.command.euler_com_rad;
  sum_eE2_ += eE.x() * eE.x() + eE.y() * eE.y();
  ++n_metric_;
  if (stack_.allocation.saturated) ++n_sat_;
  return s;
}

void ClosedLoop::log_sample(double t, const ReferenceSample& ref, ClosedLoopLog* log) noexcept {
  if (log == nullptr || step_count_ % config_.log_every != 0) return;
  const int k = log->samples;
  if (k >= static_cast<int>(log->time_s.size())) return;  // capacity reached
  const MultirotorState& x = sim_.state();
  const MultirotorOutputs& o = sim_.outputs();
  const VehicleParams& veh = config_.vehicle;
  log->time_s[static_cast<std::size_t>(k)] = t;
  put3(log->position_m, k, x.position_m);
  put3(log->reference_position_m, k, ref.position_m);
  put3(log->velocity_mps, k, x.velocity_mps);
  put3(log->euler_rad, k, stack_.command.euler_rad);
  put3(log->euler_com_rad, k, stack_.command.euler_com_rad);
  log->thrust_n[static_cast<std::size_t>(k)] = stack_.command.thrust_n;
  for (int i = 0; i < veh.rotor_count; ++i)
    log->rotor_thrust_n[static_cast<std::size_t>(k * veh.rotor_count + i)] = x.rotor_thrust_n(i);
  // Truth is that of the previous step (outputs() at its start): close enough at 1 kHz.
  put3(log->drag_force_true_n, k, o.drag_force_n);
  put3(log->drag_force_hat_n, k, stack_.estimate.drag_force_n);
  put3(log->drag_torque_true_nm, k, o.drag_torque_nm);
  put3(log->drag_torque_hat_nm, k, stack_.estimate.drag_torque_nm);
  put3(log->wind_true_mps, k, o.wind.velocity_mps);
  put3(log->wind_hat_mps, k, stack_.estimate.disturbance.wind_mps);
  put3(log->air_angular_velocity_true_radps, k, o.wind.angular_velocity_radps);
  put3(log->air_angular_velocity_hat_radps, k, stack_.estimate.disturbance.air_angular_velocity_radps);
  const AugmentationOutput& ao = stack_.command.augmentation;
  put3(log->altitude_gains, k, ao.altitude_gains);
  put3(log->attitude_kp, k, ao.attitude_kp);
  put3(log->attitude_ki, k, ao.attitude_ki);
  put3(log->attitude_kd, k, ao.attitude_kd);
  put3(log->altitude_gains_std, k, ao.altitude_gains_std);
  put3(log->attitude_kp_std, k, ao.attitude_kp_std);
  put3(log->attitude_ki_std, k, ao.attitude_ki_std);
  put3(log->attitude_kd_std, k, ao.attitude_kd_std);
  unsigned char* id = log->gains_identified.data() + 4 * static_cast<std::size_t>(k);
  id[0] = ao.altitude_gains_identified ? 1 : 0;
  for (int i = 0; i < 3; ++i) id[1 + i] = ao.attitude_gains_identified[static_cast<std::size_t>(i)] ? 1 : 0;
  log->saturated[static_cast<std::size_t>(k)] = stack_.allocation.saturated ? 1 : 0;
  for (int i = 0; i < 3; ++i)
    log->wind_observable[3 * static_cast<std::size_t>(k) + static_cast<std::size_t>(i)] =
        stack_.estimate.wind_observable[static_cast<std::size_t>(i)] ? 1 : 0;
  for (int i = 0; i < 3; ++i)
    log->air_rate_observable[3 * static_cast<std::size_t>(k) + static_cast<std::size_t>(i)] =
        stack_.estimate.air_rate_observable[static_cast<std::size_t>(i)] ? 1 : 0;
  log->samples = k + 1;
}

Status ClosedLoop::run_until(double t_end_s, ClosedLoopLog* log) noexcept {
  if (!configured_) return Status::make(StatusCode::kInvalidInput, "closed loop: not configured");
  if (!std::isfinite(t_end_s)) return Status::invalid("t_end_s", t_end_s, "must be finite");
  const double steps_f = std::floor((t_end_s - sim_.state().time_s) / config_.dt_s + 0.5);
  if (steps_f > 3.6e9) return Status::invalid("t_end_s", t_end_s, "more than 1e9 steps ahead");
  const long steps = static_cast<long>(std::max(steps_f, 0.0));
  Status status = Status::ok();
  const int rotors = config_.vehicle.rotor_count;
  for (long k = 0; k < steps; ++k) {
    ReferenceSample ref;
    const double t = sim_.state().time_s;
    const Status s = control_step(&ref);
    if (!s.is_ok() && status.is_ok()) status = s;
    log_sample(t, ref, log);
    ++step_count_;
    const Status ss = sim_.step(stack_.allocation.rotor_thrust_n.data(), rotors);
    if (!ss.is_ok()) return ss;
  }
  return status;
}

Status ClosedLoop::finish(ClosedLoopLog* log) noexcept {
  if (!configured_) return Status::make(StatusCode::kInvalidInput, "closed loop: not configured");
  ReferenceSample ref;
  const double t = sim_.state().time_s;
  const Status s = control_step(&ref);
  log_sample(t, ref, log);
  return s;
}

Status run_closed_loop(const ClosedLoopConfig& config, const ReferenceTrajectory& reference, WindField* wind,
                       ClosedLoopLog* log, ClosedLoopMetrics* metrics) noexcept {
  const double duration = reference.duration();
  if (!std::isfinite(duration) || duration < 0.0 || duration > 3600.0)
    return Status::invalid("reference.duration", duration, "must be in [0, 3600] s");
  ClosedLoop loop;
  URBANFLIGHT_RETURN_IF_ERROR(loop.configure(config, wind));
  ReferenceSample ref0;
  reference.sample(0.0, &ref0);
  URBANFLIGHT_RETURN_IF_ERROR(
      loop.reset(ref0.position_m + config.initial_position_offset_m, ref0.velocity_mps, ref0.yaw_rad));
  loop.set_reference(&reference, 0.0);
  if (log != nullptr) {
    const long steps = static_cast<long>(std::floor(duration / config.dt_s + 1e-9));
    log->reserve(static_cast<int>(steps / config.log_every + 1), config.vehicle.rotor_count);
  }
  Status status = loop.run_until(duration, log);
  const Status sf = loop.finish(log);
  if (status.is_ok()) status = sf;
  if (metrics != nullptr) *metrics = loop.metrics();
  return status;
}

}  // namespace urbanflight
