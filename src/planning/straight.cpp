// Straight legs: the jerk-limited S-curve profile, the min-jerk quintic fallback
// (eqs. 6-7), their exact and sampled checks, solve_straight and Planner::plan_straight.
#include <algorithm>
#include <cmath>
#include <limits>

#include "planner_internal.hpp"

namespace urbanflight::planning::internal {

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

// Accelerate / cruise / decelerate with jerk-limited pieces: v0 -> vc -> vf,
// vc as high as the cap and the distance allow. False when even vc = max(v0, vf)
// needs more than d.
bool scurve_profile(double d, double v0, double vf, double v_cap, double a, double j,
                    Profile1D* p) noexcept {
  const double v_lo = std::max(v0, vf);
  const double v_hi = std::max(v_cap, v_lo);
  auto dist = [&](double vc) {
    return velocity_change_distance(v0, vc, a, j) + velocity_change_distance(vc, vf, a, j);
  };
  if (dist(v_lo) > d * (1.0 + 1e-12) + 1e-12) return false;
  double vc = v_hi;
  if (dist(v_hi) > d) {
    // The largest vc with dist(vc) <= d: the root r of dist(vc) = d by safeguarded Newton,
    // started where both speed changes reach the acceleration limit (there
    // dist = vc^2 / a + vc a / j + C is a quadratic, so Newton then needs a step or two).
    // The slope of (v_x + vc)/2 T(vc - v_x): T/2 + (v_x + vc)/2 T'.
    auto slope = [&](double vx, double vc_) {
      const double x = vc_ - vx;
      if (x * j >= a * a) return 0.5 * (x / a + a / j) + 0.5 * (vx + vc_) / a;
      if (!(x > 0.0)) return kInf;
      return std::sqrt(x / j) + 0.5 * (vx + vc_) / std::sqrt(x * j);
    };
    const double C = -(v0 * v0 + vf * vf) / (2.0 * a) + (v0 + vf) * a / (2.0 * j) - d;
    const double disc = a * a / (j * j) - 4.0 * C / a;
    double nlo = v_lo, nhi = v_hi, x = v_hi;
    if (disc >= 0.0) {
      const double guess = 0.5 * a * (-a / j + std::sqrt(disc));
      if (guess > v_lo && guess < v_hi) x = guess;
    }
    for (int i = 0; i < 30; ++i) {
      const double F = dist(x) - d;
      if (F > 0.0)
        nhi = x;
      else
        nlo = x;
      const double step = F / (slope(v0, x) + slope(vf, x));
      if (std::abs(step) <= 1e-13 * v_hi) break;
      x -= step;
      if (!(x > nlo && x < nhi)) x = 0.5 * (nlo + nhi);
    }
    // Newton's end point or just below it (within 1e-9 relative, the bisection's
    // tolerance below is 1e-10): the first that fits.
    bool found = false;
    for (double cand : {x, x * (1.0 - 1e-12), x * (1.0 - 1e-9)}) {
      if (cand >= v_lo && cand <= v_hi && dist(cand) <= d) {
        vc = cand;
        found = true;
        break;
      }
    }
    if (!found) {  // Newton did not settle: bisection
      double lo = v_lo, hi = v_hi;
      for (int i = 0; i < 60 && hi - lo > 1e-10 * hi; ++i) {
        const double mid = 0.5 * (lo + hi);
        if (dist(mid) <= d)
          lo = mid;
        else
          hi = mid;
      }
      vc = lo;
    }
  }
  p->count = 0;
  const VelocityChange up = velocity_change(v0, vc, a, j);
  const VelocityChange down = velocity_change(vc, vf, a, j);
  const double d_up = 0.5 * (v0 + vc) * up.duration();
  const double d_down = 0.5 * (vc + vf) * down.duration();
  const double cruise = std::max(0.0, d - d_up - d_down);
  if (!append_velocity_change(p, up, 0.0, v0)) return false;
  if (vc > 0.0 && cruise > 0.0 && !p->append(cubic_piece(cruise / vc, d_up, vc, 0.0, 0.0)))
    return false;
  if (!append_velocity_change(p, down, d_up + cruise, vc)) return false;
  if (p->count == 0) return false;
  // Close the tiny rounding gap so the leg ends exactly at distance d.
  double x[4];
  p->eval(p->duration(), x);
  p->pieces[p->count - 1].c[0] += d - x[0];
  return true;
}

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

// Exact screen of a straight segment with e_v = dir whose pieces all have
// constant jerk (S-curves): on such a piece the thrust vector
// f(t) = s''(t) h - g - s_v(tau) is affine in t (s_v is linear in tau), with
// the constant derivative f' = s''' h - d/dt s_v. Hence, over the piece:
//  - max |f| and the tilt cone (a convex set) hold iff they hold at the ends;
//  - min |f| and min |h x f| are closed-form distances of a line to the origin;
//  - the body rate (e_v = h) is |omega|^2 = ((e1.f')^2 + (e2.f')^2 / c^2) / |f|^2
//    with c = h.e1 = |h x f| / |f|, e1.f' = s''' c - e1.(d/dt s_v) and
//    e2.f' = -e2.(d/dt s_v), so |omega| <= sqrt((|j| A / Fmin^2 + |r| / Fmin)^2 + (|r| / B)^2)
//    (A, B the max and min of |h x f|, r = d/dt s_v; exact when r = 0), and the
//    air-relative rate is at most that plus max |omega_c|.
// kAccept: every point of the segment passes the sampled checks (the bounds hold
// with a relative slack of 1e-9, far above rounding), so verify_straight would
// return true. kReject: a piece end (always a sample point) clearly fails thrust,
// tilt or motion, so verify_straight would return false. kUnknown: sample.
enum class Screen { kAccept, kReject, kUnknown };

Screen screen_straight(const Segment& seg, const StraightCheck& c) noexcept {
  if (seg.heading != HeadingMode::kLegDirection || seg.profile.count == 0) return Screen::kUnknown;
  constexpr double kSlack = 1e-9;
  const DisturbanceEstimate& d = *c.dist;
  const Checks& ck = c.checks;
  const Vec3 h = seg.dir;
  const Vec3 r = d.drag_accel_rate_mps3;
  const double rn = r.norm();
  const double cos_req = ck.cos_tilt + kSlack * (1.0 - ck.cos_tilt);
  const double cos_bad = ck.cos_tilt - kSlack * (1.0 - ck.cos_tilt);
  const double v_lim = c.v_max * (1.0 + 1e-9) + 1e-9;
  bool accept = true;
  double t_piece = 0.0;
  for (int i = 0; i < seg.profile.count; ++i) {
    const PolyPiece& pc = seg.profile.pieces[i];
    if (pc.c[4] != 0.0 || pc.c[5] != 0.0) return Screen::kUnknown;
    const double D = pc.duration_s;
    const double tau0 = d.time_s + seg.t0_s + t_piece;
    const double jerk = 6.0 * pc.c[3];
    const Vec3 F0 = (2.0 * pc.c[2]) * h - gravity_enu() - d.drag_accel_at(tau0);
    const Vec3 Fd = jerk * h - r;
    const Vec3 F1 = F0 + D * Fd;
    const double n0 = F0.norm(), n1 = F1.norm();
    // Clear failures at the piece ends (sample points of verify_straight).
    if (n0 > ck.f_max * (1.0 + kSlack) || n1 > ck.f_max * (1.0 + kSlack)) return Screen::kReject;
    if (n0 < ck.f_min * (1.0 - kSlack) || n1 < ck.f_min * (1.0 - kSlack)) return Screen::kReject;
    if (F0.z() < n0 * cos_bad || F1.z() < n1 * cos_bad) return Screen::kReject;
    // Motion: v(t) = c1 + 2 c2 t + 3 c3 t^2, extremes at the ends or at v' = 0.
    const double v0 = pc.c[1], v1 = pc.c[1] + D * (2.0 * pc.c[2] + 3.0 * D * pc.c[3]);
    // (absolute slack 1e-12 + relative 1e-12: far above the rounding of v).
    const double v_bad = v_lim * (1.0 + 1e-12) + 1e-12;
    if (c.require_forward && (v0 < -1e-9 - 1e-12 || v1 < -1e-9 - 1e-12)) return Screen::kReject;
    if (std::abs(v0) > v_bad || std::abs(v1) > v_bad) return Screen::kReject;
    if (!accept) {
      t_piece += D;
      continue;
    }
    double v_min = std::min(v0, v1), v_max = std::max(v0, v1);
    if (pc.c[3] != 0.0) {
      const double ts = -pc.c[2] / (3.0 * pc.c[3]);
      if (ts > 0.0 && ts < D) {
        const double vs = pc.c[1] + ts * (2.0 * pc.c[2] + 3.0 * ts * pc.c[3]);
        v_min = std::min(v_min, vs), v_max = std::max(v_max, vs);
      }
    }
    const double fwd = c.require_forward ? -0.5e-9 : -(v_lim - 1e-10);
    if (!(v_min >= fwd && std::abs(v_min) <= v_lim - 1e-10 && std::abs(v_max) <= v_lim - 1e-10))
      accept = false;
    // Thrust and tilt over the piece.
    const double fdd = Fd.squaredNorm();
    const double ts = fdd > 0.0 ? std::clamp(-F0.dot(Fd) / fdd, 0.0, D) : 0.0;
    const double f_lo = std::min({n0, n1, (F0 + ts * Fd).norm()});
    const double f_hi = std::max(n0, n1);
    if (!(f_hi <= ck.f_max * (1.0 - kSlack) && f_lo >= ck.f_min * (1.0 + kSlack))) accept = false;
    if (!(F0.z() >= n0 * cos_req && F1.z() >= n1 * cos_req)) accept = false;
    // |h x f| over the piece (conditioning and body rate).
    const Vec3 G0 = h.cross(F0), Gd = h.cross(Fd);
    const double gdd = Gd.squaredNorm();
    const double tg = gdd > 0.0 ? std::clamp(-G0.dot(Gd) / gdd, 0.0, D) : 0.0;
    const double g0 = G0.norm(), g1 = (G0 + D * Gd).norm();
    const double g_lo = std::min({g0, g1, (G0 + tg * Gd).norm()});
    const double g_hi = std::max(g0, g1);
    if (!(g_lo >= kMinConditioning * (1.0 + kSlack) * f_hi)) accept = false;
    if (accept) {
      // omega = Omega_y y + delta (body axes): Omega_y = e1.f' / |f| = (j c - e1.r) / |f|,
      // |delta| = |e2.f'| / (|f| c) <= |r| / B. The air-relative rate is
      // omega - R^T omega_c with (R^T omega_c)_y = p = e2.omega_c, so
      // |Omega_y y - R^T omega_c|^2 = (Omega_y - p)^2 + |omega_c|^2 - p^2.
      const double ja = std::abs(jerk);
      const double om_abs_hi = ja * g_hi / (f_lo * f_lo) + rn / f_lo;
      const double om_abs_lo = ja * g_lo / (f_hi * f_hi) - rn / f_lo;
      const double om_hi = jerk >= 0.0 ? om_abs_hi : -om_abs_lo;
      const double om_lo = jerk >= 0.0 ? om_abs_lo : -om_abs_hi;
      const double delta = rn / g_lo;
      const double omega = std::sqrt(om_abs_hi * om_abs_hi + delta * delta);
      // e2 = (f x h) / |f x h|; f x h = -(h x F0) - t (h x Fd) moves by at most D |r|.
      const Vec3 e2 = -G0 / g0;
      const Vec3 wc0 = d.air_angular_velocity_at(tau0), wc1 = d.air_angular_velocity_at(tau0 + D);
      const double wc = std::max(wc0.norm(), wc1.norm());
      const double pw = 2.0 * D * rn / g_lo * wc;
      const double p_lo = std::min(e2.dot(wc0), e2.dot(wc1)) - pw;
      const double p_hi = std::max(e2.dot(wc0), e2.dot(wc1)) + pw;
      const double p_min2 = p_lo <= 0.0 && p_hi >= 0.0 ? 0.0 : std::min(p_lo * p_lo, p_hi * p_hi);
      const double dmax = std::max(std::abs(om_hi - p_lo), std::abs(om_lo - p_hi));
      const double air = std::sqrt(dmax * dmax + std::max(0.0, wc * wc - p_min2)) + delta;
      const double lim = ck.rate * (1.0 - kSlack);
      if (!(omega <= lim && air <= lim)) accept = false;
      // Yaw rate and angular accelerations. omega_x = e2.r / |f| (e2 . h = 0), so
      // |omega_z| = |(e_v.e3) omega_x| / c <= |r| f_hi / (f_lo g_lo). The roll/pitch part of
      // omega is W = f x f' / |f|^2 (world), with W' = -2 (f x f')(f . f') / |f|^4 (f'' = 0):
      // |W'| <= |f'|^2 / |f|^2; the body components add |W| |omega_z|. The yaw acceleration
      // bound differentiates omega_z's factors (each changes at most at |omega| or |f'| / |f|).
      const double fp = ja + rn;
      const double wz = rn * f_hi / (f_lo * g_lo);
      const double axy = fp * fp / (f_lo * f_lo) + omega * wz;
      const double az = wz * (2.0 * omega * f_hi / g_lo + fp / f_lo) + rn * omega * f_hi / (f_lo * g_lo);
      if (!(wz <= ck.yaw_rate * (1.0 - kSlack) && axy <= ck.roll_accel * (1.0 - kSlack) &&
            az <= ck.yaw_accel * (1.0 - kSlack)))
        accept = false;
    }
    // The first sample point of verify_straight (the start of piece 0, where an S-curve
    // too sharp for the rate limit fails first): once the bounds cannot accept, a failure
    // there rejects as the sampled checks would (the same evaluation).
    if (i == 0 && !accept && segment_limit_use(seg, d, ck, 0.0) > 1.0) return Screen::kReject;
    t_piece += D;
  }
  return accept ? Screen::kAccept : Screen::kUnknown;
}

// Checks a straight segment at fixed points of each piece (both sides of every
// jerk switch), then refines around the most used point.
bool verify_straight(const Segment& seg, const StraightCheck& c, int points_per_piece) noexcept {
  if (!straight_kinematics_ok(seg, c)) return false;
  const Screen screen = screen_straight(seg, c);
  if (screen == Screen::kAccept) return true;
  if (screen == Screen::kReject) return false;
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
  const double peak =
      refine_peak([&](double tau) { return use(pc, worst_t0, tau); }, worst_a, worst_b, 12);
  return !bad_motion && peak <= 1.0;
}

}  // namespace

