// Battery energy model and the energy verdict of a plan (issue 4, docs/power.md).
//
// E_nominal = cells * cell_voltage_v * capacity_mah / 1000          [Wh]
// E_usable  = usable_fraction * state_of_charge * E_nominal          (depth of discharge)
// E_avail   = (1 - reserve_fraction) * E_usable                      (landing/contingency reserve)
// Plus an equivalent circuit per cell for the voltage (docs/power.md, Battery):
//   V_cell = OCV(SoC) - V_1 - R_0 I,   V_1' = -V_1 / (R_1 C_1) + I / C_1,
//   SoC'   = -I / (3600 Q_Ah),          cells in series carry the same current I.
// At constant power P each step solves R_0 I^2 - (OCV - V_1) I + P / cells = 0.
// No temperature effect (documented limit).
#pragma once

#include <array>
#include <cstdint>

#include "urbanflight/core/status.hpp"
#include "urbanflight/power/power_model.hpp"
#include "urbanflight/vehicle/vehicle_params.hpp"

namespace urbanflight {

constexpr int kMaxOcvPoints = 32;

// A plain value: safe to share across threads (read-only).
struct Battery {
  int cells = 6;                  // series cells (6S for the S1000)
  double capacity_mah = 15000.0;  // rated capacity
  double cell_voltage_v = 3.7;    // nominal LiPo cell voltage
  double usable_fraction = 0.85;  // fraction of the rated energy drawable before cut-off
  double reserve_fraction = 0.2;  // fraction of the usable energy kept in reserve
  double state_of_charge = 1.0;   // charge left now, as a fraction of full

  // Equivalent circuit of one cell (defaults: a 15-16 Ah high-discharge LiPo cell, the
  // S1000's 6S pack; docs/power.md gives the sources, all uncertain: keep them parameters).
  // Open-circuit voltage at rest against SoC, ocv_points knots in increasing SoC (linear).
  int ocv_points = 21;
  std::array<double, kMaxOcvPoints> ocv_soc{0.00, 0.05, 0.10, 0.15, 0.20, 0.25, 0.30, 0.35, 0.40, 0.45, 0.50,
                                            0.55, 0.60, 0.65, 0.70, 0.75, 0.80, 0.85, 0.90, 0.95, 1.00};
  std::array<double, kMaxOcvPoints> ocv_v{3.27, 3.61, 3.69, 3.71, 3.73, 3.75, 3.77, 3.79, 3.80, 3.82, 3.84,
                                          3.85, 3.87, 3.91, 3.95, 3.98, 4.02, 4.08, 4.11, 4.15, 4.20};
  double internal_resistance_ohm = 0.003;  // R_0 per cell
  double rc_resistance_ohm = 0.0015;       // R_1 per cell (0: no RC pair)
  double rc_capacitance_f = 20000.0;       // C_1 per cell (tau = R_1 C_1 = 30 s)
  double cutoff_voltage_v = 3.3;           // per cell, under load: the low-voltage cut-off

  Status validate() const noexcept;
  // OCV of one cell at soc (clamped to the table).
  double open_circuit_voltage_v(double soc) const noexcept;
  double nominal_energy_wh() const noexcept { return cells * cell_voltage_v * capacity_mah * 1e-3; }
  double available_energy_wh() const noexcept {
    return nominal_energy_wh() * usable_fraction * state_of_charge * (1.0 - reserve_fraction);
  }
};

struct BatteryVerdict {
  double energy_needed_wh = 0.0;
  double energy_available_wh = 0.0;
  double margin_wh = 0.0;        // available - needed
  double margin_fraction = 0.0;  // margin / available
  bool ok = false;               // needed <= available (and, with a load, no cut-off before the goal)
  // With a load profile (battery_check_profile): the equivalent circuit's prediction.
  bool has_voltage = false;
  double voltage_at_goal_v = 0.0;  // pack, under the load at the goal
  double min_voltage_v = 0.0;      // pack, over the flight
  double soc_at_goal = 0.0;
  double time_to_cutoff_s = 0.0;  // from the start; after the goal the last power is held
  double cutoff_margin_s = 0.0;   // time_to_cutoff - flight duration (< 0: cut-off in flight)
  bool cutoff_before_goal = false;
};

Status battery_check(double energy_needed_wh, const Battery& battery, BatteryVerdict* out) noexcept;

enum class LoadKind : std::int8_t { kPower = 0, kCurrent = 1 };

struct DischargeSummary {
  bool cutoff_reached = false;  // within the samples
  double cutoff_time_s = 0.0;   // first crossing of cells * cutoff_voltage_v (interpolated)
  double final_voltage_v = 0.0;
  double min_voltage_v = 0.0;
  double final_soc = 0.0;
  double final_rc_voltage_v = 0.0;  // V_1 per cell at the end
  double energy_wh = 0.0;           // drawn from the pack (terminal power)
  bool power_limited = false;       // a power above the pack's maximum (E^2 / 4 R_0) was asked
};

// The pack along a load given at time_s[n] (non-decreasing), piecewise linear, as power
// [W] or current [A] (>= 0: discharge). Steps of at most max_step_s between samples.
// Writes the pack voltage, current and SoC at each sample (any pointer may be null).
// The RC pair starts at initial_rc_voltage_v per cell (0: a rested pack).
// Allocation-free, bounded (at most n + span / max_step_s steps).
Status discharge(const Battery& battery, LoadKind kind, const double* time_s, const double* load, int n,
                 double* voltage_v, double* current_a, double* soc, DischargeSummary* out,
                 double max_step_s = 0.5, double initial_rc_voltage_v = 0.0) noexcept;

// The energy verdict plus the voltage: the flight's power profile through the circuit,
// then its last power held until the cut-off (at most hold_limit_s more).
Status battery_check_profile(const Battery& battery, const double* time_s, const double* power_w, int n,
                             BatteryVerdict* out, double hold_limit_s = 7200.0) noexcept;

struct HoverEndurance {
  double hover_power_w = 0.0;  // electrical
  double energy_available_wh = 0.0;
  double endurance_s = 0.0;
};

// Hover at takeoff_mass_kg in still air until the available energy is spent.
Status hover_endurance(const VehicleParams& vehicle, const PowerModel& model, const Battery& battery,
                       double takeoff_mass_kg, HoverEndurance* out) noexcept;

}  // namespace urbanflight
