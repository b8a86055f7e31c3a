// The planned trajectory: fixed-capacity segments, the waypoints it passes and
// sampling by differential flatness (eqs. 17-22, ERRATA 9). Sampling is
// noexcept, allocation free and bounded work per call.
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include "urbanflight/core/disturbance.hpp"
#include "urbanflight/core/types.hpp"
#include "urbanflight/planning/profiles.hpp"

namespace urbanflight {

enum class SegmentKind : int {
  kStraight = 0,           // p(t) = start + s(t) dir, quintic or S-curve s(t)
  kTurn = 1,               // coordinated turn P- -> P+ at constant speed
  kHoverYaw = 2,           // at rest, yaw (and heading reference) in place
  kLateralCorrection = 3,  // 3-axis min-jerk primitive from an off-track start
};
const char* to_string(SegmentKind k) noexcept;

// How the body x axis is chosen (the e_v of eq. 20 in e2 = e3 x e_v / |...|).
enum class HeadingMode : int {
  kLegDirection = 0,  // e_v = dir: zero side-slip on a straight leg, defined at rest
  kVelocity = 1,      // e_v = v / |v| (turns)
  kBlended = 2,       // e_v = (v + beta(|v|) dir) / |...|, beta = 0 for |v| >= 0.1 m/s
  kYawProfile = 3,    // e_v from a bang-coast-bang yaw (and elevation) profile (hover, vertical legs)
};

// Sub-intervals of the bank-in phase. The knots include the bank switch times t1 and t2
// (3 intervals on each bang phase and 2 on the coast, or 4 on each bang phase without a
// coast): each heading piece then interpolates a smooth part of the profile, so the flown
// roll acceleration stays with the bank profile's (bank_knot_times).
constexpr int kTurnKnots = 8;

// Turn geometry in the plane of (P-, P, P+): u = h_in, w the in-plane normal
// towards h_out; heading theta measured from u towards w.
struct TurnShape {
  Vec3 u = Vec3::UnitX(), w = Vec3::UnitY();
  double speed_mps = 0.0;
  double turn_angle_rad = 0.0;         // Delta, heading change
  double corner_distance_m = 0.0;      // L = |P- P| = |P P+|
  double bank_rad = 0.0;               // phi* reached at the end of the bank-in
  BangCoastBang bank;                  // bank-in profile
  double hold_s = 0.0;                 // half of the circular-arc time
  double half_s = 0.0;                 // bank.t3 + hold_s
  double arc_rate_radps = 0.0;         // heading rate on the arc, a_n / v
  double knot_t[kTurnKnots + 1] = {};  // knot times of the bank-in (bank_knot_times)
  PolyPiece theta[kTurnKnots];         // heading on each bank-in knot interval (C2 Hermite quintic)
  double knot_x[kTurnKnots + 1] = {}, knot_y[kTurnKnots + 1] = {};  // in-plane position from P-
  double theta_end_bank = 0.0;
  // Cached trig of the shape (sampling cost): cos/sin of theta_end_bank and the
  // bisector direction (-sin(Delta/2), cos(Delta/2)) the second half is mirrored about.
  double cos_end_bank = 1.0, sin_end_bank = 0.0;
  double bisector_u = 0.0, bisector_w = 1.0;
  // In-plane position on bank-in knot interval k relative to knot k: quintic Hermite
  // pieces matching the position, v (cos, sin)(theta) and its rate at both knots
  // (finalize_turn_positions; sampling cost), on the intervals without a bank switch
  // (position_piece[k]). Elsewhere sampling integrates v (cos, sin)(theta) by
  // quadrature from the knot.
  bool position_piece[kTurnKnots] = {};
  PolyPiece pos_x[kTurnKnots], pos_y[kTurnKnots];
};

// A PlannerLimits field as a check bounds it (PlannerDiagnostics, refusal messages).
// kAirBodyRate: the air-relative body rate |omega - R^T omega_c| (eq. 11) against
// max_body_rate_radps; kConditioning: the attitude's |e3 x e_v| floor (0.05).
enum class LimitId : int {
  kNone = 0,
  kSpeed,
  kAccel,
  kJerk,
  kThrustMax,
  kThrustMin,
  kTilt,
  kBodyRate,
  kAirBodyRate,
  kRollAccel,
  kYawRate,
  kYawAccel,
  kConditioning,
  kNotFinite
};
// The PlannerLimits field name ("max_jerk_mps3", ...).
const char* to_string(LimitId l) noexcept;

struct Segment {
  SegmentKind kind = SegmentKind::kStraight;
  HeadingMode heading = HeadingMode::kLegDirection;
  double t0_s = 0.0, t1_s = 0.0;
  Vec3 start_m = Vec3::Zero(), end_m = Vec3::Zero();
  Vec3 dir = Vec3::UnitX();  // straight: leg direction; blended: fallback heading
  Profile1D profile;         // straight: s(t)
  PolyPiece axis[3];         // lateral correction: per-axis quintic of the offset from start_m
  // kTurn: the turn's shape, in the turn pool of the Trajectory holding the segment (push_segment
  // copies it there; the planner points it at its scratch while it builds); null on every other
  // kind. Only turns carry a shape, so a trajectory's size scales with its turns. A Segment copied
  // out of a Trajectory points into that Trajectory's pool: valid while it lives and is not
  // re-planned (copy the Trajectory, or compact(), to keep one).
  const TurnShape* turn = nullptr;
  // kYawProfile: e_v = cos(el) [cos psi, sin psi, 0] + sin(el) z, (psi, el) = (psi0, el0) + sigma (dpsi, del)
  double yaw0_rad = 0.0, dyaw_rad = 0.0, el0_rad = 0.0, del_rad = 0.0;
  BangCoastBang yaw_profile;  // of the angle max(|dpsi|, |del|); sigma = x / that angle
  // kYawProfile, hover yaw: e_v += (1 - sigma) ev_offset0 + sigma ev_offset1, fixed offsets
  // along the hover thrust axis at t0 and t1 (zero elsewhere). They do not change the
  // attitude at the ends, but make e_v there the neighbours' own heading reference (scaled),
  // so the body rate is continuous at both junctions also while the thrust axis turns.
  Vec3 ev_offset0 = Vec3::Zero(), ev_offset1 = Vec3::Zero();
  // The limit used most on this segment and its use (value / checked bound, <= 1), from 65
  // uniform points; kNone unless PlannerOptions::explain_bindings.
  LimitId binding = LimitId::kNone;
  double binding_use = 0.0;

