// The drag/wind estimate that the planner and the power model consume, with its
// first derivatives, extrapolated linearly in forward time (paper Remark IV.1):
//   x_hat(tau) = x_hat(t0) + (tau - t0) x_hat_dot(t0).
// The estimator (Section VII) produces it; zero means still air and no drag.
#pragma once

#include "urbanflight/core/status.hpp"
#include "urbanflight/core/types.hpp"

namespace urbanflight {

struct DisturbanceEstimate {
  double time_s = 0.0;                                   // t0, when the estimate was made
  Vec3 drag_accel_mps2 = Vec3::Zero();                   // s_v_hat = f_D_hat / m, ENU
  Vec3 drag_accel_rate_mps3 = Vec3::Zero();              // d/dt s_v_hat
  Vec3 wind_mps = Vec3::Zero();                          // w_hat, ENU
  Vec3 wind_rate_mps2 = Vec3::Zero();                    // d/dt w_hat
  Vec3 air_angular_velocity_radps = Vec3::Zero();        // omega_c_hat, ENU
  Vec3 air_angular_velocity_rate_radps2 = Vec3::Zero();  // d/dt omega_c_hat

  // Values at forward time tau (Remark IV.1).
  Vec3 drag_accel_at(double tau_s) const noexcept {
    return drag_accel_mps2 + (tau_s - time_s) * drag_accel_rate_mps3;
  }
  Vec3 wind_at(double tau_s) const noexcept { return wind_mps + (tau_s - time_s) * wind_rate_mps2; }
  Vec3 air_angular_velocity_at(double tau_s) const noexcept {
    return air_angular_velocity_radps + (tau_s - time_s) * air_angular_velocity_rate_radps2;
  }

  Status validate() const noexcept {
    if (!std::isfinite(time_s)) return Status::invalid("disturbance.time_s", time_s, "must be finite");
    if (!all_finite(drag_accel_mps2) || !all_finite(drag_accel_rate_mps3))
      return Status::make(StatusCode::kInvalidInput, "disturbance.drag_accel: must be finite");
    if (!all_finite(wind_mps) || !all_finite(wind_rate_mps2))
      return Status::make(StatusCode::kInvalidInput, "disturbance.wind: must be finite");
    if (!all_finite(air_angular_velocity_radps) || !all_finite(air_angular_velocity_rate_radps2))
      return Status::make(StatusCode::kInvalidInput, "disturbance.air_angular_velocity: must be finite");
    return Status::ok();
  }
};

}  // namespace urbanflight
