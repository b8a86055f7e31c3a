// Internals of the planner shared by its source files (turns.cpp, straight.cpp,
// primitives.cpp, checks.cpp, planner.cpp): the checked limits, the thrust geometry,
// turn design, straight legs, start primitives and the segment checks. Not installed;
// not part of the API. Everything here is noexcept and allocation free; the functions
// are pure (safe to call concurrently) unless they write through an out pointer.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "trajectory_internal.hpp"
#include "urbanflight/planning/planner.hpp"

namespace urbanflight::internal {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kGlX[4] = {0.0694318442029737, 0.3300094782075719, 0.6699905217924281, 0.9305681557970263};
constexpr double kGlW[4] = {0.1739274225687269, 0.3260725774312731, 0.3260725774312731, 0.1739274225687269};
// Attitude is rejected where |e3 x e_v| falls below this (e_v nearly along the thrust).
constexpr double kMinConditioning = 0.05;

// The limits the sampled checks use: shrunk by the margin (docs/planner.md).
struct Checks {
  double f_min, f_max, cos_tilt, rate;
  // Kinematic caps (|a|, |j|; infinity: none) and the angular ones: |(alpha_x, alpha_y)|,
  // |omega_z|, |alpha_z| in body axes (docs/planner.md, "Limits").
  double accel, jerk, roll_accel, yaw_rate, yaw_accel;
};

// Step of the central difference of the body rate that gives the angular acceleration at
// a check point (error delta^2 / 6 times the angular jerk's derivative: negligible).
constexpr double kAlphaStepS = 1e-4;

inline Checks make_checks(const PlannerLimits& l, double m) noexcept {
  Checks c;
  // A thrust floor of a quarter of hover keeps attitude authority: near zero
  // thrust the body rate |j_perp| / f_bar spikes between any fixed check points.
  c.f_min = std::max(l.min_thrust_mps2 * (1.0 + m), 0.25 * kGravity);
  c.f_max = l.max_thrust_mps2 * (1.0 - m);
  c.cos_tilt = std::cos(l.max_tilt_rad * (1.0 - m));
  c.rate = l.max_body_rate_radps * (1.0 - m);
  c.accel = l.max_accel_mps2 * (1.0 - m);
  c.jerk = l.max_jerk_mps3 * (1.0 - m);
  c.roll_accel = l.max_roll_accel_radps2 * (1.0 - m);
  c.yaw_rate = l.max_yaw_rate_radps * (1.0 - m);
  c.yaw_accel = l.max_yaw_accel_radps2 * (1.0 - m);
  return c;
}

inline bool state_ok(const Kinematics& k, const FlatState& s, const Checks& c) noexcept {
  if (!(s.thrust_mps2 >= c.f_min && s.thrust_mps2 <= c.f_max)) return false;
  if (!(s.cos_tilt >= c.cos_tilt)) return false;
  const double r2 = c.rate * c.rate;
  if (!(s.body_rate_radps.squaredNorm() <= r2)) return false;
  if (!(s.air_body_rate_radps.squaredNorm() <= r2)) return false;
  if (!(s.heading_conditioning >= kMinConditioning)) return false;
  return all_finite(k.p) && all_finite(k.v);
}

// Thrust vector admissible: |f| in [f_min, f_max] and within the tilt cone.
inline bool thrust_ok(const Vec3& f, const Checks& c) noexcept {
  const double n = f.norm();
  return n >= c.f_min && n <= c.f_max && f.z() >= n * c.cos_tilt;
}

inline Vec3 thrust_offset(const DisturbanceEstimate& d, double tau) noexcept {
  return -gravity_enu() - d.drag_accel_at(tau);  // q = -g - s_v: f = a + q
}

// The thrust vector f = a - g - s of flatness (eq. 17) at velocity v, acceleration a and
// heading reference e_v, with d's drag: held (a + thrust_offset) or, with a drag model, at the
// air velocity v - w_hat and the attitude f gives (the fixed point of flatness_core).
inline Vec3 thrust_vector_at(const DisturbanceEstimate& d, double tau, const Vec3& v, const Vec3& a,
                             const Vec3& ev) noexcept {
  if (!d.has_drag_model()) return a + thrust_offset(d, tau);
  Kinematics k;
  k.p = Vec3::Zero();
  k.v = v;
  k.a = a;
  k.j = Vec3::Zero();
  k.ev = ev;
  k.ev_dot = Vec3::Zero();
  FlatState fs;
  flatness_core(k, d, tau, &fs);
  return fs.thrust_mps2 * fs.world_R_body.col(2);
}
// q = f - a at zero acceleration: what thrust_offset is for a held drag.
inline Vec3 thrust_offset_at(const DisturbanceEstimate& d, double tau, const Vec3& v,
                             const Vec3& ev) noexcept {
  return thrust_vector_at(d, tau, v, Vec3::Zero(), ev);
}
// The heading reference the drag model of a leg along h is evaluated with (its body x axis;
// a fixed one near the vertical, where h would be along the thrust).
inline Vec3 drag_heading(const Vec3& h) noexcept { return std::abs(h.z()) < 0.95 ? h : Vec3(Vec3::UnitX()); }
// Search range of the drag speed caps [m/s] (an infinite speed cap is searched up to it).
constexpr double kDragSpeedSearchMps = 100.0;
// Share of the rest's acceleration authority a leg keeps at its drag speed cap.
constexpr double kDragAuthorityShare = 0.5;
// Largest share of a leg's rate-derived jerk budget the drag model's rate may take
// (leg_limits: beyond it the leg's acceleration limit is lowered).
constexpr double kDragRateShare = 0.5;
// The largest speed along h, up to v_cap, at which d's drag model at zero acceleration leaves
// the leg kDragAuthorityShare of the acceleration authority it has at rest (accel_limit);
// v_cap without a model (drag_speed_cap, straight.cpp; docs/planner.md "Drag at the planned
// air velocity").
double drag_speed_cap(const Checks& c, const DisturbanceEstimate& d, const Vec3& h, double v_cap) noexcept;

// Smallest positive root of A a^2 + B a + C where the quadratic (positive at 0)
// turns negative; infinity when it never does.
inline double first_exit(double A, double B, double C) noexcept {
  if (std::abs(A) < 1e-14) return B < 0.0 ? -C / B : kInf;
  const double disc = B * B - 4.0 * A * C;
  if (disc < 0.0) return kInf;
  const double sq = std::sqrt(disc);
  const double r1 = (-B - sq) / (2.0 * A), r2 = (-B + sq) / (2.0 * A);
  const double lo = std::min(r1, r2), hi = std::max(r1, r2);
  if (lo > 0.0) return lo;
  if (hi > 0.0) return hi;
  return kInf;
}

// Largest a >= 0 such that f = +-a h + q stays admissible (thrust range, tilt
// cone): closed-form exits of the sphere |f| = f_max, the ball |f| = f_min and
// the cone f_z = |f| cos(tilt) along the line.
// Largest a >= 0 such that f = a g + q stays admissible along the unit direction g (q
// admissible): the first exit of the ray from the sphere, the ball and the cone.
inline double ray_exit(const Vec3& g, const Vec3& q, const Checks& c) noexcept {
  const double c2 = c.cos_tilt * c.cos_tilt;
  const double hq = g.dot(q), qq = q.squaredNorm();
  double a = first_exit(-1.0, -2.0 * hq, c.f_max * c.f_max - qq);      // inside the f_max sphere
  a = std::min(a, first_exit(1.0, 2.0 * hq, qq - c.f_min * c.f_min));  // outside the f_min ball
  a = std::min(a, first_exit(g.z() * g.z() - c2, 2.0 * (g.z() * q.z() - c2 * hq),
                             q.z() * q.z() - c2 * qq));  // inside the tilt cone
  return a;
}

inline double accel_limit(const Vec3& h, const Vec3& q, const Checks& c) noexcept {
  if (!thrust_ok(q, c)) return 0.0;
  const double best = std::min(ray_exit(h, q, c), ray_exit(-h, q, c));
  return std::max(0.0, best * (1.0 - 1e-9));
}

inline double yaw_of(const Vec3& v) noexcept { return std::atan2(v.y(), v.x()); }

inline Vec3 horizontal_heading(double yaw) noexcept { return Vec3(std::cos(yaw), std::sin(yaw), 0.0); }

// ---- limits named in refusals and diagnostics (explain.cpp) ----------------------

using Limit = LimitId;
inline const char* limit_field(Limit l) noexcept { return to_string(l); }
const char* limit_unit(Limit l) noexcept;
// The use of one limit at one time: value against the checked bound (use = value / bound,
// or bound / value for the thrust floor and the conditioning).
struct LimitUse {
  Limit limit = Limit::kNone;
  double use = 0.0, value = 0.0, bound = 0.0, t = 0.0;
};
// The kinematic caps a segment is held to (speed: the cap or the start speed if larger).
struct KinematicCaps {
  double speed, accel, jerk;
};
// The most used limit of a segment over `points` uniform points (each limit of the checks,
// the angular accelerations by a central difference of the body rate).
LimitUse explain_segment(const Segment& seg, const DisturbanceEstimate& d, const Checks& c,
                         const KinematicCaps& caps, int points = 257) noexcept;
// kInfeasible: "<field>: <what> needs <value> <unit> > <bound> (<field> = <limit>, limit_margin m)",
// followed by "; <detail>" when detail is given (where the value was found).
Status refusal(const LimitUse& u, const char* what, const PlannerLimits& l, double margin,
               const char* detail = nullptr) noexcept;

// Which constraint of the admissible thrust set (range, tilt cone) limits the acceleration
// along +-h from q: the one active at the nearer exit of the two rays.
inline Limit thrust_binding(const Vec3& h, const Vec3& q, const Checks& c) noexcept {
  Vec3 f = q;
  if (thrust_ok(q, c)) {
    const double ap = ray_exit(h, q, c), am = ray_exit(-h, q, c);
    f = ap <= am ? Vec3(q + ap * h) : Vec3(q - am * h);
  }
  const double n = f.norm();
  const double over = n / c.f_max, under = c.f_min / std::max(n, 1e-300);
  const double tilt = (1.0 - f.z() / std::max(n, 1e-300)) / std::max(1.0 - c.cos_tilt, 1e-300);
  if (over >= under && over >= tilt) return Limit::kThrustMax;
  return under >= tilt ? Limit::kThrustMin : Limit::kTilt;
}
// Which limit bounds a leg's acceleration and jerk (leg_limits).
struct LegBinding {
  Limit accel = Limit::kNone, jerk = Limit::kNone;
};

// ---- turns (turns.cpp) ----------------------------------------------------------

// Normal acceleration a turn in the plane (u, w) with turning angle delta may use: the
// normal direction sweeps n(theta) = cos(theta) w - sin(theta) u, theta in [0, delta], and
// along each direction the thrust f = a n + q stays admissible for every a up to the ray's
// exit. The minimum over 33 directions, times 0.995 for the variation between them (the
// exit distance changes by far less than 0.5 % per delta / 32 of direction except near a
// tangency with the thrust floor, which the turn checks then catch). Unlike a fixed cap
// (0.9 x 0.75 g), it lets a level turn bank to the tilt limit when thrust allows it.
double turn_normal_accel(const Vec3& u, const Vec3& w, double delta, const Vec3& q, const Checks& c) noexcept;

struct TurnLimits {
  double bank_cap;     // phi_max for this corner [rad]
  double rate_budget;  // body-rate budget [rad/s]
  double roll_accel;   // tau_max [rad/s^2]
  double yaw_rate;     // heading-rate cap [rad/s]
  double yaw_accel;    // heading-acceleration cap [rad/s^2]
  double jerk;         // |j| cap [m/s^3] (infinity: none)
  // Trig that does not depend on the trial speed (set with the corner's turn angle).
  double tan_bank_cap;                  // tan(bank_cap)
  double tan_half, sin_half, cos_half;  // of delta / 2
};

void set_turn_trig(double delta, TurnLimits* tl) noexcept;
// Turn at speed v for turning angle delta (ERRATA 3-5); false when none.
bool design_turn(double delta, double v, const TurnLimits& tl, TurnShape* s) noexcept;
// Largest speed up to v_hi whose turn fits within l_max; *best_shape the turn at it.
double max_turn_speed(double delta, double l_max, double v_hi, const TurnLimits& tl,
                      TurnShape* best_shape) noexcept;

// ---- straight legs (straight.cpp) -----------------------------------------------

// Largest v' >= v reachable from v (or that can still slow to v) within distance d.
double reach_speed(double v, double d, double a, double j) noexcept;
// Acceleration, jerk and snap limits along dir over the time window [t0, t1] of the
// disturbance clock.
void leg_limits(const PlannerLimits& limits, const Checks& c, const DisturbanceEstimate& disturbance,
                const Vec3& dir, double t0, double t1, double* a_out, double* j_out, double* s_out,
                LegBinding* why = nullptr) noexcept;
// One straight leg, minimum time with every check (Planner::plan_straight and the build);
// a refusal names the limit and `what` (the leg).
Status solve_straight(const PlannerLimits& limits_, const PlannerOptions& options_, const Vec3& start,
                      const Vec3& dir, double d, double v0, double a0, double vf, double t0,
                      const DisturbanceEstimate& disturbance, double a_cap, double j_cap, double s_cap,
                      const char* what, Segment* out) noexcept;

// ---- segment checks (checks.cpp) ------------------------------------------------

// Largest normalised use of a limit at one point (<= 1: admissible); 2 when
// the attitude is ill defined or a value is not finite.
double limit_use(const Kinematics& k, const FlatState& s, const Checks& c) noexcept;
// Use of the angular-acceleration limits from body rates at two times (their difference
// over dt): |(alpha_x, alpha_y)| / roll_accel and |alpha_z| / yaw_accel.
double alpha_use(const Vec3& w0, const Vec3& w1, double dt, const Checks& c) noexcept;
// Golden-section search for the largest limit use on [a, b]; the fixed check
// points can straddle a sharp peak (low thrust makes |j_perp| / f_bar spike).
template <class F>
double refine_peak(F&& use_at, double a, double b, int iterations) noexcept {
  constexpr double kR = 0.6180339887498949;
  double x1 = b - kR * (b - a), x2 = a + kR * (b - a);
  double f1 = use_at(x1), f2 = use_at(x2);
  double best = std::max(f1, f2);
  for (int i = 0; i < iterations; ++i) {
    if (f1 > f2) {
      b = x2, x2 = x1, f2 = f1;
      x1 = b - kR * (b - a);
      f1 = use_at(x1);
    } else {
      a = x1, x1 = x2, f1 = f2;
      x2 = a + kR * (b - a);
      f2 = use_at(x2);
    }
    best = std::max({best, f1, f2});
  }
  return best;
}
// Largest fraction of any limit used at time t of the segment.
double segment_limit_use(const Segment& seg, const DisturbanceEstimate& d, const Checks& c,
                         double t) noexcept;
// segment_limit_use and the angular accelerations by a central difference of the body rate.
double segment_full_use(const Segment& seg, const DisturbanceEstimate& d, const Checks& c, double t) noexcept;
// Any segment at uniform points, refined around the most used one.
bool verify_uniform(const Segment& seg, const DisturbanceEstimate& d, const Checks& c, int points) noexcept;
// A turn at its bank switch times, knots and uniform points, refined at the most used one.
bool verify_turn(const Segment& seg, const DisturbanceEstimate& d, const Checks& c) noexcept;

// ---- proven between-check bounds (checks.cpp; docs/planner.md "Between check points") ----

// On an interval where |f(t) - chord(t)| <= eps (the chord between the thrust vectors fa
// and fb at its ends; eps = S h^2 / 8 for |f''| <= S over a length h): true when the thrust
// range and the tilt cone of c hold at every point of the interval.
bool thrust_chord_ok(const Vec3& fa, const Vec3& fb, double eps, const Checks& c) noexcept;
// Upper bounds of |a|, |j| and |snap| (= |f''| while the drag estimate is affine in time)
// over [ta, tb] (segment-local) of a turn of duration T, from the exact ranges of the
// heading's derivatives on its knot pieces; [ta, tb] inside one interval of
// turn_bound_grid.
struct TurnIntervalBounds {
  double accel = 0.0, jerk = 0.0, snap = 0.0;
};
// knot_max (optional): the largest first, second and third derivative of theta over each whole
// knot piece (the same values, computed once per turn).
TurnIntervalBounds turn_interval_bounds(const TurnShape& s, double ta, double tb, double T,
                                        const double (*knot_max)[3] = nullptr) noexcept;
// The turn's between-check grid: the bank-in knots, the arc in pieces of at most T / 31
// (at most kTurnArcPieces), mirrored; returns the number of points (<= kTurnBoundGrid).
constexpr int kTurnArcPieces = 32;
constexpr int kTurnBoundGrid = 2 * (kTurnKnots + 1 + kTurnArcPieces);
int turn_bound_grid(const TurnShape& s, double T, double* grid) noexcept;
// Thrust range, tilt, and in turns the acceleration and jerk caps, proven between the check
// points of turns, hover yaw and the start primitives (chord bounds, intervals halved up to
// 4 times); true for straight legs (held by their own bounds).
bool between_ok(const Segment& seg, const DisturbanceEstimate& d, const Checks& c) noexcept;

// ---- start / replanning primitives (primitives.cpp) -----------------------------

// min_span: the profile covers at least this angle (a slower profile that still ends exactly
// at ev_to; hover_toward uses it to make the end heading consistent with the end time).
Segment hover_segment(const Vec3& p, const Vec3& ev_from, const Vec3& ev_to, double t0,
                      const PlannerLimits& l, double margin, double scale = 1.0 - 1e-3,
                      double min_span = 0.0) noexcept;
// The heading reference of a hover at trajectory time t that gives the same attitude as ev:
// ev's part perpendicular to the hover thrust axis e3(t) (e2 = e3 x e_v is unchanged), so
// a steep leg direction becomes a well-conditioned, nearly horizontal one (docs/planner.md,
// "Vertical flight"). ev itself when ev is (nearly) along e3.
Vec3 hover_heading(const Vec3& ev, const DisturbanceEstimate& d, double t) noexcept;
// The hover yaw at p from time t0 whose heading reference goes from ev_from's hover heading
// at t0 to ev_to's at its end time (a fixed point of the end time, bounded iterations).
Segment hover_toward(const Vec3& p, const Vec3& ev_from, const Vec3& ev_to, double t0,
                     const DisturbanceEstimate& d, const PlannerLimits& l, double margin,
                     double scale) noexcept;
// The 3-axis min-jerk primitive from the full start state (ERRATA 8) to
// (target, v_target, 0) over T.
void lateral_primitive(const StartState& st, const Vec3& target, const Vec3& v_target, double T,
                       Segment* s) noexcept;
// Speed, acceleration and jerk of a lateral primitive within the caps of l at every time
// (not only at check points; the speed cap raised to the start speed v_start, as on a
// straight leg): sampled values plus a bound of the change between the samples.
bool primitive_kinematics_ok(const Segment& seg, const PlannerLimits& l, double v_start) noexcept;
// The replanning primitive's checks (dense heading screen, uniform points, refinement).
bool verify_primitive(const Segment& seg, const DisturbanceEstimate& d, const Checks& c) noexcept;

// Where the straight-leg planning starts after a start primitive: the first node, its
// speed along the first leg, its input waypoint (-1: none) and the next input waypoint.
struct RouteEntry {
  Vec3 first = Vec3::Zero();
  double first_speed = 0.0;
  int first_src = -1;
  int next = 1;
};
// A moving start off the line waypoints[0] -> waypoints[1] (unit h01; s_p along it, lat
// across it, remaining to waypoints[1]): a 3-axis primitive absorbs the lateral error and
// joins the line at J with speed v_j along it and zero acceleration, or stops first with a
// primitive to rest. Fills *lateral and *entry; kInfeasible when neither works.
Status join_route(const Vec3* waypoints, const StartState& start, const DisturbanceEstimate& disturbance,
                  const PlannerLimits& limits_, const PlannerOptions& options_, const Checks& c,
                  const Vec3& h01, double s_p, double lat, double remaining, Segment* lateral,
                  RouteEntry* entry) noexcept;

}  // namespace urbanflight::internal