  double duration() const noexcept { return t1_s - t0_s; }
};

// Kinds of passed points.
enum class WaypointKind : int { kOriginal = 0, kTurnEntry = 1, kTurnExit = 2, kStart = 3, kJoin = 4 };

struct PassedWaypoint {
  Vec3 position_m = Vec3::Zero();
  double time_s = 0.0;
  int source_index = -1;  // index in the input waypoints (the corner for P-/P+), -1 for none
  WaypointKind kind = WaypointKind::kOriginal;
};

// What one plan() did (as ruckig's output parameter reports its calculation).
struct PlannerDiagnostics {
  int attempts = 0;           // builds of the route: 1 + the retries below
  int turn_retries = 0;       // a turn rebuilt with a lower bank or as a stop
  int leg_retries = 0;        // a straight leg rebuilt with lower acceleration and jerk
  int clearance_retries = 0;  // a blocked turn turned into a stop (obstacles)
  // Work over all attempts: retries are local (only the changed corners are designed again
  // and the route is re-emitted from the first changed leg), so these stay ~ the route's size.
  int corners_designed = 0;     // corner designs (max_turn_speed searches or cache hits)
  int legs_solved = 0;          // straight-leg minimum-time solves
  double compute_time_s = 0.0;  // wall time of plan() (steady clock)
  bool bindings = false;        // Segment::binding filled (PlannerOptions::explain_bindings)
};

struct TrajectorySample {
  Vec3 position_m = Vec3::Zero();
  Vec3 velocity_mps = Vec3::Zero();
  Vec3 acceleration_mps2 = Vec3::Zero();
  Vec3 jerk_mps3 = Vec3::Zero();
  Quat attitude = Quat::Identity();         // world_q_body
  Vec3 euler_rad = Vec3::Zero();            // roll, pitch, yaw (ZYX)
  Vec3 body_rate_radps = Vec3::Zero();      // omega in FLU body axes
  Vec3 air_body_rate_radps = Vec3::Zero();  // omega_a = omega - R^T omega_c_hat (eq. 11)
  double thrust_mps2 = 0.0;                 // f_bar, eq. (18)
  double tilt_rad = 0.0;
  double heading_conditioning = 1.0;  // |e3 x e_v|: attitude well defined when away from 0
  int segment_index = 0;
};

// Storage: segments (small headers), a pool of turn shapes (one per turn segment) and the
// passed / skipped points, each of a capacity fixed at construction.
// Thread safety: the const queries (sample, segment, duration, ...) may run concurrently
// from several threads; filling a Trajectory (Planner::plan) must not overlap them. Copies
// (copy construction and assignment, compact()) get their own turn pool and are independent.
class Trajectory {
 public:
  // Default capacities (enough for Planner's default of 100 waypoints).
  static constexpr int kDefaultMaxSegments = 512;
  static constexpr int kDefaultMaxPassed = 512;
  static constexpr int kDefaultMaxSkipped = 128;
  static constexpr int kDefaultMaxTurns = 128;  // a turn also skips its corner point

