// Baseline autopilot: PID altitude (mass-normalised thrust) and PID attitude
// (Euler error -> torque), the "existing flight controller" of Section VI.
//
// Sign convention (ERRATA 13): with e = z - z_com and e_E = E - E_com,
//   u_z,bl = -(k_p e + k_i e_i + k_d e_v)        [m/s^2]
//   tau_bl = -(K_p e_E + K_i e_iE + K_d e_E')    [N m], K diagonal
// plus the known hover/acceleration feedforward (g + a_z,com)/(cos phi cos theta)
// that every autopilot has. Anti-windup: conditional integration (integrators
// hold while the allocator reports saturation) and clamped integrators.
// In simulation the gains are baseline_gain_scale x nominal: what the vehicle
// "really" has, unknown to the augmentation.
#pragma once

#include "urbanflight/core/status.hpp"
#include "urbanflight/core/types.hpp"
#include "urbanflight/vehicle/vehicle_params.hpp"

namespace urbanflight {

struct BaselineGains {
  double altitude_kp_per_s2 = 4.0;
  double altitude_ki_per_s3 = 1.0;
  double altitude_kd_per_s = 3.0;
  Vec3 attitude_kp_nm_per_rad = Vec3(7.5, 7.5, 5.0);
  Vec3 attitude_ki_nm_per_rad_s = Vec3(3.0, 3.0, 1.0);
  Vec3 attitude_kd_nm_s_per_rad = Vec3(2.4, 2.4, 2.6);
  double altitude_integral_limit_m_s = 3.0;
  Vec3 attitude_integral_limit_rad_s = Vec3(0.5, 0.5, 0.5);

  Status validate() const noexcept;
  BaselineGains scaled(double scale) const noexcept;  // every P, I, D gain times scale
};

// Nominal gains for a vehicle: attitude K_p = J w_n^2, K_d = 2 zeta w_n J,
// K_i = 0.4 K_p with w_n = 5 rad/s (roll, pitch) and 3 rad/s (yaw), zeta = 0.8;
// altitude k_p = 4 /s^2, k_d = 3 /s, k_i = 1 /s^3. Derivation: docs/control.md.
BaselineGains nominal_baseline_gains(const VehicleParams& vehicle) noexcept;

struct BaselineInput {
  double altitude_error_m = 0.0;               // e = z - z_com
  double vertical_speed_error_mps = 0.0;       // e_v = v_z - v_z,com
  Vec3 euler_error_rad = Vec3::Zero();         // e_E = E - E_com (yaw wrapped)
  Vec3 euler_rate_error_radps = Vec3::Zero();  // e_E' = H(E) omega - E_com'
  bool saturated = false;                      // actuators saturated at the previous step
};

struct BaselineOutput {
  double thrust_accel_mps2 = 0.0;  // u_z,bl (no feedforward)
  Vec3 torque_nm = Vec3::Zero();   // tau_bl
  double altitude_integral_m_s = 0.0;
  Vec3 euler_integral_rad_s = Vec3::Zero();
};

// Thread safety: not safe to share; step() updates the integrators. One instance per
// control loop.
class BaselineController {
 public:
  Status configure(const BaselineGains& gains, double dt_s) noexcept;
  void reset() noexcept;
  // Non-finite input: held output, kInvalidInput.
  Status step(const BaselineInput& in, BaselineOutput* out) noexcept;
  const BaselineGains& gains() const noexcept { return gains_; }
  const BaselineOutput& last() const noexcept { return out_; }

 private:
  BaselineGains gains_{};
  double dt_s_ = 0.001;
  double e_iz_ = 0.0;
  Vec3 e_iE_ = Vec3::Zero();
  BaselineOutput out_{};
};

// The integrator rule the baseline uses (conditional integration + clamp);
// the augmentation mirrors it so that both see the same e_i.
inline double integrate_clamped(double x, double rate, double dt, double limit, bool hold) noexcept {
  if (hold) return x;
  const double y = x + dt * rate;
  return y > limit ? limit : (y < -limit ? -limit : y);
}

}  // namespace urbanflight
