// Battery energy model and the energy verdict of a plan (issue 4, docs/power.md).
//
// E_nominal = cells * cell_voltage_v * capacity_mah / 1000          [Wh]
// E_usable  = usable_fraction * state_of_charge * E_nominal          (depth of discharge)
// E_avail   = (1 - reserve_fraction) * E_usable                      (landing/contingency reserve)
// A constant-voltage energy budget: no Peukert or temperature effect (documented limit).
#pragma once

#include "urbanflight/core/status.hpp"
#include "urbanflight/power/power_model.hpp"
#include "urbanflight/vehicle/vehicle_params.hpp"

namespace urbanflight {
namespace power {

struct Battery {
  int cells = 6;                   // series cells (6S for the S1000)
  double capacity_mah = 15000.0;   // rated capacity
  double cell_voltage_v = 3.7;     // nominal LiPo cell voltage
  double usable_fraction = 0.85;   // fraction of the rated energy drawable before cut-off
  double reserve_fraction = 0.2;   // fraction of the usable energy kept in reserve
  double state_of_charge = 1.0;    // charge left now, as a fraction of full

  Status validate() const noexcept;
  double nominal_energy_wh() const noexcept {
    return cells * cell_voltage_v * capacity_mah * 1e-3;
  }
  double available_energy_wh() const noexcept {
    return nominal_energy_wh() * usable_fraction * state_of_charge * (1.0 - reserve_fraction);
  }
};

struct BatteryVerdict {
  double energy_needed_wh = 0.0;
  double energy_available_wh = 0.0;
  double margin_wh = 0.0;        // available - needed
  double margin_fraction = 0.0;  // margin / available
  bool ok = false;               // needed <= available
};

Status battery_check(double energy_needed_wh, const Battery& battery, BatteryVerdict* out) noexcept;

struct HoverEndurance {
  double hover_power_w = 0.0;        // electrical
  double energy_available_wh = 0.0;
  double endurance_s = 0.0;
};

// Hover at takeoff_mass_kg in still air until the available energy is spent.
Status hover_endurance(const VehicleParams& vehicle, const PowerModel& model, const Battery& battery,
                       double takeoff_mass_kg, HoverEndurance* out) noexcept;

}  // namespace power
}  // namespace urbanflight
