#include "urbanflight/power/battery.hpp"

#include "time_series.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace urbanflight {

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
  if (ocv_points < 2 || ocv_points > kMaxOcvPoints)
    return Status::make(StatusCode::kInvalidInput, "ocv_points = %d: must be in [2, %d]", ocv_points,
                        kMaxOcvPoints);
  for (int i = 0; i < ocv_points; ++i) {
    const double x = ocv_soc[static_cast<std::size_t>(i)], y = ocv_v[static_cast<std::size_t>(i)];
    if (!std::isfinite(x) || x < 0.0 || x > 1.0)
      return Status::make(StatusCode::kInvalidInput, "ocv_soc[%d] = %g: must be in [0, 1]", i, x);
    if (i > 0 && !(x > ocv_soc[static_cast<std::size_t>(i - 1)]))
      return Status::make(StatusCode::kInvalidInput, "ocv_soc[%d] = %g: must be increasing", i, x);
    if (!std::isfinite(y) || y <= 0.0 || y > 10.0)
      return Status::make(StatusCode::kInvalidInput, "ocv_v[%d] = %g: must be in (0, 10] V", i, y);
  }
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("internal_resistance_ohm", internal_resistance_ohm));
  URBANFLIGHT_RETURN_IF_ERROR(require_nonnegative("rc_resistance_ohm", rc_resistance_ohm));
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("rc_capacitance_f", rc_capacitance_f));
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("cutoff_voltage_v", cutoff_voltage_v));
  if (cutoff_voltage_v >= ocv_v[static_cast<std::size_t>(ocv_points - 1)])
    return Status::invalid("cutoff_voltage_v", cutoff_voltage_v, "must be below the full-charge OCV");
  return Status::ok();
}

double Battery::open_circuit_voltage_v(double soc) const noexcept {
  const int n = ocv_points;
  if (soc <= ocv_soc[0]) return ocv_v[0];
  for (int i = 1; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (soc <= ocv_soc[k]) {
      const double w = (soc - ocv_soc[k - 1]) / (ocv_soc[k] - ocv_soc[k - 1]);
      return ocv_v[k - 1] + w * (ocv_v[k] - ocv_v[k - 1]);
    }
  }
  return ocv_v[static_cast<std::size_t>(n - 1)];
}

namespace {

// State of one cell of the pack (all cells alike, in series).
struct CellState {
  double soc;
  double v1;  // RC-pair voltage
};

// Current [A] and cell terminal voltage for a pack load; the power case solves
// R0 I^2 - E I + p = 0 (p per cell) on the low-current root, written without cancellation;
// beyond the pack's maximum power E^2 / (4 R0) it delivers that maximum (flagged).
struct CellLoad {
  double current_a;
  double voltage_v;
  bool limited;
};
CellLoad cell_load(const Battery& b, const CellState& x, LoadKind kind, double load) noexcept {
  const double e = b.open_circuit_voltage_v(x.soc) - x.v1;
  const double r0 = b.internal_resistance_ohm;
  CellLoad c{0.0, e, false};
  if (kind == LoadKind::kCurrent) {
    c.current_a = load;
  } else {
    const double p = load / b.cells;
    const double disc = e * e - 4.0 * r0 * p;
    if (e <= 0.0 || disc < 0.0) {
      c.current_a = std::max(e, 0.0) / (2.0 * r0);
      c.limited = p > 0.0;
    } else {
      c.current_a = 2.0 * p / (e + std::sqrt(disc));
    }
  }
  c.voltage_v = e - r0 * c.current_a;
  return c;
}

// Exact step of the linear circuit at constant current over dt.
void advance(const Battery& b, double current_a, double dt, CellState* x) noexcept {
  x->soc -= current_a * dt / (3.6 * b.capacity_mah);
  if (b.rc_resistance_ohm > 0.0) {
    const double decay = std::exp(-dt / (b.rc_resistance_ohm * b.rc_capacitance_f));
    x->v1 = x->v1 * decay + b.rc_resistance_ohm * current_a * (1.0 - decay);
  }
}

}  // namespace

