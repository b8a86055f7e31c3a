// A city of axis-aligned box buildings standing on flat ground (z = 0), ENU.
//
// The wind fields (wind/urban.hpp) and, later, the planners' occupancy grids
// are built on it. Construction may allocate; every query is allocation-free
// and O(number of buildings), which is a few hundred at most.
#pragma once

#include <cstdint>
#include <vector>

#include "urbanflight/core/status.hpp"
#include "urbanflight/core/types.hpp"

namespace urbanflight {

using Vec2 = Eigen::Vector2d;

struct Building {
  Vec2 centre_xy_m = Vec2::Zero();
  Vec2 half_size_xy_m = Vec2::Constant(5.0);  // half extents along x (east) and y (north)
  double height_m = 10.0;                      // roof height above the ground

  Status validate() const noexcept;
  // Horizontal distance from the footprint outline (0 inside the footprint).
  double footprint_distance_m(double x, double y) const noexcept;
};

struct CityBounds {
  Vec2 min_xy_m = Vec2::Zero();
  Vec2 max_xy_m = Vec2::Zero();
  double max_height_m = 0.0;
};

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
  // (roof included; below ground counts as inside only under a building).
  bool contains(const Vec3& position_m, double margin_m = 0.0) const noexcept;
  // Highest roof over (x, y); 0 over the streets.
  double height_at(double x_m, double y_m) const noexcept;
  // Exact Euclidean distance from position to the nearest building box
  // [footprint] x [0, height]; 0 inside one; +infinity for an empty city.
  double distance_to_nearest_building(const Vec3& position_m) const noexcept;

 private:
  std::vector<Building> buildings_;
  CityBounds bounds_;
};

}  // namespace urbanflight
