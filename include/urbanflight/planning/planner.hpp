// Minimum-time coordinated-turn trajectory planner (paper Section IV with the
// corrections of ERRATA 1-9, 19; algorithm and margins: docs/planner.md).
//
// plan() is noexcept, allocates nothing and does bounded work: every search
// is a bisection with a fixed iteration count and every retry loop is capped.
#pragma once

#include "urbanflight/core/disturbance.hpp"
#include "urbanflight/core/status.hpp"
#include "urbanflight/planning/limits.hpp"
#include "urbanflight/planning/trajectory.hpp"

namespace urbanflight::planning {

struct PlannerOptions {
  // Feasibility is checked at fixed sample points against the limits shrunk by
  // this fraction, which covers the variation between the points.
  double limit_margin = 0.02;
  // Relative bracket width at which the minimum-time bisections stop.
  double time_tolerance = 1e-3;
  // Turning angles above this are served by stop, yaw in place, go.
  double max_turn_angle_rad = 150.0 * kPi / 180.0;
  // Legs closer than this to the vertical fly in vertical-flight mode (fixed yaw); every
  // other leg flies side-slip free. 5 deg: the side-slip-free heading is ill-defined as the
  // horizontal speed vanishes, its yaw-rate demand grows as 1 / sin(angle from the vertical)
  // (docs/planner.md, "Vertical flight").
  double vertical_cone_rad = 5.0 * kPi / 180.0;
  // A turn may use at most this fraction of each adjacent leg.
  double corner_fraction = 0.5;
  // Long legs accelerate / cruise / decelerate with jerk-limited pieces (beyond
  // the paper); false: the paper's single quintic per leg.
  bool use_scurve = true;
  Status validate() const noexcept;
};

// Thread safety: not safe to share; plan() and plan_straight() write the planner's scratch
// storage. Use one Planner per thread (separate instances are fully independent).
class Planner {
 public:
  static constexpr int kMaxWaypoints = 100;

  explicit Planner(const PlannerLimits& limits = PlannerLimits{},
                   const PlannerOptions& options = PlannerOptions{}) noexcept
      : limits_(limits), options_(options) {}

  // Replace the limits and options (keeps the scratch storage).
  void configure(const PlannerLimits& limits, const PlannerOptions& options) noexcept {
    limits_ = limits;
    options_ = options;
  }
  const PlannerLimits& limits() const noexcept { return limits_; }
  const PlannerOptions& options() const noexcept { return options_; }

  // Plans through waypoints[0..n) starting from `start`. `obstacles` may be null.
  Status plan(const Vec3* waypoints, int n, const StartState& start,
              const DisturbanceEstimate& disturbance, const ObstacleQuery* obstacles,
              Trajectory* out) noexcept;

  // One straight leg with its minimum-time search and feasibility: from speed v0
  // and acceleration a0 (signed projections along dir, ERRATA 8) to speed vf and
  // zero acceleration over distance d, starting at trajectory time t0.
  Status plan_straight(const Vec3& start, const Vec3& dir, double d, double v0, double a0,
                       double vf, double t0, const DisturbanceEstimate& disturbance,
                       Segment* out) noexcept;

 private:
  struct Node {
    Vec3 p = Vec3::Zero();
    int source = -1;
    bool stop = true;
    double turn_angle = 0.0;
    Vec3 w = Vec3::UnitY();
    double l_max = 0.0;
    double v_turn_max = 0.0;
    TurnShape shape{};  // the turn at v_turn_max (max_turn_speed designs it)
    double bank_scale = 1.0;
    double an_max = 0.0;  // normal acceleration the turn may use (thrust and tilt, every direction)
    bool forced_stop = false;
  };
  struct Leg {
    Vec3 h = Vec3::UnitX();
    double d = 0.0;
    bool vertical = false;
    double accel_scale = 1.0;
    double a_lim = 0.0, j_lim = 0.0;
  };
  enum class Outcome { kOk, kFail, kRetryTurn, kRetryLeg };

  Outcome build(Trajectory* out, Status* status, int* which) noexcept;

  PlannerLimits limits_;
  PlannerOptions options_;
  // Scratch of one plan() call (fixed capacity, no allocation).
  const DisturbanceEstimate* dist_ = nullptr;
  const ObstacleQuery* obstacles_ = nullptr;
  Node nodes_[kMaxWaypoints + 1];
  Leg legs_[kMaxWaypoints + 1];
  double speed_[kMaxWaypoints + 1] = {};
  int merged_src_[kMaxWaypoints] = {};
  int merged_leg_[kMaxWaypoints] = {};
  double merged_s_[kMaxWaypoints] = {};
  int node_count_ = 0, merged_count_ = 0;
  StartState start_{};
  bool start_moving_ = false;
  double start_accel_ = 0.0;
  double start_yaw_ = 0.0;
  Segment lateral_{};
  Segment turn_seg_{};  // the turn being built (build())
  Segment leg_seg_{};   // the straight leg being built (build())
  bool has_lateral_ = false;
  int first_src_skipped_ = -1;
  Vec3 skipped_start_ = Vec3::Zero();
};

}  // namespace urbanflight::planning
