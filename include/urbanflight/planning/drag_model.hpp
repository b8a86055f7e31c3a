// The drag model the planner evaluates at its own planned air velocity (paper Section III.B;
// DisturbanceEstimate::drag_coeff_per_m, docs/planner.md "Drag at the planned air velocity").
#pragma once

#include "urbanflight/core/disturbance.hpp"
#include "urbanflight/core/types.hpp"
#include "urbanflight/vehicle/vehicle_params.hpp"

namespace urbanflight {

// c_D / m per body axis [1/m]: the vehicle's drag coefficients over its mass (zero for a
// non-positive mass).
inline Vec3 drag_coeff_per_m(const VehicleParams& p) noexcept {
  return p.mass_kg > 0.0 ? Vec3(p.drag_coeff_n_per_mps2 / p.mass_kg) : Vec3(Vec3::Zero());
}

// d with the drag model c = coeff_per_m and its reference at the state where d was estimated:
// velocity v, acceleration a and yaw psi. The attitude there is the one d's own drag gives
// (eqs. 17-22: thrust a - g - d.drag_accel_at(d.time_s), heading (cos psi, sin psi, 0)), and
// drag_model_ref_mps2 = m(v, R, d.time_s), so that the planner's drag at that state is d's
// estimate; d's part beyond the model is kept as a constant term. Pure, noexcept, no
// allocation: safe to call from any thread.
DisturbanceEstimate with_drag_model(const DisturbanceEstimate& d, const Vec3& coeff_per_m,
                                    const Vec3& velocity_mps, const Vec3& acceleration_mps2,
                                    double yaw_rad) noexcept;

}  // namespace urbanflight
