// What Python holds of a planned trajectory (shared by the planning and
// mission bindings).
#pragma once

#include <vector>

#include "urbanflight/core/disturbance.hpp"
#include "urbanflight/planning/trajectory.hpp"

namespace urbanflight::bindings {

// What Python holds: only the used segments and points (a Trajectory has fixed
// capacity, hundreds of kB); planning itself runs in a per-thread scratch Trajectory.
struct PyTrajectory {
  using Segment = Segment;
  using PassedWaypoint = PassedWaypoint;
  using TrajectorySample = TrajectorySample;
  std::vector<Segment> segments;
  std::vector<PassedWaypoint> passed, skipped;
  DisturbanceEstimate disturbance;
  PlannerDiagnostics diagnostics;
  double duration = 0.0;
  void sample(double t, TrajectorySample* out) const noexcept {
    sample_segments(segments.data(), static_cast<int>(segments.size()), duration, disturbance, t, out);
  }
};

}  // namespace urbanflight::bindings
