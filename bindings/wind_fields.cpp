// Bindings of the Dryden, Urban, Grid and Sum wind fields (the City: environment.cpp). Thin:
// argument conversion and validation messages only.
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "common.hpp"
#include "object_lock.hpp"
#include "urbanflight/environment/city.hpp"
#include "urbanflight/wind/dryden.hpp"
#include "urbanflight/wind/grid.hpp"
#include "urbanflight/wind/sum.hpp"
#include "urbanflight/wind/urban.hpp"

namespace urbanflight::bindings {
namespace {

// Keeps the Python field objects alive for as long as the sum exists.
struct PySumWind final : SumWind {
  std::vector<py::object> refs;
};

// The Dryden field with its per-object lock (the only stateful field).
struct PyDryden final : DrydenWind, Lockable {};

std::vector<double> axis_vector(py::handle obj, const char* field) {
  DoubleArray a = to_array(obj, field);
  if (a.ndim() != 1)
    raise_invalid(std::string(field) + ": must be a 1-D array, got ndim " + std::to_string(a.ndim()));
  return std::vector<double>(a.data(), a.data() + a.size());
}

std::vector<double> grid_values(py::handle obj, const char* field, std::size_t nx, std::size_t ny,
                                std::size_t nz) {
  DoubleArray a = to_array(obj, field);
  const bool ok = a.ndim() == 3 && static_cast<std::size_t>(a.shape(0)) == nx &&
                  static_cast<std::size_t>(a.shape(1)) == ny && static_cast<std::size_t>(a.shape(2)) == nz;
  if (!ok) {
    std::string shape = "(";
    for (py::ssize_t i = 0; i < a.ndim(); ++i) shape += (i ? ", " : "") + std::to_string(a.shape(i));
    shape += a.ndim() == 1 ? ",)" : ")";
    raise_invalid(std::string(field) + ": has shape " + shape + ", must be (len(x), len(y), len(z)) = (" +
                  std::to_string(nx) + ", " + std::to_string(ny) + ", " + std::to_string(nz) + ")");
  }
  return std::vector<double>(a.data(), a.data() + a.size());
}

// UrbanWindParams fields settable by keyword.
const std::pair<const char*, double UrbanWindParams::*> kUrbanFields[] = {
    {"wind_direction_rad", &UrbanWindParams::wind_direction_rad},
    {"reference_speed_mps", &UrbanWindParams::reference_speed_mps},
    {"reference_height_m", &UrbanWindParams::reference_height_m},
    {"roughness_length_m", &UrbanWindParams::roughness_length_m},
    {"speed_modulation", &UrbanWindParams::speed_modulation},
    {"speed_period_s", &UrbanWindParams::speed_period_s},
    {"wake_deficit", &UrbanWindParams::wake_deficit},
    {"wake_length_per_height", &UrbanWindParams::wake_length_per_height},
    {"channel_speedup", &UrbanWindParams::channel_speedup},
    {"channel_width_m", &UrbanWindParams::channel_width_m},
    {"updraft_fraction", &UrbanWindParams::updraft_fraction},
    {"vortex_min_height_m", &UrbanWindParams::vortex_min_height_m},
    {"vortex_circulation_m2ps", &UrbanWindParams::vortex_circulation_m2ps},
    {"vortex_core_radius_m", &UrbanWindParams::vortex_core_radius_m},
    {"vortex_radius_m", &UrbanWindParams::vortex_radius_m},
    {"circulation_modulation", &UrbanWindParams::circulation_modulation},
    {"vortex_period_s", &UrbanWindParams::vortex_period_s},
    {"cell_size_m", &UrbanWindParams::cell_size_m},
};

}  // namespace

void bind_wind_fields(py::module_& w) {
  py::class_<PyDryden, WindField, std::shared_ptr<PyDryden>>(
      w, "Dryden",
      "MIL-F-8785C Dryden gusts (gust only, no mean).\n\nThread safety: safe to share across threads. "
      "The field is stateful (its gust history advances with time); every call takes the field's own "
      "lock, so concurrent calls serialise and give the result of some sequential order. A run that "
      "flies through a shared field (track, Multirotor, mission ClosedLoop) holds the lock for the "
      "whole call, so runs in several threads through one field give the sequential result each; "
      "give each thread its own Dryden to run them in parallel.")
      .def(py::init([](py::handle altitude_m, py::handle wind_speed_20ft_mps, py::object mean_wind_mps,
                       py::object sigma_mps, py::object length_scale_m, py::handle airspeed_floor_mps,
                       py::handle seed, py::handle dt_s) {
             DrydenParams p;
             p.altitude_m = to_double(altitude_m, "altitude_m");
             p.wind_speed_20ft_mps = to_double(wind_speed_20ft_mps, "wind_speed_20ft_mps");
             if (!mean_wind_mps.is_none()) p.mean_wind_mps = to_vec3(mean_wind_mps, "mean_wind_mps");
             if (!sigma_mps.is_none()) p.sigma_mps = to_vec3(sigma_mps, "sigma_mps");
             if (!length_scale_m.is_none()) p.length_scale_m = to_vec3(length_scale_m, "length_scale_m");
             p.airspeed_floor_mps = to_double(airspeed_floor_mps, "airspeed_floor_mps");
             p.seed = to_seed(seed, "seed");
             p.dt_s = to_double(dt_s, "dt_s");
             auto d = std::make_shared<PyDryden>();
             check(d->configure(p));
             return d;
           }),
           py::arg("altitude_m") = DrydenParams{}.altitude_m,
           py::arg("wind_speed_20ft_mps") = DrydenParams{}.wind_speed_20ft_mps,
           py::arg("mean_wind_mps") = py::none(), py::arg("sigma_mps") = py::none(),
           py::arg("length_scale_m") = py::none(),
           py::arg("airspeed_floor_mps") = DrydenParams{}.airspeed_floor_mps,
           py::arg("seed") = DrydenParams{}.seed, py::arg("dt_s") = DrydenParams{}.dt_s)
      .def(
          "advance",
          [](PyDryden& d, py::handle t, py::handle position, py::handle observer_velocity) {
            const double ts = to_double(t, "t");
            if (!std::isfinite(ts)) raise_invalid("t = " + std::to_string(ts) + ": must be finite");
            const Vec3 p = to_vec3(position, "position"), v = to_vec3(observer_velocity, "observer_velocity");
            py::gil_scoped_release release;
            std::lock_guard<std::mutex> lock(d.mutex);
            d.advance(ts, p, v);
          },
          py::arg("t"), py::arg("position"), py::arg("observer_velocity"),
          "generate the gust grid up to t for an observer with this inertial velocity")
      .def_property_readonly("sigma_mps", [](const PyDryden& d) { return Vec3(d.sigma_mps()); })
      .def_property_readonly("length_scale_m", [](const PyDryden& d) { return Vec3(d.length_scale_m()); })
      .def_property_readonly("airspeed_mps",
                             [](const PyDryden& d) {
                               py::gil_scoped_release release;
                               std::lock_guard<std::mutex> lock(d.mutex);
                               return d.airspeed_mps();
                             })
      .def_property_readonly("dt_s", [](const PyDryden& d) { return d.params().dt_s; });

  py::class_<UrbanWind, WindField, std::shared_ptr<UrbanWind>>(
      w, "Urban", "Analytic urban wind over a City; no arguments: the calibrated default city field")
      .def(py::init([](py::object city, py::kwargs kwargs) {
             UrbanWindParams p;
             for (auto item : kwargs) {
               const std::string key = py::str(item.first);
               bool found = false;
               for (const auto& f : kUrbanFields)
                 if (key == f.first) {
                   p.*(f.second) = to_double(item.second, f.first);
                   found = true;
                 }
               if (!found) raise_invalid(key + ": not a parameter of urbanflight.wind.Urban");
             }
             auto u = std::make_shared<UrbanWind>();
             const City c = city.is_none()
                                ? City::default_city()
                                : to_ref<City>(city, "city", "an urbanflight.environment.City or None");
             check(u->configure(c, p));
             return u;
           }),
           py::arg("city") = py::none())
      .def_property_readonly("city", [](const UrbanWind& u) { return std::make_shared<City>(u.city()); })
      .def_property_readonly("params", [](const UrbanWind& u) {
        py::dict d;
        for (const auto& f : kUrbanFields) d[f.first] = u.params().*(f.second);
        return d;
      });

  py::class_<GridWind, WindField, std::shared_ptr<GridWind>>(
      w, "Grid", "Steady wind on a rectilinear grid; u, v, w shaped (len(x), len(y), len(z))")
      .def(py::init([](py::handle x, py::handle y, py::handle z, py::handle u, py::handle v, py::handle wv) {
             std::vector<double> xs = axis_vector(x, "x"), ys = axis_vector(y, "y"), zs = axis_vector(z, "z");
             const std::size_t nx = xs.size(), ny = ys.size(), nz = zs.size();
             std::vector<double> us = grid_values(u, "u", nx, ny, nz), vs = grid_values(v, "v", nx, ny, nz),
                                 ws = grid_values(wv, "w", nx, ny, nz);
             auto g = std::make_shared<GridWind>();
             check(GridWind::create(std::move(xs), std::move(ys), std::move(zs), std::move(us), std::move(vs),
                                    std::move(ws), g.get()));
             return g;
           }),
           py::arg("x"), py::arg("y"), py::arg("z"), py::arg("u"), py::arg("v"), py::arg("w"))
      .def_property_readonly("shape",
                             [](const GridWind& g) { return py::make_tuple(g.nx(), g.ny(), g.nz()); });

  py::class_<PySumWind, WindField, std::shared_ptr<PySumWind>>(
      w, "Sum",
      "Sum of up to 8 wind fields; sums nest at most 8 deep with at most 64 fields in the tree "
      "(docs/limits.md).\n\nThread safety: as its fields (a call locks every Dryden field in the tree).")
      .def(py::init([](py::args fields) {
        auto s = std::make_shared<PySumWind>();
        for (std::size_t i = 0; i < fields.size(); ++i) {
          py::object f = fields[i];
          WindField* ptr = nullptr;
          try {
            ptr = f.cast<WindField*>();
          } catch (const py::cast_error&) {
            raise_invalid("fields[" + std::to_string(i) + "]: must be an urbanflight.wind field, got " +
                          short_repr(f));
          }
          const Status st = s->add(ptr);
          if (!st.is_ok()) {
            std::string msg = st.message();
            for (const char* prefix : {"field: ", "fields: "})
              if (msg.rfind(prefix, 0) == 0) msg = msg.substr(std::char_traits<char>::length(prefix));
            raise_invalid("fields[" + std::to_string(i) + "]: " + msg);
          }
          s->refs.push_back(f);
        }
        return s;
      }))
      .def_property_readonly("fields", [](const PySumWind& s) { return py::tuple(py::cast(s.refs)); });
}

}  // namespace urbanflight::bindings