Status discharge(const Battery& battery, LoadKind kind, const double* time_s, const double* load, int n,
                 double* voltage_v, double* current_a, double* soc, DischargeSummary* out, double max_step_s,
                 double initial_rc_voltage_v) noexcept {
  URBANFLIGHT_RETURN_IF_ERROR(battery.validate());
  if (!std::isfinite(initial_rc_voltage_v) || std::abs(initial_rc_voltage_v) > 10.0)
    return Status::invalid("initial_rc_voltage_v", initial_rc_voltage_v, "must be in [-10, 10] V");
  if (n < 1) return Status::make(StatusCode::kInvalidInput, "time_s: n = %d samples, needs at least one", n);
  if (time_s == nullptr || load == nullptr)
    return Status::make(StatusCode::kInvalidInput, "discharge: null input array");
  if (kind != LoadKind::kPower && kind != LoadKind::kCurrent)
    return Status::make(StatusCode::kInvalidInput, "load kind = %d: must be power or current",
                        static_cast<int>(kind));
  if (!std::isfinite(max_step_s) || max_step_s <= 0.0)
    return Status::invalid("max_step_s", max_step_s, "must be finite and > 0");
  const char* name = kind == LoadKind::kPower ? "power_w" : "current_a";
  URBANFLIGHT_RETURN_IF_ERROR(detail::check_time_series(time_s, n));
  for (int k = 0; k < n; ++k) {
    if (!std::isfinite(load[k]) || load[k] < 0.0 || load[k] > 1e7)
      return Status::make(StatusCode::kInvalidInput, "%s[%d] = %g: must be in [0, 1e7]", name, k, load[k]);
  }
  const double span = time_s[n - 1] - time_s[0];
  if (span / max_step_s > 1e7)
    return Status::make(StatusCode::kInvalidInput,
                        "time_s span %g s over max_step_s %g s: more than 1e7 steps", span, max_step_s);
  const double cutoff = battery.cutoff_voltage_v;
  CellState x{battery.state_of_charge, battery.rc_resistance_ohm > 0.0 ? initial_rc_voltage_v : 0.0};
  DischargeSummary s;
  CellLoad c = cell_load(battery, x, kind, load[0]);
  s.min_voltage_v = c.voltage_v;
  s.power_limited = c.limited;
  if (c.voltage_v <= cutoff) {
    s.cutoff_reached = true;
    s.cutoff_time_s = time_s[0];
  }
  const auto record = [&](int k, const CellLoad& cl) {
    if (voltage_v) voltage_v[k] = battery.cells * cl.voltage_v;
    if (current_a) current_a[k] = cl.current_a;
    if (soc) soc[k] = x.soc;
  };
  record(0, c);
  double e_wh = 0.0;
  for (int k = 1; k < n; ++k) {
    const double t0 = time_s[k - 1], dt_total = time_s[k] - t0;
    const int steps = dt_total > 0.0 ? static_cast<int>(std::ceil(dt_total / max_step_s)) : 0;
    for (int j = 0; j < steps; ++j) {
      const double h = dt_total / steps;
      const double ta = t0 + j * h;
      // Midpoint load of the linear piece; the current is held over the sub-step.
      const double w = (j + 0.5) / steps;
      const double l = load[k - 1] + w * (load[k] - load[k - 1]);
      const CellLoad mid = cell_load(battery, x, kind, l);
      const double v_before = mid.voltage_v;
      advance(battery, mid.current_a, h, &x);
      const CellLoad after = cell_load(battery, x, kind, l);
      s.power_limited |= mid.limited;
      e_wh += battery.cells * 0.5 * (v_before + after.voltage_v) * mid.current_a * h / 3600.0;
      // The cut-off: the terminal voltage at the threshold, or the charge used up (an OCV
      // table ending above the threshold), whichever comes first (interpolated in the step).
      const bool empty = x.soc <= 0.0;
      if (!s.cutoff_reached && (after.voltage_v <= cutoff || empty)) {
        s.cutoff_reached = true;
        const double dv = v_before - after.voltage_v;
        double f =
            after.voltage_v <= cutoff && dv > 0.0 ? std::clamp((v_before - cutoff) / dv, 0.0, 1.0) : 1.0;
        const double dsoc = mid.current_a * h / (3.6 * battery.capacity_mah);
        if (empty && dsoc > 0.0) f = std::min(f, std::clamp((x.soc + dsoc) / dsoc, 0.0, 1.0));
        s.cutoff_time_s = ta + f * h;
      }
      s.min_voltage_v = std::min(s.min_voltage_v, after.voltage_v);
    }
    c = cell_load(battery, x, kind, load[k]);
    s.min_voltage_v = std::min(s.min_voltage_v, c.voltage_v);
    if (!s.cutoff_reached && c.voltage_v <= cutoff) {
      s.cutoff_reached = true;
      s.cutoff_time_s = time_s[k];
    }
    record(k, c);
  }
  s.final_voltage_v = battery.cells * c.voltage_v;
  s.min_voltage_v *= battery.cells;
  s.final_soc = x.soc;
  s.final_rc_voltage_v = x.v1;
  s.energy_wh = e_wh;
  if (out) *out = s;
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

Status battery_check_profile(const Battery& battery, const double* time_s, const double* power_w, int n,
                             BatteryVerdict* out, double hold_limit_s) noexcept {
  if (!std::isfinite(hold_limit_s) || hold_limit_s < 0.0 || hold_limit_s > 1e6)
    return Status::invalid("hold_limit_s", hold_limit_s, "must be in [0, 1e6] s");
  DischargeSummary flight;
  URBANFLIGHT_RETURN_IF_ERROR(
      discharge(battery, LoadKind::kPower, time_s, power_w, n, nullptr, nullptr, nullptr, &flight));
  double needed = 0.0;
  for (int k = 1; k < n; ++k) needed += 0.5 * (power_w[k] + power_w[k - 1]) * (time_s[k] - time_s[k - 1]);
  needed /= 3600.0;
  BatteryVerdict v;
  URBANFLIGHT_RETURN_IF_ERROR(battery_check(needed, battery, &v));
  v.has_voltage = true;
  v.voltage_at_goal_v = flight.final_voltage_v;
  v.min_voltage_v = flight.min_voltage_v;
  v.soc_at_goal = flight.final_soc;
  v.cutoff_before_goal = flight.cutoff_reached;
  const double duration = time_s[n - 1] - time_s[0];
  if (flight.cutoff_reached) {
    v.time_to_cutoff_s = flight.cutoff_time_s - time_s[0];
  } else {
    // Hold the last power from the goal's state (SoC and RC voltage carried over).
    Battery rest = battery;
    rest.state_of_charge = std::clamp(flight.final_soc, 0.0, 1.0);
    const double p_last = power_w[n - 1];
    const double tt[2] = {0.0, hold_limit_s};
    const double pp[2] = {p_last, p_last};
    DischargeSummary hold;
    URBANFLIGHT_RETURN_IF_ERROR(discharge(rest, LoadKind::kPower, tt, pp, 2, nullptr, nullptr, nullptr, &hold,
                                          1.0, flight.final_rc_voltage_v));
    v.time_to_cutoff_s = duration + (hold.cutoff_reached ? hold.cutoff_time_s : hold_limit_s);
  }
  v.cutoff_margin_s = v.time_to_cutoff_s - duration;
  v.ok = v.ok && !v.cutoff_before_goal;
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

}  // namespace urbanflight
