// Sampled segment checks: the use of every limit at a point (thrust, tilt, body rate,
// yaw rate, acceleration, jerk, angular accelerations), uniform and turn check grids with
// a refinement around the most used point (docs/planner.md, "Limits").
#include <algorithm>
#include <cmath>

#include "planner_internal.hpp"
#include "straight_bounds.hpp"

namespace urbanflight::internal {

// Checks a straight (or any profile) segment at fixed points of each piece.
// Largest normalised use of a limit at one point (<= 1: admissible); 2 when
// the attitude is ill defined or a value is not finite.
double limit_use(const Kinematics& k, const FlatState& s, const Checks& c) noexcept {
  if (!state_ok(k, s, c) && !(s.heading_conditioning >= kMinConditioning)) return 2.0;
  if (!all_finite(k.p) || !std::isfinite(s.thrust_mps2)) return 2.0;
  const double r2 = c.rate * c.rate;
  double u = std::max(s.body_rate_radps.squaredNorm(), s.air_body_rate_radps.squaredNorm()) / r2;
  u = std::sqrt(u);
  u = std::max(u, s.thrust_mps2 / c.f_max);
  u = std::max(u, c.f_min / std::max(s.thrust_mps2, 1e-12));
  u = std::max(u, (1.0 - s.cos_tilt) / (1.0 - c.cos_tilt));
  u = std::max(u, std::abs(s.body_rate_radps.z()) / c.yaw_rate);
  u = std::max(u, k.a.norm() / c.accel);
  u = std::max(u, k.j.norm() / c.jerk);
  return u;
}

// Use of the angular-acceleration limits from body rates at two times (their difference
// over dt): |(alpha_x, alpha_y)| / roll_accel and |alpha_z| / yaw_accel.
double alpha_use(const Vec3& w0, const Vec3& w1, double dt, const Checks& c) noexcept {
  if (!(dt > 0.0)) return 0.0;
  const Vec3 al = (w1 - w0) / dt;
  const double u =
      std::max(std::sqrt(al.x() * al.x() + al.y() * al.y()) / c.roll_accel, std::abs(al.z()) / c.yaw_accel);
  return std::isfinite(u) ? u : 2.0;
}

// Largest fraction of any limit used at time t of the segment.
double segment_limit_use(const Segment& seg, const DisturbanceEstimate& d, const Checks& c,
                         double t) noexcept {
  Kinematics k;
  FlatState fs;
  segment_kinematics_no_position(seg, t, &k);
  flatness_core(k, d, d.time_s + seg.t0_s + t, &fs);
  return limit_use(k, fs, c);
}

// segment_limit_use and the angular accelerations by a central difference of the body
// rate (one-sided at the segment's ends).
double segment_full_use(const Segment& seg, const DisturbanceEstimate& d, const Checks& c,
                        double t) noexcept {
  const double T = seg.duration();
  const double ta = std::max(0.0, t - kAlphaStepS), tb = std::min(T, t + kAlphaStepS);
  Kinematics k;
  FlatState fa, fb;
  segment_kinematics_no_position(seg, ta, &k);
  flatness_core(k, d, d.time_s + seg.t0_s + ta, &fa);
  segment_kinematics_no_position(seg, tb, &k);
  flatness_core(k, d, d.time_s + seg.t0_s + tb, &fb);
  return std::max(segment_limit_use(seg, d, c, t),
                  alpha_use(fa.body_rate_radps, fb.body_rate_radps, tb - ta, c));
}

// Any segment at uniform points, refined around the most used one.
bool verify_uniform(const Segment& seg, const DisturbanceEstimate& d, const Checks& c, int points) noexcept {
  const double T = seg.duration();
  auto use = [&](double t) { return segment_full_use(seg, d, c, t); };
  double worst = -1.0, worst_t = 0.0;
  const double step = T / (points - 1);
  for (int n = 0; n < points; ++n) {
    const double u = use(step * n);
    if (u > 1.0) return false;
    if (u > worst) worst = u, worst_t = step * n;
  }
  if (!(T > 0.0)) return between_ok(seg, d, c);
  return refine_peak(use, std::max(0.0, worst_t - step), std::min(T, worst_t + step), 12) <= 1.0 &&
         between_ok(seg, d, c);
}

namespace {

double limit_use_of(const CheckState& s, const Checks& c) noexcept {
  if (!(s.heading_conditioning >= kMinConditioning) || !s.finite || !std::isfinite(s.thrust_mps2)) return 2.0;
  double u = std::sqrt(std::max(s.rate_sq, s.air_rate_sq) / (c.rate * c.rate));
  u = std::max(u, s.thrust_mps2 / c.f_max);
  u = std::max(u, c.f_min / std::max(s.thrust_mps2, 1e-12));
  u = std::max(u, (1.0 - s.cos_tilt) / (1.0 - c.cos_tilt));
  u = std::max(u, std::abs(s.body_rate_radps.z()) / c.yaw_rate);
  u = std::max(u, s.accel_mps2 / c.accel);
  u = std::max(u, s.jerk_mps3 / c.jerk);
  return u;
}

// A turn's limit use at t, with the angular accelerations from the body rates at t -+ delta.
double turn_use(const Segment& seg, const TurnFrame& fr, const DisturbanceEstimate& d, const Checks& c,
                double t) noexcept {
  const double T = seg.duration();
  const double ta = std::max(0.0, t - kAlphaStepS), tb = std::min(T, t + kAlphaStepS);
  CheckState a, b, m;
  turn_check_state(seg, fr, d, ta, &a);
  turn_check_state(seg, fr, d, tb, &b);
  turn_check_state(seg, fr, d, t, &m);
  return std::max(limit_use_of(m, c), alpha_use(a.body_rate_radps, b.body_rate_radps, tb - ta, c));
}

}  // namespace

// A turn at its bank switch times and uniform points (each with its mirror image in the
// second half, from one evaluation of the first half), then a refinement around the
// most used point (as verify_uniform).
bool verify_turn(const Segment& seg, const DisturbanceEstimate& d, const Checks& c) noexcept {
  const TurnShape& s = *seg.turn;
  const double T = seg.duration();
  const TurnFrame fr = turn_frame(seg, d);
  auto use = [&](double t) { return turn_use(seg, fr, d, c, t); };
  // The bank switch times (where the roll acceleration jumps) and their mirror images.
  for (double t : {s.bank.t1, s.bank.t2, s.bank.t3, s.half_s}) {
    if (use(t) > 1.0 || use(T - t) > 1.0) return false;
  }
  // Both sides of every knot of the bank-in (the heading's third derivative, hence the
  // angular acceleration, jumps there, and the switches t1, t2 are knots): the angular
  // acceleration on each side from a one-sided difference, mirrored in the second half.
  for (int k = 0; k <= kTurnKnots; ++k) {
    for (double side : {-2.0 * kAlphaStepS, 2.0 * kAlphaStepS}) {
      const double t = s.knot_t[k] + side;
      if (t < 0.0 || t > s.half_s) continue;
      if (use(t) > 1.0 || use(T - t) > 1.0) return false;
    }
  }
  // Uniform points t_n = n T / 31, n = 0..31.
  constexpr int kPoints = 32;
  double worst = -1.0, worst_t = 0.0;
  const double step = T / (kPoints - 1);
  for (int n = 0; n < kPoints; ++n) {
    const double t = step * n;
    const double u = use(t);
    if (u > 1.0) return false;
    if (u > worst) worst = u, worst_t = t;
  }
  if (!(T > 0.0)) return true;
  return refine_peak(use, std::max(0.0, worst_t - step), std::min(T, worst_t + step), 12) <= 1.0 &&
         between_ok(seg, d, c);
}

// ---- proven between-check bounds (docs/planner.md, "Between check points") ----------

bool thrust_chord_ok(const Vec3& fa, const Vec3& fb, double eps, const Checks& c) noexcept {
  // |f(t) - chord(t)| <= eps on the interval: |f| is within eps of the chord's norm, which is
  // convex (largest at an end) and at least the chord's distance to the origin; the tilt is
  // quasi-convex along the chord (its sublevel sets, cones of half-angle < 90 deg, are convex)
  // and a vector within eps of a chord point of norm >= lo turns by at most asin(eps / lo).
  const double na = fa.norm(), nb = fb.norm();
  if (!(std::max(na, nb) + eps <= c.f_max)) return false;
  const Vec3 df = fb - fa;
  const double dd = df.squaredNorm();
  const double s = dd > 0.0 ? std::clamp(-fa.dot(df) / dd, 0.0, 1.0) : 0.0;
  const double lo = (fa + s * df).norm();
  if (!(lo - eps >= c.f_min) || !(lo > 0.0)) return false;
  // tilt(end) + asin(eps / lo) <= tilt limit, without trig: cos of the sum >= cos_tilt (cos is
  // decreasing on [0, pi]; past pi the sum's cosine is negative, below any cos_tilt > 0).
  const double ca = std::min(fa.z() / na, fb.z() / nb);  // the end of the larger tilt
  const double sa = std::sqrt(std::max(0.0, 1.0 - ca * ca));
  const double sd = std::min(1.0, eps / lo), cd = std::sqrt(std::max(0.0, 1.0 - sd * sd));
  return ca * cd - sa * sd >= c.cos_tilt;
}

TurnIntervalBounds turn_interval_bounds(const TurnShape& s, double ta, double tb, double T,
                                        const double (*knot_max)[3]) noexcept {
  // The first half's local times of [ta, tb] (the second half is its mirror image in time:
  // the same magnitudes of the heading's derivatives).
  double a = ta, b = tb;
  if (ta >= s.half_s) a = T - tb, b = T - ta;
  a = std::clamp(a, 0.0, s.half_s);
  b = std::clamp(b, a, s.half_s);
  const double t3 = s.bank.t3;
  double m1 = 0.0, m2 = 0.0, m3 = 0.0;
  if (t3 > 0.0 && a < t3) {
    for (int k = 0; k < kTurnKnots; ++k) {
      const double lo = s.knot_t[k], hi = s.knot_t[k + 1];
      const double oa = std::max(a, lo), ob = std::min(b, hi);
      if (ob < oa) continue;
      if (knot_max != nullptr && oa == lo && ob == hi) {  // the whole knot piece: its ranges
        m1 = std::max(m1, knot_max[k][0]);
        m2 = std::max(m2, knot_max[k][1]);
        m3 = std::max(m3, knot_max[k][2]);
        continue;
      }
      const PolyPiece q = shift_piece(s.theta[k], oa - lo, ob - lo);
      m1 = std::max(m1, max_abs_derivative(q, 1));
      m2 = std::max(m2, max_abs_derivative(q, 2));
      m3 = std::max(m3, max_abs_derivative(q, 3));
    }
  }
  if (!(t3 > 0.0) || b > t3) m1 = std::max(m1, std::abs(s.arc_rate_radps));
  const double v = s.speed_mps;
  TurnIntervalBounds r;
  r.accel = v * m1;
  r.jerk = v * std::hypot(m2, m1 * m1);
  r.snap = v * std::hypot(m3 + m1 * m1 * m1, 3.0 * m1 * m2);
  return r;
}

int turn_bound_grid(const TurnShape& s, double T, double* grid) noexcept {
  // First half: the bank-in knots (t1, t2 among them), then the arc in pieces of at most
  // T / 31; then their mirror images.
  double half[kTurnKnots + 1 + kTurnArcPieces];
  int n = 0;
  const double t3 = std::max(0.0, s.bank.t3);
  if (t3 > 0.0) {
    for (int k = 0; k <= kTurnKnots; ++k) half[n++] = s.knot_t[k];
  } else {
    half[n++] = 0.0;
  }
  const double arc = s.half_s - t3;
  if (arc > 0.0) {
    const int pieces =
        std::clamp(static_cast<int>(std::ceil(arc / std::max(T / 31.0, 1e-9))), 1, kTurnArcPieces);
    for (int i = 1; i <= pieces; ++i) half[n++] = i == pieces ? s.half_s : t3 + arc * i / pieces;
  }
  int m = 0;
  for (int i = 0; i < n; ++i) grid[m++] = half[i];
  for (int i = n - 2; i >= 0; --i) grid[m++] = T - half[i];
  return m;
}

namespace {

// The interval [ta, tb] with the thrust vectors fa, fb at its ends: accepted when the
// bounds of `bounds(ta, tb)` hold, else halved (f evaluated at the middle) down to `depth`
// more levels.
template <class F, class B>
bool chord_rec(const F& f_at, const B& bounds, double ta, double tb, const Vec3& fa, const Vec3& fb,
               const Checks& c, int depth) noexcept {
  const TurnIntervalBounds b = bounds(ta, tb);
  const double h = tb - ta;
  if (b.accel <= c.accel && b.jerk <= c.jerk && thrust_chord_ok(fa, fb, b.snap * h * h / 8.0, c)) return true;
  if (depth == 0) return false;
  const double tm = 0.5 * (ta + tb);
  const Vec3 fm = f_at(tm);
  return chord_rec(f_at, bounds, ta, tm, fa, fm, c, depth - 1) &&
         chord_rec(f_at, bounds, tm, tb, fm, fb, c, depth - 1);
}

constexpr int kBetweenDepth = 4;  // at most 16 sub-intervals per grid interval

// With a drag model (the drag at the planned air velocity) the thrust vector is no longer the
// acceleration plus an offset affine in time, so the chord bound's eps = S h^2 / 8 (S the bound
// of the snap; f'' = snap for a held drag) does not hold: f'' = snap - s'', s'' the second
// derivative of the drag along the attitude and the air velocity. Such segments (turns, hover
// yaw, lateral corrections) fall back to dense checks: the thrust range and tilt at every point
// of the finest grid the bound would reach (each interval in 2^kBetweenDepth parts); a turn's
// acceleration and jerk keep their proven kinematic bounds (they do not depend on the drag).
// Sampled, not proven (docs/planner.md, "Drag at the planned air velocity").
template <class F>
bool dense_ok(const F& f_at, double ta, double tb, const Checks& c) noexcept {
  constexpr int kParts = 1 << kBetweenDepth;
  for (int i = 1; i < kParts; ++i) {
    const Vec3 f = f_at(ta + (tb - ta) * i / kParts);
    if (!thrust_chord_ok(f, f, 0.0, c)) return false;
  }
  return true;
}

}  // namespace

bool between_ok(const Segment& seg, const DisturbanceEstimate& d, const Checks& c) noexcept {
  const double T = seg.duration();
  const bool model = d.has_drag_model();
  auto f_at = [&](double t) {
    Kinematics k;
    segment_kinematics_no_position(seg, t, &k);
    const double tau = d.time_s + seg.t0_s + t;
    if (model) return thrust_vector_at(d, tau, k.v, k.a, k.ev);
    return Vec3(k.a + thrust_offset(d, tau));
  };
  // One interval [ta, tb] with the thrust vectors fa, fb at its ends.
  auto interval_ok = [&](const auto& bounds, double ta, double tb, const Vec3& fa, const Vec3& fb) {
    if (!model) return chord_rec(f_at, bounds, ta, tb, fa, fb, c, kBetweenDepth);
    const TurnIntervalBounds b = bounds(ta, tb);
    return b.accel <= c.accel && b.jerk <= c.jerk && thrust_chord_ok(fa, fa, 0.0, c) &&
           thrust_chord_ok(fb, fb, 0.0, c) && dense_ok(f_at, ta, tb, c);
  };
  switch (seg.kind) {
    case SegmentKind::kHoverYaw: {
      // a = 0: f = q(t) is affine in time for a held drag (eps = 0), the ends bound the whole
      // hover; with a drag model the drag turns with the heading (dense checks).
      if (!model) return thrust_chord_ok(f_at(0.0), f_at(std::max(0.0, T)), 0.0, c);
      auto none = [](double, double) { return TurnIntervalBounds{}; };
      constexpr int kIntervals = 16;
      Vec3 fa = f_at(0.0);
      for (int i = 0; i < kIntervals; ++i) {
        const double ta = T * i / kIntervals, tb = T * (i + 1) / kIntervals;
        const Vec3 fb = f_at(std::max(0.0, tb));
        if (!interval_ok(none, ta, tb, fa, fb)) return false;
        fa = fb;
      }
      return true;
    }
    case SegmentKind::kTurn: {
      if (!(T > 0.0)) return true;
      double grid[kTurnBoundGrid];
      const int n = turn_bound_grid(*seg.turn, T, grid);
      // The ranges over each whole knot piece once (both halves use them).
      double knot_max[kTurnKnots][3] = {};
      if (seg.turn->bank.t3 > 0.0)
        for (int k = 0; k < kTurnKnots; ++k)
          for (int j = 0; j < 3; ++j) knot_max[k][j] = max_abs_derivative(seg.turn->theta[k], j + 1);
      auto bounds = [&](double ta, double tb) {
        return turn_interval_bounds(*seg.turn, ta, tb, T, knot_max);
      };
      Vec3 fa = f_at(grid[0]);
      for (int i = 0; i + 1 < n; ++i) {
        const Vec3 fb = f_at(grid[i + 1]);
        if (grid[i + 1] > grid[i] && !interval_ok(bounds, grid[i], grid[i + 1], fa, fb)) return false;
        fa = fb;
      }
      return true;
    }
    case SegmentKind::kLateralCorrection: {
      if (!(T > 0.0)) return true;
      // Each axis is a quintic: the snap is affine in t, its norm largest at an end. Speed,
      // acceleration and jerk are held at every time by primitive_kinematics_ok.
      auto snap_at = [&](double t) {
        Vec3 s;
        for (int i = 0; i < 3; ++i) s[i] = 24.0 * seg.axis[i].c[4] + 120.0 * seg.axis[i].c[5] * t;
        return s;
      };
      auto bounds = [&](double ta, double tb) {
        TurnIntervalBounds b;
        b.snap = std::max(snap_at(ta).norm(), snap_at(tb).norm());
        return b;
      };
      constexpr int kIntervals = 64;
      Vec3 fa = f_at(0.0);
      for (int i = 0; i < kIntervals; ++i) {
        const double ta = T * i / kIntervals, tb = T * (i + 1) / kIntervals;
        const Vec3 fb = f_at(tb);
        if (!interval_ok(bounds, ta, tb, fa, fb)) return false;
        fa = fb;
      }
      return true;
    }
    default:
      return true;  // straight legs: whole-piece bounds (straight_bounds) or sampled (vertical, drag model)
  }
}

}  // namespace urbanflight::internal
