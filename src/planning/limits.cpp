#include "urbanflight/planning/limits.hpp"

#include <cmath>

namespace urbanflight {

PlannerLimits PlannerLimits::from_vehicle(const VehicleParams& p, const TrackingMargins& m) noexcept {
  PlannerLimits l;
  l.min_thrust_mps2 = p.rotor_count * p.rotor_thrust_min_n / p.mass_kg;
  l.max_thrust_mps2 = m.thrust_fraction * (p.rotor_count * p.rotor_thrust_max_n / p.mass_kg);
  l.max_tilt_rad = p.max_tilt_rad - m.tilt_reserve_rad;
  l.max_body_rate_radps = m.rate_fraction * p.max_body_rate_radps;
  l.max_roll_accel_radps2 = m.rate_fraction * p.max_angular_accel_radps2;
  l.max_yaw_rate_radps = m.rate_fraction * p.max_yaw_rate_radps;
  l.max_yaw_accel_radps2 = m.rate_fraction * p.max_yaw_accel_radps2;
  l.max_speed_mps = m.max_speed_mps;
  return l;
}

// isnan first in every comparison: an ordered comparison with NaN raises FE_INVALID.
static bool in_fraction_range(double x) noexcept { return !std::isnan(x) && x > 0.0 && x <= 1.0; }

Status TrackingMargins::validate() const noexcept {
  if (std::isnan(tilt_reserve_rad) || !(tilt_reserve_rad >= 0.0 && tilt_reserve_rad < 0.5 * kPi))
    return Status::invalid("margins.tilt_reserve_rad", tilt_reserve_rad, "must be in [0, pi/2)");
  if (!in_fraction_range(thrust_fraction))
    return Status::invalid("margins.thrust_fraction", thrust_fraction, "must be in (0, 1]");
  if (!in_fraction_range(rate_fraction))
    return Status::invalid("margins.rate_fraction", rate_fraction, "must be in (0, 1]");
  if (std::isnan(max_speed_mps) || !(max_speed_mps >= 1e-3))
    return Status::invalid("margins.max_speed_mps", max_speed_mps, "must be >= 0.001 (infinity: no cap)");
  return Status::ok();
}

// Rate, acceleration, jerk and speed limits below this (in their SI units) are no
// vehicle: a subnormal yaw acceleration limit planned a 1e162 s yaw-in-place whose times
// had lost all precision (fuzz reproducer tests/fuzz/corpus/planner/repro-subnormal-yaw-accel).
constexpr double kMinLimit = 1e-3;

// isnan first: an ordered comparison with NaN raises FE_INVALID (FP-trap tests).
static bool at_least_or_inf(double x, double lo) noexcept { return !std::isnan(x) && x >= lo; }
static Status require_limit(const char* field, double x) noexcept {
  if (std::isfinite(x) && x >= kMinLimit) return Status::ok();
  return Status::invalid(field, x, "must be finite and >= 0.001");
}

Status PlannerLimits::validate() const noexcept {
  URBANFLIGHT_RETURN_IF_ERROR(require_nonnegative("limits.min_thrust_mps2", min_thrust_mps2));
  if (!std::isfinite(max_thrust_mps2) || max_thrust_mps2 <= kGravity)
    return Status::invalid("limits.max_thrust_mps2", max_thrust_mps2,
                           "must be finite and above g = 9.80665 (the vehicle must hover)");
  if (min_thrust_mps2 >= kGravity)
    return Status::invalid("limits.min_thrust_mps2", min_thrust_mps2,
                           "must be below g = 9.80665 (the vehicle must hover)");
  if (!std::isfinite(max_tilt_rad) || max_tilt_rad < kMinLimit || max_tilt_rad >= 0.5 * kPi)
    return Status::invalid("limits.max_tilt_rad", max_tilt_rad,
                           "must be in [0.001, pi/2), i.e. up to 90 deg");
  URBANFLIGHT_RETURN_IF_ERROR(require_limit("limits.max_body_rate_radps", max_body_rate_radps));
  URBANFLIGHT_RETURN_IF_ERROR(require_limit("limits.max_roll_accel_radps2", max_roll_accel_radps2));
  // Above 1e3 rad/s^2 (the S1000 has ~6, racing quadrotors a few hundred) the bank-in is
  // so short that the body rate peaked above its limit between the planner's check points
  // (fuzz reproducer tests/fuzz/corpus/planner/repro-huge-roll-accel: 4.4e11 rad/s^2).
  if (max_roll_accel_radps2 > 1e3)
    return Status::invalid("limits.max_roll_accel_radps2", max_roll_accel_radps2, "must be <= 1000 rad/s^2");
  URBANFLIGHT_RETURN_IF_ERROR(require_limit("limits.max_yaw_rate_radps", max_yaw_rate_radps));
  URBANFLIGHT_RETURN_IF_ERROR(require_limit("limits.max_yaw_accel_radps2", max_yaw_accel_radps2));
  if (!at_least_or_inf(max_speed_mps, kMinLimit))
    return Status::invalid("limits.max_speed_mps", max_speed_mps, "must be >= 0.001 (infinity: no cap)");
  if (!at_least_or_inf(max_accel_mps2, kMinLimit))
    return Status::invalid("limits.max_accel_mps2", max_accel_mps2, "must be >= 0.001 (infinity: no cap)");
  if (!at_least_or_inf(max_jerk_mps3, kMinLimit))
    return Status::invalid("limits.max_jerk_mps3", max_jerk_mps3, "must be >= 0.001 (infinity: no cap)");
  return Status::ok();
}

Status StartState::validate() const noexcept {
  if (!all_finite(position_m))
    return Status::make(StatusCode::kInvalidInput, "start.position_m: must be finite");
  if (!all_finite(velocity_mps))
    return Status::make(StatusCode::kInvalidInput, "start.velocity_mps: must be finite");
  if (!all_finite(acceleration_mps2))
    return Status::make(StatusCode::kInvalidInput, "start.acceleration_mps2: must be finite");
  if (!std::isfinite(yaw_rad)) return Status::invalid("start.yaw_rad", yaw_rad, "must be finite");
  return Status::ok();
}

}  // namespace urbanflight
