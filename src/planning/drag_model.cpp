#include "urbanflight/planning/drag_model.hpp"

#include <cmath>

#include "trajectory_internal.hpp"

namespace urbanflight {

DisturbanceEstimate with_drag_model(const DisturbanceEstimate& d, const Vec3& coeff_per_m,
                                    const Vec3& velocity_mps, const Vec3& acceleration_mps2,
                                    double yaw_rad) noexcept {
  DisturbanceEstimate held = d;  // the estimate's attitude: its own drag, no model
  held.drag_coeff_per_m.setZero();
  held.drag_model_ref_mps2.setZero();
  Kinematics k;
  k.p = Vec3::Zero();
  k.v = velocity_mps;
  k.a = acceleration_mps2;
  k.j = Vec3::Zero();
  k.ev = Vec3(std::cos(yaw_rad), std::sin(yaw_rad), 0.0);
  k.ev_dot = Vec3::Zero();
  FlatState fs;
  flatness_core(k, held, d.time_s, &fs);
  DisturbanceEstimate out = d;
  out.drag_coeff_per_m = coeff_per_m;
  out.drag_model_ref_mps2 = out.drag_model_accel(velocity_mps, fs.world_R_body, d.time_s);
  return out;
}

}  // namespace urbanflight
