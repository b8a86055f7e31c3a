// Quadratic body-axis drag as an acceleration (Section III.B): the one formula the
// estimator's model, the mission's plan check and the closed loop's dropout hold share.
#pragma once

#include "urbanflight/core/types.hpp"

namespace urbanflight {

// s = R (-(c / m) o v_a^B |v_a^B|), v_a^B = R^T (v - w): the drag acceleration [m/s^2, ENU] of a
// body moving at velocity_mps in the wind wind_mps with attitude world_q_body (normalised here),
// with per-body-axis coefficients over mass coeff_over_mass_per_m [1/m]. Stateless and
// allocation-free: safe to call from any thread.
inline Vec3 body_drag_accel(const Vec3& coeff_over_mass_per_m, const Vec3& wind_mps, const Vec3& velocity_mps,
                            const Quat& world_q_body) noexcept {
  const Mat3 r = world_q_body.normalized().toRotationMatrix();
  const Vec3 va = r.transpose() * (velocity_mps - wind_mps);
  return r * (-(coeff_over_mass_per_m.array() * va.array() * va.array().abs())).matrix();
}

}  // namespace urbanflight
