// Straight legs: the jerk-limited S-curve profile, the min-jerk quintic fallback
// (eqs. 6-7), their exact and sampled checks, solve_straight and Planner::plan_straight.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "planner_internal.hpp"
#include "snap_profile.hpp"
#include "straight_bounds.hpp"

namespace urbanflight::internal {

// ---- straight legs ------------------------------------------------------------

// Largest v' >= v reachable from v (or that can still slow to v) within distance d:
// solves velocity_change_distance(v, v', a, j) = d in closed form.
double reach_speed(double v, double d, double a, double j) noexcept {
  if (d <= 0.0) return v;
  // Acceleration limit reached (dv >= a^2/j): (2v + dv)/2 (dv/a + a/j) = d, a quadratic in dv.
  const double b = v / a + 0.5 * a / j;
  const double disc = b * b - (2.0 / a) * (v * a / j - d);
  if (disc >= 0.0) {
    const double dv = a * (-b + std::sqrt(disc));
    if (dv >= a * a / j) return v + dv;
  }
  // Otherwise (2v + x^2) x = d sqrt(j) with x = sqrt(dv): a depressed cubic with one real root.
  const double p = 2.0 * v, q = d * std::sqrt(j);
  const double r = std::sqrt(0.25 * q * q + p * p * p / 27.0);
  const double x = std::cbrt(0.5 * q + r) + std::cbrt(0.5 * q - r);
  return v + std::max(0.0, x * x);
}

namespace {

struct StraightCheck {
  const DisturbanceEstimate* dist;
  Checks checks;         // accel / jerk caps infinite here: checked exactly (a_cap, j_cap)
  double v_max;          // speed cap (with the start/end speeds allowed)
  bool require_forward;  // no velocity reversal (ERRATA 7)
  double a_cap = std::numeric_limits<double>::infinity();  // |s''| (with the start's allowed)
  double j_cap = std::numeric_limits<double>::infinity();  // |s'''|
};

// Speed, acceleration and jerk of every piece of a straight profile, exactly: the
// extremes of each polynomial derivative over its piece (max_abs_derivative, closed-form
// isolation of the roots of the next derivative), so the caps hold continuously, with a
// relative slack of 1e-9 (rounding).
bool straight_kinematics_ok(const Segment& seg, const StraightCheck& c) noexcept {
  const double v_lim = c.v_max * (1.0 + 1e-9) + 1e-9;
  for (int i = 0; i < seg.profile.count; ++i) {
    const PolyPiece& pc = seg.profile.pieces[i];
    double lo, hi;
    derivative_range(pc, 1, &lo, &hi);
    if (!(std::max(-lo, hi) <= v_lim)) return false;
    if (c.require_forward && lo < -1e-9) return false;
    if (std::isfinite(c.a_cap) && !(max_abs_derivative(pc, 2) <= c.a_cap * (1.0 + 1e-9))) return false;
    if (std::isfinite(c.j_cap) && !(max_abs_derivative(pc, 3) <= c.j_cap * (1.0 + 1e-9))) return false;
  }
  return true;
}

// The checked limits as the whole-piece bounds take them, and the disturbance of a piece
// that starts at disturbance-clock time tau0.
PieceLimits piece_limits(const Checks& c) noexcept {
  PieceLimits lim;
  lim.f_min = c.f_min;
  lim.f_max = c.f_max;
  lim.cos_tilt = c.cos_tilt;
  lim.rate = c.rate;
  lim.yaw_rate = c.yaw_rate;
  lim.roll_accel = c.roll_accel;
  lim.yaw_accel = c.yaw_accel;
  lim.min_conditioning = kMinConditioning;
  return lim;
}

PieceDisturbance piece_disturbance(const DisturbanceEstimate& d, double tau0, double duration) noexcept {
  PieceDisturbance pd;
  pd.q0 = thrust_offset(d, tau0);
  pd.r = d.drag_accel_rate_mps3;
  pd.wc0 = d.air_angular_velocity_at(tau0);
  pd.wc1 = d.air_angular_velocity_at(tau0 + duration);
  return pd;
}

// Every piece of a straight segment with e_v = dir bounded over its whole interval
// (straight_bounds.hpp: thrust range, tilt cone, conditioning, body and air-relative
// rate, yaw rate, roll/pitch and yaw angular acceleration), against the checked limits.
// This is the between-check bound of straight legs: a leg is accepted only when these
// closed-form bounds hold, so the limits hold at every instant, not only at sample points.
bool bounds_ok(const Segment& seg, const StraightCheck& c) noexcept {
  const DisturbanceEstimate& d = *c.dist;
  const PieceLimits lim = piece_limits(c.checks);
  double t_piece = 0.0;
  for (int i = 0; i < seg.profile.count; ++i) {
    const PolyPiece& pc = seg.profile.pieces[i];
    const PieceDisturbance pd = piece_disturbance(d, d.time_s + seg.t0_s + t_piece, pc.duration_s);
    if (!bound_straight_piece(pc, seg.dir, pd, lim, nullptr)) return false;
    t_piece += pc.duration_s;
  }
  return seg.profile.count > 0;
}

// The fallback of a straight leg over T from (0, v0, a0) to (d, vf, 0): the C3 pair of
// quintics (c3_quintic_profile; zero jerk at both ends) or the paper's single min-jerk
// quintic (eqs. 6-7).
void fallback_profile(double T, double v0, double a0, double d, double vf, bool c3, Profile1D* out) noexcept {
  out->count = 0;
  if (c3 && c3_quintic_profile(T, v0, a0, d, vf, out)) return;
  out->count = 0;
  out->append(quintic_min_jerk(T, 0.0, v0, a0, d, vf, 0.0));
}

// Why a straight candidate fails, as its checks decide it (verify_straight): the exact
// extremes of speed, acceleration and jerk over each piece (straight_kinematics_ok), then for
// e_v = dir the whole-piece bounds' own values (bounds_ok), the sampled explanation for a
// yaw-profile heading. Per limit: its largest use over the pieces (use = value / bound, > 1
// when it fails), the piece it was found on (-1: sampled) and whether it is a whole-piece
// bound; and whether the candidate turns round (ERRATA 7: refused for its own sake).
constexpr int kLimitCount = static_cast<int>(Limit::kNotFinite) + 1;
struct LimitFinding {
  LimitUse use;
  int piece = -1;
  bool from_bound = false;
};
struct StraightFailure {
  LimitFinding per_limit[kLimitCount];
  bool reversal = false;
};

StraightFailure straight_failure(const Segment& seg, const StraightCheck& c, const Checks& sampled) noexcept {
  StraightFailure r;
  auto take = [&](Limit l, double value, double bound, bool lower, double t, int piece, bool is_bound) {
    double u = lower ? bound / std::max(value, 1e-300) : value / bound;
    if (!std::isfinite(value) || std::isnan(u)) u = kInf;
    LimitFinding& f = r.per_limit[static_cast<int>(l)];
    if (u > f.use.use || f.use.limit == Limit::kNone) {
      f.use = LimitUse{l, u, value, bound, t};
      f.piece = piece;
      f.from_bound = is_bound;
    }
  };
  double t_piece = 0.0;
  for (int i = 0; i < seg.profile.count; ++i) {
    const PolyPiece& pc = seg.profile.pieces[i];
    double lo, hi;
    derivative_range(pc, 1, &lo, &hi);
    if (c.require_forward && lo < -1e-9) r.reversal = true;
    take(Limit::kSpeed, std::max(-lo, hi), c.v_max, false, t_piece, i, false);
    if (std::isfinite(c.a_cap))
      take(Limit::kAccel, max_abs_derivative(pc, 2), c.a_cap, false, t_piece, i, false);
    if (std::isfinite(c.j_cap))
      take(Limit::kJerk, max_abs_derivative(pc, 3), c.j_cap, false, t_piece, i, false);
    t_piece += pc.duration_s;
  }
  // (A drag model: the leg was checked at points, and is explained by sampling too.)
  if (seg.heading != HeadingMode::kLegDirection || c.dist->has_drag_model()) {
    const LimitUse u = explain_segment(seg, *c.dist, sampled, KinematicCaps{c.v_max, c.a_cap, c.j_cap});
    take(u.limit, u.value, u.bound, u.limit == Limit::kThrustMin || u.limit == Limit::kConditioning, u.t, -1,
         false);
    return r;
  }
  const DisturbanceEstimate& d = *c.dist;
  const PieceLimits lim = piece_limits(c.checks);
  t_piece = 0.0;
  for (int i = 0; i < seg.profile.count; ++i) {
    const PolyPiece& pc = seg.profile.pieces[i];
    PieceBounds b;
    bound_straight_piece(pc, seg.dir, piece_disturbance(d, d.time_s + seg.t0_s + t_piece, pc.duration_s), lim,
                         &b);
    const double t = t_piece;
    take(Limit::kThrustMax, b.f_hi, lim.f_max, false, t, i, true);
    take(Limit::kThrustMin, b.f_lo, lim.f_min, true, t, i, true);
    take(Limit::kTilt, b.tilt_hi, std::acos(std::clamp(lim.cos_tilt, -1.0, 1.0)), false, t, i, true);
    take(Limit::kConditioning, b.conditioning_lo, lim.min_conditioning, true, t, i, true);
    take(Limit::kBodyRate, b.rate, lim.rate, false, t, i, true);
    take(Limit::kAirBodyRate, b.air_rate, lim.rate, false, t, i, true);
    take(Limit::kYawRate, b.yaw_rate, lim.yaw_rate, false, t, i, true);
    take(Limit::kRollAccel, b.roll_accel, lim.roll_accel, false, t, i, true);
    take(Limit::kYawAccel, b.yaw_accel, lim.yaw_accel, false, t, i, true);
    t_piece += pc.duration_s;
  }
  return r;
}

// Checks a straight segment at fixed points of each piece (both sides of every
// jerk switch), then refines around the most used point.
// Legs with e_v = dir are decided by the whole-piece bounds alone (bounds_ok); the sampled
// checks remain for the yaw-profile heading of vertical legs.
bool verify_straight(const Segment& seg, const StraightCheck& c, int points_per_piece) noexcept {
  if (!straight_kinematics_ok(seg, c)) return false;
  // The whole-piece bounds need a drag polynomial in time: with a drag model (the drag at the
  // planned air velocity) the leg is checked at points like the yaw-profile legs.
  if (seg.heading == HeadingMode::kLegDirection && !c.dist->has_drag_model()) return bounds_ok(seg, c);
  double t_piece = 0.0;
  FlatState s;
  Kinematics k;
  bool bad_motion = false;
  // The flat state on piece pc at its local time tau (tau may lie just outside the piece:
  // the piece's polynomial, for one-sided differences at its ends).
  auto state = [&](const PolyPiece& pc, double t_start, double tau) {
    double x[4];
    pc.eval(tau, x);
    k.p = seg.start_m + x[0] * seg.dir;
    k.v = x[1] * seg.dir;
    k.a = x[2] * seg.dir;
    k.j = x[3] * seg.dir;
    if (seg.heading == HeadingMode::kLegDirection) {
      k.ev = seg.dir;
      k.ev_dot.setZero();
    } else {
      Kinematics kk;
      segment_kinematics(seg, t_start + tau, &kk);
      k.ev = kk.ev;
      k.ev_dot = kk.ev_dot;
    }
    flatness_core(k, *c.dist, c.dist->time_s + seg.t0_s + t_start + tau, &s);
  };
  auto use = [&](const PolyPiece& pc, double t_start, double tau) {
    double x[4];
    pc.eval(tau, x);
    if (c.require_forward && x[1] < -1e-9) bad_motion = true;
    if (std::abs(x[1]) > c.v_max * (1.0 + 1e-9) + 1e-9) bad_motion = true;
    state(pc, t_start, tau + kAlphaStepS);
    const Vec3 w1 = s.body_rate_radps;
    state(pc, t_start, tau - kAlphaStepS);
    const Vec3 w0 = s.body_rate_radps;
    state(pc, t_start, tau);
    return std::max(limit_use(k, s, c.checks), alpha_use(w0, w1, 2.0 * kAlphaStepS, c.checks));
  };
  double worst = -1.0, worst_t0 = 0.0, worst_a = 0.0, worst_b = 0.0;
  int worst_piece = 0;
  for (int i = 0; i < seg.profile.count; ++i) {
    const PolyPiece& pc = seg.profile.pieces[i];
    const double step = pc.duration_s / (points_per_piece - 1);
    for (int n = 0; n < points_per_piece; ++n) {
      const double tau = step * n;
      const double u = use(pc, t_piece, tau);
      if (bad_motion || u > 1.0) return false;
      if (u > worst) {
        worst = u, worst_piece = i, worst_t0 = t_piece;
        worst_a = std::max(0.0, tau - step), worst_b = std::min(pc.duration_s, tau + step);
      }
    }
    t_piece += pc.duration_s;
  }
  if (seg.profile.count == 0) return false;
  const PolyPiece& pc = seg.profile.pieces[worst_piece];
  const double peak = refine_peak([&](double tau) { return use(pc, worst_t0, tau); }, worst_a, worst_b, 12);
  return !bad_motion && peak <= 1.0;
}

}  // namespace

// Acceleration, jerk and snap limits along dir over the time window [t0, t1] of the
// disturbance clock: a from thrust and tilt (eq. 8, 10), j <= omega f_bar with
// the vorticity and the drag rate taken out of the rate budget (eq. 9, 11, ERRATA 1),
// and j, snap from the roll/pitch angular acceleration (docs/planner.md, "Snap-limited
// straight legs").
void leg_limits(const PlannerLimits& limits, const Checks& c, const DisturbanceEstimate& disturbance,
                const Vec3& dir, double t0, double t1, double* a_out, double* j_out, double* s_out,
                LegBinding* why) noexcept {
  // The thrust offsets q = f - a the leg meets: at both ends of the window for a held drag;
  // with a drag model also at rest, half and full speed cap along dir (the drag at those air
  // velocities, docs/planner.md "Drag at the planned air velocity").
  Vec3 qs[6];
  int nq = 0;
  const bool model = disturbance.has_drag_model();
  const double v_top = std::min(limits.max_speed_mps, kDragSpeedSearchMps);
  for (double t : {t0, t1}) {
    if (!model) {
      qs[nq++] = thrust_offset(disturbance, disturbance.time_s + t);
      continue;
    }
    for (double share : {0.0, 0.5, 1.0})
      qs[nq++] =
          thrust_offset_at(disturbance, disturbance.time_s + t, share * v_top * dir, drag_heading(dir));
  }
  double a_lim = kInf;
  int worst_q = 0;
  for (int i = 0; i < nq; ++i) {
    const double a = accel_limit(dir, qs[i], c);
    if (a < a_lim) a_lim = a, worst_q = i;
  }
  const double vort = std::max(disturbance.air_angular_velocity_at(disturbance.time_s + t0).norm(),
                               disturbance.air_angular_velocity_at(disturbance.time_s + t1).norm());
  const double budget = c.rate - vort;
  *a_out = std::min(0.95 * a_lim, limits.max_accel_mps2);
  // The smallest thrust the leg can see: min |q + a dir| over |a| <= *a_out at both ends
  // (the distance of that segment from the origin; in level flight g, at a = 0).
  auto min_thrust = [&](const Vec3& q) {
    const double a = std::clamp(-dir.dot(q), -*a_out, *a_out);
    return (q + a * dir).norm();
  };
  double f_low = kInf;
  for (int i = 0; i < nq; ++i) f_low = std::min(f_low, min_thrust(qs[i]));
  f_low = std::max(c.f_min, f_low);
  // The drag's rate: the estimate's, and with a model its change with the speed, |d/dt (c o u |u|)|
  // <= 2 max(c) |u| |a| at the fastest air speed (the turn of the drag with the body is left to the
  // checks).
  // That rate grows with the acceleration, so where it would take more than kDragRateShare of the
  // rate-derived jerk budget the leg accelerates less instead (a lower acceleration, the same
  // speed; refusing the leg would leave the caller only a plan without the model).
  double drag_rate = disturbance.drag_accel_rate_mps3.norm();
  bool drag_rate_bound = false;
  if (model) {
    const double per_accel = 2.0 * disturbance.drag_coeff_per_m.maxCoeff() *
                             (v_top + disturbance.wind_at(disturbance.time_s + t0).norm());
    const double j_budget = 0.8 * budget * f_low - drag_rate;
    if (j_budget > 0.0 && per_accel * *a_out > kDragRateShare * j_budget) {
      *a_out = kDragRateShare * j_budget / per_accel;  // f_low (over the wider range) stays a bound
      drag_rate_bound = true;
    }
    drag_rate += per_accel * *a_out;
  }
  // The roll/pitch angular acceleration of a straight piece is at most
  // |s''''| / |f| + |s'''|^2 / |f|^2 (+ the drag rate's terms; straight_bounds.cpp), and
  // alpha_b = 0.9 roll_accel is given to these two (0.1: the drag rate's part). A snap-limited
  // speed change with peak acceleration A reaches the jerk min(J, sqrt(A S)), so the largest
  // snap is S1 = alpha_b f^2 / (f + A) when the jerk caps allow sqrt(A S1) (the jerk is then
  // set to that: it is never reached beyond it), else S = (alpha_b - J^2 / f^2) f under the
  // capped J (docs/planner.md, "Snap-limited straight legs").
  const double alpha_b = 0.9 * c.roll_accel;
  const double j_caps = std::min(0.8 * budget * f_low - drag_rate, limits.max_jerk_mps3);
  const double s1 = alpha_b * f_low * f_low / (f_low + *a_out);
  const double j_needed = std::sqrt(*a_out * s1);
  const double j_rate = 0.8 * budget * f_low - drag_rate;
  const bool snap_bound = j_caps >= j_needed;
  if (snap_bound) {
    *j_out = j_needed;
    *s_out = s1;
  } else {
    *j_out = j_caps;
    const double j_use = std::max(0.0, j_caps) / f_low;
    *s_out = (alpha_b - j_use * j_use) * f_low;
  }
  if (why != nullptr) {
    why->accel = drag_rate_bound                         ? Limit::kBodyRate
                 : limits.max_accel_mps2 <= 0.95 * a_lim ? Limit::kAccel
                                                         : thrust_binding(dir, qs[worst_q], c);
    why->jerk = snap_bound                       ? Limit::kRollAccel
                : limits.max_jerk_mps3 <= j_rate ? Limit::kJerk
                                                 : Limit::kBodyRate;
  }
}

double drag_speed_cap(const Checks& c, const DisturbanceEstimate& d, const Vec3& h, double v_cap) noexcept {
  if (!d.has_drag_model()) return v_cap;
  const Vec3 ev = drag_heading(h);
  const double a_rest = accel_limit(h, thrust_offset_at(d, d.time_s, Vec3::Zero(), ev), c);
  auto keeps = [&](double v) {
    return accel_limit(h, thrust_offset_at(d, d.time_s, v * h, ev), c) >= kDragAuthorityShare * a_rest;
  };
  double hi = std::min(v_cap, kDragSpeedSearchMps);
  if (keeps(hi)) return v_cap;
  double lo = 0.0;
  for (int i = 0; i < 30; ++i) {  // bisection to 1e-9 of the range
    const double mid = 0.5 * (lo + hi);
    if (keeps(mid))
      lo = mid;
    else
      hi = mid;
  }
  return std::min(v_cap, std::max(lo, 0.1));  // never a standstill: the checks refuse what cannot fly
}

Status solve_straight(const PlannerLimits& limits_, const PlannerOptions& options_, const Vec3& start,
                      const Vec3& dir, double d, double v0, double a0, double vf, double t0,
                      const DisturbanceEstimate& disturbance, double a_cap, double j_cap, double s_cap,
                      const char* what, Segment* out) noexcept {
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("d", d));
  const Checks c = make_checks(limits_, options_.limit_margin);
  out->kind = SegmentKind::kStraight;
  out->start_m = start;
  out->dir = dir;
  out->end_m = start + d * dir;
  out->t0_s = t0;
  if (out->heading != HeadingMode::kYawProfile) out->heading = HeadingMode::kLegDirection;

