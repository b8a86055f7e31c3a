// The occupancy map as the planner's obstacle query: a corner triangle is
// free when the inflated height map leaves all of it free, and the swept tests
// prove the whole trajectory at least the inflation away from the buildings.
// Real-time safe: the map's queries allocate nothing. Safe to share across
// threads (const queries of a map nobody rebuilds meanwhile).
#pragma once

#include "urbanflight/environment/occupancy.hpp"
#include "urbanflight/planning/limits.hpp"

namespace urbanflight {

class OccupancyObstacles final : public ObstacleQuery {
 public:
  explicit OccupancyObstacles(const OccupancyMap* map) noexcept : map_(map) {}
  bool triangle_free(const Vec3& a, const Vec3& b, const Vec3& c) const noexcept override {
    return map_ == nullptr || map_->triangle_free(a, b, c);
  }
  bool point_free(const Vec3& p) const noexcept override { return map_ == nullptr || !map_->occupied(p); }
  // The swept tests of the whole-trajectory clearance (planning/clearance.hpp).
  bool supports_swept() const noexcept override { return map_ != nullptr && map_->built(); }
  bool swept_segment_free(const Vec3& a, const Vec3& b, Vec3* obstacle_m) const noexcept override {
    return map_ == nullptr || map_->swept_segment_free(a, b, obstacle_m);
  }
  bool box_free(const Vec3& lo, const Vec3& hi, Vec3* obstacle_m) const noexcept override {
    return map_ == nullptr || map_->box_free(lo, hi, obstacle_m);
  }
  // A quarter cell: a box on a curved piece overlaps at most the cells within a quarter
  // cell of the path (docs/planner.md "Obstacle clearance").
  double swept_piece_m() const noexcept override {
    return map_ == nullptr ? 0.5 : 0.25 * map_->params().resolution_m;
  }

 private:
  const OccupancyMap* map_;
};

}  // namespace urbanflight
