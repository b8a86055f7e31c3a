// Planner inputs: the limits the trajectory respects, the start state and the
// obstacle query (docs/planner.md).
#pragma once

#include <cmath>
#include <limits>

#include "urbanflight/core/status.hpp"
#include "urbanflight/core/types.hpp"
#include "urbanflight/vehicle/vehicle_params.hpp"

namespace urbanflight {

// Control authority PlannerLimits::from_vehicle leaves to the tracking controller
// (docs/planner.md, "Defaults that track"). The planner plans *at* the limits it is
// given; a trajectory at the vehicle's own tilt, thrust and rate limits leaves the
// controller nothing to reject the drag and the gusts the plan did not model. A value
// type: safe to share across threads (read-only).
struct TrackingMargins {
  double tilt_reserve_rad = 0.17453292519943295;  // 10 deg: planned tilt <= vehicle tilt - this
  double thrust_fraction = 0.7;                   // planned thrust <= this x the rotors' total thrust
  double rate_fraction = 0.8;  // of the body rate, roll/pitch and yaw rate/acceleration limits
  double max_speed_mps = 9.0;  // cruise speed cap (the unmodelled drag grows with its square)

  // No reserve: the vehicle's own limits and PlannerLimits' default speed cap (15 m/s).
  static TrackingMargins none() noexcept {
    TrackingMargins m;
    m.tilt_reserve_rad = 0.0;
    m.thrust_fraction = 1.0;
    m.rate_fraction = 1.0;
    m.max_speed_mps = 15.0;
    return m;
  }
  // Names the first wrong field: tilt reserve in [0, pi/2), fractions in (0, 1], speed cap
  // >= 0.001 m/s (infinity: none). The limits they give are checked by PlannerLimits::validate.
  Status validate() const noexcept;
};

// Limits of the simplified model (eqs. 3-4) with f_bar and omega as inputs.
struct PlannerLimits {
  double min_thrust_mps2 = 0.0;              // f_min of eq. (10), mass-normalised
  double max_thrust_mps2 = 2.0 * kGravity;   // f_max of eq. (10)
  double max_tilt_rad = 0.7853981633974483;  // 45 deg, angle of e3 from the vertical
  double max_body_rate_radps = 3.0;          // eq. (11), Euclidean norm of omega and of omega_a
  double max_roll_accel_radps2 = 6.0;        // tau_max of eq. (12) (torque limit / roll inertia)
  double max_yaw_rate_radps = 1.0;
  double max_yaw_accel_radps2 = 2.0;
  // Optional caps; infinity means none.
  double max_speed_mps = 15.0;  // cruise speed cap (S1000: 16 m/s, docs/planner.md)
  double max_accel_mps2 = std::numeric_limits<double>::infinity();  // along a straight leg
  double max_jerk_mps3 = std::numeric_limits<double>::infinity();   // along a straight leg

  // Thrust range from the rotors, tilt/rate limits from the vehicle, less the margins
  // (default: TrackingMargins{}, a reserve for the tracking controller; TrackingMargins::none()
  // for the vehicle's own limits). max_thrust = thrust_fraction x the rotors' total,
  // max_tilt = vehicle tilt - tilt_reserve, the four rate/acceleration limits x rate_fraction,
  // max_speed = the margins' cap; min thrust and the optional caps are not reduced. Check the
  // margins with TrackingMargins::validate and the result with validate().
  static PlannerLimits from_vehicle(const VehicleParams& p,
                                    const TrackingMargins& margins = TrackingMargins{}) noexcept;
  // Names the first wrong field: max thrust below g cannot hover, tilt in [0.001 rad, 90 deg),
  // rate, acceleration, speed and jerk limits >= 0.001 (SI units; smaller is no vehicle).
  Status validate() const noexcept;
};

// The state the trajectory starts from (ENU). It may be moving and off the
// line to the next waypoint; the trajectory starts exactly at it.
struct StartState {
  Vec3 position_m = Vec3::Zero();
  Vec3 velocity_mps = Vec3::Zero();
  Vec3 acceleration_mps2 = Vec3::Zero();
  double yaw_rad = 0.0;  // honoured when starting at rest (yaw in place first)

  static StartState at_rest(const Vec3& p, double yaw_rad) noexcept {
    StartState s;
    s.position_m = p;
    s.yaw_rad = yaw_rad;
    return s;
  }
  // The default start of a plan through p, next, ...: at rest at p facing the horizontal
  // direction to `next` (no yaw in place before the first leg); yaw 0 when `next` is
  // straight above or below p, or the direction is not finite.
  static StartState facing(const Vec3& p, const Vec3& next) noexcept {
    const Vec3 h = next - p;
    const double d = std::hypot(h.x(), h.y());
    return at_rest(p, (std::isfinite(d) && d > 1e-9) ? std::atan2(h.y(), h.x()) : 0.0);
  }
  Status validate() const noexcept;
};

// Obstacle query used to keep corner triangles and the whole trajectory free. Implementations must be
// real-time safe (the planner calls them from plan(), which is noexcept).
class ObstacleQuery {
 public:
  virtual ~ObstacleQuery() = default;
  // True when the closed triangle (a, b, c) contains no obstacle.
  virtual bool triangle_free(const Vec3& a, const Vec3& b, const Vec3& c) const noexcept = 0;
  // True when p is outside every obstacle.
  virtual bool point_free(const Vec3& p) const noexcept = 0;

  // Swept tests for the whole-trajectory clearance (planning/clearance.hpp,
  // docs/planner.md "Obstacle clearance"). A query that answers them says so with
  // supports_swept(); the planner then proves every segment clear with them. The
  // defaults (callback queries) answer nothing, and only the corner triangles and
  // points are checked. On false, *obstacle_m (if not null) receives a point of the
  // obstacle that blocks.
  virtual bool supports_swept() const noexcept { return false; }
  // Exact: true when the closed segment [a, b] meets no obstacle.
  virtual bool swept_segment_free(const Vec3& a, const Vec3& b, Vec3* obstacle_m) const noexcept {
    (void)a, (void)b, (void)obstacle_m;
    return true;
  }
  // Conservative: true only when the closed axis-aligned box [lo, hi] holds no obstacle.
  virtual bool box_free(const Vec3& lo, const Vec3& hi, Vec3* obstacle_m) const noexcept {
    (void)lo, (void)hi, (void)obstacle_m;
    return true;
  }
  // Largest extent along the path of one box on a curved segment [m] (the check's
  // resolution; a fraction of the query's cell size).
  virtual double swept_piece_m() const noexcept { return 0.5; }
};

}  // namespace urbanflight
