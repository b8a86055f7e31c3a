// Occupancy of a city for route search and the planner's obstacle query: a
// 2.5-D height map of the buildings grown by the vehicle's radius plus a
// margin (the inflation), with a ground clearance floor and a ceiling.
//
// A cell is blocked up to the highest inflated roof that reaches any part of
// it, so the map is conservative: a point the map calls free is at least
// `inflation_m` from every building. Polygon footprints are rasterised
// exactly (a cell is blocked iff its closed square is within inflation_m of
// the footprint); box footprints by the cell-centre test against inflation +
// half the cell diagonal (a superset). The column is blocked from the ground
// up, also under a building with min_height_m > 0 (2.5-D, conservative).
// Queries are allocation-free; a built map is safe to share across threads.
#pragma once

#include <vector>

#include "urbanflight/core/status.hpp"
#include "urbanflight/environment/city.hpp"

namespace urbanflight {

struct OccupancyParams {
  double resolution_m = 2.0;        // horizontal cell size
  double inflation_m = 3.0;         // vehicle radius + safety margin
  double ground_clearance_m = 3.0;  // lowest free altitude
  double ceiling_m = 120.0;         // highest free altitude
  double map_margin_m = 30.0;       // the map extends this far beyond the city's footprint
  Status validate() const noexcept;
};

// Thread safety: after build(), every query is const and may run concurrently; build() must
// not overlap queries.
class OccupancyMap {
 public:
  OccupancyMap() = default;

  // Rasterises the city (allocates once).
  Status build(const City& city, const OccupancyParams& params);

  // Blocked: inside an inflated building, below the ground clearance, above
  // the ceiling, non-finite, or outside the map.
  bool occupied(const Vec3& p) const noexcept;
  // Free along the closed straight segment: swept_segment_free without the location.
  bool segment_free(const Vec3& a, const Vec3& b) const noexcept;
  // Exact swept test of the closed segment [a, b] (occupancy_swept.cpp): every cell whose
  // closed footprint the segment's ground projection touches is checked at the segment's
  // lowest altitude over that cell, and the segment stays within the floor, the ceiling
  // and the map. A degenerate segment is a point. On false, *obstacle_m (if not null) is
  // the blocking cell's centre at its inflated top (or the point below the floor, above
  // the ceiling or outside the map).
  bool swept_segment_free(const Vec3& a, const Vec3& b, Vec3* obstacle_m = nullptr) const noexcept;
  // The closed axis-aligned box [lo, hi] is free: every cell it overlaps is topped below
  // lo.z, lo.z >= the floor, hi.z <= the ceiling, inside the map. *obstacle_m as above.
  bool box_free(const Vec3& lo, const Vec3& hi, Vec3* obstacle_m = nullptr) const noexcept;
  // Free over the whole triangle (a, b, c), interior included (the planner's
  // corner triangles).
  bool triangle_free(const Vec3& a, const Vec3& b, const Vec3& c) const noexcept;

  // Inflated obstacle top over (x, y) [m]; +inf outside the map.
  double blocked_height_m(double x, double y) const noexcept;

  const OccupancyParams& params() const noexcept { return params_; }
  int nx() const noexcept { return nx_; }
  int ny() const noexcept { return ny_; }
  const Vec2& min_xy_m() const noexcept { return min_xy_; }
  Vec2 max_xy_m() const noexcept { return min_xy_ + params_.resolution_m * Vec2(nx_, ny_); }
  // Row-major (ix * ny + iy) inflated heights.
  const std::vector<double>& heights_m() const noexcept { return heights_; }
  bool built() const noexcept { return nx_ > 0; }

 private:
  int cell_index(double x, double y) const noexcept;  // -1 outside

  OccupancyParams params_{};
  Vec2 min_xy_ = Vec2::Zero();
  int nx_ = 0, ny_ = 0;
  std::vector<double> heights_;
};

}  // namespace urbanflight