  // Allocates the storage (the only allocation: filling and sampling allocate nothing).
  explicit Trajectory(int max_segments = kDefaultMaxSegments, int max_passed = kDefaultMaxPassed,
                      int max_skipped = kDefaultMaxSkipped, int max_turns = kDefaultMaxTurns);
  Trajectory(const Trajectory& other);
  Trajectory& operator=(const Trajectory& other);
  Trajectory(Trajectory&&) noexcept = default;  // the storage moves: segments keep their shapes
  Trajectory& operator=(Trajectory&&) noexcept = default;
  ~Trajectory() = default;
  // Capacities for a route of n waypoints planned by Planner (at most 3 segments per
  // waypoint: hover yaw, leg, turn; the start primitive; 2 passed and 1 skipped points each;
  // at most one turn per waypoint).
  static Trajectory for_waypoints(int n) { return Trajectory(3 * n + 8, 2 * n + 8, n + 8, n + 2); }
  // A copy holding exactly the used entries (allocates; what a holder of a finished
  // trajectory keeps, e.g. the Python binding).
  Trajectory compact() const;
  int segment_capacity() const noexcept { return static_cast<int>(segments_.size()); }
  int passed_capacity() const noexcept { return static_cast<int>(passed_.size()); }
  int skipped_capacity() const noexcept { return static_cast<int>(skipped_.size()); }
  int turn_capacity() const noexcept { return static_cast<int>(turns_.size()); }
  // Bytes of the object and its storage at its capacities.
  std::size_t memory_bytes() const noexcept;

  double duration() const noexcept { return duration_s_; }
  int segment_count() const noexcept { return segment_count_; }
  const Segment& segment(int i) const noexcept { return segments_[i]; }
  // Turn shapes in use, in the order of their turn segments.
  int turn_count() const noexcept { return turn_count_; }
  const TurnShape* turn(int i) const noexcept { return &turns_[i]; }
  int passed_count() const noexcept { return passed_count_; }
  const PassedWaypoint& passed(int i) const noexcept { return passed_[i]; }
  int skipped_count() const noexcept { return skipped_count_; }
  // Corner points the turns cut (and an original start point the vehicle is not at).
  const PassedWaypoint& skipped(int i) const noexcept { return skipped_[i]; }
  const DisturbanceEstimate& disturbance() const noexcept { return disturbance_; }
  const PlannerDiagnostics& diagnostics() const noexcept { return diagnostics_; }

  // t in [0, duration()] (clamped outside). Never NaN for a planned trajectory.
  void sample(double t, TrajectorySample* out) const noexcept;
  void sample(const double* t, int n, TrajectorySample* out) const noexcept;

  void clear() noexcept;
  // Builders used by the planner; false when full. A turn segment's shape (s.turn, not null) is
  // copied into the turn pool and the stored segment points at the copy.
  bool push_segment(const Segment& s) noexcept;
  bool push_passed(const PassedWaypoint& w) noexcept;
  bool push_skipped(const PassedWaypoint& w) noexcept;
  void set_disturbance(const DisturbanceEstimate& d) noexcept { disturbance_ = d; }
  void set_diagnostics(const PlannerDiagnostics& d) noexcept { diagnostics_ = d; }
  // Keeps the first segments / passed / skipped entries (the planner's local retries).
  void truncate(int segments, int passed, int skipped) noexcept;
  Segment& back() noexcept { return segments_[segment_count_ - 1]; }
  Segment& segment_mut(int i) noexcept { return segments_[i]; }

 private:
  // No storage at all: only for compact(), which then allocates each pool once at its size.
  struct NoStorage {};
  explicit Trajectory(NoStorage) noexcept {}
  // Copies o's entries and capacities (compact: capacities = the used counts, at least 1) and
  // points the copied turn segments into this pool (allocates).
  void copy_from(const Trajectory& o, bool compact);

  double duration_s_ = 0.0;
  int segment_count_ = 0, passed_count_ = 0, skipped_count_ = 0, turn_count_ = 0;
  std::vector<Segment> segments_;
  std::vector<TurnShape> turns_;
  std::vector<PassedWaypoint> passed_, skipped_;
  DisturbanceEstimate disturbance_{};
  PlannerDiagnostics diagnostics_{};
};

// Samples a segment sequence sorted by t0_s (what Trajectory::sample does; also
// used by holders that keep only the used segments, e.g. the Python binding).
void sample_segments(const Segment* segments, int count, double duration_s, const DisturbanceEstimate& d,
                     double t, TrajectorySample* out) noexcept;

// Kinematics of one segment at local time t (position to jerk, and the heading
// reference e_v with its rate). Used by sampling and by the planner's checks.
struct Kinematics {
  Vec3 p, v, a, j, ev, ev_dot;
};
void segment_kinematics(const Segment& s, double t_local, Kinematics* k) noexcept;
// Attitude, rates and thrust by flatness (eqs. 17-22) at absolute time tau of
// the disturbance clock.
void flatness(const Kinematics& k, const DisturbanceEstimate& d, double tau, TrajectorySample* out) noexcept;

}  // namespace urbanflight
