#include "urbanflight/control/baseline_pid.hpp"

#include <cmath>

namespace urbanflight {

Status BaselineGains::validate() const noexcept {
  URBANFLIGHT_RETURN_IF_ERROR(require_nonnegative("altitude_kp_per_s2", altitude_kp_per_s2));
  URBANFLIGHT_RETURN_IF_ERROR(require_nonnegative("altitude_ki_per_s3", altitude_ki_per_s3));
  URBANFLIGHT_RETURN_IF_ERROR(require_nonnegative("altitude_kd_per_s", altitude_kd_per_s));
  URBANFLIGHT_RETURN_IF_ERROR(
      require_nonnegative("altitude_integral_limit_m_s", altitude_integral_limit_m_s));
  for (int i = 0; i < 3; ++i) {
    URBANFLIGHT_RETURN_IF_ERROR(require_nonnegative("attitude_kp_nm_per_rad", attitude_kp_nm_per_rad(i)));
    URBANFLIGHT_RETURN_IF_ERROR(require_nonnegative("attitude_ki_nm_per_rad_s", attitude_ki_nm_per_rad_s(i)));
    URBANFLIGHT_RETURN_IF_ERROR(require_nonnegative("attitude_kd_nm_s_per_rad", attitude_kd_nm_s_per_rad(i)));
    URBANFLIGHT_RETURN_IF_ERROR(
        require_nonnegative("attitude_integral_limit_rad_s", attitude_integral_limit_rad_s(i)));
  }
  return Status::ok();
}

BaselineGains BaselineGains::scaled(double scale) const noexcept {
  BaselineGains g = *this;
  g.altitude_kp_per_s2 *= scale;
  g.altitude_ki_per_s3 *= scale;
  g.altitude_kd_per_s *= scale;
  g.attitude_kp_nm_per_rad *= scale;
  g.attitude_ki_nm_per_rad_s *= scale;
  g.attitude_kd_nm_s_per_rad *= scale;
  return g;
}

BaselineGains nominal_baseline_gains(const VehicleParams& vehicle) noexcept {
  BaselineGains g;
  const Vec3 j = vehicle.inertia_kgm2.diagonal();
  const Vec3 wn(5.0, 5.0, 3.0);
  const double zeta = 0.8;
  g.attitude_kp_nm_per_rad = j.cwiseProduct(wn.cwiseProduct(wn));
  g.attitude_kd_nm_s_per_rad = 2.0 * zeta * j.cwiseProduct(wn);
  g.attitude_ki_nm_per_rad_s = 0.4 * g.attitude_kp_nm_per_rad;
  return g;
}

Status BaselineController::configure(const BaselineGains& gains, double dt_s) noexcept {
  URBANFLIGHT_RETURN_IF_ERROR(gains.validate());
  if (!std::isfinite(dt_s) || dt_s <= 0.0) return Status::invalid("dt_s", dt_s, "must be > 0");
  gains_ = gains;
  dt_s_ = dt_s;
  reset();
  return Status::ok();
}

void BaselineController::reset() noexcept {
  e_iz_ = 0.0;
  e_iE_.setZero();
  out_ = BaselineOutput{};
}

Status BaselineController::step(const BaselineInput& in, BaselineOutput* out) noexcept {
  if (!std::isfinite(in.altitude_error_m) || !std::isfinite(in.vertical_speed_error_mps) ||
      !all_finite(in.euler_error_rad) || !all_finite(in.euler_rate_error_radps)) {
    if (out != nullptr) *out = out_;
    return Status::make(StatusCode::kInvalidInput, "baseline: input must be finite");
  }
  const BaselineGains& g = gains_;
  e_iz_ = integrate_clamped(e_iz_, in.altitude_error_m, dt_s_, g.altitude_integral_limit_m_s, in.saturated);
  for (int i = 0; i < 3; ++i)
    e_iE_(i) = integrate_clamped(e_iE_(i), in.euler_error_rad(i), dt_s_, g.attitude_integral_limit_rad_s(i),
                                 in.saturated);
  // ERRATA 13: negative feedback on e = z - z_com.
  out_.thrust_accel_mps2 = -(g.altitude_kp_per_s2 * in.altitude_error_m + g.altitude_ki_per_s3 * e_iz_ +
                             g.altitude_kd_per_s * in.vertical_speed_error_mps);
  out_.torque_nm = -(g.attitude_kp_nm_per_rad.cwiseProduct(in.euler_error_rad) +
                     g.attitude_ki_nm_per_rad_s.cwiseProduct(e_iE_) +
                     g.attitude_kd_nm_s_per_rad.cwiseProduct(in.euler_rate_error_radps));
  out_.altitude_integral_m_s = e_iz_;
  out_.euler_integral_rad_s = e_iE_;
  if (out != nullptr) *out = out_;
  return Status::ok();
}

}  // namespace urbanflight