  Checks c_straight = c;  // |a|, |j| along the leg are checked exactly (straight_kinematics_ok)
  c_straight.accel = c_straight.jerk = kInf;
  StraightCheck sc{&disturbance,
                   c_straight,
                   std::max({limits_.max_speed_mps, std::abs(v0), vf}),
                   v0 >= 0.0,
                   std::max(limits_.max_accel_mps2, std::abs(a0)),
                   limits_.max_jerk_mps3};
  const double t_est = t0 + d / std::max({0.5 * limits_.max_speed_mps, std::abs(v0), vf, 1.0}) + 2.0;
  double a_lim, j_lim, s_lim;
  leg_limits(limits_, c, disturbance, dir, t0, t_est, &a_lim, &j_lim, &s_lim);
  a_lim = std::min(a_lim, a_cap);
  j_lim = std::min(j_lim, j_cap);
  s_lim = std::min(s_lim, s_cap);
  if (!(a_lim > 1e-3) || !(j_lim > 1e-3) || !(s_lim > 1e-3)) {
    LegBinding why;
    double s_raw;
    leg_limits(limits_, c, disturbance, dir, t0, t_est, &a_lim, &j_lim, &s_raw, &why);
    const bool accel = !(std::min(a_lim, a_cap) > 1e-3);
    const bool jerk = !accel && !(std::min(j_lim, j_cap) > 1e-3);
    // The snap comes from the roll/pitch angular-acceleration limit (leg_limits).
    const Limit l = accel  ? (a_cap < a_lim ? Limit::kAccel : why.accel)
                    : jerk ? (j_cap < j_lim ? Limit::kJerk : why.jerk)
                           : Limit::kRollAccel;
    return Status::make(StatusCode::kInfeasible,
                        "%s: %s leaves %.3g %s of %s authority (at least 0.001 needed) under the "
                        "limits and the disturbance estimate",
                        limit_field(l), what,
                        accel  ? std::min(a_lim, a_cap)
                        : jerk ? std::min(j_lim, j_cap)
                               : s_lim,
                        accel  ? "m/s^2"
                        : jerk ? "m/s^3"
                               : "m/s^4",
                        accel  ? "acceleration"
                        : jerk ? "jerk"
                               : "snap");
  }

