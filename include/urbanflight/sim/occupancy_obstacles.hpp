// The occupancy map as the planner's obstacle query: a corner triangle is
// free when the inflated height map leaves all of it free (so every turn stays
// at least the inflation away from the buildings). Real-time safe: the map's
// queries allocate nothing.
#pragma once

#include "urbanflight/environment/occupancy.hpp"
#include "urbanflight/planning/limits.hpp"

namespace urbanflight {

class OccupancyObstacles final : public planning::ObstacleQuery {
 public:
  explicit OccupancyObstacles(const OccupancyMap* map) noexcept : map_(map) {}
  bool triangle_free(const Vec3& a, const Vec3& b, const Vec3& c) const noexcept override {
    return map_ == nullptr || map_->triangle_free(a, b, c);
  }
  bool point_free(const Vec3& p) const noexcept override { return map_ == nullptr || !map_->occupied(p); }

 private:
  const OccupancyMap* map_;
};

}  // namespace urbanflight
