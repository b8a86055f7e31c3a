// Bindings of the City and the Dryden, Urban, Grid and Sum wind fields. Thin:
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

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

DoubleArray as_array(py::handle obj, const char* field) {
  DoubleArray a;
  try {
    a = DoubleArray::ensure(obj);
  } catch (const py::error_already_set&) {
    a = {};
  }
  if (!a) raise_invalid(std::string(field) + ": must be a numeric array");
  return a;
}

std::vector<double> axis_vector(py::handle obj, const char* field) {
  DoubleArray a = as_array(obj, field);
  if (a.ndim() != 1)
    raise_invalid(std::string(field) + ": must be a 1-D array, got ndim " + std::to_string(a.ndim()));
  return std::vector<double>(a.data(), a.data() + a.size());
}

std::vector<double> grid_values(py::handle obj, const char* field, std::size_t nx, std::size_t ny,
                                std::size_t nz) {
  DoubleArray a = as_array(obj, field);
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

py::array_t<double> buildings_array(const City& c) {
  py::array_t<double> out({static_cast<py::ssize_t>(c.size()), py::ssize_t(5)});
  double* d = out.mutable_data();
  for (const Building& b : c.buildings()) {
    *d++ = b.centre_xy_m.x();
    *d++ = b.centre_xy_m.y();
    *d++ = b.half_size_xy_m.x();
    *d++ = b.half_size_xy_m.y();
    *d++ = b.height_m;
  }
  return out;
}

City city_from_array(py::handle obj) {
  DoubleArray a = as_array(obj, "buildings");
  if (a.ndim() != 2 || a.shape(1) != 5)
    raise_invalid("buildings: must have shape (M, 5) [cx, cy, hx, hy, height]");
  std::vector<Building> b;
  const double* d = a.data();
  for (py::ssize_t i = 0; i < a.shape(0); ++i, d += 5)
    b.push_back({Vec2(d[0], d[1]), Vec2(d[2], d[3]), d[4]});
  City c;
  check(City::create(std::move(b), &c));
  return c;
}

std::vector<Vec2> ring_from(py::handle obj, const std::string& field) {
  DoubleArray a = as_array(obj, field.c_str());
  if (a.ndim() != 2 || a.shape(1) != 2) raise_invalid(field + ": must have shape (K, 2) [x, y] in m");
  std::vector<Vec2> r;
  const double* d = a.data();
  for (py::ssize_t i = 0; i < a.shape(0); ++i) r.emplace_back(d[2 * i], d[2 * i + 1]);
  return r;
}

double number_from(py::handle obj, const std::string& field) {
  try {
    if (!py::isinstance<py::bool_>(obj)) return obj.cast<double>();
  } catch (const py::cast_error&) {
  }
  raise_invalid(field + ": must be a number");
}

// Polygon buildings from a sequence of {"outer": (K, 2), "holes": [(K, 2), ...],
// "height_m": h, "min_height_m": m} dicts ("holes" and "min_height_m" optional).
std::vector<Building> polygons_from(py::handle obj) {
  if (!py::isinstance<py::sequence>(obj) || py::isinstance<py::str>(obj))
    raise_invalid("polygons: must be a list of {outer, holes, height_m, min_height_m} dicts");
  std::vector<Building> out;
  const py::sequence seq = py::reinterpret_borrow<py::sequence>(obj);
  for (std::size_t k = 0; k < seq.size(); ++k) {
    const std::string name = "polygons[" + std::to_string(k) + "]";
    const py::handle item = seq[k];
    if (!py::isinstance<py::dict>(item)) raise_invalid(name + ": must be a dict with outer and height_m");
    const py::dict d = py::reinterpret_borrow<py::dict>(item);
    if (!d.contains("outer") || !d.contains("height_m"))
      raise_invalid(name + ": needs 'outer' and 'height_m'");
    Building b;
    b.outer_xy_m = ring_from(d["outer"], name + ".outer");
    if (d.contains("holes")) {
      const py::handle holes = d["holes"];
      if (!py::isinstance<py::sequence>(holes))
        raise_invalid(name + ".holes: must be a list of (K, 2) rings");
      const py::sequence hs = py::reinterpret_borrow<py::sequence>(holes);
      for (std::size_t h = 0; h < hs.size(); ++h)
        b.holes_xy_m.push_back(ring_from(hs[h], name + ".holes[" + std::to_string(h) + "]"));
    }
    b.height_m = number_from(d["height_m"], name + ".height_m");
    if (d.contains("min_height_m")) b.min_height_m = number_from(d["min_height_m"], name + ".min_height_m");
    const Status s = b.validate();
    if (!s.is_ok()) raise_invalid(name + "." + s.message());
    out.push_back(std::move(b));
  }
  return out;
}

py::array_t<double> ring_array(const std::vector<Vec2>& r) {
  py::array_t<double> a({static_cast<py::ssize_t>(r.size()), py::ssize_t(2)});
  double* d = a.mutable_data();
  for (const Vec2& v : r) {
    *d++ = v.x();
    *d++ = v.y();
  }
  return a;
}

py::list footprints_list(const City& c) {
  py::list out;
  for (const Building& b : c.buildings()) {
    py::dict d;
    if (b.is_polygon()) {
      d["outer"] = ring_array(b.outer_xy_m);
    } else {
      const Vec2 lo = b.centre_xy_m - b.half_size_xy_m, hi = b.centre_xy_m + b.half_size_xy_m;
      d["outer"] = ring_array({lo, Vec2(hi.x(), lo.y()), hi, Vec2(lo.x(), hi.y())});
    }
    py::list holes;
    for (const auto& h : b.holes_xy_m) holes.append(ring_array(h));
    d["holes"] = holes;
    d["height_m"] = b.height_m;
    d["min_height_m"] = b.min_height_m;
    d["is_polygon"] = b.is_polygon();
    out.append(d);
  }
  return out;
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
  py::class_<City, std::shared_ptr<City>>(
      w, "City",
      "Box and extruded-polygon buildings on flat ground (z = 0), ENU.\n\n"
      "Thread safety: immutable after construction (queries only read "
      "it); safe to share across threads.",
      py::dynamic_attr())
      .def(py::init([](py::object buildings, py::object polygons) {
             std::vector<Building> b;
             if (!buildings.is_none()) b = city_from_array(buildings).buildings();
             if (!polygons.is_none())
               for (Building& p : polygons_from(polygons)) b.push_back(std::move(p));
             auto c = std::make_shared<City>();
             check(City::create(std::move(b), c.get()));
             return c;
           }),
           py::arg("buildings") = py::none(), py::arg("polygons") = py::none(),
           "buildings: (M, 5) array [cx, cy, hx, hy, height] in m (boxes); polygons: list of dicts "
           "{outer: (K, 2), holes: [(K, 2), ...], height_m, min_height_m} (extruded polygons, ENU m)")
      .def_property_readonly(
          "buildings", &buildings_array,
          "(M, 5) array [cx, cy, hx, hy, height] in m; a polygon's axis-aligned bounding box")
      .def_property_readonly(
          "footprints", &footprints_list,
          "every building as {outer, holes, height_m, min_height_m, is_polygon} (a box as its "
          "4 corners)")
      .def_property_readonly(
          "bounds",
          [](const City& c) {
            const CityBounds& b = c.bounds();
            return py::make_tuple(Vec2(b.min_xy_m), Vec2(b.max_xy_m), b.max_height_m);
          },
          "(min_xy_m, max_xy_m, max_height_m)")
      .def(
          "contains",
          [](const City& c, py::handle points, py::handle margin) -> py::object {
            const double margin_m = to_double(margin, "margin_m");
            if (!std::isfinite(margin_m))
              raise_invalid("margin_m = " + std::to_string(margin_m) + ": must be finite");
            bool single = false;
            py::array_t<double> pts = to_points(points, "points", &single);
            const double* q = pts.data();
            for (py::ssize_t i = 0; i < 3 * pts.shape(0); ++i)
              if (!std::isfinite(q[i])) raise_invalid("points: must be finite");
            const py::ssize_t n = pts.shape(0);
            py::array_t<bool> out(n);
            const double* p = pts.data();
            for (py::ssize_t i = 0; i < n; ++i)
              out.mutable_data()[i] = c.contains(Vec3(p[3 * i], p[3 * i + 1], p[3 * i + 2]), margin_m);
            if (single) return py::bool_(out.data()[0]);
            return std::move(out);
          },
          py::arg("points"), py::arg("margin_m") = 0.0,
          "inside a building grown by margin_m; bool or (N,) bools")
      .def(
          "height_at",
          [](const City& c, py::handle x, py::handle y) {
            const double xm = to_double(x, "x_m"), ym = to_double(y, "y_m");
            if (!std::isfinite(xm)) raise_invalid("x_m = " + std::to_string(xm) + ": must be finite");
            if (!std::isfinite(ym)) raise_invalid("y_m = " + std::to_string(ym) + ": must be finite");
            return c.height_at(xm, ym);
          },
          py::arg("x_m"), py::arg("y_m"))
      .def(
          "distance_to_nearest_building",
          [](const City& c, py::handle p) {
            return c.distance_to_nearest_building(to_vec3(p, "position_m"));
          },
          py::arg("position_m"))
      .def("__len__", &City::size);
  w.def(
      "default_city", []() { return std::make_shared<City>(City::default_city()); },
      "The deterministic ~400 m x 400 m test city (docs/wind.md)");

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
           py::arg("altitude_m") = 30.0, py::arg("wind_speed_20ft_mps") = 7.7167,
           py::arg("mean_wind_mps") = py::none(), py::arg("sigma_mps") = py::none(),
           py::arg("length_scale_m") = py::none(), py::arg("airspeed_floor_mps") = 1.0, py::arg("seed") = 0,
           py::arg("dt_s") = 0.001)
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
