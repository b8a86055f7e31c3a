// What Python holds of a planned trajectory (shared by the planning and
// mission bindings).
#pragma once

#include "urbanflight/core/disturbance.hpp"
#include "urbanflight/planning/trajectory.hpp"

namespace urbanflight::bindings {

// What Python holds: a compact copy (Trajectory::compact: the used segments, turn shapes and
// points only; a planner's Trajectory has fixed capacity); planning itself runs in a
// per-thread scratch Trajectory.
struct PyTrajectory {
  Trajectory traj{1, 1, 1, 1};
  void sample(double t, TrajectorySample* out) const noexcept { traj.sample(t, out); }
};

}  // namespace urbanflight::bindings
