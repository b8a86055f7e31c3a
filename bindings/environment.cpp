// Bindings of the environment: the City (box and polygon buildings), its occupancy map and
// the A* route search. Thin: argument conversion and validation messages only.
#include <cmath>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "common.hpp"
#include "urbanflight/environment/city.hpp"
#include "urbanflight/environment/occupancy.hpp"
#include "urbanflight/environment/route_search.hpp"

namespace urbanflight::bindings {
namespace {

Eigen::MatrixX3d as_rows(const std::vector<Vec3>& pts) {
  Eigen::MatrixX3d a(Eigen::Index(pts.size()), 3);
  for (std::size_t i = 0; i < pts.size(); ++i) a.row(Eigen::Index(i)) = pts[i].transpose();
  return a;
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
  DoubleArray a = to_array(obj, "buildings");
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
  DoubleArray a = to_array(obj, field.c_str());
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

}  // namespace

void init_environment(py::module_& m) {
  py::class_<City, std::shared_ptr<City>>(
      m, "City",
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
  m.def(
      "default_city", []() { return std::make_shared<City>(City::default_city()); },
      "The deterministic ~400 m x 400 m test city (docs/wind.md)");

  py::class_<OccupancyMap>(m, "OccupancyMap",
                           "2.5-D inflated height map of a City for route search and obstacle queries.\n\n"
                           "Thread safety: immutable after construction; safe to share across threads "
                           "(plan() and find_route() read it with the GIL released).")
      .def(py::init([](py::handle city_obj, py::handle resolution_m, py::handle inflation_m,
                       py::handle ground_clearance_m, py::handle ceiling_m, py::handle map_margin_m) {
             const City& city = to_ref<City>(city_obj, "city", "an urbanflight.environment.City");
             OccupancyParams p;
             p.resolution_m = to_double(resolution_m, "resolution_m");
             p.inflation_m = to_double(inflation_m, "inflation_m");
             p.ground_clearance_m = to_double(ground_clearance_m, "ground_clearance_m");
             p.ceiling_m = to_double(ceiling_m, "ceiling_m");
             p.map_margin_m = to_double(map_margin_m, "map_margin_m");
             OccupancyMap map;
             check(map.build(city, p));
             return map;
           }),
           py::arg("city"), py::arg("resolution_m") = OccupancyParams{}.resolution_m,
           py::arg("inflation_m") = OccupancyParams{}.inflation_m,
           py::arg("ground_clearance_m") = OccupancyParams{}.ground_clearance_m,
           py::arg("ceiling_m") = OccupancyParams{}.ceiling_m,
           py::arg("map_margin_m") = OccupancyParams{}.map_margin_m)
      .def(
          "occupied",
          [](const OccupancyMap& map, py::handle points) -> py::object {
            bool single = false;
            auto pts = to_points(points, "points", &single);
            const double* d = pts.data();
            py::array_t<bool> out(pts.shape(0));
            auto o = out.mutable_unchecked<1>();
            for (py::ssize_t i = 0; i < pts.shape(0); ++i)
              o(i) = map.occupied(Vec3(d[3 * i], d[3 * i + 1], d[3 * i + 2]));
            if (single) return py::bool_(o(0));
            return std::move(out);
          },
          py::arg("points"), "True where blocked; a bool for (3,), an (N,) array for (N, 3)")
      .def(
          "segment_free",
          [](const OccupancyMap& map, py::handle a, py::handle b) {
            return map.segment_free(to_vec3(a, "a"), to_vec3(b, "b"));
          },
          py::arg("a"), py::arg("b"))
      .def(
          "triangle_free",
          [](const OccupancyMap& map, py::handle a, py::handle b, py::handle c) {
            return map.triangle_free(to_vec3(a, "a"), to_vec3(b, "b"), to_vec3(c, "c"));
          },
          py::arg("a"), py::arg("b"), py::arg("c"))
      .def_property_readonly(
          "heights_m",
          [](const OccupancyMap& map) {
            Eigen::MatrixXd h(map.nx(), map.ny());
            for (int i = 0; i < map.nx(); ++i)
              for (int j = 0; j < map.ny(); ++j) h(i, j) = map.heights_m()[std::size_t(i) * map.ny() + j];
            return h;
          },
          "inflated obstacle tops, indexed [ix, iy]")
      .def_property_readonly("min_xy_m", [](const OccupancyMap& map) { return Vec2(map.min_xy_m()); })
      .def_property_readonly("max_xy_m", [](const OccupancyMap& map) { return Vec2(map.max_xy_m()); })
      .def_property_readonly("resolution_m",
                             [](const OccupancyMap& map) { return map.params().resolution_m; })
      .def_property_readonly("inflation_m", [](const OccupancyMap& map) { return map.params().inflation_m; });

  py::class_<RouteSearchResult>(m, "RouteSearchResult", "A* lattice path and its pruned waypoints")
      .def_property_readonly("waypoints", [](const RouteSearchResult& r) { return as_rows(r.waypoints_m); })
      .def_property_readonly("raw_path", [](const RouteSearchResult& r) { return as_rows(r.raw_path_m); })
      .def_readonly("expansions", &RouteSearchResult::expansions)
      .def_readonly("raw_length_m", &RouteSearchResult::raw_length_m)
      .def_readonly("pruned_length_m", &RouteSearchResult::pruned_length_m);

  m.def(
      "find_route",
      [](py::handle map_obj, py::handle start, py::handle goal, py::handle resolution_m,
         py::handle vertical_resolution_m, py::handle clearance_weight, py::handle clearance_radius_m) {
        const OccupancyMap& map = to_ref<OccupancyMap>(map_obj, "map", "an urbanflight.OccupancyMap");
        RouteSearchParams p;
        p.resolution_m = to_double(resolution_m, "resolution_m");
        p.vertical_resolution_m = to_double(vertical_resolution_m, "vertical_resolution_m");
        p.clearance_weight = to_double(clearance_weight, "clearance_weight");
        p.clearance_radius_m = to_double(clearance_radius_m, "clearance_radius_m");
        const Vec3 s = to_vec3(start, "start"), g = to_vec3(goal, "goal");
        RouteSearchResult r;
        Status st;
        {
          py::gil_scoped_release release;
          st = find_route(map, s, g, p, &r);
        }
        check(st);
        return r;
      },
      py::arg("map"), py::arg("start"), py::arg("goal"),
      py::arg("resolution_m") = RouteSearchParams{}.resolution_m,
      py::arg("vertical_resolution_m") = RouteSearchParams{}.vertical_resolution_m,
      py::arg("clearance_weight") = RouteSearchParams{}.clearance_weight,
      py::arg("clearance_radius_m") = RouteSearchParams{}.clearance_radius_m,
      "A* with a clearance cost from start to goal, then line-of-sight pruning");
}

}  // namespace urbanflight::bindings
