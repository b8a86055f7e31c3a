// A city of buildings standing on flat ground (z = 0), ENU: axis-aligned boxes
// (the simple case) or extruded polygons (an outer ring with holes, from
// GeoJSON or OpenStreetMap footprints; docs/formats.md).
//
// The wind fields (wind/urban.hpp) and the planners' occupancy grids are built
// on it. Construction may allocate; every query is allocation-free and
// O(number of buildings x vertices). A const City is safe to share across
// threads (queries read only).
#pragma once

#include <cstdint>
#include <vector>

#include "urbanflight/core/status.hpp"
#include "urbanflight/core/types.hpp"

namespace urbanflight {

using Vec2 = Eigen::Vector2d;

// A box, or (outer_xy_m not empty) an extruded polygon. For a polygon,
// City::create sets centre_xy_m / half_size_xy_m to the footprint's
// axis-aligned bounding box; every query uses the polygon itself. Rings are
// vertex lists (closing vertex optional, either orientation; even-odd rule),
// and should be simple (the Python readers make them valid with shapely).
struct Building {
  Building() = default;
  // A box: Building{centre, half_size, height}.
  Building(const Vec2& centre, const Vec2& half_size, double height) noexcept
      : centre_xy_m(centre), half_size_xy_m(half_size), height_m(height) {}

  Vec2 centre_xy_m = Vec2::Zero();
  Vec2 half_size_xy_m = Vec2::Constant(5.0);  // half extents along x (east) and y (north)
  double height_m = 10.0;                     // roof height above the ground
  double min_height_m = 0.0;                  // bottom of the solid (OSM min_height; a bridge > 0)
  std::vector<Vec2> outer_xy_m;               // polygon outer ring; empty: the box above
  std::vector<std::vector<Vec2>> holes_xy_m;  // polygon holes (courtyards)

  bool is_polygon() const noexcept { return !outer_xy_m.empty(); }
  Status validate() const noexcept;
  // Inside the footprint (boundary included).
  bool footprint_contains(double x, double y) const noexcept;
  // Horizontal distance from the footprint (0 inside the footprint).
  double footprint_distance_m(double x, double y) const noexcept;
  // Exact distance between the closed rectangle [lo, hi] and the footprint
  // (0 if they touch or overlap).
  double footprint_rect_distance_m(const Vec2& lo, const Vec2& hi) const noexcept;
};

struct CityBounds {
  Vec2 min_xy_m = Vec2::Zero();
  Vec2 max_xy_m = Vec2::Zero();
  double max_height_m = 0.0;
};

// Thread safety: immutable after create(); every query may run concurrently.
class City {
 public:
  City() = default;  // no buildings: open terrain
  // Validates every building (index in the message) and stores them.
  static Status create(std::vector<Building> buildings, City* out);

  // The deterministic test city (docs/wind.md): about 400 m x 400 m centred on
  // the origin, a 5 x 5 grid of blocks separated by 16-24 m streets, 10-60 m
  // buildings, two open squares. The same on every platform.
  static City default_city();

  const std::vector<Building>& buildings() const noexcept { return buildings_; }
  std::size_t size() const noexcept { return buildings_.size(); }
  // Footprint hull of the buildings; all zero for an empty city.
  const CityBounds& bounds() const noexcept { return bounds_; }

  // True if position lies inside a building grown by margin_m on every side
  // (roof included; below ground counts as inside only under a building; a
  // building with min_height_m > 0 is solid only from min_height_m up).
  bool contains(const Vec3& position_m, double margin_m = 0.0) const noexcept;
  // Highest roof over (x, y); 0 over the streets.
  double height_at(double x_m, double y_m) const noexcept;
  // Exact Euclidean distance from position to the nearest building solid
  // [footprint] x [min_height, height]; 0 inside one; +infinity for an empty city.
  double distance_to_nearest_building(const Vec3& position_m) const noexcept;

 private:
  std::vector<Building> buildings_;
  CityBounds bounds_;
};

}  // namespace urbanflight
