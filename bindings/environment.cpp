#include "common.hpp"
#include "urbanflight/environment/occupancy.hpp"
#include "urbanflight/environment/route_search.hpp"

namespace urbanflight::bindings {
namespace {

Eigen::MatrixX3d as_rows(const std::vector<Vec3>& pts) {
  Eigen::MatrixX3d a(Eigen::Index(pts.size()), 3);
  for (std::size_t i = 0; i < pts.size(); ++i) a.row(Eigen::Index(i)) = pts[i].transpose();
  return a;
}

}  // namespace

void init_environment(py::module_& m) {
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
           py::arg("city"), py::arg("resolution_m") = 2.0, py::arg("inflation_m") = 3.0,
           py::arg("ground_clearance_m") = 3.0, py::arg("ceiling_m") = 120.0, py::arg("map_margin_m") = 30.0)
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
      py::arg("map"), py::arg("start"), py::arg("goal"), py::arg("resolution_m") = 4.0,
      py::arg("vertical_resolution_m") = 4.0, py::arg("clearance_weight") = 2.0,
      py::arg("clearance_radius_m") = 12.0,
      "A* with a clearance cost from start to goal, then line-of-sight pruning");
}

}  // namespace urbanflight::bindings
