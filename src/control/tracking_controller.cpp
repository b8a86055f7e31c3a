#include "urbanflight/control/tracking_controller.hpp"

#include <algorithm>
#include <cmath>

#include "urbanflight/core/rotation.hpp"

namespace urbanflight {

Status PositionLoopParams::validate() const noexcept {
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("position.kp_per_s2", kp_per_s2));
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("position.kd_per_s", kd_per_s));
  if (!(std::isfinite(ki_per_s3) && ki_per_s3 >= 0.0))
    return Status::invalid("position.ki_per_s3", ki_per_s3, "must be finite and >= 0");
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("position.integral_limit_m_s", integral_limit_m_s));
  if (!(max_tilt_rad > 0.0 && max_tilt_rad < 1.4))
    return Status::invalid("position.max_tilt_rad", max_tilt_rad, "must be in (0, 1.4) rad");
  URBANFLIGHT_RETURN_IF_ERROR(
      require_positive("position.command_filter_natural_freq_radps", command_filter_natural_freq_radps));
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("position.command_filter_damping", command_filter_damping));
  return Status::ok();
}

TrackingControllerParams default_tracking_params(const VehicleParams& vehicle, ControlMode mode,
                                                 double baseline_gain_scale) noexcept {
  TrackingControllerParams p;
  p.mode = mode;
  p.baseline_nominal = nominal_baseline_gains(vehicle);
  p.baseline_true = p.baseline_nominal.scaled(baseline_gain_scale);
  p.position.max_tilt_rad = std::max(vehicle.max_tilt_rad - kTiltCommandMargin, 0.5 * vehicle.max_tilt_rad);
  return p;
}

Status TrackingController::configure(const VehicleParams& vehicle, const TrackingControllerParams& params,
                                     double dt_s) noexcept {
  configured_ = false;
  URBANFLIGHT_RETURN_IF_ERROR(vehicle.validate());
  URBANFLIGHT_RETURN_IF_ERROR(params.position.validate());
  if (!std::isfinite(dt_s) || dt_s <= 0.0 || dt_s > 0.02)
    return Status::invalid("dt_s", dt_s, "must be in (0, 0.02]");
  if (params.position.command_filter_natural_freq_radps * dt_s > 0.2)
    return Status::invalid("position.command_filter_natural_freq_radps",
                           params.position.command_filter_natural_freq_radps, "must be <= 0.2 / dt_s");
  URBANFLIGHT_RETURN_IF_ERROR(baseline_.configure(params.baseline_true, dt_s));
  URBANFLIGHT_RETURN_IF_ERROR(
      augmentation_.configure(vehicle, params.baseline_nominal, params.augmentation, dt_s));
  vehicle_ = vehicle;
  params_ = params;
  dt_s_ = dt_s;
  configured_ = true;
  reset();
  return Status::ok();
}

void TrackingController::reset() noexcept {
  baseline_.reset();
  augmentation_.reset();
  first_ = true;
  e_ip_.setZero();
  filt_e_.setZero();
  filt_rate_.setZero();
  out_ = ControllerOutput{};
}

