// Vehicle model parameters (paper Section III) with units in the names.
//
// Rotors are stored in fixed-capacity arrays plus a count (PX4 style), so a
// VehicleParams is a plain value that never allocates.
#pragma once

#include <array>

#include "urbanflight/core/status.hpp"
#include "urbanflight/core/types.hpp"

namespace urbanflight {

constexpr int kMaxRotors = 12;

using RotorVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxRotors, 1>;
// Rows: total thrust [N], roll, pitch, yaw torque [N m] (body FLU).
using AllocationMatrix = Eigen::Matrix<double, 4, Eigen::Dynamic, 0, 4, kMaxRotors>;

struct Rotor {
  Vec3 position_m = Vec3::Zero();  // hub position in the body frame (FLU), from the centre of mass
  int spin = 1;           // +1: spins about +z_body (counter-clockwise seen from above), -1: clockwise
  double radius_m = 0.1;  // disc radius
};

struct VehicleParams {
  double mass_kg = 1.0;
  Mat3 inertia_kgm2 = Mat3::Identity() * 0.01;  // body frame, about the centre of mass

  int rotor_count = 0;
  std::array<Rotor, kMaxRotors> rotors{};

  // Rotor aerodynamics: thrust f = k_t Omega^2, reaction torque k_q Omega^2.
  double thrust_coeff_n_per_radps2 = 1e-5;   // k_t [N/(rad/s)^2]
  double torque_coeff_nm_per_radps2 = 1e-7;  // k_q [N m/(rad/s)^2]
  double motor_time_constant_s = 0.02;       // first-order thrust response
  double rotor_thrust_min_n = 0.0;           // per rotor
  double rotor_thrust_max_n = 10.0;          // per rotor
  double rotor_inertia_kgm2 = 1e-5;          // J_m, about the spin axis

  // Quadratic drag on the air-relative velocity / rate, per body axis (Section III.B).
  Vec3 drag_coeff_n_per_mps2 = Vec3::Zero();         // c_D = [c_Dx c_Dy c_Dz], N/(m/s)^2
  Vec3 rot_drag_coeff_nm_per_radps2 = Vec3::Zero();  // c_tau, N m/(rad/s)^2

  // Limits the planner and controller respect.
  double max_tilt_rad = 0.7853981633974483;  // 45 deg
  double max_body_rate_radps = 3.0;
  double max_angular_accel_radps2 = 6.0;  // roll/pitch angular acceleration limit (tau_max / J)
  double max_yaw_rate_radps = 1.5;
  double max_yaw_accel_radps2 = 3.0;

  // Checks every field; the message names the first wrong one and its value.
  Status validate() const noexcept;

  double torque_to_thrust_ratio_m() const noexcept {
    return torque_coeff_nm_per_radps2 / thrust_coeff_n_per_radps2;
  }
  double total_thrust_max_n() const noexcept { return rotor_count * rotor_thrust_max_n; }
  double weight_n() const noexcept { return mass_kg * kGravity; }
  double disc_area_m2(int i) const noexcept { return kPi * rotors[i].radius_m * rotors[i].radius_m; }
};

// B such that [f_T, tau_x, tau_y, tau_z]^T = B f for rotor thrusts f: rows are
// 1, (r_i x e3)_x, (r_i x e3)_y and the reaction torque -spin_i k_q / k_t.
AllocationMatrix allocation_matrix(const VehicleParams& p) noexcept;

// Rotor thrusts that hold hover (total thrust m g, zero torque): the minimum-norm
// solution of B f = [m g 0 0 0]. Fails if a thrust falls outside the rotor range.
Status hover_rotor_thrust(const VehicleParams& p, RotorVector* thrust_n) noexcept;

}  // namespace urbanflight
