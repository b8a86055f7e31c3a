#include "urbanflight/power/battery.hpp"

#include <cmath>

namespace urbanflight {
namespace power {

Status Battery::validate() const noexcept {
  if (cells < 1 || cells > 100)
    return Status::make(StatusCode::kInvalidInput, "cells = %d: must be in [1, 100]", cells);
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("capacity_mah", capacity_mah));
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("cell_voltage_v", cell_voltage_v));
  if (!std::isfinite(usable_fraction) || usable_fraction <= 0.0 || usable_fraction > 1.0)
    return Status::invalid("usable_fraction", usable_fraction, "must be in (0, 1]");
  if (!std::isfinite(reserve_fraction) || reserve_fraction < 0.0 || reserve_fraction >= 1.0)
    return Status::invalid("reserve_fraction", reserve_fraction, "must be in [0, 1)");
  if (!std::isfinite(state_of_charge) || state_of_charge < 0.0 || state_of_charge > 1.0)
    return Status::invalid("state_of_charge", state_of_charge, "must be in [0, 1]");
  return Status::ok();
}

Status battery_check(double energy_needed_wh, const Battery& battery, BatteryVerdict* out) noexcept {
  URBANFLIGHT_RETURN_IF_ERROR(require_nonnegative("energy_needed_wh", energy_needed_wh));
  URBANFLIGHT_RETURN_IF_ERROR(battery.validate());
  BatteryVerdict v;
  v.energy_needed_wh = energy_needed_wh;
  v.energy_available_wh = battery.available_energy_wh();
  v.margin_wh = v.energy_available_wh - energy_needed_wh;
  v.margin_fraction = v.energy_available_wh > 0.0 ? v.margin_wh / v.energy_available_wh
                                                   : (energy_needed_wh > 0.0 ? -1.0 : 0.0);
  v.ok = v.margin_wh >= 0.0;
  *out = v;
  return Status::ok();
}

Status hover_endurance(const VehicleParams& vehicle, const PowerModel& model, const Battery& battery,
                       double takeoff_mass_kg, HoverEndurance* out) noexcept {
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("takeoff_mass_kg", takeoff_mass_kg));
  URBANFLIGHT_RETURN_IF_ERROR(battery.validate());
  VehicleParams v = vehicle;
  v.mass_kg = takeoff_mass_kg;
  const double tau = 0.0;
  const Vec3 zero = Vec3::Zero();
  PowerSample s;
  PowerProfileView view;
  view.electrical_power_w = &s.electrical_power_w;
  URBANFLIGHT_RETURN_IF_ERROR(
      power_profile(v, model, DisturbanceEstimate{}, &tau, &zero, &zero, 1, view, nullptr));
  HoverEndurance h;
  h.hover_power_w = s.electrical_power_w;
  h.energy_available_wh = battery.available_energy_wh();
  h.endurance_s = h.energy_available_wh * 3600.0 / h.hover_power_w;
  *out = h;
  return Status::ok();
}

}  // namespace power
}  // namespace urbanflight
