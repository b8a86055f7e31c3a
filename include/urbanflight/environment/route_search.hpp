// Waypoints through a city: A* on a 3-D lattice over an OccupancyMap with a
// clearance cost, then line-of-sight pruning to a short list of waypoints
// (the paper's Section VII step before trajectory generation).
//
// Edge cost = length x (1 + clearance_weight x max(0, 1 - d / clearance_radius_m)),
// d the horizontal distance from the edge's end node to the nearest blocked node
// at its altitude; the Euclidean heuristic is admissible since the factor is >= 1.
// Not a real-time path: it allocates its search arrays on every call.
#pragma once

#include <vector>

#include "urbanflight/core/status.hpp"
#include "urbanflight/environment/occupancy.hpp"

namespace urbanflight {

struct RouteSearchParams {
  double resolution_m = 4.0;           // lattice step, horizontal
  double vertical_resolution_m = 4.0;  // lattice step, vertical
  double clearance_weight = 2.0;       // extra cost per metre flown close to obstacles
  double clearance_radius_m = 12.0;    // clearance below this is penalised
  long max_expansions = 3'000'000;     // bound on the search
  Status validate() const noexcept;
};

struct RouteSearchResult {
  std::vector<Vec3> raw_path_m;   // lattice path, start and goal included
  std::vector<Vec3> waypoints_m;  // after line-of-sight pruning, start and goal included
  long expansions = 0;
  double raw_length_m = 0.0;
  double pruned_length_m = 0.0;
};

// Fails with kInvalidInput when start or goal is blocked (inside an inflated
// building, below the ground clearance, above the ceiling or off the map), and
// with kInfeasible when the goal cannot be reached (enclosed) or the search
// exhausts max_expansions.
Status find_route(const OccupancyMap& map, const Vec3& start_m, const Vec3& goal_m,
                  const RouteSearchParams& params, RouteSearchResult* out);

// Greedy line-of-sight pruning: from each kept point, jump to the farthest
// later point still visible along a free segment.
void prune_line_of_sight(const OccupancyMap& map, const std::vector<Vec3>& path,
                         std::vector<Vec3>* waypoints);

}  // namespace urbanflight
