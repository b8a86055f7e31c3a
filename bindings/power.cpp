// Bindings of the power module (include/urbanflight/power). Thin: no algorithm here.
#include <cstdint>
#include <string>

#include "common.hpp"
#include "urbanflight/core/disturbance.hpp"
#include "urbanflight/power/battery.hpp"
#include "urbanflight/power/induced_velocity.hpp"
#include "urbanflight/power/power_model.hpp"

namespace urbanflight::bindings {
namespace {

using power::Battery;
using power::BatteryVerdict;
using power::HoverEndurance;
using power::PowerModel;

static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 must be three packed doubles");

using CArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

const Vec3* as_vec3(const CArray& a) { return reinterpret_cast<const Vec3*>(a.data()); }

}  // namespace

void init_power(py::module_& m) {
  auto p = m.def_submodule("power", "Required power, induced velocity and battery (docs/power.md)");

  py::list names;
  for (auto r : {power::RotorRegime::kNormal, power::RotorRegime::kVortexRing,
                 power::RotorRegime::kWindmillBrake})
    names.append(power::to_string(r));
  p.attr("REGIME_NAMES") = py::tuple(names);

  py::class_<PowerModel>(p, "PowerModel",
                         "Electrical power model: P_elec = (max(P_ideal, 0) / FM + P_profile) / "
                         "eta_motor + P_avionics")
      .def(py::init([](double rho, double fm, double eta, double profile, double avionics) {
             PowerModel pm;
             pm.air_density_kgm3 = rho;
             pm.figure_of_merit = fm;
             pm.motor_efficiency = eta;
             pm.profile_power_w = profile;
             pm.avionics_power_w = avionics;
             check(pm.validate());
             return pm;
           }),
           py::arg("air_density_kgm3") = kAirDensitySeaLevel, py::arg("figure_of_merit") = 0.55,
           py::arg("motor_efficiency") = 0.75, py::arg("profile_power_w") = 0.0,
           py::arg("avionics_power_w") = 0.0)
      .def_readwrite("air_density_kgm3", &PowerModel::air_density_kgm3)
      .def_readwrite("figure_of_merit", &PowerModel::figure_of_merit)
      .def_readwrite("motor_efficiency", &PowerModel::motor_efficiency)
      .def_readwrite("profile_power_w", &PowerModel::profile_power_w)
      .def_readwrite("avionics_power_w", &PowerModel::avionics_power_w)
      .def("validate", [](const PowerModel& pm) { check(pm.validate()); })
      .def_static(
          "s1000",
          [](double target, double mass, double fm) {
            PowerModel pm = power::s1000_power_model(target, mass, fm);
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
               ", profile_power_w=" + std::to_string(pm.profile_power_w) +
               ", avionics_power_w=" + std::to_string(pm.avionics_power_w) + ")";
      });

  py::class_<Battery>(p, "Battery", "Battery energy budget (docs/power.md, Battery)")
      .def(py::init([](py::handle cells, py::handle cap, py::handle vcell, py::handle usable,
                       py::handle reserve, py::handle soc) {
             Battery b;
             b.cells = static_cast<int>(to_int(cells, "cells", 1, 100));
             b.capacity_mah = to_double(cap, "capacity_mah");
             b.cell_voltage_v = to_double(vcell, "cell_voltage_v");
             b.usable_fraction = to_double(usable, "usable_fraction");
             b.reserve_fraction = to_double(reserve, "reserve_fraction");
             b.state_of_charge = to_double(soc, "state_of_charge");
             check(b.validate());
             return b;
           }),
           py::arg("cells") = 6, py::arg("capacity_mah") = 15000.0,
           py::arg("cell_voltage_v") = 3.7, py::arg("usable_fraction") = 0.85,
           py::arg("reserve_fraction") = 0.2, py::arg("state_of_charge") = 1.0)
      .def_readwrite("cells", &Battery::cells)
      .def_readwrite("capacity_mah", &Battery::capacity_mah)
      .def_readwrite("cell_voltage_v", &Battery::cell_voltage_v)
      .def_readwrite("usable_fraction", &Battery::usable_fraction)
      .def_readwrite("reserve_fraction", &Battery::reserve_fraction)
      .def_readwrite("state_of_charge", &Battery::state_of_charge)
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
      .def_property_readonly("endurance_min",
                             [](const HoverEndurance& h) { return h.endurance_s / 60.0; })
      .def("__repr__", [](const HoverEndurance& h) {
        return "HoverEndurance(hover_power_w=" + std::to_string(h.hover_power_w) +
               ", endurance_min=" + std::to_string(h.endurance_s / 60.0) + ")";
      });

  p.def(
      "_battery_check",
      [](double energy_wh, const Battery& b) {
        BatteryVerdict v;
        check(power::battery_check(energy_wh, b, &v));
        return v;
      },
      py::arg("energy_needed_wh"), py::arg("battery"));

  p.def(
      "_hover_endurance",
      [](const VehicleParams& v, const PowerModel& pm, const Battery& b, double mass) {
        check(v.validate());
        HoverEndurance h;
        check(power::hover_endurance(v, pm, b, mass, &h));
        return h;
      },
      py::arg("vehicle"), py::arg("model"), py::arg("battery"), py::arg("takeoff_mass_kg"));

  // Flat, equally sized float64 arrays (broadcast in Python). Returns (v_i, regime).
  p.def(
      "_induced_velocity",
      [](const CArray& t, const CArray& v, const CArray& s, const CArray& rho, const CArray& a) {
        const py::ssize_t n = t.size();
        if (v.size() != n || s.size() != n || rho.size() != n || a.size() != n)
          raise_invalid("induced_velocity: inputs must have the same size after broadcasting");
        py::array_t<double> vi(n);
        py::array_t<std::int8_t> regime(n);
        double* out = vi.mutable_data();
        std::int8_t* reg = regime.mutable_data();
        const double *pt = t.data(), *pv = v.data(), *ps = s.data(), *pr = rho.data(),
                     *pa = a.data();
        Status st;
        py::ssize_t bad = -1;
        {
          py::gil_scoped_release release;
          for (py::ssize_t k = 0; k < n; ++k) {
            power::InducedVelocity iv;
            st = power::induced_velocity(pt[k], pv[k], ps[k], pr[k], pa[k], &iv);
            if (!st.is_ok()) {
              bad = k;
              break;
            }
            out[k] = iv.induced_velocity_mps;
            reg[k] = static_cast<std::int8_t>(iv.regime);
          }
        }
        if (bad >= 0)
          raise_invalid(std::string(st.message()) + " (element " + std::to_string(bad) + ")");
        return py::make_tuple(vi, regime);
      });

  // tau (N,), velocity (N, 3), acceleration (N, 3) -> dict of arrays and summary scalars.
  p.def(
      "_power_profile",
      [](const VehicleParams& vehicle, const PowerModel& pm, const DisturbanceEstimate& d,
         const CArray& tau, const CArray& vel, const CArray& acc) {
        const py::ssize_t n = tau.size();
        if (tau.ndim() != 1) raise_invalid("time_s: must be a 1-D array");
        if (vel.ndim() != 2 || vel.shape(1) != 3 || vel.shape(0) != n)
          raise_invalid("velocity_mps: must have shape (N, 3) with N = len(time)");
        if (acc.ndim() != 2 || acc.shape(1) != 3 || acc.shape(0) != n)
          raise_invalid("acceleration_mps2: must have shape (N, 3) with N = len(time)");
        if (n > py::ssize_t(1) << 30) raise_invalid("time_s: too many samples");
        py::array_t<double> pe(n), pi(n), th(n), vi(n), va(n), sa(n);
        py::array_t<std::int8_t> reg(n);
        power::PowerProfileView out;
        out.electrical_power_w = pe.mutable_data();
        out.ideal_power_w = pi.mutable_data();
        out.thrust_n = th.mutable_data();
        out.induced_velocity_mps = vi.mutable_data();
        out.airspeed_mps = va.mutable_data();
        out.sin_alpha = sa.mutable_data();
        out.regime = reg.mutable_data();
        power::PowerSummary sum;
        Status st;
        {
          py::gil_scoped_release release;
          st = power::power_profile(vehicle, pm, d, tau.data(), as_vec3(vel), as_vec3(acc),
                                    static_cast<int>(n), out, &sum);
        }
        check(st);
        py::dict r;
        r["power_w"] = pe;
        r["ideal_power_w"] = pi;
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
