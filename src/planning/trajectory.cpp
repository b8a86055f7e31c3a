#include "urbanflight/planning/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <functional>
#include <limits>

#include "fast_math.hpp"
#include "trajectory_internal.hpp"
#include "urbanflight/core/rotation.hpp"

namespace urbanflight {

const char* to_string(SegmentKind k) noexcept {
  switch (k) {
    case SegmentKind::kStraight:
      return "straight";
    case SegmentKind::kTurn:
      return "turn";
    case SegmentKind::kHoverYaw:
      return "hover_yaw";
    case SegmentKind::kLateralCorrection:
      return "lateral_correction";
  }
  return "unknown";
}

namespace {

// 4-point Gauss-Legendre on [0, 1].
constexpr double kGlX[4] = {0.0694318442029737, 0.3300094782075719, 0.6699905217924281, 0.9305681557970263};
constexpr double kGlW[4] = {0.1739274225687269, 0.3260725774312731, 0.3260725774312731, 0.1739274225687269};

// First half of a turn (P- to the bisector) at local time t: heading derivatives
// th = {theta, theta', theta'', theta'''}, cs = {cos theta, sin theta} and, when x is
// not null, the in-plane position (*x, *y).
void turn_half(const TurnShape& s, double t, double* x, double* y, double th[4], double cs[2]) noexcept {
  const double t3 = s.bank.t3;
  if (t3 > 0.0 && t <= t3) {
    int k = 0;
    while (k < kTurnKnots - 1 && t >= s.knot_t[k + 1]) ++k;
    const double tau = std::max(0.0, t - s.knot_t[k]);
    if (x != nullptr && s.position_piece[k]) {
      *x = s.knot_x[k] + s.pos_x[k].value(tau);
      *y = s.knot_y[k] + s.pos_y[k].value(tau);
    } else if (x != nullptr) {
      // Position by fixed-order quadrature of v (cos theta, sin theta) from knot k.
      double sx = 0.0, sy = 0.0;
      for (int i = 0; i < 4; ++i) {
        double sn, cn;
        fast::sincos(s.theta[k].value(kGlX[i] * tau), &sn, &cn);
        sx += kGlW[i] * cn;
        sy += kGlW[i] * sn;
      }
      *x = s.knot_x[k] + s.speed_mps * tau * sx;
      *y = s.knot_y[k] + s.speed_mps * tau * sy;
    }
    s.theta[k].eval(tau, th);
    fast::sincos(th[0], &cs[1], &cs[0]);
    return;
  }
  // Circular arc at constant bank: radius R = v^2 / a_n = v / theta' (ERRATA 5).
  const double w = s.arc_rate_radps;
  const double th3 = s.theta_end_bank;
  const double dt = std::max(0.0, t - t3);
  th[0] = th3 + w * dt;
  th[1] = w;
  th[2] = 0.0;
  th[3] = 0.0;
  fast::sincos(th[0], &cs[1], &cs[0]);
  if (x == nullptr) return;
  if (w > 0.0) {
    const double r = s.speed_mps / w;
    *x = s.knot_x[kTurnKnots] + r * (cs[1] - s.sin_end_bank);
    *y = s.knot_y[kTurnKnots] - r * (cs[0] - s.cos_end_bank);
  } else {
    *x = s.knot_x[kTurnKnots] + s.speed_mps * dt * s.cos_end_bank;
    *y = s.knot_y[kTurnKnots] + s.speed_mps * dt * s.sin_end_bank;
  }
}

}  // namespace

void bank_knot_times(const BangCoastBang& b, double kt[kTurnKnots + 1]) noexcept {
  static_assert(kTurnKnots == 8, "the knot layout below is for 8 intervals");
  const double t1 = b.t1, t2 = b.t2, t3 = b.t3;
  kt[0] = 0.0;
  kt[kTurnKnots] = t3;
  kt[kTurnKnots / 2] = 0.5 * t3;
  if (!(t2 > t1 * (1.0 + 1e-9))) {  // no coast: the switch is at t3 / 2, 4 intervals per half
    for (int k = 1; k < 4; ++k) {
      kt[k] = 0.5 * t3 * k / 4.0;
      kt[kTurnKnots - k] = t3 - kt[k];
    }
    return;
  }
  // k1 intervals on each bang phase and 8 - 2 k1 on the coast, k1 in 1..3 chosen for the most
  // even interval lengths (the Hermite pieces and the quadratures are most accurate then).
  int k1 = 1;
  double best = std::numeric_limits<double>::infinity();
  for (int k = 1; k <= 3; ++k) {
    const double len = std::max(t1 / k, (t2 - t1) / (kTurnKnots - 2 * k));
    if (len < best) best = len, k1 = k;
  }
  const int kc = kTurnKnots - 2 * k1;
  for (int k = 1; k <= k1; ++k) kt[k] = t1 * k / k1;
  for (int k = 1; k < kc / 2; ++k) kt[k1 + k] = t1 + (t2 - t1) * k / kc;
  for (int k = 1; k < kTurnKnots / 2; ++k) kt[kTurnKnots - k] = t3 - kt[k];
}

void finalize_turn_positions(TurnShape* s) noexcept {
  const double t3 = s->bank.t3;
  for (bool& b : s->position_piece) b = false;
  if (!(t3 > 0.0)) return;
  const double v = s->speed_mps;
  // Velocity and acceleration components at the start (tau = 0) or end (tau = dk) of piece k.
  auto state = [&](int k, double tau, double out[4]) {
    double th[4], sn, cn;
    s->theta[k].eval(tau, th);
    fast::sincos(th[0], &sn, &cn);
    out[0] = v * cn, out[1] = -v * th[1] * sn;  // x', x''
    out[2] = v * sn, out[3] = v * th[1] * cn;   // y', y''
  };
  double a[4], b[4];
  state(0, 0.0, a);
  for (int k = 0; k < kTurnKnots; ++k) {
    const double dk = s->knot_t[k + 1] - s->knot_t[k];
    if (k + 1 < kTurnKnots)
      state(k + 1, 0.0, b);
    else
      state(k, dk, b);
    s->pos_x[k] = quintic_min_jerk(dk, 0.0, a[0], a[1], s->knot_x[k + 1] - s->knot_x[k], b[0], b[1]);
    s->pos_y[k] = quintic_min_jerk(dk, 0.0, a[2], a[3], s->knot_y[k + 1] - s->knot_y[k], b[2], b[3]);
    for (int i = 0; i < 4; ++i) a[i] = b[i];
    // A bank switch inside the interval (the roll acceleration jumps) makes the heading
    // piece stiff there; the quintic position would be off by ~1e-7 m: keep the quadrature.
    const double lo = s->knot_t[k], hi = s->knot_t[k + 1];
    const bool has_switch = (s->bank.t1 > lo && s->bank.t1 < hi) || (s->bank.t2 > lo && s->bank.t2 < hi);
    s->position_piece[k] = !has_switch;
  }
}

namespace {

// Turn kinematics from the first half, mirrored about the bisector through the
// corner C = (L, 0) in the second half. The mirror m(q) = 2 (b . q) b - q is linear, so
// the second half maps the first half's in-plane coordinates with the world images of
// the mirrored axes, m(e_u) and m(e_w), about C (velocity and jerk also reverse with
// time). One sincos of the heading; e_v = v / |v| at the constant speed v, and its
// rate (a - e_v (e_v . a)) / v = a / v (the acceleration is normal to the velocity).
void turn_kinematics(const Segment& seg, double t, Kinematics* k, bool with_position) noexcept {
  const TurnShape& s = *seg.turn;
  const bool second = t > s.half_s;
  double x = 0.0, y = 0.0, th[4], cs[2];
  turn_half(s, second ? std::max(0.0, 2.0 * s.half_s - t) : t, with_position ? &x : nullptr, &y, th, cs);
  Vec3 bu = s.u, bw = s.w;
  if (second) {
    const Vec3 b = s.bisector_u * s.u + s.bisector_w * s.w;
    bu = (2.0 * s.bisector_u) * b - s.u;
    bw = (2.0 * s.bisector_w) * b - s.w;
  }
  const double v = s.speed_mps, c = cs[0], sn = cs[1];
  const double rev = second ? -1.0 : 1.0;
  const Vec3 tangent = c * bu + sn * bw;  // velocity direction of the first half
  const Vec3 normal = c * bw - sn * bu;
  if (with_position) {
    if (second)
      k->p = seg.start_m + s.corner_distance_m * s.u + (x - s.corner_distance_m) * bu + y * bw;
    else
      k->p = seg.start_m + x * bu + y * bw;
  } else {
    k->p = seg.start_m;
  }
  k->v = (rev * v) * tangent;
  k->a = (v * th[1]) * normal;
  k->j = (rev * v * th[2]) * normal - (rev * v * th[1] * th[1]) * tangent;
  if (v > 1e-12) {
    k->ev = rev * tangent;
    k->ev_dot = th[1] * normal;
  } else {
    k->ev = seg.dir;
    k->ev_dot.setZero();
  }
}

void yaw_profile_heading(const Segment& s, double t, Vec3* ev, Vec3* ev_dot) noexcept {
  double x[3];
  s.yaw_profile.eval(t, x);
  const double span = std::abs(s.yaw_profile.target);
  const double sigma = span > 0.0 ? x[0] / s.yaw_profile.target : 0.0;
  const double sigma_dot = span > 0.0 ? x[1] / s.yaw_profile.target : 0.0;
  const double psi = s.yaw0_rad + sigma * s.dyaw_rad;
  const double el = s.el0_rad + sigma * s.del_rad;
  const double cp = std::cos(psi), sp = std::sin(psi), ce = std::cos(el), se = std::sin(el);
  *ev = Vec3(ce * cp, ce * sp, se) + (1.0 - sigma) * s.ev_offset0 + sigma * s.ev_offset1;
  *ev_dot = sigma_dot * (s.dyaw_rad * ce * Vec3(-sp, cp, 0.0) + s.del_rad * Vec3(-se * cp, -se * sp, ce) +
                         (s.ev_offset1 - s.ev_offset0));
}

// ZYX roll, pitch, yaw as euler_from_rotation (core/rotation), with fast_atan2.
Vec3 euler_of(const Mat3& r) noexcept {
  const double sp = std::clamp(-r(2, 0), -1.0, 1.0);
  const double pitch = std::asin(sp);
  if (std::abs(sp) > 1.0 - 1e-12) return Vec3(0.0, pitch, fast::atan2(-r(0, 1), r(1, 1)));
  return Vec3(fast::atan2(r(2, 1), r(2, 2)), pitch, fast::atan2(r(1, 0), r(0, 0)));
}

// Shepperd's method on an orthonormal matrix, w >= 0 (as quaternion_from_rotation,
// inlined for the sampling loop, without its final normalisation).
Quat quaternion_of(const Mat3& r) noexcept {
  const double tr = r(0, 0) + r(1, 1) + r(2, 2);
  double w, x, y, z;
  if (tr > 0.0) {
    const double s = 2.0 * std::sqrt(1.0 + tr), is = 1.0 / s;
    w = 0.25 * s, x = (r(2, 1) - r(1, 2)) * is, y = (r(0, 2) - r(2, 0)) * is, z = (r(1, 0) - r(0, 1)) * is;
  } else if (r(0, 0) > r(1, 1) && r(0, 0) > r(2, 2)) {
    const double s = 2.0 * std::sqrt(1.0 + r(0, 0) - r(1, 1) - r(2, 2)), is = 1.0 / s;
    w = (r(2, 1) - r(1, 2)) * is, x = 0.25 * s, y = (r(0, 1) + r(1, 0)) * is, z = (r(0, 2) + r(2, 0)) * is;
  } else if (r(1, 1) > r(2, 2)) {
    const double s = 2.0 * std::sqrt(1.0 + r(1, 1) - r(0, 0) - r(2, 2)), is = 1.0 / s;
    w = (r(0, 2) - r(2, 0)) * is, x = (r(0, 1) + r(1, 0)) * is, y = 0.25 * s, z = (r(1, 2) + r(2, 1)) * is;
  } else {
    const double s = 2.0 * std::sqrt(1.0 + r(2, 2) - r(0, 0) - r(1, 1)), is = 1.0 / s;
    w = (r(1, 0) - r(0, 1)) * is, x = (r(0, 2) + r(2, 0)) * is, y = (r(1, 2) + r(2, 1)) * is, z = 0.25 * s;
  }
  // R is orthonormal to rounding (unit e3, e2 and their cross product), so the
  // quaternion is unit to rounding as well: only the sign is fixed (w >= 0).
  if (w < 0.0) return Quat(-w, -x, -y, -z);
  return Quat(w, x, y, z);
}

}  // namespace

namespace {

void kinematics_impl(const Segment& s, double t, Kinematics* k, bool with_position) noexcept {
  t = std::clamp(t, 0.0, std::max(0.0, s.duration()));
  switch (s.kind) {
    case SegmentKind::kStraight: {
      double x[4];
      s.profile.eval(t, x);
      k->p = s.start_m + x[0] * s.dir;
      k->v = x[1] * s.dir;
      k->a = x[2] * s.dir;
      k->j = x[3] * s.dir;
      break;
    }
    case SegmentKind::kTurn:
      if (s.turn != nullptr) {
        turn_kinematics(s, t, k, with_position);
        break;
      }
      [[fallthrough]];  // a turn without its shape (not planned): at rest at its start
    case SegmentKind::kHoverYaw:
      k->p = s.start_m;
      k->v.setZero();
      k->a.setZero();
      k->j.setZero();
      break;
    case SegmentKind::kLateralCorrection: {
      double x[4];
      for (int i = 0; i < 3; ++i) {
        s.axis[i].eval(t, x);
        k->p[i] = s.start_m[i] + x[0];
        k->v[i] = x[1];
        k->a[i] = x[2];
        k->j[i] = x[3];
      }
      break;
    }
  }
  // A turn sets its velocity heading itself (turn_kinematics).
  if (s.kind == SegmentKind::kTurn && s.turn != nullptr && s.heading == HeadingMode::kVelocity) return;
  switch (s.heading) {
    case HeadingMode::kLegDirection:
      k->ev = s.dir;
      k->ev_dot.setZero();
      break;
    case HeadingMode::kVelocity: {
      const double sp = k->v.norm();
      if (sp > 1e-12) {
        const double inv = 1.0 / sp;
        k->ev = k->v * inv;
        k->ev_dot = (k->a - k->ev * k->ev.dot(k->a)) * inv;
      } else {
        k->ev = s.dir;
        k->ev_dot.setZero();
      }
      break;
    }
    case HeadingMode::kBlended: {
      // beta(|v|) = max(0, 0.1 - |v|)^2 / 0.1: a C1 blend towards dir below 0.1 m/s so that
      // e_v is defined at rest (beta = 0.1 there) and its rate, hence the body rate, stays
      // continuous where the blend ends; exact zero side-slip above 0.1 m/s.
      constexpr double kBlend = 0.1;
      const double sp = k->v.norm();
      const double gap = std::max(0.0, kBlend - sp);
      const double beta = gap * gap / kBlend;
      const double dsp = sp > 1e-12 ? k->v.dot(k->a) / sp : 0.0;
      const double beta_dot = -2.0 * gap / kBlend * dsp;
      const Vec3 w = k->v + beta * s.dir;
      const Vec3 w_dot = k->a + beta_dot * s.dir;
      const double wn = w.norm();
      if (wn > 1e-12) {
        const double inv = 1.0 / wn;
        k->ev = w * inv;
        k->ev_dot = (w_dot - k->ev * k->ev.dot(w_dot)) * inv;
      } else {
        k->ev = s.dir;
        k->ev_dot.setZero();
      }
      break;
    }
    case HeadingMode::kYawProfile:
      yaw_profile_heading(s, t, &k->ev, &k->ev_dot);
      break;
  }
}

}  // namespace

void segment_kinematics(const Segment& s, double t, Kinematics* k) noexcept {
  kinematics_impl(s, t, k, true);
}

void segment_kinematics_no_position(const Segment& s, double t, Kinematics* k) noexcept {
  kinematics_impl(s, t, k, false);
}

namespace {

struct FlatAxes {
  Vec3 e1, e2, e3;
  double fn, cn;      // |f| (0 for a zero thrust vector), |e3 x e_v|
  double wx, wy, wz;  // body rate
  bool parallel;      // e_v parallel to e3 (a fixed axis replaced it)
};

// Eqs. (17)-(22) with ERRATA 9: e3 = f/|f|, e2 = e3 x e_v / |e3 x e_v|, e1 = e2 x e3.
// Body rates from the derivatives of the axes, omega = (e2'.e3, e3'.e1, e1'.e2)
// (ERRATA 1: the full rate), without forming the derivatives of the axes:
//  - e3' = (f' - e3 (e3 . f')) / |f|, so omega_x = e2'.e3 = -e2.e3' = -e2.f' / |f| and
//    omega_y = e3'.e1 = e1.f' / |f|;
//  - e2 . e_v = 0 with e_v = cn e1 + (e_v.e3) e3 (cn = |e3 x e_v|, e_v a unit vector) gives
//    e2'.e_v = -cn omega_z + (e_v.e3) omega_x = -e2.e_v', so
//    omega_z = ((e_v.e3) omega_x + e2.e_v') / cn.
// Degenerate cases: a zero thrust vector maps to e3 = z with e3' = 0, an e_v parallel
// to e3 to a fixed axis with e2' = 0 (omega_x = omega_z = 0).
inline void flat_axes(const Vec3& f, const Vec3& f_dot, const Vec3& ev, const Vec3& ev_dot,
                      FlatAxes* o) noexcept {
  double fn = f.norm();  // eq. (18)
  Vec3 e3 = Vec3::UnitZ();
  double inv_fn = 0.0;  // e3' = 0 for a zero thrust vector
  if (fn > 1e-9) {      // one division per normalisation (multiplies by the reciprocal)
    inv_fn = 1.0 / fn;
    e3 = f * inv_fn;  // eq. (19)
  } else {
    fn = 0.0;
  }
  Vec3 c = e3.cross(ev);
  double cn = c.norm();
  o->parallel = cn < 1e-12;
  if (o->parallel) {  // e_v parallel to e3: any horizontal-ish axis keeps the attitude finite
    const Vec3 alt = std::abs(e3.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
    c = e3.cross(alt);
    cn = c.norm();
  }
  const double inv_cn = 1.0 / cn;
  o->e3 = e3;
  o->e2 = c * inv_cn;       // eq. (21), ERRATA 9
  o->e1 = o->e2.cross(e3);  // eq. (22)
  o->fn = fn;
  o->cn = cn;
  o->wy = o->e1.dot(f_dot) * inv_fn;
  o->wx = 0.0, o->wz = 0.0;
  if (!o->parallel) {
    o->wx = -o->e2.dot(f_dot) * inv_fn;
    o->wz = (ev.dot(e3) * o->wx + o->e2.dot(ev_dot)) * inv_cn;
  }
}

// Drag at the planned air velocity (DisturbanceEstimate's model; docs/planner.md, "Drag at the
// planned air velocity"). The attitude depends on the drag through f = a - g - s (eq. 17) and
// the drag on the attitude through v_a^B = R^T (v - w): s is a fixed point of
//   s = b + R sigma(u),  u = R^T v_a,  sigma(u) = -c o u |u|,  b = drag_accel_at(tau) - ref,
// and the rate the body rate needs (f' = j - s', eqs. 20-22) one of
//   s' = b' + R (omega x sigma(u) + sigma'),  sigma' = -2 c o |u| o u',
//   u' = R^T (a - w') - omega x u                              (R' = R [omega]x),
// with R and omega from (f, f') by flat_axes. Both are iterated together from the world-frame
// model (R = I). A change ds turns the thrust axis by at most |ds| / |f| (over the
// conditioning |e3 x e_v| for the axes about it), and that turns sigma with the body and
// changes u: s changes by at most (|sigma| + 2 |c|_inf |u|^2) |ds| / (|f| cn), a contraction
// while the drag is well below the thrust (the S1000 at 15 m/s air speed: |sigma| = 6 m/s^2
// against f ~ 11 m/s^2; the rigid rotation of sigma dominates, so the measured factor is
// about |sigma| / |f|). Stops when s and s' change by less than kDragTol (relative to 1 +
// their size) or after kDragIterations; *converged false then (the planner's checks reject
// such a point: it is reported as ill-conditioned).
constexpr int kDragIterations = 40;
constexpr double kDragTol = 1e-10;

inline Vec3 drag_sigma(const Vec3& c, const Vec3& u) noexcept {
  return Vec3(-c.x() * u.x() * std::abs(u.x()), -c.y() * u.y() * std::abs(u.y()),
              -c.z() * u.z() * std::abs(u.z()));
}

// flat_axes with the drag at the planned air velocity; *s_out the drag used (may be null).
inline bool flat_axes_drag(const Kinematics& k, const DisturbanceEstimate& d, double tau, FlatAxes* x,
                           Vec3* s_out) noexcept {
  const Vec3& c = d.drag_coeff_per_m;
  const Vec3 b = d.drag_accel_at(tau) - d.drag_model_ref_mps2;
  const Vec3& b_rate = d.drag_accel_rate_mps3;
  const Vec3 va = k.v - d.wind_at(tau);
  const Vec3 aa = k.a - d.wind_rate_mps2;  // d/dt v_a
  auto sigma_rate = [&](const Vec3& u, const Vec3& ud) {
    return Vec3(-2.0 * c.x() * std::abs(u.x()) * ud.x(), -2.0 * c.y() * std::abs(u.y()) * ud.y(),
                -2.0 * c.z() * std::abs(u.z()) * ud.z());
  };
  Vec3 s = b + drag_sigma(c, va), s_dot = b_rate + sigma_rate(va, aa);
  bool converged = false;
  for (int i = 0; i < kDragIterations && !converged; ++i) {
    flat_axes(k.a - gravity_enu() - s, k.j - s_dot, k.ev, k.ev_dot, x);
    const Vec3 u(x->e1.dot(va), x->e2.dot(va), x->e3.dot(va));  // R^T v_a
    const Vec3 w(x->wx, x->wy, x->wz);
    const Vec3 ud = Vec3(x->e1.dot(aa), x->e2.dot(aa), x->e3.dot(aa)) - w.cross(u);
    const Vec3 sb = drag_sigma(c, u);                  // body axes
    const Vec3 sbd = w.cross(sb) + sigma_rate(u, ud);  // R^T (d/dt (R sigma))
    const Vec3 s_new = b + sb.x() * x->e1 + sb.y() * x->e2 + sb.z() * x->e3;
    const Vec3 sd_new = b_rate + sbd.x() * x->e1 + sbd.y() * x->e2 + sbd.z() * x->e3;
    if (!all_finite(s_new) || !all_finite(sd_new)) break;
    converged = (s_new - s).norm() <= kDragTol * (1.0 + s_new.norm()) &&
                (sd_new - s_dot).norm() <= kDragTol * (1.0 + sd_new.norm());
    s = s_new;
    s_dot = sd_new;
  }
  if (!converged && !(all_finite(s) && all_finite(s_dot))) {  // diverged: the held estimate (finite)
    s = d.drag_accel_at(tau);
    s_dot = b_rate;
  }
  flat_axes(k.a - gravity_enu() - s, k.j - s_dot, k.ev, k.ev_dot, x);
  if (s_out != nullptr) *s_out = s;
  return converged;
}

// The axes of flatness at k with d's drag: held (drag_accel_at(tau)) or at the planned air velocity.
inline bool flat_axes_of(const Kinematics& k, const DisturbanceEstimate& d, double tau,
                         FlatAxes* x) noexcept {
  if (d.has_drag_model()) return flat_axes_drag(k, d, tau, x, nullptr);
  flat_axes(k.a - gravity_enu() - d.drag_accel_at(tau), k.j - d.drag_accel_rate_mps3, k.ev, k.ev_dot, x);
  return true;
}

}  // namespace

void flatness_core(const Kinematics& k, const DisturbanceEstimate& d, double tau, FlatState* out) noexcept {
  FlatAxes x;  // eq. (17): f = a - g - s, the drag held or at the planned air velocity
  const bool converged = flat_axes_of(k, d, tau, &x);
  out->world_R_body.col(0) = x.e1;
  out->world_R_body.col(1) = x.e2;
  out->world_R_body.col(2) = x.e3;
  out->body_rate_radps = Vec3(x.wx, x.wy, x.wz);
  // eq. (11): omega_a = omega - R^T omega_c
  const Vec3 wc = d.air_angular_velocity_at(tau);
  out->air_body_rate_radps = Vec3(x.wx - x.e1.dot(wc), x.wy - x.e2.dot(wc), x.wz - x.e3.dot(wc));
  out->thrust_mps2 = x.fn;
  out->cos_tilt = x.e3.z();
  // A drag fixed point that did not converge is refused by the checks as ill-conditioned.
  out->heading_conditioning = converged ? x.cn : 0.0;
}

TurnFrame turn_frame(const Segment& seg, const DisturbanceEstimate& d) noexcept {
  const TurnShape& s = *seg.turn;
  const Vec3 b = s.u.cross(s.w);
  auto in_frame = [&](const Vec3& x) { return Vec3(s.u.dot(x), s.w.dot(x), b.dot(x)); };
  TurnFrame f;
  // q(t) = -g - s_v(tau), tau - d.time_s = seg.t0_s + t (eq. 17); omega_c likewise (eq. 11).
  f.q0 = in_frame(-gravity_enu() - d.drag_accel_mps2 - seg.t0_s * d.drag_accel_rate_mps3);
  f.q_rate = in_frame(-d.drag_accel_rate_mps3);
  f.wc0 = in_frame(d.air_angular_velocity_radps + seg.t0_s * d.air_angular_velocity_rate_radps2);
  f.wc_rate = in_frame(d.air_angular_velocity_rate_radps2);
  f.up = in_frame(Vec3::UnitZ());
  return f;
}

namespace {

// The turn in its own frame at local time t from the first half's heading state
// (th, cs) at the time that t maps to: velocity, acceleration, jerk and the heading
// reference in the plane (mirrored about the bisector in the second half, where
// velocity and jerk also reverse with time), then flatness (flat_axes) on frame
// coordinates. Flatness only uses norms, dot and cross products, which a rotation of
// the frame leaves unchanged; the tilt is e3 . z with z in frame coordinates.
void turn_check_at(const Segment& seg, const TurnFrame& fr, const DisturbanceEstimate& d, double t,
                   bool second, const double th[4], const double cs[2], CheckState* out,
                   bool world = false) noexcept {
  const TurnShape& s = *seg.turn;
  const double v = s.speed_mps, c = cs[0], sn = cs[1];
  // Not a planned turn (or degenerate), or a drag model (the frame's q is linear in time only
  // for a held drag): the world-frame equations.
  if (world || !(v > 1e-12) || d.has_drag_model()) {
    Kinematics k;
    turn_kinematics(seg, t, &k, false);
    FlatState fs;
    flatness_core(k, d, d.time_s + seg.t0_s + t, &fs);
    out->thrust_mps2 = fs.thrust_mps2;
    out->cos_tilt = fs.cos_tilt;
    out->heading_conditioning = fs.heading_conditioning;
    out->rate_sq = fs.body_rate_radps.squaredNorm();
    out->air_rate_sq = fs.air_body_rate_radps.squaredNorm();
    out->body_rate_radps = fs.body_rate_radps;
    out->accel_mps2 = k.a.norm();
    out->jerk_mps3 = k.j.norm();
    out->finite = k.v.allFinite() && std::isfinite(out->rate_sq) && std::isfinite(out->air_rate_sq);
    return;
  }
  // Unit tangent and normal of the first half, acceleration and jerk in the plane.
  double tx = c, ty = sn, nx = -sn, ny = c;
  const double a_n = v * th[1], j_n = v * th[2], j_t = -v * th[1] * th[1];
  if (second) {  // mirror m(q) = 2 (b . q) b - q; the tangent also reverses
    const double bx = s.bisector_u, by = s.bisector_w;
    const double dt = 2.0 * (bx * tx + by * ty), dn = 2.0 * (bx * nx + by * ny);
    tx = -(dt * bx - tx), ty = -(dt * by - ty);
    nx = dn * bx - nx, ny = dn * by - ny;
  }
  // The second half's jerk: -m(j_n n + j_t t) = -j_n m(n) + j_t (-m(t)).
  const double sj = second ? -1.0 : 1.0;
  const Vec3 q = fr.q0 + t * fr.q_rate;
  const Vec3 f(a_n * nx + q.x(), a_n * ny + q.y(), q.z());  // eq. (17)
  // f' = j - d/dt s_v (q_rate = -d/dt s_v in frame coordinates).
  const Vec3 f_dot(sj * j_n * nx + j_t * tx + fr.q_rate.x(), sj * j_n * ny + j_t * ty + fr.q_rate.y(),
                   fr.q_rate.z());
  const Vec3 ev(tx, ty, 0.0), ev_dot(th[1] * nx, th[1] * ny, 0.0);
  FlatAxes x;
  flat_axes(f, f_dot, ev, ev_dot, &x);
  if (x.parallel) {  // the replacement axis is a world axis: the world-frame equations
    turn_check_at(seg, fr, d, t, second, th, cs, out, true);
    return;
  }
  const Vec3 wc = fr.wc0 + t * fr.wc_rate;  // eq. (11)
  const double ax = x.wx - x.e1.dot(wc), ay = x.wy - x.e2.dot(wc), az = x.wz - x.e3.dot(wc);
  out->thrust_mps2 = x.fn;
  out->cos_tilt = x.e3.dot(fr.up);
  out->heading_conditioning = x.cn;
  out->rate_sq = x.wx * x.wx + x.wy * x.wy + x.wz * x.wz;
  out->air_rate_sq = ax * ax + ay * ay + az * az;
  out->body_rate_radps = Vec3(x.wx, x.wy, x.wz);
  out->accel_mps2 = std::abs(a_n);
  out->jerk_mps3 = std::sqrt(j_n * j_n + j_t * j_t);  // finite, moderate: no hypot scaling needed
  out->finite = std::isfinite(out->rate_sq) && std::isfinite(out->air_rate_sq);
}

}  // namespace

void turn_check_state(const Segment& seg, const TurnFrame& fr, const DisturbanceEstimate& d, double t,
                      CheckState* out) noexcept {
  t = std::clamp(t, 0.0, std::max(0.0, seg.duration()));
  const TurnShape& s = *seg.turn;
  const bool second = t > s.half_s;
  double th[4], cs[2];
  turn_half(s, second ? std::max(0.0, 2.0 * s.half_s - t) : t, nullptr, nullptr, th, cs);
  turn_check_at(seg, fr, d, t, second, th, cs, out);
}

void turn_check_pair(const Segment& seg, const TurnFrame& fr, const DisturbanceEstimate& d, double t,
                     CheckState* first, CheckState* mirrored) noexcept {
  const TurnShape& s = *seg.turn;
  t = std::clamp(t, 0.0, std::max(0.0, s.half_s));
  double th[4], cs[2];
  turn_half(s, t, nullptr, nullptr, th, cs);
  turn_check_at(seg, fr, d, t, false, th, cs, first);
  turn_check_at(seg, fr, d, std::max(0.0, seg.duration() - t), true, th, cs, mirrored);
}

// Eqs. (17)-(22) with ERRATA 9: e3 = f/|f|, e2 = e3 x e_v / |e3 x e_v|, e1 = e2 x e3.
// Body rates from the derivatives of the axes: omega = (e2'.e3, e3'.e1, e1'.e2).
void flatness(const Kinematics& k, const DisturbanceEstimate& d, double tau, TrajectorySample* out) noexcept {
  // flatness_core's equations, with the axes used directly (no FlatState).
  FlatAxes x;  // eq. (17)
  flat_axes_of(k, d, tau, &x);
  Mat3 r;
  r.col(0) = x.e1;
  r.col(1) = x.e2;
  r.col(2) = x.e3;
  const Vec3 wc = d.air_angular_velocity_at(tau);  // eq. (11)
  out->position_m = k.p;
  out->velocity_mps = k.v;
  out->acceleration_mps2 = k.a;
  out->jerk_mps3 = k.j;
  out->body_rate_radps = Vec3(x.wx, x.wy, x.wz);
  out->air_body_rate_radps = Vec3(x.wx - x.e1.dot(wc), x.wy - x.e2.dot(wc), x.wz - x.e3.dot(wc));
  out->attitude = quaternion_of(r);
  out->euler_rad = euler_of(r);
  out->thrust_mps2 = x.fn;
  out->tilt_rad = fast::acos(std::clamp(x.e3.z(), -1.0, 1.0));
  out->heading_conditioning = x.cn;
}

Trajectory::Trajectory(int max_segments, int max_passed, int max_skipped, int max_turns)
    : segments_(static_cast<std::size_t>(std::max(1, max_segments))),
      turns_(static_cast<std::size_t>(std::max(1, max_turns))),
      passed_(static_cast<std::size_t>(std::max(1, max_passed))),
      skipped_(static_cast<std::size_t>(std::max(1, max_skipped))) {}

namespace {

// The first n entries of src, then default entries up to capacity (at least 1).
template <class T>
void copy_prefix(const std::vector<T>& src, int n, int capacity, std::vector<T>* dst) {
  const std::size_t used = static_cast<std::size_t>(std::max(0, n));
  const std::size_t size = std::max<std::size_t>({1, used, static_cast<std::size_t>(std::max(0, capacity))});
  dst->clear();
  dst->reserve(size);
  dst->assign(src.begin(), src.begin() + static_cast<std::ptrdiff_t>(used));
  dst->resize(size);
}

}  // namespace

void Trajectory::copy_from(const Trajectory& o, bool compact) {
  const auto cap = [compact](int used, std::size_t capacity) {
    return compact ? used : static_cast<int>(capacity);
  };
  copy_prefix(o.segments_, o.segment_count_, cap(o.segment_count_, o.segments_.size()), &segments_);
  copy_prefix(o.turns_, o.turn_count_, cap(o.turn_count_, o.turns_.size()), &turns_);
  copy_prefix(o.passed_, o.passed_count_, cap(o.passed_count_, o.passed_.size()), &passed_);
  copy_prefix(o.skipped_, o.skipped_count_, cap(o.skipped_count_, o.skipped_.size()), &skipped_);
  // The copied turn segments point into o's pool: the same slots of this one.
  const TurnShape* first = o.turns_.data();
  const TurnShape* last = first + o.turn_count_;
  const std::less<const TurnShape*> before;
  for (int i = 0; i < o.segment_count_; ++i) {
    Segment& g = segments_[static_cast<std::size_t>(i)];
    if (g.turn == nullptr) continue;
    g.turn = !before(g.turn, first) && before(g.turn, last)
                 ? &turns_[static_cast<std::size_t>(g.turn - first)]
                 : nullptr;
  }
  duration_s_ = o.duration_s_;
  segment_count_ = o.segment_count_;
  turn_count_ = o.turn_count_;
  passed_count_ = o.passed_count_;
  skipped_count_ = o.skipped_count_;
  disturbance_ = o.disturbance_;
  diagnostics_ = o.diagnostics_;
}

Trajectory::Trajectory(const Trajectory& other) { copy_from(other, false); }

Trajectory& Trajectory::operator=(const Trajectory& other) {
  if (this != &other) copy_from(other, false);
  return *this;
}

Trajectory Trajectory::compact() const {
  // From empty pools: a (1, 1, 1, 1) start would allocate and build one entry of each only
  // for copy_from to replace them (a quarter of the copy's cost for a 10-waypoint route).
  Trajectory c{NoStorage{}};
  c.copy_from(*this, true);
  return c;
}

std::size_t Trajectory::memory_bytes() const noexcept {
  return sizeof(Trajectory) + segments_.size() * sizeof(Segment) + turns_.size() * sizeof(TurnShape) +
         (passed_.size() + skipped_.size()) * sizeof(PassedWaypoint);
}

void Trajectory::clear() noexcept {
  duration_s_ = 0.0;
  segment_count_ = passed_count_ = skipped_count_ = turn_count_ = 0;
  diagnostics_ = PlannerDiagnostics{};
}

void Trajectory::truncate(int segments, int passed, int skipped) noexcept {
  segment_count_ = std::clamp(segments, 0, segment_count_);
  passed_count_ = std::clamp(passed, 0, passed_count_);
  skipped_count_ = std::clamp(skipped, 0, skipped_count_);
  duration_s_ = segment_count_ > 0 ? segments_[segment_count_ - 1].t1_s : 0.0;  // in time order
  // The pool keeps the shapes of the kept turns (pushed in order: up to the last kept one's).
  turn_count_ = 0;
  for (int i = segment_count_ - 1; i >= 0; --i) {
    if (segments_[i].turn != nullptr) {
      turn_count_ = static_cast<int>(segments_[i].turn - turns_.data()) + 1;
      break;
    }
  }
}

bool Trajectory::push_segment(const Segment& s) noexcept {
  if (segment_count_ >= static_cast<int>(segments_.size())) return false;
  const TurnShape* shape = nullptr;
  if (s.kind == SegmentKind::kTurn) {
    if (s.turn == nullptr || turn_count_ >= static_cast<int>(turns_.size())) return false;
    TurnShape& slot = turns_[static_cast<std::size_t>(turn_count_++)];
    if (&slot != s.turn) slot = *s.turn;
    shape = &slot;
  }
  Segment& d = segments_[segment_count_++];
  d = s;
  d.turn = shape;
  duration_s_ = std::max(duration_s_, s.t1_s);
  return true;
}

bool Trajectory::push_passed(const PassedWaypoint& w) noexcept {
  if (passed_count_ >= static_cast<int>(passed_.size())) return false;
  passed_[passed_count_++] = w;
  return true;
}

bool Trajectory::push_skipped(const PassedWaypoint& w) noexcept {
  if (skipped_count_ >= static_cast<int>(skipped_.size())) return false;
  skipped_[skipped_count_++] = w;
  return true;
}

namespace {

// Clamps t to [0, duration] (NaN to 0) and returns the index of the last segment
// with t0 <= t, trying the hint first (sorted batches advance it by one or zero).
int locate(const Segment* segments, int count, double duration_s, double* t, int hint) noexcept {
  double tc = *t;
  if (!(tc >= 0.0)) tc = 0.0;  // also maps NaN to the start
  if (tc > duration_s) tc = duration_s;
  *t = tc;
  for (int c = hint; c <= hint + 1 && c < count; ++c) {
    if (c >= 0 && segments[c].t0_s <= tc && (c + 1 == count || segments[c + 1].t0_s > tc)) return c;
  }
  int lo = 0, hi = count - 1;  // binary search over start times
  while (lo < hi) {
    const int mid = (lo + hi + 1) / 2;
    if (segments[mid].t0_s <= tc)
      lo = mid;
    else
      hi = mid - 1;
  }
  return lo;
}

void sample_at(const Segment* segments, int index, const DisturbanceEstimate& d, double t,
               TrajectorySample* out) noexcept {
  const Segment& s = segments[index];
  Kinematics k;
  segment_kinematics(s, t - s.t0_s, &k);
  flatness(k, d, d.time_s + t, out);
  out->segment_index = index;
}

}  // namespace

void sample_segments(const Segment* segments, int count, double duration_s, const DisturbanceEstimate& d,
                     double t, TrajectorySample* out) noexcept {
  if (count == 0) {
    *out = TrajectorySample{};
    return;
  }
  const int index = locate(segments, count, duration_s, &t, -1);
  sample_at(segments, index, d, t, out);
}

void Trajectory::sample(double t, TrajectorySample* out) const noexcept {
  sample_segments(segments_.data(), segment_count_, duration_s_, disturbance_, t, out);
}

void Trajectory::sample(const double* t, int n, TrajectorySample* out) const noexcept {
  if (segment_count_ == 0) {
    for (int i = 0; i < n; ++i) out[i] = TrajectorySample{};
    return;
  }
  int cursor = 0;  // sorted times move it forward by at most a step; any order stays correct
  for (int i = 0; i < n; ++i) {
    double ti = t[i];
    cursor = locate(segments_.data(), segment_count_, duration_s_, &ti, cursor);
    sample_at(segments_.data(), cursor, disturbance_, ti, out + i);
  }
}

}  // namespace urbanflight