  // An accelerating start: under the jerk cap its speed rises by at least a0^2 / (2 j) before
  // it can fall (snap_accel_settle). From a start within the speed cap that the rise would take
  // beyond it, no profile exists: refused naming the cap. (A start above the cap, e.g. a brake to
  // a lower cap, may rise by what its settle forces: the S-curve candidate below.)
  if (a0 > 0.0 && v0 >= 0.0 && v0 <= limits_.max_speed_mps) {
    const double v_rise = v0 + a0 * a0 / (2.0 * limits_.max_jerk_mps3);
    if (v_rise > limits_.max_speed_mps * (1.0 + 1e-9))
      return Status::make(StatusCode::kInfeasible,
                          "max_speed_mps: %s needs %.6g m/s > %.6g m/s (max_speed_mps = %.4g): its start "
                          "(%.4g m/s, accelerating at %.4g m/s^2) rises by a0^2 / (2 max_jerk_mps3) = %.4g "
                          "m/s before it can slow down",
                          what, v_rise, limits_.max_speed_mps, limits_.max_speed_mps, v0, a0, v_rise - v0);
  }
  double best_T = kInf;
  Segment cand = *out;
  // Candidate 1: snap-limited accelerate / cruise / decelerate (beyond the paper): zero
  // acceleration and jerk at both ends, so the leg joins its neighbours C3 (snap_profile.hpp).
  // For a start with acceleration a_start (the last resort below) the acceleration is first
  // brought to zero under the jerk and snap limits (snap_scurve_profile_from); its speed may
  // then rise above the start's to the settle's end speed.
  const double v_max_base = sc.v_max;
  auto scurve_search = [&](double a_start) {
    auto scurve_ok = [&](double k) {
      if (!snap_scurve_profile_from(d, v0, a_start, vf, limits_.max_speed_mps, k * a_lim, k * j_lim,
                                    k * s_lim, &cand.profile))
        return false;
      // The speed the settle forces (beyond the cap only from a start already above it).
      const double v_settle = v0 + snap_accel_settle(a_start, k * j_lim, k * s_lim).speed_change();
      sc.v_max = v0 > limits_.max_speed_mps ? std::max(v_max_base, v_settle) : v_max_base;
      cand.t1_s = t0 + cand.profile.duration();
      const bool ok = verify_straight(cand, sc, 6);
      sc.v_max = v_max_base;
      return ok;
    };
    // The limits above are conservative bounds: try them widened by 20 % first
    // (never beyond the user caps), then as computed, then lower.
    const double k_max =
        std::min(1.2, std::min(limits_.max_accel_mps2 / a_lim, limits_.max_jerk_mps3 / j_lim));
    bool found = k_max > 1.0 && scurve_ok(k_max);
    for (double k = 1.0; !found && k > 0.2; k *= 0.7) found = scurve_ok(k);
    if (found) {
      best_T = cand.profile.duration();
      out->profile = cand.profile;  // the only field a candidate changes (with t1_s, set below)
    }
  };
  const bool scurve_start = options_.use_scurve && v0 >= 0.0 && vf >= 0.0;
  if (scurve_start && std::abs(a0) < 1e-9) scurve_search(0.0);
  // Candidate 2: the min-jerk quintic (eqs. 6-7) with the smallest feasible T.
  // The bisection screens with 16 points; the chosen T is then confirmed with 32.
  // A kinematic pre-screen rejects clearly infeasible T before the flatness checks:
  // the acceleration along h cannot exceed the thrust/tilt bound at either end of the
  // leg (loose: no margin), the jerk cannot exceed (rate + vorticity) f_max + |d/dt s_v|.
  int quintic_points = 16;
  const Checks loose = make_checks(limits_, 0.0);
  // (With a drag model the drag can also help, e.g. braking into a headwind: no screen on a.)
  const double a_screen =
      disturbance.has_drag_model()
          ? kInf
          : std::max(accel_limit(dir, thrust_offset(disturbance, disturbance.time_s + t0), loose),
                     accel_limit(dir, thrust_offset(disturbance, disturbance.time_s + t_est), loose));
  const double j_screen = (limits_.max_body_rate_radps + disturbance.air_angular_velocity_radps.norm()) *
                              limits_.max_thrust_mps2 +
                          disturbance.drag_accel_rate_mps3.norm();
  double T_slowest = 0.0, T_fastest = kInf;
  // With the S-curves (the default) the fallback is the C3 pair of quintics (zero jerk at both
  // ends, so the leg joins its neighbours with continuous jerk); the paper's mode keeps the
  // single min-jerk quintic (eqs. 6-7).
  const bool c3_fallback = options_.use_scurve;
  auto quintic_ok = [&](double T) {
    T_slowest = std::max(T_slowest, T);
    T_fastest = std::min(T_fastest, T);
    fallback_profile(T, v0, a0, d, vf, c3_fallback, &cand.profile);
    double x[4];
    for (int i = 0; i <= 16; ++i) {
      cand.profile.eval(T * i / 16.0, x);
      if (std::abs(x[2]) > a_screen || std::abs(x[3]) > j_screen) return false;
    }
    cand.t1_s = t0 + T;
    return verify_straight(cand, sc, quintic_points);
  };
  double T_feas = kInf;
  const double vsum = v0 + vf;
  const double T_nat = vsum > 1e-6 ? 2.0 * d / vsum : kInf;
  // The quintic is the fallback only: its end jerk is not zero, so a leg flown by it would
  // break the jerk (body-rate) continuity at its junctions that the S-curve keeps.
  if (!std::isfinite(best_T)) {
    const double T_guess = std::max({std::sqrt(5.7735 * d / a_lim), std::cbrt(60.0 * d / j_lim),
                                     std::abs(v0) / a_lim + std::abs(a0) / j_lim});
    if (std::isfinite(T_nat) && quintic_ok(T_nat)) T_feas = T_nat;
    double T_try = std::isfinite(T_nat) ? std::min(T_nat, T_guess) : T_guess;
    for (int i = 0; i < 16 && !std::isfinite(T_feas); ++i, T_try *= 1.5)
      if (quintic_ok(T_try)) T_feas = T_try;
    // The feasible durations can be a window between two of those points (a fast start that
    // must stop: shorter exceeds the thrust or tilt, longer turns round, e.g. 2.5-2.95 s for
    // 15.4 m/s -> 0 in 18.1 m): a scan of ratio 1.1 over the same range before refusing.
    const double scan_lo = T_fastest, scan_hi = T_slowest;
    for (int i = 1; i < 64 && !std::isfinite(T_feas) && scan_hi > scan_lo; ++i) {
      const double T = scan_lo * std::pow(scan_hi / scan_lo, i / 64.0);
      if (quintic_ok(T)) T_feas = T;
    }
  }
  if (std::isfinite(T_feas) && T_feas <= best_T) {
    double hi = T_feas, lo = 0.25 * T_feas;
    for (int i = 0; i < 3 && quintic_ok(lo); ++i) {
      hi = lo;
      lo *= 0.25;
    }
    for (int i = 0; i < 40 && (hi - lo) > options_.time_tolerance * hi; ++i) {
      const double mid = 0.5 * (lo + hi);
      if (quintic_ok(mid))
        hi = mid;
      else
        lo = mid;
    }
    quintic_points = 32;
    bool confirmed = false;
    for (int i = 0; i < 8 && !confirmed && hi < best_T; ++i) {
      confirmed = quintic_ok(hi);
      if (!confirmed) hi *= 1.0 + options_.time_tolerance;
    }
    if (confirmed && hi < best_T) {
      best_T = hi;
      out->profile = cand.profile;  // the only field a candidate changes (with t1_s, set below)
    }
  }
  // An accelerating (or decelerating) start that no quintic could fly, e.g. a brake to a lower
  // speed cap while still accelerating (the quintic overshoots the start speed): the settle of
  // its acceleration, then the S-curve. (Last: the quintic keeps the replans it already flew.)
  if (!std::isfinite(best_T) && scurve_start && std::abs(a0) >= 1e-9) scurve_search(a0);
  if (!std::isfinite(best_T)) {
    // Explained by the checks that refused the quintics (straight_failure: the exact
    // extremes and the whole-piece bounds' own values, not a re-sampling, which can miss what
    // a bound caught between its points), over 40 durations spanning the ones tried, those
    // that turn round left out. A limit exceeded at every one of them is named (the one whose
    // smallest excess is largest, at the duration of that smallest excess); when no single
    // limit is, the limit exceeded most at the duration whose worst excess is smallest.
    LimitFinding always[kLimitCount], nearest;
    double T_always[kLimitCount] = {}, T_nearest = 0.0;
    bool any = false;
    const double T_lo = std::min(T_fastest, T_slowest);
    for (int i = 0; i < 40 && T_slowest > 0.0; ++i) {
      const double T = T_lo * std::pow(T_slowest / T_lo, i / 39.0);
      fallback_profile(T, v0, a0, d, vf, c3_fallback, &cand.profile);
      cand.t1_s = t0 + T;
      const StraightFailure f = straight_failure(cand, sc, c);
      if (f.reversal) continue;
      const LimitFinding* worst = &f.per_limit[0];
      for (int l = 0; l < kLimitCount; ++l) {
        const LimitFinding& x = f.per_limit[l];
        if (x.use.use > worst->use.use) worst = &x;
        if (!any || x.use.use < always[l].use.use) always[l] = x, T_always[l] = T;
      }
      if (!any || worst->use.use < nearest.use.use) nearest = *worst, T_nearest = T;
      any = true;
    }
    // (Among the limits exceeded at every duration, the lowest derivative order first: a
    // speed, acceleration, thrust or tilt that no duration meets is the cause; the rates
    // and angular accelerations of the short durations follow from it.)
    auto order = [](Limit l) {
      switch (l) {
        case Limit::kSpeed:
          return 1;
        case Limit::kAccel:
        case Limit::kThrustMax:
        case Limit::kThrustMin:
        case Limit::kTilt:
        case Limit::kConditioning:
          return 2;
        case Limit::kJerk:
        case Limit::kBodyRate:
        case Limit::kAirBodyRate:
        case Limit::kYawRate:
          return 3;
        default:
          return 4;
      }
    };
    const LimitFinding* pick = &nearest;
    double T_pick = T_nearest;
    for (int l = 0; l < kLimitCount && any; ++l) {
      const LimitFinding& x = always[l];
      if (x.use.limit == Limit::kNone || !(x.use.use > 1.0 + 1e-9)) continue;
      const bool better = pick == &nearest || order(x.use.limit) < order(pick->use.limit) ||
                          (order(x.use.limit) == order(pick->use.limit) && x.use.use > pick->use.use);
      if (better) pick = &x, T_pick = T_always[l];
    }
    if (any && pick->use.use > 1.0 + 1e-9) {
      char detail[96];
      std::snprintf(detail, sizeof detail, "%s, piece %d of the %.4g s quintic",
                    pick->from_bound ? "whole-piece bound" : "exact extreme", pick->piece + 1, T_pick);
      return refusal(pick->use, what, limits_, options_.limit_margin, pick->piece >= 0 ? detail : nullptr);
    }
    // No quintic failed a limit without turning round: the slowest, explained by sampling.
    fallback_profile(T_slowest, v0, a0, d, vf, c3_fallback, &cand.profile);
    cand.t1_s = t0 + T_slowest;
    const LimitUse u = explain_segment(cand, disturbance, c, KinematicCaps{sc.v_max, sc.a_cap, sc.j_cap});
    return refusal(u, what, limits_, options_.limit_margin);
  }
  out->t1_s = t0 + best_T;
  return Status::ok();
}

}  // namespace urbanflight::internal

namespace urbanflight {

using internal::kInf;

double reach_speed_for_test(double v, double d, double a, double j) noexcept {
  return internal::reach_speed(v, d, a, j);
}

Status Planner::plan_straight(const Vec3& start, const Vec3& dir, double d, double v0, double a0, double vf,
                              double t0, const DisturbanceEstimate& disturbance, Segment* out) noexcept {
  URBANFLIGHT_RETURN_IF_ERROR(limits_.validate());
  out->heading = HeadingMode::kLegDirection;
  return internal::solve_straight(limits_, options_, start, dir, d, v0, a0, vf, t0, disturbance, kInf, kInf,
                                  kInf, "straight leg", out);
}
}  // namespace urbanflight
