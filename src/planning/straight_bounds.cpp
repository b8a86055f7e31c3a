#include "straight_bounds.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace urbanflight {

namespace {

constexpr double kSlack = 1e-9;

}  // namespace

PolyPiece shift_piece(const PolyPiece& p, double a, double b) noexcept {
  static constexpr double kBinom[6][6] = {{1, 0, 0, 0, 0, 0}, {1, 1, 0, 0, 0, 0}, {1, 2, 1, 0, 0, 0},
                                          {1, 3, 3, 1, 0, 0}, {1, 4, 6, 4, 1, 0}, {1, 5, 10, 10, 5, 1}};
  PolyPiece q;
  q.duration_s = b - a;
  for (int k = 0; k < 6; ++k) {
    double s = 0.0, pw = 1.0;
    for (int m = k; m < 6; ++m) {
      s += kBinom[m][k] * p.c[m] * pw;
      pw *= a;
    }
    q.c[k] = s;
  }
  return q;
}

namespace {

// Bounds of one interval [0, D] of the (shifted) piece with the disturbance at its start.
// with_tilt: also the largest tilt of a control point (an angle: atan2 and hypot per point), which
// only explanations read (the acceptance uses the cone test).
bool bound_interval(const PolyPiece& pc, const Vec3& h, const PieceDisturbance& d, const PieceLimits& lim,
                    bool with_tilt, PieceBounds* o) noexcept {
  const double D = std::max(0.0, pc.duration_s);
  // s''(t) = A0 + A1 t + A2 t^2 + A3 t^3; f(t) = s''(t) h + q0 - r t (eq. 17).
  const double A[4] = {2.0 * pc.c[2], 6.0 * pc.c[3], 12.0 * pc.c[4], 20.0 * pc.c[5]};
  const double hq = h.dot(d.q0), hr = h.dot(d.r), rn = d.r.norm();
  // Along h: a cubic; its exact range from derivative_range of a piece whose s'' it is.
  PolyPiece par;
  par.duration_s = D;
  par.c[2] = 0.5 * (A[0] + hq);
  par.c[3] = (A[1] - hr) / 6.0;
  par.c[4] = A[2] / 12.0;
  par.c[5] = A[3] / 20.0;
  double pl, ph;
  derivative_range(par, 2, &pl, &ph);
  const double par_min = pl <= 0.0 && ph >= 0.0 ? 0.0 : std::min(std::abs(pl), std::abs(ph));
  const double par_max = std::max(std::abs(pl), std::abs(ph));
  // Across h: f_perp(t) = q_perp - r_perp t, a segment (closed-form distance to the origin).
  const Vec3 qp = d.q0 - hq * h, rp = d.r - hr * h;
  const double rr = rp.squaredNorm();
  const double tg = rr > 0.0 ? std::clamp(qp.dot(rp) / rr, 0.0, D) : 0.0;
  const double g0 = qp.norm(), g1 = (qp - D * rp).norm();
  const double g_lo = std::min({g0, g1, (qp - tg * rp).norm()});
  const double g_hi = std::max(g0, g1);
  // |f|^2 = f_par^2 + |f_perp|^2.
  double f_lo = std::sqrt(par_min * par_min + g_lo * g_lo);
  double f_hi = std::sqrt(par_max * par_max + g_hi * g_hi);
  // f is a cubic curve: inside the convex hull of its Bezier control points, so inside the
  // thrust ball and the tilt cone (both convex) when they are.
  const Vec3 a0 = A[0] * h + d.q0, a1 = D * (A[1] * h - d.r), a2 = (D * D * A[2]) * h,
             a3 = (D * D * D * A[3]) * h;
  const Vec3 b[4] = {a0, a0 + a1 / 3.0, a0 + (2.0 / 3.0) * a1 + a2 / 3.0, a0 + a1 + a2 + a3};
  double b_max = 0.0, tilt_hi = 0.0;
  bool cone = true;
  const double cos_req = lim.cos_tilt + kSlack * (1.0 - lim.cos_tilt);
  for (const Vec3& x : b) {
    const double n = x.norm();
    b_max = std::max(b_max, n);
    cone = cone && x.z() >= n * cos_req;
    if (with_tilt) tilt_hi = std::max(tilt_hi, std::atan2(std::hypot(x.x(), x.y()), x.z()));
  }
  f_hi = std::min(f_hi, b_max);
  o->f_lo = f_lo;
  o->f_hi = f_hi;
  o->in_tilt_cone = cone;
  o->tilt_hi = tilt_hi;
  o->conditioning_lo = f_hi > 0.0 ? g_lo / f_hi : 0.0;
  if (!(f_lo > 0.0) || !(g_lo > 0.0)) return false;
  // Jerk and snap along h: s''' (quadratic, exact range), s'''' (linear, ends).
  double j_lo, j_hi;
  derivative_range(pc, 3, &j_lo, &j_hi);
  const double ja = std::max(std::abs(j_lo), std::abs(j_hi));
  const double sa = std::max(std::abs(24.0 * pc.c[4]), std::abs(24.0 * pc.c[4] + 120.0 * pc.c[5] * D));
  const double fp = ja + rn;  // |f'| <= |s'''| + |r|
  // Body rate by flatness with e_v = h (flat_axes): omega_y = e1.f'/|f| = (s''' cn - e1.r)/|f|,
  // cn = |f_perp| / |f| in [g_lo / f_hi, g_hi / f_lo]; (omega_x, omega_z) has norm
  // |e2.r| / |f_perp| <= |r| / g_lo (e2 . h = 0 and cn^2 + (h.e3)^2 = 1).
  const double cf_lo = g_lo / (f_hi * f_hi), cf_hi = g_hi / (f_lo * f_lo);
  const double jc_lo = std::min(j_lo * cf_lo, j_lo * cf_hi);
  const double jc_hi = std::max(j_hi * cf_lo, j_hi * cf_hi);
  const double om_lo = jc_lo - rn / f_lo, om_hi = jc_hi + rn / f_lo;
  const double om_abs = std::max(std::abs(om_lo), std::abs(om_hi));
  const double delta = rn / g_lo;
  const double omega = std::sqrt(om_abs * om_abs + delta * delta);
  // Air-relative rate (eq. 11): |omega_y y - R^T omega_c|^2 = (omega_y - p)^2 + |omega_c|^2 - p^2,
  // p = e2 . omega_c; e2 = -(h x f)/|h x f| moves by at most 2 D |r| / g_lo over the interval.
  const Vec3 hx = h.cross(d.q0);
  const Vec3 e2 = -hx / hx.norm();
  const double wc = std::max(d.wc0.norm(), d.wc1.norm());
  const double pw = 2.0 * D * rn / g_lo * wc;
  const double p_lo = std::min(e2.dot(d.wc0), e2.dot(d.wc1)) - pw;
  const double p_hi = std::max(e2.dot(d.wc0), e2.dot(d.wc1)) + pw;
  const double p_min2 = p_lo <= 0.0 && p_hi >= 0.0 ? 0.0 : std::min(p_lo * p_lo, p_hi * p_hi);
  const double dmax = std::max(std::abs(om_hi - p_lo), std::abs(om_lo - p_hi));
  const double air = std::sqrt(dmax * dmax + std::max(0.0, wc * wc - p_min2)) + delta;
  // Yaw rate |omega_z| = |h.e3| |omega_x| / cn <= |r| / g_lo. Angular acceleration in body
  // axes is R^T d/dt omega_world with omega_world = W + omega_z e3, W = f x f' / |f|^2:
  //  - roll/pitch: |W'| + |omega_z| |e3'|, W' = f x f'' / |f|^2 - 2 W (f . f') / |f|^2 with
  //    f'' = s'''' h: |f x f''| = |s''''| |f_perp| and |f . f'| <= |f_par| |s'''| + |f| |r|, or
  //    (the looser form the leg limits use) |W'| <= |s''''| / |f| + |f'|^2 / |f|^2;
  //    |e3'| = |W| <= |omega|;
  //  - yaw: omega_z' with omega_z = (h.e3)(e2.r) / |f_perp|, each factor changing at most at
  //    |omega|, |omega| |r| and |r|: |omega_z'| <= |r| (2 |omega| + |r| / g_lo) / g_lo.
  const double wz = delta;
  const double snap_term = sa * std::min(1.0 / f_lo, g_hi / (f_lo * f_lo));
  const double jerk_term = std::min(fp * fp, 2.0 * omega * (par_max * ja + f_hi * rn)) / (f_lo * f_lo);
  const double axy = snap_term + jerk_term + omega * wz;
  const double az = rn * (2.0 * omega + rn / g_lo) / g_lo;
  o->rate = omega;
  o->air_rate = air;
  o->yaw_rate = wz;
  o->roll_accel = axy;
  o->yaw_accel = az;
  const double k = 1.0 - kSlack;
  return f_hi <= lim.f_max * k && f_lo >= lim.f_min * (1.0 + kSlack) && cone &&
         o->conditioning_lo >= lim.min_conditioning * (1.0 + kSlack) && omega <= lim.rate * k &&
         air <= lim.rate * k && wz <= lim.yaw_rate * k && axy <= lim.roll_accel * k &&
         az <= lim.yaw_accel * k;
}

void merge(const PieceBounds& a, PieceBounds* o) noexcept {
  o->f_lo = std::min(o->f_lo, a.f_lo);
  o->f_hi = std::max(o->f_hi, a.f_hi);
  o->in_tilt_cone = o->in_tilt_cone && a.in_tilt_cone;
  o->tilt_hi = std::max(o->tilt_hi, a.tilt_hi);
  o->conditioning_lo = std::min(o->conditioning_lo, a.conditioning_lo);
  o->rate = std::max(o->rate, a.rate);
  o->air_rate = std::max(o->air_rate, a.air_rate);
  o->yaw_rate = std::max(o->yaw_rate, a.yaw_rate);
  o->roll_accel = std::max(o->roll_accel, a.roll_accel);
  o->yaw_accel = std::max(o->yaw_accel, a.yaw_accel);
}

// The interval [ta, tb] of the piece; a failing interval is halved (the bounds tighten as
// the interval shrinks) down to `depth` more levels.
// complete: bound every sub-interval even after one failed (the bounds then cover the
// whole piece); else stop at the first failure.
bool bound_rec(const PolyPiece& p, double ta, double tb, const Vec3& h, const PieceDisturbance& d,
               const PieceLimits& lim, int depth, bool complete, PieceBounds* o) noexcept {
  const double D = p.duration_s;
  PieceDisturbance ds = d;
  ds.q0 = d.q0 - ta * d.r;
  const double wa = D > 0.0 ? ta / D : 0.0, wb = D > 0.0 ? tb / D : 1.0;
  ds.wc0 = d.wc0 + wa * (d.wc1 - d.wc0);
  ds.wc1 = d.wc0 + wb * (d.wc1 - d.wc0);
  PieceBounds b;
  if (bound_interval(shift_piece(p, ta, tb), h, ds, lim, complete, &b)) {
    merge(b, o);
    return true;
  }
  if (depth == 0) {
    merge(b, o);
    return false;
  }
  const double tm = 0.5 * (ta + tb);
  const bool first = bound_rec(p, ta, tm, h, d, lim, depth - 1, complete, o);
  if (!first && !complete) return false;
  const bool second = bound_rec(p, tm, tb, h, d, lim, depth - 1, complete, o);
  return first && second;
}

}  // namespace

bool bound_straight_piece(const PolyPiece& piece, const Vec3& h, const PieceDisturbance& d,
                          const PieceLimits& lim, PieceBounds* out) noexcept {
  PieceBounds o;
  o.f_lo = std::numeric_limits<double>::infinity();
  o.in_tilt_cone = true;
  o.conditioning_lo = std::numeric_limits<double>::infinity();
  // Sub-intervals where the whole-piece bound is too loose: up to 4 (2 halvings) for the
  // S-curves' pieces of degree <= 4, whose bounds are tight, and up to 32 (5 halvings) for a
  // quintic, whose snap and jerk peak at its ends, where f . f' (the jerk term) vanishes.
  const int depth = piece.c[5] != 0.0 ? 5 : 2;
  const bool ok =
      bound_rec(piece, 0.0, std::max(0.0, piece.duration_s), h, d, lim, depth, out != nullptr, &o);
  if (out != nullptr) *out = o;
  return ok;
}

}  // namespace urbanflight
