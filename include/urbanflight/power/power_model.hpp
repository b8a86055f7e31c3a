// Required power along a planned trajectory (paper Section V, eqs. 23-28, ERRATA 10-12).
//
// At forward time tau of the plan, with the drag and wind estimates extrapolated
// linearly from their time t0 (Remark IV.1):
//   T_c(tau) = m a_c(tau) - m g - m s_v_hat(tau)          eq. (23), s_v mass-normalised
//   v_a(tau) = v_c(tau) - w_hat(tau)                      free stream
//   sin alpha(tau) = T_c . v_a / (|T_c| |v_a|)            eq. (27), thrust direction at tau
//   v_i from eqs. (25)-(26) for the mean rotor thrust |T_c| / n (induced_velocity.hpp)
//   P_ideal = T_c . v_a + |T_c| v_i                       eq. (28)
// The drag in T_c is either the estimate s_v_hat (the paper, DragSource::kEstimate) or, by
// default, the airframe's quadratic drag at the free stream (DragSource::kAirframe):
//   T_c = m a_c - m g - F_D,  F_D = -sum_i c_i v_i |v_i| b_i  (body axes b_i, x along the
// path heading, docs/power.md section 1), so T_c . v_a carries the parasite power.
// Electrical (battery) power per rotor j with thrust T_j (ERRATA 12, docs/power.md):
//   P_ind,j  = T_j (e3 . v_a) + kappa T_j v_i,j                   induced + climb + parasite
//   P_0,j    = (1/FM - kappa) T_j^1.5 / sqrt(2 rho A) (1 + k mu_j^2),  mu_j = |v_perp| / (Omega_j R)
//   P_shaft  = max(P_ind,j, 0) + P_0,j           (no regeneration: the ESC draws, never returns)
//   P_elec   = sum_j P_shaft,j / eta_motor + P_avionics
// FM is the hover figure of merit (ideal / shaft power), kappa the induced power factor
// (capped at 1/FM), k the profile advance-ratio factor, Omega_j = sqrt(T_j / k_t).
#pragma once

#include "urbanflight/core/disturbance.hpp"
#include "urbanflight/core/status.hpp"
#include "urbanflight/core/types.hpp"
#include "urbanflight/power/induced_velocity.hpp"
#include "urbanflight/vehicle/vehicle_params.hpp"

namespace urbanflight {

// Which drag the thrust T_c of eq. (23) balances.
enum class DragSource : std::int8_t {
  kAirframe = 0,  // the vehicle's drag coefficients at v_a = v_c - w_hat (default)
  kEstimate = 1,  // the estimate s_v_hat extrapolated in forward time (the paper's eq. 23)
};

const char* to_string(DragSource d) noexcept;

// A plain value: safe to share across threads (read-only).
struct PowerModel {
  double air_density_kgm3 = kAirDensitySeaLevel;
  double figure_of_merit = 0.55;         // hover: ideal power / rotor shaft power, in [0.01, 1]
  double motor_efficiency = 0.75;        // shaft power / electrical power (motor and ESC), in [0.01, 1]
  double induced_power_factor = 1.15;    // kappa in [1, 3] (capped at 1/FM); Leishman eq. 5.3
  double profile_advance_factor = 4.65;  // k of P_0 (1 + k mu^2), in [0, 20]; Leishman eq. 5.41
  double profile_power_w = 0.0;          // extra constant shaft power, >= 0
  double avionics_power_w = 0.0;         // electrical power drawn besides the motors, >= 0
  double regeneration_efficiency = 0.0;  // 0: no regeneration; else the fraction of negative
                                         // shaft power returned to the battery, in [0, 1]
  DragSource drag_source = DragSource::kAirframe;

  Status validate() const noexcept;
};

// Ideal induced hover power of the vehicle at mass_kg (sum over rotors of
// T^1.5 / sqrt(2 rho A) with T = m g / n on each).
double ideal_hover_power_w(const VehicleParams& vehicle, double rho_kgm3, double mass_kg) noexcept;

// S1000 calibration: FM fixed at figure_of_merit, motor efficiency set so that hover at
// calibration_mass_kg draws hover_power_target_w. The DJI figure (1500 W at 9.5 kg) is
// uncertain (REFERENCE_DATA.md): keep it a parameter. docs/power.md, "Calibration".
PowerModel s1000_power_model(double hover_power_target_w = 1500.0, double calibration_mass_kg = 9.5,
                             double figure_of_merit = 0.55) noexcept;

struct PowerSample {
  double electrical_power_w = 0.0;
  double ideal_power_w = 0.0;         // eq. (28)
  double profile_power_w = 0.0;       // P_0 summed over the rotors (shaft)
  double thrust_n = 0.0;              // |T_c|, total
  double induced_velocity_mps = 0.0;  // v_i of the mean rotor
  double airspeed_mps = 0.0;          // |v_a|
  double sin_alpha = 0.0;             // eq. (27)
  RotorRegime regime = RotorRegime::kNormal;
};

// Per-sample power at forward time tau_s (same clock as disturbance.time_s).
// Inputs are assumed valid (vehicle, model, disturbance validated, finite vectors):
// allocation-free, no branches on errors. Uses the mean disc area of the rotors.
PowerSample required_power_at(const VehicleParams& vehicle, const PowerModel& model,
                              const DisturbanceEstimate& disturbance, double tau_s, const Vec3& velocity_mps,
                              const Vec3& acceleration_mps2) noexcept;

// Caller-owned output buffers of length n; any pointer may be null to skip that output.
struct PowerProfileView {
  double* electrical_power_w = nullptr;
  double* ideal_power_w = nullptr;
  double* profile_power_w = nullptr;
  double* thrust_n = nullptr;
  double* induced_velocity_mps = nullptr;
  double* airspeed_mps = nullptr;
  double* sin_alpha = nullptr;
  std::int8_t* regime = nullptr;
};

struct PowerSummary {
  double energy_wh = 0.0;  // trapezoidal integral of electrical power over [tau_0, tau_n-1]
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
                     const DisturbanceEstimate& disturbance, const double* tau_s, const Vec3* velocity_mps,
                     const Vec3* acceleration_mps2, int n, PowerProfileView out,
                     PowerSummary* summary) noexcept;

// Electrical power of rotors whose thrusts are known (a simulated or logged flight):
// the same per-rotor model as above with the actual rotor thrusts, the disc normal
// (body z in ENU) and the free stream at the vehicle (v - w, ENU); the rotor's own
// velocity from the body rate is neglected. rotor_thrust_n holds n rows of
// vehicle.rotor_count thrusts (row-major). Writes electrical_power_w[n] (may be null)
// and the trapezoidal energy over time_s into *energy_wh (may be null). Allocation-free.
Status drawn_power_profile(const VehicleParams& vehicle, const PowerModel& model, const double* time_s,
                           const double* rotor_thrust_n, const Vec3* disc_normal,
                           const Vec3* air_velocity_mps, int n, double* electrical_power_w,
                           double* energy_wh) noexcept;

// Trapezoidal integral of power [W] over time [s], in Wh. n >= 1 (n = 1 gives 0).
double trapezoid_energy_wh(const double* time_s, const double* power_w, int n) noexcept;

}  // namespace urbanflight
