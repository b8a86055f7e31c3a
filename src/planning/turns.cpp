// Turn design (paper Section IV-B with ERRATA 3-5, 19): the bank-in profile, the
// heading pieces of the coordinated turn and the fastest turn that fits a corner.
#include <algorithm>
#include <cmath>

#include "fast_math.hpp"
#include "planner_internal.hpp"

namespace urbanflight::internal {

// Normal acceleration a turn in the plane (u, w) with turning angle delta may use: the
// normal direction sweeps n(theta) = cos(theta) w - sin(theta) u, theta in [0, delta], and
// along each direction the thrust f = a n + q stays admissible for every a up to the ray's
// exit. The minimum over 33 directions, times 0.995 for the variation between them (the
// exit distance changes by far less than 0.5 % per delta / 32 of direction except near a
// tangency with the thrust floor, which the turn checks then catch). This replaces the
// fixed 0.9 x 0.75 g cap: a level turn banks to the tilt limit when thrust allows it.
double turn_normal_accel(const Vec3& u, const Vec3& w, double delta, const Vec3& q,
                         const Checks& c) noexcept {
  if (!thrust_ok(q, c)) return 0.0;
  constexpr int kDirs = 33;
  double best = kInf;
  for (int i = 0; i < kDirs; ++i) {
    const double th = delta * i / (kDirs - 1);
    best = std::min(best, ray_exit(std::cos(th) * w - std::sin(th) * u, q, c));
  }
  return std::max(0.0, std::min(0.995 * best, c.accel));
}

// ---- turns -----------------------------------------------------------------

void set_turn_trig(double delta, TurnLimits* tl) noexcept {
  tl->tan_bank_cap = fast::tan(tl->bank_cap);
  fast::sincos(0.5 * delta, &tl->sin_half, &tl->cos_half);
  tl->tan_half = tl->sin_half / tl->cos_half;
}

namespace {

// Roll-rate peak for bank phi at speed v: the roll rate and the heading rate
// a_n / v (ERRATA 19) share the body-rate budget, and the heading acceleration
// g sec^2(phi) phi' / v stays within the yaw-acceleration limit.
double roll_rate_for(double phi, double v, const TurnLimits& tl) noexcept {
  double sn, c;
  fast::sincos(phi, &sn, &c);
  const double psi_dot = kGravity * (sn / c) / v;
  double w = std::sqrt(std::max(0.0, tl.rate_budget * tl.rate_budget - psi_dot * psi_dot));
  w = std::min(w, tl.yaw_accel * v * c * c / kGravity);
  // Jerk of the turn: |j|^2 = (v theta'')^2 + (v theta'^2)^2 with v theta'' = g phi' sec^2(phi)
  // and v theta'^2 = g^2 tan^2(phi) / v, both largest at the end bank phi (conservative).
  if (std::isfinite(tl.jerk)) {
    const double arc = kGravity * kGravity * (sn / c) * (sn / c) / v;
    w = std::min(w, std::sqrt(std::max(0.0, tl.jerk * tl.jerk - arc * arc)) * c * c / kGravity);
  }
  return w;
}

// int_0^t3 tan(phi(t)) dt for the bank-in profile (quadrature on the bang
// phases, closed form on the coast).
double bank_tan_integral(const BangCoastBang& b) noexcept {
  double sum = 0.0, x[3];
  auto gl = [&](double a, double len) {
    double s = 0.0;
    for (int i = 0; i < 4; ++i) {
      b.eval(a + kGlX[i] * len, x);
      s += kGlW[i] * fast::tan(x[0]);
    }
    return s * len;
  };
  sum += gl(0.0, b.t1);
  if (b.t2 > b.t1) {
    double p1[3], p2[3];
    b.eval(b.t1, p1);
    b.eval(b.t2, p2);
    sum += (std::log(std::cos(p1[0])) - std::log(std::cos(p2[0]))) / b.omega_p;
  }
  sum += gl(b.t2, b.t3 - b.t2);
  return sum;
}

}  // namespace

// Turn at speed v for turning angle delta (ERRATA 3-5): bank in to phi* with
// zero final rate, arc at constant phi*, symmetric bank out; a_n = g tan(phi)
// (ERRATA 4 option a). Fills the shape including L = |P- P|. tl carries the trig of
// delta (set_turn_trig).
bool design_turn(double delta, double v, const TurnLimits& tl, TurnShape* s) noexcept {
  if (!(v > 0.0) || !(delta > 0.0)) return false;
  const double half = 0.5 * delta;
  const double psi_cap = std::min(tl.yaw_rate, 0.7 * tl.rate_budget);
  // The arc's jerk v theta'^2 = g^2 tan^2(phi) / v within 0.9^2 of the cap (the bank-in's
  // part needs the rest).
  const double tan_phi =
      std::min({tl.tan_bank_cap, v * psi_cap / kGravity, 0.9 * std::sqrt(tl.jerk * v) / kGravity});
  double phi = std::atan(tan_phi);
  auto profile = [&](double ph) { return BangCoastBang::make(ph, roll_rate_for(ph, v, tl), tl.roll_accel); };
  auto bank_heading = [&](double ph) {
    const BangCoastBang b = profile(ph);
    if (b.t3 <= 0.0) return kInf;
    return kGravity * bank_tan_integral(b) / v;
  };
  const double w_phi = roll_rate_for(phi, v, tl);
  if (w_phi < 1e-3) return false;
  bool hold = true;
  BangCoastBang b = BangCoastBang::make(phi, w_phi, tl.roll_accel);  // == profile(phi)
  // bank_heading(phi) <= g tan(phi) t3 / v (tan(phi(t)) <= tan(phi) on the bank-in, and
  // the quadrature's weights sum to one; tan(phi) = tan_phi to an ulp): when that bound
  // is clearly below the half angle the integral need not be evaluated (same decision).
  const bool surely_hold = b.t3 > 0.0 && kGravity * tan_phi * b.t3 / v <= half * (1.0 - 1e-6);
  if (!surely_hold &&
      bank_heading(phi) > half) {  // a gentle turn: bank in only as far as the half angle needs
    double lo = 0.0, hi = phi;
    for (int i = 0; i < 26; ++i) {
      const double mid = 0.5 * (lo + hi);
      if (bank_heading(mid) > half)
        hi = mid;
      else
        lo = mid;
    }
    phi = hi;
    hold = false;
    b = profile(phi);
  }
  if (!(b.t3 > 0.0)) return false;
  s->speed_mps = v;
  s->turn_angle_rad = delta;
  s->bank_rad = phi;
  s->bank = b;
  // Heading at the knots: theta = g/v int tan(phi) (eq. 16 with a_n = g tan phi), its
  // rate g tan(phi) / v and acceleration g phi' (1 + tan^2 phi) / v. The bank-in is
  // point-symmetric, phi(t3 - t) = phi* - phi(t) with the same rate, and so are the
  // knots and the Gauss-Legendre nodes: tan(phi) on the second half follows from the
  // first half by tan(phi* - x) = (T* - T) / (1 + T* T), a division instead of a tan.
  static_assert(kTurnKnots % 2 == 0, "the knots are mirrored about t3 / 2");
  constexpr int kHalf = kTurnKnots / 2;
  bank_knot_times(b, s->knot_t);  // symmetric: interval k and kTurnKnots - 1 - k have equal length
  const double* kt = s->knot_t;
  const double tan_star = fast::tan(phi);
  auto mirror_tan = [tan_star](double tn) { return (tan_star - tn) / (1.0 + tan_star * tn); };
  double tan_node[kTurnKnots][4], tan_knot[kTurnKnots + 1], rate_knot[kTurnKnots + 1], x[3];
  for (int k = 0; k < kHalf; ++k) {
    const double dk = kt[k + 1] - kt[k];
    for (int i = 0; i < 4; ++i) {
      b.eval(kt[k] + kGlX[i] * dk, x);
      tan_node[k][i] = fast::tan(x[0]);
      tan_node[kTurnKnots - 1 - k][3 - i] = mirror_tan(tan_node[k][i]);  // kGlX symmetric
    }
  }
  for (int k = 0; k <= kHalf; ++k) {
    b.eval(kt[k], x);
    tan_knot[k] = fast::tan(x[0]);
    rate_knot[k] = x[1];
    if (k < kHalf) {
      tan_knot[kTurnKnots - k] = mirror_tan(tan_knot[k]);
      rate_knot[kTurnKnots - k] = x[1];
    }
  }
  double th[kTurnKnots + 1][3];
  double integral = 0.0;
  for (int k = 0; k <= kTurnKnots; ++k) {
    if (k > 0)
      for (int i = 0; i < 4; ++i) integral += kGlW[i] * tan_node[k - 1][i] * (kt[k] - kt[k - 1]);
    const double tn = tan_knot[k];
    th[k][0] = kGravity * integral / v;
    th[k][1] = kGravity * tn / v;
    th[k][2] = kGravity * rate_knot[k] * (1.0 + tn * tn) / v;
  }
  // Without an arc the bank-in must end exactly on the bisector heading: scale
  // a_n by the quadrature's tiny residual so that theta(t3) = delta / 2.
  const double scale = hold ? 1.0 : half / th[kTurnKnots][0];
  for (auto& r : th)
    for (double& q : r) q *= scale;
  s->knot_x[0] = s->knot_y[0] = 0.0;
  for (int k = 0; k < kTurnKnots; ++k) {
    const double dk = kt[k + 1] - kt[k];
    s->theta[k] =
        quintic_min_jerk(dk, th[k][0], th[k][1], th[k][2], th[k + 1][0], th[k + 1][1], th[k + 1][2]);
    double sx = 0.0, sy = 0.0;
    for (int i = 0; i < 4; ++i) {
      double sn, cn;
      fast::sincos(s->theta[k].value(kGlX[i] * dk), &sn, &cn);
      sx += kGlW[i] * cn;
      sy += kGlW[i] * sn;
    }
    s->knot_x[k + 1] = s->knot_x[k] + v * dk * sx;
    s->knot_y[k + 1] = s->knot_y[k] + v * dk * sy;
  }
  s->theta_end_bank = th[kTurnKnots][0];
  fast::sincos(s->theta_end_bank, &s->sin_end_bank, &s->cos_end_bank);
  s->bisector_u = -tl.sin_half;
  s->bisector_w = tl.cos_half;
  s->arc_rate_radps = th[kTurnKnots][1];
  s->hold_s = 0.0;
  if (hold && s->arc_rate_radps > 0.0)
    s->hold_s = std::max(0.0, (half - s->theta_end_bank) / s->arc_rate_radps);
  s->half_s = b.t3 + s->hold_s;
  // End of the first half, on the bisector by construction of L (ERRATA 5).
  double ex = s->knot_x[kTurnKnots], ey = s->knot_y[kTurnKnots];
  if (s->hold_s > 0.0) {
    const double r = v / s->arc_rate_radps;
    const double th_end = s->theta_end_bank + s->arc_rate_radps * s->hold_s;
    double se, ce;
    fast::sincos(th_end, &se, &ce);
    ex += r * (se - s->sin_end_bank);
    ey -= r * (ce - s->cos_end_bank);
  }
  s->corner_distance_m = ex + ey * tl.tan_half;
  return std::isfinite(s->corner_distance_m) && s->corner_distance_m > 0.0;
}

// Largest speed in [v_lo, v_hi] whose turn fits within l_max (bisection; the
// footprint grows with speed).
// *best_shape receives the turn at the returned speed (when that speed is > 0), so the
// build need not design it again.
double max_turn_speed(double delta, double l_max, double v_hi, const TurnLimits& tl,
                      TurnShape* best_shape) noexcept {
  TurnShape s;
  // Start from the pure circle at the bank cap, L = v^2 tan(delta/2) / (g tan phi),
  // and iterate v <- v sqrt(l_max / L) (the footprint grows about as v^2); keep the
  // best fitting speed. Bisection below the circle speed if that does not settle.
  const double v_circle = std::sqrt(l_max * kGravity * tl.tan_bank_cap / tl.tan_half);
  // The curvature of a turn is at most g tan(bank_cap) / v^2 (the circle's), so its
  // footprint is at least the circle's: above the circle speed (with a margin far
  // beyond the quadrature error) the turn at v_hi cannot fit and is not designed.
  const bool hi_may_fit = v_hi <= v_circle * (1.0 + 1e-3);
  if (hi_may_fit && design_turn(delta, v_hi, tl, &s) && s.corner_distance_m <= l_max) {
    *best_shape = s;
    return v_hi;
  }
  // The footprint grows about as v^p with p a little below 2 (the circle's exponent):
  // the bank-in takes about the same time at every speed. The first step assumes
  // p = 1.8 (1.81-1.86 measured on the benchmark's right-angle corners), later steps the
  // exponent measured by the last two designs (a secant step on log L(log v)). This
  // reaches the accepted band [1 - 2e-3, 1] l_max in fewer designs than p = 2 throughout.
  double best = 0.0, v = std::min(v_hi, v_circle);
  double p = 1.8, v_prev = 0.0, l_prev = 0.0;
  for (int i = 0; i < 6; ++i) {
    if (!design_turn(delta, v, tl, &s)) break;
    const double L = s.corner_distance_m;
    if (L <= l_max) {
      if (v > best) {
        best = v;
        *best_shape = s;
      }
      if (L >= l_max * (1.0 - 2e-3)) return best;
    }
    if (v_prev > 0.0 && v != v_prev && L != l_prev) {
      const double measured = std::log(L / l_prev) / std::log(v / v_prev);
      if (measured > 0.5 && measured < 3.0) p = measured;  // safeguard: keep the last good one
    }
    v_prev = v, l_prev = L;
    v = std::min(v_hi, v * std::pow(l_max / L, 1.0 / p) * (1.0 - 5e-4));
  }
  double lo = best, hi = std::min(v_hi, 1.01 * v_circle);
  for (int i = 0; i < 12 && hi > lo * (1.0 + 2e-3); ++i) {
    const double mid = 0.5 * (lo + hi);
    if (design_turn(delta, mid, tl, &s) && s.corner_distance_m <= l_max) {
      lo = mid;
      *best_shape = s;
    } else
      hi = mid;
  }
  return lo;
}

}  // namespace urbanflight::internal
