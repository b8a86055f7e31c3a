#include "urbanflight/sim/planned_reference.hpp"

#include <cmath>
#include <utility>

namespace urbanflight {

Status PlannedReference::assign(const Segment* segments, int count, double duration_s,
                                const DisturbanceEstimate& disturbance) {
  if (segments == nullptr || count <= 0)
    return Status::make(StatusCode::kInvalidInput, "trajectory: has no segments");
  URBANFLIGHT_RETURN_IF_ERROR(require_nonnegative("trajectory.duration", duration_s));
  URBANFLIGHT_RETURN_IF_ERROR(disturbance.validate());
  int turns = 0;
  for (int i = 0; i < count; ++i) turns += segments[i].kind == SegmentKind::kTurn;
  // Own storage, turn shapes included (the segments' shapes live in the caller's storage).
  Trajectory copy(count, 1, 1, turns);
  for (int i = 0; i < count; ++i) {
    if (segments[i].kind == SegmentKind::kTurn && segments[i].turn == nullptr)
      return Status::make(StatusCode::kInvalidInput, "trajectory.segments[%d]: a turn without its shape", i);
    copy.push_segment(segments[i]);
  }
  segments_ = std::move(copy);
  duration_s_ = duration_s;
  disturbance_ = disturbance;
  return Status::ok();
}

Status PlannedReference::assign(const Trajectory& trajectory) {
  if (trajectory.segment_count() <= 0)
    return Status::make(StatusCode::kInvalidInput, "trajectory: has no segments");
  return assign(&trajectory.segment(0), trajectory.segment_count(), trajectory.duration(),
                trajectory.disturbance());
}

void PlannedReference::sample_full(double t_s, TrajectorySample* out) const noexcept {
  if (segments_.segment_count() == 0) {
    *out = TrajectorySample{};
    return;
  }
  sample_segments(&segments_.segment(0), segments_.segment_count(), duration_s_, disturbance_, t_s, out);
}

void PlannedReference::sample(double t_s, ReferenceSample* out) const noexcept {
  TrajectorySample s;
  sample_full(t_s, &s);
  *out = ReferenceSample{};
  out->position_m = s.position_m;
  out->velocity_mps = s.velocity_mps;
  out->acceleration_mps2 = s.acceleration_mps2;
  out->jerk_mps3 = s.jerk_mps3;
  out->yaw_rad = s.euler_rad.z();
  const double phi = s.euler_rad.x(), theta = s.euler_rad.y();
  const double c_theta = std::cos(theta);
  // Bounded: the planner keeps the tilt below its limit (< 90 deg).
  out->yaw_rate_radps =
      std::abs(c_theta) > 1e-3
          ? (s.body_rate_radps.y() * std::sin(phi) + s.body_rate_radps.z() * std::cos(phi)) / c_theta
          : 0.0;
  out->has_attitude = true;
  out->euler_rad = s.euler_rad;
  out->body_rate_radps = s.body_rate_radps;
}

}  // namespace urbanflight