// Acceleration and jerk limits along dir over the time window [t0, t1] of the
// disturbance clock: a from thrust and tilt (eq. 8, 10), j <= omega f_bar with
// the vorticity and the drag rate taken out of the rate budget (eq. 9, 11, ERRATA 1).
void leg_limits(const PlannerLimits& limits, const Checks& c, const DisturbanceEstimate& disturbance,
                const Vec3& dir, double t0, double t1, double* a_out, double* j_out,
                LegBinding* why) noexcept {
  const Vec3 q0 = thrust_offset(disturbance, disturbance.time_s + t0);
  const Vec3 q1 = thrust_offset(disturbance, disturbance.time_s + t1);
  const double a_lim = std::min(accel_limit(dir, q0, c), accel_limit(dir, q1, c));
  const double vort = std::max(disturbance.air_angular_velocity_at(disturbance.time_s + t0).norm(),
                               disturbance.air_angular_velocity_at(disturbance.time_s + t1).norm());
  const double budget = c.rate - vort;
  const double f_low = std::max(c.f_min, std::min({(q0 + a_lim * dir).norm(), (q0 - a_lim * dir).norm(),
                                                   (q1 + a_lim * dir).norm(), (q1 - a_lim * dir).norm()}));
  *a_out = std::min(0.95 * a_lim, limits.max_accel_mps2);
  // The roll/pitch acceleration of a constant-jerk piece is at most |f'|^2 / |f|^2
  // (screen_straight): j <= sqrt(roll_accel) f_low keeps it (0.9: the drag rate's part).
  const double j_alpha = 0.9 * std::sqrt(c.roll_accel) * f_low;
  const double j_rate = 0.8 * budget * f_low - disturbance.drag_accel_rate_mps3.norm();
  *j_out = std::min({j_rate, j_alpha, limits.max_jerk_mps3});
  if (why != nullptr) {
    why->accel = limits.max_accel_mps2 <= 0.95 * a_lim
                     ? Limit::kAccel
                     : std::min(thrust_binding(dir, q0, c), thrust_binding(dir, q1, c));
    why->jerk = *j_out == limits.max_jerk_mps3 ? Limit::kJerk
                : *j_out == j_alpha             ? Limit::kRollAccel
                                                : Limit::kBodyRate;
  }
}

