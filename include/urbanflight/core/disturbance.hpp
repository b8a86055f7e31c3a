// The drag/wind estimate that the planner and the power model consume, with its
// first derivatives, extrapolated linearly in forward time (paper Remark IV.1):
//   x_hat(tau) = x_hat(t0) + (tau - t0) x_hat_dot(t0).
// The estimator (Section VII) produces it; zero means still air and no drag. An optional
// quadratic drag model (drag_coeff_per_m) lets the planner evaluate the drag at its own
// planned air velocity instead of holding it (docs/planner.md).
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
  // Quadratic drag model (paper Section III.B) that the planner evaluates at its OWN planned
  // air velocity (docs/planner.md, "Drag at the planned air velocity"):
  //   s(tau, v, R) = drag_accel_at(tau) + m(v, R, tau) - drag_model_ref_mps2,
  //   m(v, R, tau) = R (-c o v_a^B |v_a^B|),  v_a^B = R^T (v - wind_at(tau)),
  // with c = drag_coeff_per_m (c_D / m per FLU body axis, 1/m), o and |.| per component.
  // drag_model_ref_mps2 is m at the state where drag_accel_mps2 was estimated, so that s there
  // is the estimate; the estimate's part beyond the model (a mass error, an unmodelled force)
  // is kept as the constant term drag_accel_at(tau) - drag_model_ref_mps2
  // (planning::with_drag_model sets it from the estimate's state). Zero coefficients (the
  // default): no model, the drag is drag_accel_at(tau) at every velocity (held, Remark IV.1).
  Vec3 drag_coeff_per_m = Vec3::Zero();
  Vec3 drag_model_ref_mps2 = Vec3::Zero();

  bool has_drag_model() const noexcept { return drag_coeff_per_m.squaredNorm() > 0.0; }
  // m(v, R, tau) above (ENU), for the attitude world_R_body.
  Vec3 drag_model_accel(const Vec3& velocity_mps, const Mat3& world_R_body, double tau_s) const noexcept {
    const Vec3 va = world_R_body.transpose() * (velocity_mps - wind_at(tau_s));
    return world_R_body * Vec3(-(drag_coeff_per_m.array() * va.array() * va.array().abs()).matrix());
  }
  // s(tau, v, R) above: the drag at velocity v and attitude R (drag_accel_at(tau) without a model).
  Vec3 drag_accel_at(double tau_s, const Vec3& velocity_mps, const Mat3& world_R_body) const noexcept {
    if (!has_drag_model()) return drag_accel_at(tau_s);
    return drag_accel_at(tau_s) + drag_model_accel(velocity_mps, world_R_body, tau_s) - drag_model_ref_mps2;
  }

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
    for (int i = 0; i < 3; ++i)
      if (std::isnan(drag_coeff_per_m[i]) || !(drag_coeff_per_m[i] >= 0.0 && drag_coeff_per_m[i] <= 1.0))
        return Status::make(StatusCode::kInvalidInput,
                            "disturbance.drag_coeff_per_m[%d] = %g: must be in [0, 1] 1/m (c_D / m)", i,
                            drag_coeff_per_m[i]);
    if (!all_finite(drag_model_ref_mps2))
      return Status::make(StatusCode::kInvalidInput, "disturbance.drag_model_ref_mps2: must be finite");
    return Status::ok();
  }
};

}  // namespace urbanflight
