// Bindings of the power module (include/urbanflight/power). Thin: no algorithm here.
#include <array>
#include <cstdint>
#include <string>

#include "common.hpp"
#include "urbanflight/core/disturbance.hpp"
#include "urbanflight/power/battery.hpp"
#include "urbanflight/power/induced_velocity.hpp"
#include "urbanflight/power/power_model.hpp"

namespace urbanflight::bindings {
namespace {

static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 must be three packed doubles");

// The default-constructed structs: the source of every py::arg default below.
const PowerModel kPowerModelDefaults{};
const Battery kBatteryDefaults{};

using CArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

const Vec3* as_vec3(const CArray& a) { return reinterpret_cast<const Vec3*>(a.data()); }

DragSource parse_drag_source(const std::string& d) {
  if (d == "airframe") return DragSource::kAirframe;
  if (d == "estimate") return DragSource::kEstimate;
  raise_invalid("drag_source = '" + d + "': must be 'airframe' or 'estimate'");
  return DragSource::kAirframe;
}

using Table = std::array<double, kMaxOcvPoints>;
py::array_t<double> table_of(const Table& t, int n) {
  py::array_t<double> a(n);
  for (int i = 0; i < n; ++i) a.mutable_data()[i] = t[static_cast<std::size_t>(i)];
  return a;
}
// A table argument as a float array, or InvalidInputError naming it (not pybind11's
// "Unable to cast").
CArray to_table(const py::handle& obj, const char* field) {
  CArray a = CArray::ensure(obj);
  if (!a) raise_invalid(std::string(field) + " = " + short_repr(obj) + ": must be a 1-D array of numbers");
  return a;
}
void set_ocv(Battery& b, const CArray& soc, const CArray& v) {
  if (soc.ndim() != 1 || v.ndim() != 1 || soc.size() != v.size())
    raise_invalid("ocv_soc, ocv_v: must be 1-D arrays of the same length");
  if (soc.size() < 2 || soc.size() > kMaxOcvPoints)
    raise_invalid("ocv_soc: " + std::to_string(soc.size()) + " points, must be in [2, " +
                  std::to_string(kMaxOcvPoints) + "]");
  b.ocv_points = static_cast<int>(soc.size());
  b.ocv_soc.fill(0.0);
  b.ocv_v.fill(0.0);
  for (py::ssize_t i = 0; i < soc.size(); ++i) {
    b.ocv_soc[static_cast<std::size_t>(i)] = soc.data()[i];
    b.ocv_v[static_cast<std::size_t>(i)] = v.data()[i];
  }
}

}  // namespace

void init_power(py::module_& m) {
  auto p = m.def_submodule("power", "Required power, induced velocity and battery (docs/power.md)");

  py::list names;
  for (auto r : {RotorRegime::kNormal, RotorRegime::kVortexRing, RotorRegime::kWindmillBrake})
    names.append(to_string(r));
  p.attr("REGIME_NAMES") = py::tuple(names);

  py::class_<PowerModel>(p, "PowerModel",
                         "Electrical power model (docs/power.md, section 4): per rotor "
                         "P_elec = (max(T (e3.v_a) + kappa T v_i, 0) + P_0 (1 + k mu^2)) / eta, "
                         "P_0 = (1/FM - kappa) T v_h; drag from the airframe or the estimate")
      .def(py::init([](double rho, double fm, double eta, double profile, double avionics, double kappa,
                       double k, double regen, const std::string& drag) {
             PowerModel pm;
             pm.air_density_kgm3 = rho;
             pm.figure_of_merit = fm;
             pm.motor_efficiency = eta;
             pm.profile_power_w = profile;
             pm.avionics_power_w = avionics;
             pm.induced_power_factor = kappa;
             pm.profile_advance_factor = k;
             pm.regeneration_efficiency = regen;
             pm.drag_source = parse_drag_source(drag);
             check(pm.validate());
             return pm;
           }),
           // Defaults from the struct (power_model.hpp), not restated here.
           py::arg("air_density_kgm3") = kPowerModelDefaults.air_density_kgm3,
           py::arg("figure_of_merit") = kPowerModelDefaults.figure_of_merit,
           py::arg("motor_efficiency") = kPowerModelDefaults.motor_efficiency,
           py::arg("profile_power_w") = kPowerModelDefaults.profile_power_w,
           py::arg("avionics_power_w") = kPowerModelDefaults.avionics_power_w,
           py::arg("induced_power_factor") = kPowerModelDefaults.induced_power_factor,
           py::arg("profile_advance_factor") = kPowerModelDefaults.profile_advance_factor,
           py::arg("regeneration_efficiency") = kPowerModelDefaults.regeneration_efficiency,
           py::arg("drag_source") = std::string(to_string(kPowerModelDefaults.drag_source)))
      .def_readwrite("air_density_kgm3", &PowerModel::air_density_kgm3)
      .def_readwrite("figure_of_merit", &PowerModel::figure_of_merit)
      .def_readwrite("motor_efficiency", &PowerModel::motor_efficiency)
      .def_readwrite("profile_power_w", &PowerModel::profile_power_w)
      .def_readwrite("avionics_power_w", &PowerModel::avionics_power_w)
      .def_readwrite("induced_power_factor", &PowerModel::induced_power_factor)
      .def_readwrite("profile_advance_factor", &PowerModel::profile_advance_factor)
      .def_readwrite("regeneration_efficiency", &PowerModel::regeneration_efficiency)
      .def_property(
          "drag_source", [](const PowerModel& pm) { return std::string(to_string(pm.drag_source)); },
          [](PowerModel& pm, const std::string& d) { pm.drag_source = parse_drag_source(d); })
      .def("validate", [](const PowerModel& pm) { check(pm.validate()); })
      .def_static(
          "s1000",
          [](double target, double mass, double fm) {
            PowerModel pm = s1000_power_model(target, mass, fm);
            check(pm.validate());
            return pm;
          },
          py::arg("hover_power_target_w") = 1500.0, py::arg("calibration_mass_kg") = 9.5,
          py::arg("figure_of_merit") = 0.55,
          "S1000 preset: motor efficiency calibrated so hover at calibration_mass_kg draws "
          "hover_power_target_w (DJI's ~1500 W at 9.5 kg, uncertain)")
      .def("__repr__", [](const PowerModel& pm) {
        return "PowerModel(air_density_kgm3=" + std::to_string(pm.air_density_kgm3) +
               ", figure_of_merit=" + std::to_string(pm.figure_of_merit) +
               ", motor_efficiency=" + std::to_string(pm.motor_efficiency) +
               ", induced_power_factor=" + std::to_string(pm.induced_power_factor) +
               ", profile_advance_factor=" + std::to_string(pm.profile_advance_factor) +
               ", profile_power_w=" + std::to_string(pm.profile_power_w) +
               ", avionics_power_w=" + std::to_string(pm.avionics_power_w) +
               ", regeneration_efficiency=" + std::to_string(pm.regeneration_efficiency) + ", drag_source='" +
               to_string(pm.drag_source) + "')";
      });

  py::class_<Battery>(p, "Battery", "Battery energy budget (docs/power.md, Battery)")
      .def(py::init([](py::handle cells, py::handle cap, py::handle vcell, py::handle usable,
                       py::handle reserve, py::handle soc, py::handle r0, py::handle r1, py::handle c1,
                       py::handle cutoff, py::object ocv_soc, py::object ocv_v) {
             Battery b;
             b.cells = static_cast<int>(to_int(cells, "cells", 1, 100));
             b.capacity_mah = to_double(cap, "capacity_mah");
             b.cell_voltage_v = to_double(vcell, "cell_voltage_v");
             b.usable_fraction = to_double(usable, "usable_fraction");
             b.reserve_fraction = to_double(reserve, "reserve_fraction");
             b.state_of_charge = to_double(soc, "state_of_charge");
             b.internal_resistance_ohm = to_double(r0, "internal_resistance_ohm");
             b.rc_resistance_ohm = to_double(r1, "rc_resistance_ohm");
             b.rc_capacitance_f = to_double(c1, "rc_capacitance_f");
             b.cutoff_voltage_v = to_double(cutoff, "cutoff_voltage_v");
             if (ocv_soc.is_none() != ocv_v.is_none()) raise_invalid("ocv_soc, ocv_v: give both or neither");
             if (!ocv_soc.is_none()) set_ocv(b, to_table(ocv_soc, "ocv_soc"), to_table(ocv_v, "ocv_v"));
             check(b.validate());
             return b;
           }),
           // Defaults from the struct (battery.hpp), not restated here; no table: the default one.
           py::arg("cells") = kBatteryDefaults.cells, py::arg("capacity_mah") = kBatteryDefaults.capacity_mah,
           py::arg("cell_voltage_v") = kBatteryDefaults.cell_voltage_v,
           py::arg("usable_fraction") = kBatteryDefaults.usable_fraction,
           py::arg("reserve_fraction") = kBatteryDefaults.reserve_fraction,
           py::arg("state_of_charge") = kBatteryDefaults.state_of_charge,
           py::arg("internal_resistance_ohm") = kBatteryDefaults.internal_resistance_ohm,
           py::arg("rc_resistance_ohm") = kBatteryDefaults.rc_resistance_ohm,
           py::arg("rc_capacitance_f") = kBatteryDefaults.rc_capacitance_f,
           py::arg("cutoff_voltage_v") = kBatteryDefaults.cutoff_voltage_v, py::arg("ocv_soc") = py::none(),
           py::arg("ocv_v") = py::none())
      .def_readwrite("cells", &Battery::cells)
      .def_readwrite("capacity_mah", &Battery::capacity_mah)
      .def_readwrite("cell_voltage_v", &Battery::cell_voltage_v)
      .def_readwrite("usable_fraction", &Battery::usable_fraction)
      .def_readwrite("reserve_fraction", &Battery::reserve_fraction)
      .def_readwrite("state_of_charge", &Battery::state_of_charge)
      .def_readwrite("internal_resistance_ohm", &Battery::internal_resistance_ohm)
      .def_readwrite("rc_resistance_ohm", &Battery::rc_resistance_ohm)
      .def_readwrite("rc_capacitance_f", &Battery::rc_capacitance_f)
      .def_readwrite("cutoff_voltage_v", &Battery::cutoff_voltage_v)
      .def_property_readonly("ocv_soc", [](const Battery& b) { return table_of(b.ocv_soc, b.ocv_points); })
      .def_property_readonly("ocv_v", [](const Battery& b) { return table_of(b.ocv_v, b.ocv_points); })
      .def("open_circuit_voltage_v", &Battery::open_circuit_voltage_v, py::arg("soc"),
           "OCV of one cell at soc (linear in the table, clamped)")
      .def_property_readonly("nominal_energy_wh", &Battery::nominal_energy_wh)
      .def_property_readonly("available_energy_wh", &Battery::available_energy_wh)
      .def("validate", [](const Battery& b) { check(b.validate()); })
      .def("__repr__", [](const Battery& b) {
        return "Battery(cells=" + std::to_string(b.cells) +
               ", capacity_mah=" + std::to_string(b.capacity_mah) +
               ", available_energy_wh=" + std::to_string(b.available_energy_wh()) + ")";
      });

  py::class_<BatteryVerdict>(p, "BatteryVerdict", "Energy needed vs available")
      .def_readonly("energy_needed_wh", &BatteryVerdict::energy_needed_wh)
      .def_readonly("energy_available_wh", &BatteryVerdict::energy_available_wh)
      .def_readonly("margin_wh", &BatteryVerdict::margin_wh)
      .def_readonly("margin_fraction", &BatteryVerdict::margin_fraction)
      .def_readonly("ok", &BatteryVerdict::ok)
      .def_readonly("has_voltage", &BatteryVerdict::has_voltage)
      .def_readonly("voltage_at_goal_v", &BatteryVerdict::voltage_at_goal_v)
      .def_readonly("min_voltage_v", &BatteryVerdict::min_voltage_v)
      .def_readonly("soc_at_goal", &BatteryVerdict::soc_at_goal)
      .def_readonly("time_to_cutoff_s", &BatteryVerdict::time_to_cutoff_s)
      .def_readonly("cutoff_margin_s", &BatteryVerdict::cutoff_margin_s)
      .def_readonly("cutoff_before_goal", &BatteryVerdict::cutoff_before_goal)
      .def("__bool__", [](const BatteryVerdict& v) { return v.ok; })
      .def("__repr__", [](const BatteryVerdict& v) {
        return "BatteryVerdict(ok=" + std::string(v.ok ? "True" : "False") +
               ", energy_needed_wh=" + std::to_string(v.energy_needed_wh) +
               ", energy_available_wh=" + std::to_string(v.energy_available_wh) +
               ", margin_wh=" + std::to_string(v.margin_wh) + ")";
      });

  py::class_<HoverEndurance>(p, "HoverEndurance", "Hover power and endurance")
      .def_readonly("hover_power_w", &HoverEndurance::hover_power_w)
      .def_readonly("energy_available_wh", &HoverEndurance::energy_available_wh)
      .def_readonly("endurance_s", &HoverEndurance::endurance_s)
      .def_property_readonly("endurance_min", [](const HoverEndurance& h) { return h.endurance_s / 60.0; })
      .def("__repr__", [](const HoverEndurance& h) {
        return "HoverEndurance(hover_power_w=" + std::to_string(h.hover_power_w) +
               ", endurance_min=" + std::to_string(h.endurance_s / 60.0) + ")";
      });

  p.def(
      "_battery_check",
      [](py::handle energy_wh, const Battery& b) {
        BatteryVerdict v;
        check(battery_check(to_double(energy_wh, "energy_needed_wh"), b, &v));
        return v;
      },
      py::arg("energy_needed_wh"), py::arg("battery"));

  // time (N,), load (N,) as power [W] or current [A] -> dict of arrays and summary scalars.
  p.def(
      "_discharge",
      [](const Battery& b, const CArray& t, const CArray& load, const std::string& kind,
         py::handle max_step_obj) {
        const double max_step_s = to_double(max_step_obj, "max_step_s");
        if (t.ndim() != 1 || load.ndim() != 1 || t.size() != load.size())
          raise_invalid("time_s, load: must be 1-D arrays of the same length");
        if (t.size() > py::ssize_t(1) << 30) raise_invalid("time_s: too many samples");
        LoadKind k = LoadKind::kPower;
        if (kind == "current")
          k = LoadKind::kCurrent;
        else if (kind != "power")
          raise_invalid("kind = '" + kind + "': must be 'power' or 'current'");
        const py::ssize_t n = t.size();
        py::array_t<double> v(n), i(n), soc(n);
        DischargeSummary sum;
        Status st;
        {
          py::gil_scoped_release release;
          st = discharge(b, k, t.data(), load.data(), static_cast<int>(n), v.mutable_data(), i.mutable_data(),
                         soc.mutable_data(), &sum, max_step_s);
        }
        check(st);
        py::dict r;
        r["voltage_v"] = v;
        r["current_a"] = i;
        r["soc"] = soc;
        r["cutoff_reached"] = sum.cutoff_reached;
        r["cutoff_time_s"] = sum.cutoff_time_s;
        r["final_voltage_v"] = sum.final_voltage_v;
        r["min_voltage_v"] = sum.min_voltage_v;
        r["final_soc"] = sum.final_soc;
        r["energy_wh"] = sum.energy_wh;
        r["power_limited"] = sum.power_limited;
        return r;
      },
      py::arg("battery"), py::arg("time_s"), py::arg("load"), py::arg("kind"), py::arg("max_step_s"));

  p.def(
      "_battery_check_profile",
      [](const Battery& b, const CArray& t, const CArray& pw, py::handle hold_limit_obj) {
        const double hold_limit_s = to_double(hold_limit_obj, "hold_limit_s");
        if (t.ndim() != 1 || pw.ndim() != 1 || t.size() != pw.size())
          raise_invalid("time_s, power_w: must be 1-D arrays of the same length");
        if (t.size() > py::ssize_t(1) << 30) raise_invalid("time_s: too many samples");
        BatteryVerdict v;
        Status st;
        {
          py::gil_scoped_release release;
          st = battery_check_profile(b, t.data(), pw.data(), static_cast<int>(t.size()), &v, hold_limit_s);
        }
        check(st);
        return v;
      },
      py::arg("battery"), py::arg("time_s"), py::arg("power_w"), py::arg("hold_limit_s"));

  // time (N,), rotor thrusts (N, n_rotors), disc normal (N, 3), free stream (N, 3).
  p.def(
      "_drawn_power",
      [](const VehicleParams& vehicle, const PowerModel& pm, const CArray& t, const CArray& thrust,
         const CArray& normal, const CArray& va) {
        const py::ssize_t n = t.size();
        if (t.ndim() != 1) raise_invalid("time_s: must be a 1-D array");
        if (thrust.ndim() != 2 || thrust.shape(0) != n || thrust.shape(1) != vehicle.rotor_count)
          raise_invalid("rotor_thrust_n: must have shape (N, rotor_count) with N = len(time)");
        if (normal.ndim() != 2 || normal.shape(1) != 3 || normal.shape(0) != n)
          raise_invalid("disc_normal: must have shape (N, 3) with N = len(time)");
        if (va.ndim() != 2 || va.shape(1) != 3 || va.shape(0) != n)
          raise_invalid("air_velocity_mps: must have shape (N, 3) with N = len(time)");
        if (n > py::ssize_t(1) << 30) raise_invalid("time_s: too many samples");
        py::array_t<double> pe(n);
        double e = 0.0;
        Status st;
        {
          py::gil_scoped_release release;
          st = drawn_power_profile(vehicle, pm, t.data(), thrust.data(), as_vec3(normal), as_vec3(va),
                                   static_cast<int>(n), pe.mutable_data(), &e);
        }
        check(st);
        py::dict r;
        r["power_w"] = pe;
        r["energy_wh"] = e;
        return r;
      },
      py::arg("vehicle"), py::arg("model"), py::arg("time_s"), py::arg("rotor_thrust_n"),
      py::arg("disc_normal"), py::arg("air_velocity_mps"));

  p.def(
      "_hover_endurance",
      [](const VehicleParams& v, const PowerModel& pm, const Battery& b, py::handle mass) {
        check(v.validate());
        HoverEndurance h;
        check(hover_endurance(v, pm, b, to_double(mass, "takeoff_mass_kg"), &h));
        return h;
      },
      py::arg("vehicle"), py::arg("model"), py::arg("battery"), py::arg("takeoff_mass_kg"));

  // Flat, equally sized float64 arrays (broadcast in Python). Returns (v_i, regime).
  p.def("_induced_velocity",
        [](const CArray& t, const CArray& v, const CArray& s, const CArray& rho, const CArray& a) {
          const py::ssize_t n = t.size();
          if (v.size() != n || s.size() != n || rho.size() != n || a.size() != n)
            raise_invalid("induced_velocity: inputs must have the same size after broadcasting");
          py::array_t<double> vi(n);
          py::array_t<std::int8_t> regime(n);
          double* out = vi.mutable_data();
          std::int8_t* reg = regime.mutable_data();
          const double *pt = t.data(), *pv = v.data(), *ps = s.data(), *pr = rho.data(), *pa = a.data();
          Status st;
          py::ssize_t bad = -1;
          {
            py::gil_scoped_release release;
            for (py::ssize_t k = 0; k < n; ++k) {
              InducedVelocity iv;
              st = induced_velocity(pt[k], pv[k], ps[k], pr[k], pa[k], &iv);
              if (!st.is_ok()) {
                bad = k;
                break;
              }
              out[k] = iv.induced_velocity_mps;
              reg[k] = static_cast<std::int8_t>(iv.regime);
            }
          }
          if (bad >= 0) raise_invalid(std::string(st.message()) + " (element " + std::to_string(bad) + ")");
          return py::make_tuple(vi, regime);
        });

  // tau (N,), velocity (N, 3), acceleration (N, 3) -> dict of arrays and summary scalars.
  p.def(
      "_power_profile",
      [](const VehicleParams& vehicle, const PowerModel& pm, const DisturbanceEstimate& d, const CArray& tau,
         py::handle vel_obj, py::handle acc_obj) {
        // The trajectory's samples, converted like every other point array.
        bool single = false;
        const CArray vel = to_points(vel_obj, "trajectory.sample(t).velocity", &single);
        const CArray acc = to_points(acc_obj, "trajectory.sample(t).acceleration", &single);
        const py::ssize_t n = tau.size();
        if (tau.ndim() != 1) raise_invalid("time_s: must be a 1-D array");
        if (vel.ndim() != 2 || vel.shape(1) != 3 || vel.shape(0) != n)
          raise_invalid("trajectory.sample(t).velocity: must have shape (" + std::to_string(n) +
                        ", 3), got " + std::to_string(vel.shape(0)) + " rows");
        if (acc.ndim() != 2 || acc.shape(1) != 3 || acc.shape(0) != n)
          raise_invalid("trajectory.sample(t).acceleration: must have shape (" + std::to_string(n) +
                        ", 3), got " + std::to_string(acc.shape(0)) + " rows");
        if (n > py::ssize_t(1) << 30) raise_invalid("time_s: too many samples");
        py::array_t<double> pe(n), pi(n), pp(n), th(n), vi(n), va(n), sa(n);
        py::array_t<std::int8_t> reg(n);
        PowerProfileView out;
        out.electrical_power_w = pe.mutable_data();
        out.ideal_power_w = pi.mutable_data();
        out.profile_power_w = pp.mutable_data();
        out.thrust_n = th.mutable_data();
        out.induced_velocity_mps = vi.mutable_data();
        out.airspeed_mps = va.mutable_data();
        out.sin_alpha = sa.mutable_data();
        out.regime = reg.mutable_data();
        PowerSummary sum;
        Status st;
        {
          py::gil_scoped_release release;
          st = power_profile(vehicle, pm, d, tau.data(), as_vec3(vel), as_vec3(acc), static_cast<int>(n), out,
                             &sum);
        }
        check(st);
        py::dict r;
        r["power_w"] = pe;
        r["ideal_power_w"] = pi;
        r["profile_power_w"] = pp;
        r["thrust_n"] = th;
        r["induced_velocity_mps"] = vi;
        r["airspeed_mps"] = va;
        r["sin_alpha"] = sa;
        r["regime"] = reg;
        r["energy_wh"] = sum.energy_wh;
        r["peak_power_w"] = sum.peak_power_w;
        r["initial_power_w"] = sum.initial_power_w;
        r["duration_s"] = sum.duration_s;
        return r;
      },
      py::arg("vehicle"), py::arg("model"), py::arg("disturbance"), py::arg("time_s"),
      py::arg("velocity_mps"), py::arg("acceleration_mps2"));
}

}  // namespace urbanflight::bindings
