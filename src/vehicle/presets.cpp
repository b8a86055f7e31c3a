#include "urbanflight/vehicle/presets.hpp"

#include <cmath>

namespace urbanflight {

void set_circular_layout(VehicleParams* p, int n, double arm_m, double first_angle_rad, int first_spin,
                         double radius_m) noexcept {
  p->rotor_count = n;
  for (int i = 0; i < n; ++i) {
    const double a = first_angle_rad + 2.0 * kPi * i / n;
    p->rotors[i].position_m = Vec3(arm_m * std::cos(a), arm_m * std::sin(a), 0.0);
    p->rotors[i].spin = (i % 2 == 0) ? first_spin : -first_spin;
    p->rotors[i].radius_m = radius_m;
  }
}

VehicleParams s1000(double takeoff_mass_kg) noexcept {
  VehicleParams p;
  p.mass_kg = takeoff_mass_kg;  // DJI: 6.0 - 11.0 kg takeoff; 9.5 kg is the hover-power point
  p.inertia_kgm2 = Vec3(0.30, 0.30, 0.55).asDiagonal();  // estimate (lumped masses), see docs/vehicles.md
  // X layout: arm to hub 0.5225 m (1045 mm wheelbase), first rotor at 22.5 deg, 15 in props.
  set_circular_layout(&p, 8, 0.5225, deg_to_rad(22.5), 1, 0.5 * 0.381);
  p.thrust_coeff_n_per_radps2 = 5.41e-5;          // NASA prog_models DJIS1000
  p.torque_coeff_nm_per_radps2 = 5.41e-5 * 0.02;  // estimate: k_q / k_t = 0.02 m for a 15x5.2 prop
  p.motor_time_constant_s = 0.05;                 // estimate for a 4114 motor with a 15 in prop
  p.rotor_thrust_min_n = 0.0;
  p.rotor_thrust_max_n = 25.0;                              // estimate: ~2.5 kgf per arm on 6S
  p.rotor_inertia_kgm2 = 1.8e-4;                            // estimate (REFERENCE_DATA)
  p.drag_coeff_n_per_mps2 = Vec3(0.25, 0.25, 0.45);         // estimate: 0.5 rho Cd A
  p.rot_drag_coeff_nm_per_radps2 = Vec3(0.03, 0.03, 0.05);  // estimate
  p.max_tilt_rad = deg_to_rad(45.0);
  p.max_body_rate_radps = 3.0;
  p.max_angular_accel_radps2 = 8.0;
  p.max_yaw_rate_radps = 1.0;
  p.max_yaw_accel_radps2 = 2.0;
  return p;
}

VehicleParams hexacopter() noexcept {
  VehicleParams p;
  p.mass_kg = 2.0;
  p.inertia_kgm2 = Vec3(0.022, 0.022, 0.040).asDiagonal();
  set_circular_layout(&p, 6, 0.275, deg_to_rad(30.0), 1, 0.127);  // 10 in props
  p.thrust_coeff_n_per_radps2 = 1.2e-5;
  p.torque_coeff_nm_per_radps2 = 1.2e-5 * 0.016;
  p.motor_time_constant_s = 0.03;
  p.rotor_thrust_min_n = 0.0;
  p.rotor_thrust_max_n = 8.0;
  p.rotor_inertia_kgm2 = 3.0e-5;
  p.drag_coeff_n_per_mps2 = Vec3(0.05, 0.05, 0.10);
  p.rot_drag_coeff_nm_per_radps2 = Vec3(0.004, 0.004, 0.006);
  p.max_tilt_rad = deg_to_rad(45.0);
  p.max_body_rate_radps = 4.0;
  p.max_angular_accel_radps2 = 15.0;
  p.max_yaw_rate_radps = 2.0;
  p.max_yaw_accel_radps2 = 4.0;
  return p;
}

VehicleParams quadrotor() noexcept {
  VehicleParams p;
  p.mass_kg = 0.03;
  p.inertia_kgm2 = Vec3(1.43e-5, 1.43e-5, 2.89e-5).asDiagonal();
  // RotorPy: r1 = d [1 1 0]/sqrt2, r2 = d [1 -1 0]/sqrt2, r3 = -r1, r4 = -r2, d = 0.043 m,
  // rotor_directions [1 -1 1 -1] with yaw moment +dir k_m Omega^2, i.e. our spin = -dir.
  const double d = 0.043;
  const double c = d * 0.70710678118;
  p.rotor_count = 4;
  const double xy[4][2] = {{c, c}, {c, -c}, {-c, -c}, {-c, c}};
  const int spin[4] = {-1, 1, -1, 1};
  for (int i = 0; i < 4; ++i) {
    p.rotors[i].position_m = Vec3(xy[i][0], xy[i][1], 0.0);
    p.rotors[i].spin = spin[i];
    p.rotors[i].radius_m = 0.0225;  // 45 mm Crazyflie 2.x propeller (not in RotorPy)
  }
  p.thrust_coeff_n_per_radps2 = 2.3e-08;   // k_eta
  p.torque_coeff_nm_per_radps2 = 7.8e-10;  // k_m
  p.motor_time_constant_s = 0.072;         // tau_m (RotorPy lags rotor speed, we lag thrust)
  p.rotor_thrust_min_n = 0.0;
  p.rotor_thrust_max_n = 2.3e-08 * 2500.0 * 2500.0;  // rotor_speed_max 2500 rad/s
  p.rotor_inertia_kgm2 = 0.0;                        // RotorPy has no rotor gyroscopic term
  p.drag_coeff_n_per_mps2 = Vec3::Zero();            // RotorPy c_Dx = c_Dy = c_Dz = 0
  p.rot_drag_coeff_nm_per_radps2 = Vec3::Zero();
  p.max_tilt_rad = deg_to_rad(45.0);
  p.max_body_rate_radps = 10.0;
  p.max_angular_accel_radps2 = 60.0;
  p.max_yaw_rate_radps = 3.0;
  p.max_yaw_accel_radps2 = 10.0;
  return p;
}

}  // namespace urbanflight
