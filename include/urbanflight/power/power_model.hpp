// Required power along a planned trajectory (paper Section V, eqs. 23-28, ERRATA 10-12).
//
// At forward time tau of the plan, with the drag and wind estimates extrapolated
// linearly from their time t0 (Remark IV.1):
//   T_c(tau) = m a_c(tau) - m g - m s_v_hat(tau)          eq. (23), s_v mass-normalised
//   v_a(tau) = v_c(tau) - w_hat(tau)                      free stream
//   sin alpha(tau) = T_c . v_a / (|T_c| |v_a|)            eq. (27), thrust direction at tau
//   v_i from eqs. (25)-(26) for the mean rotor thrust |T_c| / n (induced_velocity.hpp)
//   P_ideal = T_c . v_a + |T_c| v_i                       eq. (28)
// Electrical (battery) power, ERRATA 12:
//   P_elec = (max(P_ideal, 0) / FM + P_profile) / eta_motor + P_avionics
// where FM is the rotor figure of merit and eta_motor the motor/ESC efficiency.
#pragma once

#include "urbanflight/core/disturbance.hpp"
#include "urbanflight/core/status.hpp"
#include "urbanflight/core/types.hpp"
#include "urbanflight/power/induced_velocity.hpp"
#include "urbanflight/vehicle/vehicle_params.hpp"

namespace urbanflight {
namespace power {

struct PowerModel {
  double air_density_kgm3 = kAirDensitySeaLevel;
  double figure_of_merit = 0.55;     // ideal hover power / rotor shaft power, in [0.01, 1]
  double motor_efficiency = 0.75;    // shaft power / electrical power (motor and ESC), in [0.01, 1]
  double profile_power_w = 0.0;      // extra shaft power not in FM (e.g. blade profile in cruise), >= 0
  double avionics_power_w = 0.0;     // electrical power drawn besides the motors, >= 0

  Status validate() const noexcept;
};

// Ideal induced hover power of the vehicle at mass_kg (sum over rotors of
// T^1.5 / sqrt(2 rho A) with T = m g / n on each).
double ideal_hover_power_w(const VehicleParams& vehicle, double rho_kgm3, double mass_kg) noexcept;

// S1000 calibration: FM fixed at figure_of_merit, motor efficiency set so that hover at
// calibration_mass_kg draws hover_power_target_w. The DJI figure (1500 W at 9.5 kg) is
// uncertain (REFERENCE_DATA.md): keep it a parameter. docs/power.md, "Calibration".
PowerModel s1000_power_model(double hover_power_target_w = 1500.0,
                             double calibration_mass_kg = 9.5,
                             double figure_of_merit = 0.55) noexcept;

struct PowerSample {
  double electrical_power_w = 0.0;
  double ideal_power_w = 0.0;            // eq. (28)
  double thrust_n = 0.0;                 // |T_c|, total
  double induced_velocity_mps = 0.0;     // v_i of the mean rotor
  double airspeed_mps = 0.0;             // |v_a|
  double sin_alpha = 0.0;                // eq. (27)
  RotorRegime regime = RotorRegime::kNormal;
};

// Per-sample power at forward time tau_s (same clock as disturbance.time_s).
// Inputs are assumed valid (vehicle, model, disturbance validated, finite vectors):
// allocation-free, no branches on errors. Uses the mean disc area of the rotors.
PowerSample required_power_at(const VehicleParams& vehicle, const PowerModel& model,
                              const DisturbanceEstimate& disturbance, double tau_s,
                              const Vec3& velocity_mps, const Vec3& acceleration_mps2) noexcept;

// Caller-owned output buffers of length n; any pointer may be null to skip that output.
struct PowerProfileView {
  double* electrical_power_w = nullptr;
  double* ideal_power_w = nullptr;
  double* thrust_n = nullptr;
  double* induced_velocity_mps = nullptr;
  double* airspeed_mps = nullptr;
  double* sin_alpha = nullptr;
  std::int8_t* regime = nullptr;
};

struct PowerSummary {
  double energy_wh = 0.0;        // trapezoidal integral of electrical power over [tau_0, tau_n-1]
  double peak_power_w = 0.0;
  double initial_power_w = 0.0;  // at tau_0: the power needed now to start the plan
  double duration_s = 0.0;       // tau_n-1 - tau_0, the time to go
  int vortex_ring_samples = 0;
  int windmill_brake_samples = 0;
};

// Array version: validates everything once, then evaluates n >= 1 samples at forward
// times tau_s[k] (non-decreasing) into `out`, and the energy summary into *summary
// (may be null). Allocation-free.
Status power_profile(const VehicleParams& vehicle, const PowerModel& model,
                     const DisturbanceEstimate& disturbance, const double* tau_s,
                     const Vec3* velocity_mps, const Vec3* acceleration_mps2, int n,
                     PowerProfileView out, PowerSummary* summary) noexcept;

// Trapezoidal integral of power [W] over time [s], in Wh. n >= 1 (n = 1 gives 0).
double trapezoid_energy_wh(const double* time_s, const double* power_w, int n) noexcept;

}  // namespace power
}  // namespace urbanflight
