// What Python holds of a planned trajectory (shared by the planning and
// mission bindings).
#pragma once

#include <utility>

#include "urbanflight/core/disturbance.hpp"
#include "urbanflight/planning/trajectory.hpp"

namespace urbanflight::bindings {

// What Python holds: a compact copy (Trajectory::compact: the used segments, turn shapes and
// points only; a planner's Trajectory has fixed capacity); planning itself runs in a
// per-thread scratch Trajectory.
struct PyTrajectory {
  // Takes the compact copy over (a move: no storage of its own to allocate first).
  explicit PyTrajectory(Trajectory&& t) noexcept : traj(std::move(t)) {}
  Trajectory traj;
  void sample(double t, TrajectorySample* out) const noexcept { traj.sample(t, out); }
};

}  // namespace urbanflight::bindings