Status solve_straight(const PlannerLimits& limits_, const PlannerOptions& options_, const Vec3& start,
                      const Vec3& dir, double d, double v0, double a0, double vf, double t0,
                      const DisturbanceEstimate& disturbance, double a_cap, double j_cap,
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
  StraightCheck sc{&disturbance, c_straight, std::max({limits_.max_speed_mps, std::abs(v0), vf}),
                   v0 >= 0.0, std::max(limits_.max_accel_mps2, std::abs(a0)), limits_.max_jerk_mps3};
  const double t_est = t0 + d / std::max({0.5 * limits_.max_speed_mps, std::abs(v0), vf, 1.0}) + 2.0;
  double a_lim, j_lim;
  leg_limits(limits_, c, disturbance, dir, t0, t_est, &a_lim, &j_lim);
  a_lim = std::min(a_lim, a_cap);
  j_lim = std::min(j_lim, j_cap);
  if (!(a_lim > 1e-3) || !(j_lim > 1e-3)) {
    LegBinding why;
    leg_limits(limits_, c, disturbance, dir, t0, t_est, &a_lim, &j_lim, &why);
    const bool accel = !(std::min(a_lim, a_cap) > 1e-3);
    const Limit l = accel ? (a_cap < a_lim ? Limit::kAccel : why.accel) : (j_cap < j_lim ? Limit::kJerk : why.jerk);
    return Status::make(StatusCode::kInfeasible,
                        "%s: %s leaves %.3g %s of %s authority (at least 0.001 needed) under the "
                        "limits and the disturbance estimate",
                        limit_field(l), what, accel ? std::min(a_lim, a_cap) : std::min(j_lim, j_cap),
                        accel ? "m/s^2" : "m/s^3", accel ? "acceleration" : "jerk");
  }

  double best_T = kInf;
  Segment cand = *out;
  // Candidate 1: jerk-limited accelerate / cruise / decelerate (beyond the paper).
  if (options_.use_scurve && std::abs(a0) < 1e-9 && v0 >= 0.0 && vf >= 0.0) {
    auto scurve_ok = [&](double k) {
      if (!scurve_profile(d, v0, vf, limits_.max_speed_mps, k * a_lim, k * j_lim, &cand.profile))
        return false;
      cand.t1_s = t0 + cand.profile.duration();
      return verify_straight(cand, sc, 6);
    };
    // The limits above are conservative bounds: try them widened by 20 % first
    // (never beyond the user caps), then as computed, then lower.
    const double k_max = std::min(
        1.2, std::min(limits_.max_accel_mps2 / a_lim, limits_.max_jerk_mps3 / j_lim));
    bool found = k_max > 1.0 && scurve_ok(k_max);
    for (double k = 1.0; !found && k > 0.2; k *= 0.7) found = scurve_ok(k);
    if (found) {
      best_T = cand.profile.duration();
      out->profile = cand.profile;  // the only field a candidate changes (with t1_s, set below)
    }
  }
  // Candidate 2: the min-jerk quintic (eqs. 6-7) with the smallest feasible T.
  // The bisection screens with 16 points; the chosen T is then confirmed with 32.
  // A kinematic pre-screen rejects clearly infeasible T before the flatness checks:
  // the acceleration along h cannot exceed the thrust/tilt bound at either end of the
  // leg (loose: no margin), the jerk cannot exceed (rate + vorticity) f_max + |d/dt s_v|.
  int quintic_points = 16;
  const Checks loose = make_checks(limits_, 0.0);
  const double a_screen = std::max(accel_limit(dir, thrust_offset(disturbance, disturbance.time_s + t0), loose),
                                   accel_limit(dir, thrust_offset(disturbance, disturbance.time_s + t_est), loose));
  const double j_screen = (limits_.max_body_rate_radps + disturbance.air_angular_velocity_radps.norm()) *
                              limits_.max_thrust_mps2 + disturbance.drag_accel_rate_mps3.norm();
  double T_slowest = 0.0;
  auto quintic_ok = [&](double T) {
    T_slowest = std::max(T_slowest, T);
    const PolyPiece q = quintic_min_jerk(T, 0.0, v0, a0, d, vf, 0.0);
    double x[4];
    for (int i = 0; i <= 16; ++i) {
      q.eval(T * i / 16.0, x);
      if (std::abs(x[2]) > a_screen || std::abs(x[3]) > j_screen) return false;
    }
    cand.profile.count = 0;
    cand.profile.append(q);
    cand.t1_s = t0 + T;
    return verify_straight(cand, sc, quintic_points);
  };
  double T_feas = kInf;
  const double vsum = v0 + vf;
  const double T_nat = vsum > 1e-6 ? 2.0 * d / vsum : kInf;
  if (std::isfinite(best_T)) {
    // Feasibility is monotone in T below T_nat: the quintic can only beat the
    // S-curve if it is feasible at the S-curve's duration.
    if (quintic_ok(best_T)) T_feas = best_T;
  } else {
    const double T_guess = std::max({std::sqrt(5.7735 * d / a_lim), std::cbrt(60.0 * d / j_lim),
                                     std::abs(v0) / a_lim + std::abs(a0) / j_lim});
    if (std::isfinite(T_nat) && quintic_ok(T_nat)) T_feas = T_nat;
    double T_try = std::isfinite(T_nat) ? std::min(T_nat, T_guess) : T_guess;
    for (int i = 0; i < 16 && !std::isfinite(T_feas); ++i, T_try *= 1.5)
      if (quintic_ok(T_try)) T_feas = T_try;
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
  if (!std::isfinite(best_T)) {
    // The slowest quintic tried, explained: the limit it exceeds most.
    cand.profile.count = 0;
    cand.profile.append(quintic_min_jerk(T_slowest, 0.0, v0, a0, d, vf, 0.0));
    cand.t1_s = t0 + T_slowest;
    const LimitUse u = explain_segment(cand, disturbance, c, KinematicCaps{sc.v_max, sc.a_cap, sc.j_cap});
    return refusal(u, what, limits_, options_.limit_margin);
  }
  out->t1_s = t0 + best_T;
  return Status::ok();
}


}  // namespace urbanflight::planning::internal

namespace urbanflight::planning {

using internal::kInf;

double reach_speed_for_test(double v, double d, double a, double j) noexcept {
  return internal::reach_speed(v, d, a, j);
}

Status Planner::plan_straight(const Vec3& start, const Vec3& dir, double d, double v0, double a0,
                              double vf, double t0, const DisturbanceEstimate& disturbance,
                              Segment* out) noexcept {
  URBANFLIGHT_RETURN_IF_ERROR(limits_.validate());
  out->heading = HeadingMode::kLegDirection;
  return internal::solve_straight(limits_, options_, start, dir, d, v0, a0, vf, t0, disturbance, kInf, kInf,
                                  "straight leg", out);
}
}  // namespace urbanflight::planning
