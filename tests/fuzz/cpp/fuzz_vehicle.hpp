// VehicleParams from fuzz bytes: a preset or a circular layout, then any subset
// of the fields overridden (edge cases included, see fuzz_input.hpp).
#pragma once

#include "fuzz_input.hpp"
#include "urbanflight/vehicle/presets.hpp"
#include "urbanflight/vehicle/vehicle_params.hpp"

namespace urbanflight::fuzz {

inline VehicleParams decode_vehicle(Input& in) {
  VehicleParams v;
  switch (in.byte() % 4) {
    case 0:
      v = s1000(4.0 + 7.0 * in.unit());
      break;
    case 1:
      v = hexacopter();
      break;
    case 2:
      v = quadrotor();
      break;
    default: {
      v = hexacopter();
      const int n = in.int_in(0, kMaxRotors + 1);
      // set_circular_layout writes rotors[0..n): keep n within the array.
      set_circular_layout(&v, n > kMaxRotors ? kMaxRotors : n, in.number(0.05, 1.0), in.number(-3.2, 3.2),
                          in.flag() ? 1 : -1, in.number(0.02, 0.5));
      if (n > kMaxRotors) v.rotor_count = n;  // out of range: validate() must say so
      break;
    }
  }
  const std::uint32_t mask = in.u32();
  if (mask & (1u << 0)) v.mass_kg = in.number(0.01, 20.0);
  if (mask & (1u << 1)) {
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) v.inertia_kgm2(r, c) = in.number(-0.5, 2.0);
  }
  if (mask & (1u << 2)) {
    const double d = in.number(1e-4, 2.0);
    v.inertia_kgm2 = Mat3::Identity() * d;
    v.inertia_kgm2(0, 1) = v.inertia_kgm2(1, 0) = in.number(-0.1, 0.1) * d;
  }
  if (mask & (1u << 3)) v.rotor_count = in.int_in(-1, kMaxRotors + 2);
  if (mask & (1u << 4)) {
    const int i = in.int_in(0, kMaxRotors - 1);
    v.rotors[i].position_m = in.vec(-1.0, 1.0);
    v.rotors[i].spin = in.int_in(-2, 2);
    v.rotors[i].radius_m = in.number(0.01, 0.5);
  }
  if (mask & (1u << 5))
    v.rotors[in.int_in(0, kMaxRotors - 1)].position_m =
        v.rotors[in.int_in(0, kMaxRotors - 1)].position_m;  // possibly coincident rotors
  if (mask & (1u << 6)) v.thrust_coeff_n_per_radps2 = in.number(1e-7, 1e-3);
  if (mask & (1u << 7)) v.torque_coeff_nm_per_radps2 = in.number(1e-9, 1e-4);
  if (mask & (1u << 8)) v.motor_time_constant_s = in.number(1e-3, 0.5);
  if (mask & (1u << 9)) v.rotor_thrust_min_n = in.number(0.0, 5.0);
  if (mask & (1u << 10)) v.rotor_thrust_max_n = in.number(0.1, 60.0);
  if (mask & (1u << 11)) v.rotor_inertia_kgm2 = in.number(0.0, 1e-3);
  if (mask & (1u << 12)) v.drag_coeff_n_per_mps2 = in.vec(0.0, 1.0);
  if (mask & (1u << 13)) v.rot_drag_coeff_nm_per_radps2 = in.vec(0.0, 0.1);
  if (mask & (1u << 14)) v.max_tilt_rad = in.number(0.01, 1.6);
  if (mask & (1u << 15)) v.max_body_rate_radps = in.number(0.1, 10.0);
  if (mask & (1u << 16)) v.max_angular_accel_radps2 = in.number(0.1, 50.0);
  if (mask & (1u << 17)) v.max_yaw_rate_radps = in.number(0.1, 5.0);
  if (mask & (1u << 18)) v.max_yaw_accel_radps2 = in.number(0.1, 10.0);
  return v;
}

}  // namespace urbanflight::fuzz
