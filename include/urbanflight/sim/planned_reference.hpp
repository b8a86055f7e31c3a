// The planner's trajectory as the tracking controller's reference: the closed
// loop samples the C++ segments directly (no tabulation, no Python sampling).
// Position to jerk come from the segments; yaw and yaw rate from the planned
// attitude (flatness, eqs. 17-22), yaw rate by the ZYX kinematics
//   psi' = (q sin phi + r cos phi) / cos theta.
#pragma once

#include <vector>

#include "urbanflight/control/reference.hpp"
#include "urbanflight/core/disturbance.hpp"
#include "urbanflight/core/status.hpp"
#include "urbanflight/planning/trajectory.hpp"

namespace urbanflight {

// Thread safety: sample() and sample_full() are const and may run concurrently; assign()
// must not overlap them.
class PlannedReference final : public ReferenceTrajectory {
 public:
  PlannedReference() = default;
  // Copies the used segments and their turn shapes (allocates once); sample() does not allocate.
  Status assign(const Trajectory& trajectory);
  Status assign(const Segment* segments, int count, double duration_s,
                const DisturbanceEstimate& disturbance);

  double duration() const override { return duration_s_; }
  void sample(double t_s, ReferenceSample* out) const noexcept override;
  // The full planned sample (attitude, thrust, ...) at t.
  void sample_full(double t_s, TrajectorySample* out) const noexcept;
  int segment_count() const noexcept { return segments_.segment_count(); }

 private:
  Trajectory segments_{1, 1, 1, 1};  // the used segments and their turn shapes
  double duration_s_ = 0.0;
  DisturbanceEstimate disturbance_{};
};

}  // namespace urbanflight