Status TrackingController::step(const ControllerInput& in, ControllerOutput* out) noexcept {
  const ReferenceSample& ref = in.reference;
  const bool finite =
      all_finite(in.position_m) && all_finite(in.velocity_mps) && all_finite(in.attitude.coeffs()) &&
      in.attitude.squaredNorm() > 0.25 && all_finite(in.body_rate_radps) &&
      std::isfinite(in.rotor_speed_sum_radps) && all_finite(in.drag_accel_mps2) &&
      all_finite(in.drag_angular_accel_radps2) && all_finite(ref.position_m) &&
      all_finite(ref.velocity_mps) && all_finite(ref.acceleration_mps2) && std::isfinite(ref.yaw_rad) &&
      std::isfinite(ref.yaw_rate_radps) &&
      (!in.applied_known || (std::isfinite(in.applied_thrust_n) && all_finite(in.applied_torque_nm)));
  if (!configured_ || !finite) {
    out_.input_rejected = true;
    if (out != nullptr) *out = out_;
    return Status::make(StatusCode::kInvalidInput, configured_ ? "tracking controller: input must be finite"
                                                               : "tracking controller: not configured");
  }
  const bool adaptive = params_.mode == ControlMode::kAdaptive;
  const PositionLoopParams& pl = params_.position;
  const double dt = dt_s_;
  const Mat3 r = in.attitude.normalized().toRotationMatrix();
  const Vec3 euler = euler_from_rotation(r);

  // ---- position loop ---------------------------------------------------------
  const Vec3 e_p = in.position_m - ref.position_m;
  const Vec3 e_v = in.velocity_mps - ref.velocity_mps;
  for (int i = 0; i < 2; ++i)
    e_ip_(i) = integrate_clamped(e_ip_(i), e_p(i), dt, pl.integral_limit_m_s, in.saturated);
  Vec3 f_des =
      ref.acceleration_mps2 - pl.kp_per_s2 * e_p - pl.kd_per_s * e_v - pl.ki_per_s3 * e_ip_ - gravity_enu();
  if (adaptive) f_des -= in.drag_accel_mps2;
  // The vertical channel is the altitude loop's; keep f_des,z for the direction only.
  bool tilt_limited = false;
  const double fz_min = 0.2 * kGravity;
  if (f_des.z() < fz_min) {
    f_des.z() = fz_min;
    tilt_limited = true;
  }
  const double h = std::hypot(f_des.x(), f_des.y());
  const double h_max = f_des.z() * std::tan(pl.max_tilt_rad);
  if (h > h_max) {
    f_des.x() *= h_max / h;
    f_des.y() *= h_max / h;
    tilt_limited = true;
  }
  const Vec3 e3 = f_des.normalized();
  const Vec3 y_c(-std::sin(ref.yaw_rad), std::cos(ref.yaw_rad), 0.0);
  const Vec3 x_b = y_c.cross(e3).normalized();
  Mat3 r_des;
  r_des.col(0) = x_b;
  r_des.col(1) = e3.cross(x_b);
  r_des.col(2) = e3;
  Vec3 e_com_raw = euler_from_rotation(r_des);

  // ---- command filter: E_f'' = w^2 (E_c - E_f) - 2 zeta w E_f' ---------------
  if (first_) {
    filt_e_ = e_com_raw;
    filt_rate_.setZero();
  }
  // Yaw continuity: filter the unwrapped yaw.
  e_com_raw.z() = filt_e_.z() + wrap_angle(e_com_raw.z() - filt_e_.z());
  const double wf = pl.command_filter_natural_freq_radps, zf = pl.command_filter_damping;
  const Vec3 filt_acc = wf * wf * (e_com_raw - filt_e_) - 2.0 * zf * wf * filt_rate_;
  const Vec3 e_com(filt_e_.x(), filt_e_.y(), wrap_angle(filt_e_.z()));
  const Vec3 e_com_rate = filt_rate_;
  filt_e_ += dt * filt_rate_;
  filt_rate_ += dt * filt_acc;
  filt_e_.z() = wrap_angle(filt_e_.z());

  // ---- altitude and attitude errors ------------------------------------------
  const double e_z = e_p.z(), e_vz = e_v.z();
  Vec3 e_E = euler - e_com;
  e_E.z() = wrap_angle(e_E.z());
  const Vec3 e_E_rate = euler_rate_matrix(euler) * in.body_rate_radps - e_com_rate;
  const double cc = std::max(std::cos(euler.x()) * std::cos(euler.y()), params_.augmentation.min_cos_tilt);
  const double u_ff = (kGravity + ref.acceleration_mps2.z()) / cc;  // the autopilot's feedforward

  BaselineInput bi;
  bi.altitude_error_m = e_z;
  bi.vertical_speed_error_mps = e_vz;
  bi.euler_error_rad = e_E;
  bi.euler_rate_error_radps = e_E_rate;
  bi.saturated = in.saturated;
  BaselineOutput bo;
  (void)baseline_.step(bi, &bo);

  double thrust_accel = bo.thrust_accel_mps2 + u_ff;
  Vec3 torque = bo.torque_nm;
  AugmentationOutput ao = augmentation_.last();
  if (adaptive) {
    AugmentationInput ai;
    ai.altitude_error_m = e_z;
    ai.vertical_speed_error_mps = e_vz;
    ai.vertical_accel_com_mps2 = ref.acceleration_mps2.z();
    ai.baseline_feedforward_mps2 = u_ff;
    ai.drag_accel_z_mps2 = in.drag_accel_mps2.z();
    ai.euler_rad = euler;
    ai.euler_error_rad = e_E;
    ai.euler_com_rate_radps = e_com_rate;
    ai.euler_com_accel_radps2 = filt_acc;
    ai.body_rate_radps = in.body_rate_radps;
    ai.drag_angular_accel_radps2 = in.drag_angular_accel_radps2;
    ai.rotor_speed_sum_radps = in.rotor_speed_sum_radps;
    ai.saturated = in.saturated;
    ai.applied_known = in.applied_known;
    ai.applied_thrust_accel_mps2 = in.applied_thrust_n / vehicle_.mass_kg;
    ai.applied_torque_nm = in.applied_torque_nm;
    (void)augmentation_.step(ai, &ao);
    thrust_accel += ao.thrust_accel_mps2;
    torque += ao.torque_nm;
  }
  first_ = false;

  out_.thrust_n = std::clamp(vehicle_.mass_kg * thrust_accel, 0.0, vehicle_.total_thrust_max_n());
  out_.torque_nm = torque;
  out_.euler_rad = euler;
  out_.euler_com_rad = e_com;
  out_.euler_com_raw_rad = Vec3(e_com_raw.x(), e_com_raw.y(), wrap_angle(e_com_raw.z()));
  out_.desired_accel_mps2 = f_des;
  out_.tilt_limited = tilt_limited;
  out_.input_rejected = false;
  out_.baseline = bo;
  out_.augmentation = ao;
  if (out != nullptr) *out = out_;
  return Status::ok();
}

}  // namespace urbanflight
