// Whole-trajectory obstacle clearance (docs/planner.md "Obstacle clearance"): every
// segment of a planned trajectory (straight legs, turns, hover-yaw, the replanning
// primitives) is covered by sets the obstacle query's swept tests can prove free:
//
//   straight, hover-yaw   p(t) = start + s(t) dir lies on the segment
//                         start + [min s, max s] dir (Bernstein bounds of the profile
//                         pieces): one exact swept_segment_free test;
//   lateral correction    per-axis quintic: on each time piece the Bernstein
//                         coefficients bound every axis, so the piece lies in that box;
//   turn                  |p''| = v |theta'| <= A (Bernstein bound of the heading rate),
//                         so on a piece of duration h the path is within A h^2 / 8 of
//                         its chord: the chord's box grown by that (plus 1 mm for the
//                         sampled positions' approximation, ~1e-8 m).
//
// Nothing is sampled: a query that says every set is free proves the whole path free.
// The pieces are cut so that each box extends at most about swept_piece_m() along the
// path. Allocation-free, noexcept, bounded (at most kMaxPiecesPerSegment pieces per
// segment; longer segments get longer, still conservative, pieces). Free functions: no
// state, safe to call from any thread on a query that is.
#pragma once

#include "urbanflight/core/status.hpp"
#include "urbanflight/planning/limits.hpp"
#include "urbanflight/planning/trajectory.hpp"

namespace urbanflight {

constexpr int kMaxPiecesPerSegment = 100000;
// Added to the chord-deviation bound of a turn piece [m]: covers the difference between
// the sampled turn position and the exact integral of its heading (about 1e-8 m).
constexpr double kTurnPositionSlack_m = 1e-3;

struct ClearanceReport {
  bool clear = true;
  int segment_index = -1;  // first blocked segment
  SegmentKind kind = SegmentKind::kStraight;
  double time_s = 0.0;             // trajectory time at the start of the blocked piece
  Vec3 path_m = Vec3::Zero();      // the path there
  Vec3 obstacle_m = Vec3::Zero();  // the query's blocking point
  // Passed points around the blocked segment: input waypoint indices (-1: the start or a
  // join point, see from_kind / to_kind).
  int from_waypoint = -1, to_waypoint = -1;
  WaypointKind from_kind = WaypointKind::kStart, to_kind = WaypointKind::kOriginal;
  long swept_tests = 0;  // queries made (diagnostics)
};

// Proves one segment clear with q's swept tests; false at the first blocked piece (the
// report says where). The report's time is s.t0_s + the piece's local start.
bool segment_clear(const Segment& s, const ObstacleQuery& q, ClearanceReport* report) noexcept;

// Every segment of t. Ok when all are clear or when q is null or answers no swept test
// (supports_swept() false); otherwise kInfeasible naming the leg, the path point and the
// obstacle ("clearance: ..."), with the details in *report (if not null).
Status check_clearance(const Trajectory& t, const ObstacleQuery* q,
                       ClearanceReport* report = nullptr) noexcept;

}  // namespace urbanflight
