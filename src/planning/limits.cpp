#include "urbanflight/planning/limits.hpp"

#include <cmath>

namespace urbanflight::planning {

PlannerLimits PlannerLimits::from_vehicle(const VehicleParams& p) noexcept {
  PlannerLimits l;
  l.min_thrust_mps2 = p.rotor_count * p.rotor_thrust_min_n / p.mass_kg;
  l.max_thrust_mps2 = p.rotor_count * p.rotor_thrust_max_n / p.mass_kg;
  l.max_tilt_rad = p.max_tilt_rad;
  l.max_body_rate_radps = p.max_body_rate_radps;
  l.max_roll_accel_radps2 = p.max_angular_accel_radps2;
  l.max_yaw_rate_radps = p.max_yaw_rate_radps;
  l.max_yaw_accel_radps2 = p.max_yaw_accel_radps2;
  return l;
}

static bool positive_or_inf(double x) noexcept { return x > 0.0 && !std::isnan(x); }

Status PlannerLimits::validate() const noexcept {
  URBANFLIGHT_RETURN_IF_ERROR(require_nonnegative("limits.min_thrust_mps2", min_thrust_mps2));
  if (!std::isfinite(max_thrust_mps2) || max_thrust_mps2 <= kGravity)
    return Status::invalid("limits.max_thrust_mps2", max_thrust_mps2,
                           "must be finite and above g = 9.80665 (the vehicle must hover)");
  if (min_thrust_mps2 >= kGravity)
    return Status::invalid("limits.min_thrust_mps2", min_thrust_mps2,
                           "must be below g = 9.80665 (the vehicle must hover)");
  if (!(max_tilt_rad > 0.0 && max_tilt_rad < 0.5 * kPi))
    return Status::invalid("limits.max_tilt_rad", max_tilt_rad, "must be in (0, pi/2), i.e. (0, 90) deg");
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("limits.max_body_rate_radps", max_body_rate_radps));
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("limits.max_roll_accel_radps2", max_roll_accel_radps2));
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("limits.max_yaw_rate_radps", max_yaw_rate_radps));
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("limits.max_yaw_accel_radps2", max_yaw_accel_radps2));
  if (!positive_or_inf(max_speed_mps))
    return Status::invalid("limits.max_speed_mps", max_speed_mps, "must be > 0 (infinity: no cap)");
  if (!positive_or_inf(max_accel_mps2))
    return Status::invalid("limits.max_accel_mps2", max_accel_mps2, "must be > 0 (infinity: no cap)");
  if (!positive_or_inf(max_jerk_mps3))
    return Status::invalid("limits.max_jerk_mps3", max_jerk_mps3, "must be > 0 (infinity: no cap)");
  return Status::ok();
}

Status StartState::validate() const noexcept {
  if (!position_m.allFinite())
    return Status::make(StatusCode::kInvalidInput, "start.position_m: must be finite");
  if (!velocity_mps.allFinite())
    return Status::make(StatusCode::kInvalidInput, "start.velocity_mps: must be finite");
  if (!acceleration_mps2.allFinite())
    return Status::make(StatusCode::kInvalidInput, "start.acceleration_mps2: must be finite");
  if (!std::isfinite(yaw_rad)) return Status::invalid("start.yaw_rad", yaw_rad, "must be finite");
  return Status::ok();
}

}  // namespace urbanflight::planning
