// Snap-limited straight-leg profiles (issue 11, continuous body rates; docs/planner.md
// "Snap-limited straight legs"): speed changes with zero acceleration and zero jerk at both
// ends, |s''| <= A, |s'''| <= J, |s''''| <= S, so that a leg that starts and ends with
// a = j = 0 joins its neighbours (turns, hover, other legs) with continuous position,
// velocity, acceleration and jerk (C3), hence continuous body rates.
//
// The acceleration of such a speed change is itself a time-optimal rest-to-rest motion:
// a(t) goes from 0 to the peak a_p and back with |a'| <= J and |a''| <= S, covering the
// "distance" int a dt = |dv|. That is the classical 7-phase jerk-limited profile applied to
// a (speed A, acceleration J, jerk S in its own terms), in closed form. The position pieces
// have constant snap (quartics).
//
// Free functions, noexcept, no allocation; the structs are plain values (safe to share
// across threads when not written).
#pragma once

#include "urbanflight/planning/profiles.hpp"

namespace urbanflight {

// Change of speed v_a -> v_b: snap +-S for t_s, constant jerk for t_j, snap -+S for t_s
// (acceleration up to a_p), constant acceleration a_p for t_a, then the mirror image
// (acceleration back to 0). All times >= 0.
struct SnapVelocityChange {
  double t_s = 0.0, t_j = 0.0, t_a = 0.0;
  double snap = 0.0;    // signed snap of the first phase (sign of v_b - v_a)
  double a_peak = 0.0;  // |a| on the constant-acceleration phase (signed with snap)
  double duration() const noexcept { return 2.0 * (2.0 * t_s + t_j) + t_a; }
};

// Time-optimal (for the given limits) snap-limited speed change. A, J, S > 0.
SnapVelocityChange snap_velocity_change(double v_a, double v_b, double A, double J, double S) noexcept;
// Its distance: the acceleration is symmetric in time, so the speed is point-symmetric
// about the midpoint and the distance is (v_a + v_b) / 2 times the duration.
double snap_velocity_change_distance(double v_a, double v_b, double A, double J, double S) noexcept;
// Appends its pieces (up to 7 quartics) starting from position s and speed v_a; false when
// the profile is full.
bool append_snap_velocity_change(Profile1D* p, const SnapVelocityChange& c, double s, double v_a) noexcept;

// Constant-snap piece from (s, v, a, j) with snap over duration.
PolyPiece quartic_piece(double duration, double s, double v, double a, double j, double snap) noexcept;

// Largest v' >= v reachable from v (equivalently: from which v can still be reached)
// within distance d: the root of snap_velocity_change_distance(v, v', A, J, S) = d
// (safeguarded secant, bounded iterations; the result never needs more than d).
double snap_reach_speed(double v, double d, double A, double J, double S) noexcept;

// Accelerate / cruise / decelerate over distance d: v0 -> vc -> vf with snap-limited speed
// changes, vc as high as v_cap and d allow (vc >= max(v0, vf)). False when even
// vc = max(v0, vf) needs more than d, or the profile is full. v0, vf >= 0.
bool snap_scurve_profile(double d, double v0, double vf, double v_cap, double A, double J, double S,
                         Profile1D* p) noexcept;

// An accelerating (or decelerating) start: the acceleration a0 (jerk 0) brought to zero with
// |s'''| <= J and |s''''| <= S (snap -sign(a0) S for t_s, constant jerk for t_j, snap back
// for t_s: half of the acceleration profile of snap_velocity_change), so that a speed change
// can follow from rest in acceleration and jerk. Under a jerk limit J alone the speed changes
// by at least a0^2 / (2 J) on the way; the snap ramps add a0 J / (2 S) (the acceleration is
// point-symmetric about its midpoint: the change is a0 / 2 times the duration).
struct SnapAccelSettle {
  double t_s = 0.0, t_j = 0.0;
  double snap = 0.0;  // signed snap of the first phase (-sign(a0))
  double a0 = 0.0;
  double duration() const noexcept { return 2.0 * t_s + t_j; }
  double speed_change() const noexcept { return 0.5 * a0 * duration(); }
};
SnapAccelSettle snap_accel_settle(double a0, double J, double S) noexcept;

// snap_scurve_profile from an accelerating start (s, s', s'', s''') = (0, v0, a0, 0): the
// settle of a0 first (snap_accel_settle), then the S-curve from its end speed, v_cap raised to
// that speed when it is above (the speed the start forces). False when the settle needs more
// than d, ends at a negative speed, or the S-curve does not fit. a0 = 0: snap_scurve_profile.
bool snap_scurve_profile_from(double d, double v0, double a0, double vf, double v_cap, double A, double J,
                              double S, Profile1D* p) noexcept;

// The C3 fallback of a straight leg (docs/planner.md, "C3 quintic fallback"): two quintic
// pieces of T / 2 each from (s, s', s'', s''') = (0, v0, a0, 0) to (d, vf, 0, 0), joined with
// continuous s to s''' at T / 2 (12 coefficients, 8 end and 4 junction conditions: unique,
// in closed form). Unlike the min-jerk quintic its end jerk is zero, so it joins its
// neighbours (and a turn's entry) with continuous jerk. False (nothing appended) when T <= 0
// or the profile is full.
bool c3_quintic_profile(double T, double v0, double a0, double d, double vf, Profile1D* out) noexcept;

}  // namespace urbanflight
