// Minimum-time coordinated-turn trajectory planner (paper Section IV with the
// corrections of ERRATA 1-9, 19; algorithm and margins: docs/planner.md).
//
// plan() is noexcept, allocates nothing and does bounded work: every search
// is a bisection with a fixed iteration count and every retry loop is capped.
#pragma once

#include <vector>

#include "urbanflight/core/disturbance.hpp"
#include "urbanflight/core/status.hpp"
#include "urbanflight/planning/limits.hpp"
#include "urbanflight/planning/trajectory.hpp"

namespace urbanflight {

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
  // Fill Segment::binding (the limit used most on each segment, PlannerDiagnostics): 65
  // extra flatness evaluations per segment, so off by default.
  bool explain_bindings = false;
  Status validate() const noexcept;
};

// Thread safety: not safe to share; plan() and plan_straight() write the planner's scratch
// storage. Use one Planner per thread (separate instances are fully independent).
class Planner {
 public:
  // Waypoint capacity of a default-constructed planner (any capacity may be given).
  static constexpr int kDefaultMaxWaypoints = 100;

  // Allocates the scratch storage for routes of up to max_waypoints waypoints (the only
  // allocation: plan() allocates nothing); plan() refuses longer routes by name.
  explicit Planner(const PlannerLimits& limits = PlannerLimits{},
                   const PlannerOptions& options = PlannerOptions{},
                   int max_waypoints = kDefaultMaxWaypoints);
  int max_waypoints() const noexcept { return max_waypoints_; }

  // Replace the limits and options (keeps the scratch storage).
  void configure(const PlannerLimits& limits, const PlannerOptions& options) noexcept {
    limits_ = limits;
    options_ = options;
  }
  const PlannerLimits& limits() const noexcept { return limits_; }
  const PlannerOptions& options() const noexcept { return options_; }

  // Plans through waypoints[0..n) starting from `start`. `obstacles` may be null.
  Status plan(const Vec3* waypoints, int n, const StartState& start, const DisturbanceEstimate& disturbance,
              const ObstacleQuery* obstacles, Trajectory* out) noexcept;

  // One straight leg with its minimum-time search and feasibility: from speed v0
  // and acceleration a0 (signed projections along dir, ERRATA 8) to speed vf and
  // zero acceleration over distance d, starting at trajectory time t0.
  Status plan_straight(const Vec3& start, const Vec3& dir, double d, double v0, double a0, double vf,
                       double t0, const DisturbanceEstimate& disturbance, Segment* out) noexcept;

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
    double a_lim = 0.0, j_lim = 0.0, s_lim = 0.0;  // s_lim: snap (snap_profile.hpp)
    double v_cap = 0.0;  // speed cap: max_speed_mps, lowered by a drag model (drag_speed_cap)
  };
  enum class Outcome { kOk, kFail, kRetryTurn, kRetryLeg };

  Outcome build(Trajectory* out, Status* status, int* which) noexcept;

  PlannerLimits limits_;
  PlannerOptions options_;
  // Scratch of one plan() call (fixed capacity, no allocation).
  const DisturbanceEstimate* dist_ = nullptr;
  const ObstacleQuery* obstacles_ = nullptr;
  int max_waypoints_ = kDefaultMaxWaypoints;
  std::vector<Node> nodes_;  // max_waypoints_ + 1 each (allocated at construction)
  std::vector<Leg> legs_;
  std::vector<double> speed_;
  std::vector<int> merged_src_, merged_leg_;  // max_waypoints_ each
  std::vector<double> merged_s_;
  int node_count_ = 0, merged_count_ = 0;
  // Local retries: a retry re-designs only the changed corners and re-emits the route from
  // the first leg whose inputs changed, resuming from the state saved at that leg's start
  // (the legs before it would come out the same).
  struct Resume {
    int segments = 0, passed = 0, skipped = 0;
    double t = 0.0, v_entry = 0.0, a_entry = 0.0, entry_offset = 0.0;
    Vec3 entry = Vec3::Zero(), prev_ev = Vec3::UnitX();
  };
  std::vector<Resume> resume_;      // at the start of each leg's emission (last build)
  std::vector<double> prev_speed_;  // corner speeds of the last build
  std::vector<char> node_dirty_;    // corners to design again
  bool full_build_ = true;
  int dirty_leg_ = 0;                           // first leg whose own limits or turn changed
  int emitted_legs_ = 0;                        // legs whose Resume entry is valid
  int corners_designed_ = 0, legs_solved_ = 0;  // PlannerDiagnostics of the current plan()
  StartState start_{};
  bool start_moving_ = false;
  double start_accel_ = 0.0;
  double start_yaw_ = 0.0;
  Segment lateral_{};
  Segment turn_seg_{};      // the turn being built (build())
  TurnShape turn_shape_{};  // its shape (turn_seg_.turn points here)
  Segment leg_seg_{};       // the straight leg being built (build())
  bool has_lateral_ = false;
  int first_src_skipped_ = -1;
  Vec3 skipped_start_ = Vec3::Zero();
};

}  // namespace urbanflight
