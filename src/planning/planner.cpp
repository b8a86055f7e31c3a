#include "urbanflight/planning/planner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "fast_math.hpp"
#include "urbanflight/planning/clearance.hpp"
#include "urbanflight/core/rotation.hpp"

namespace urbanflight::planning {

Status PlannerOptions::validate() const noexcept {
  // isnan first: an ordered comparison with NaN raises FE_INVALID (FP-trap tests).
  if (std::isnan(limit_margin) || std::isnan(time_tolerance) || std::isnan(max_turn_angle_rad) ||
      std::isnan(vertical_cone_rad) || std::isnan(corner_fraction)) {
    const char* f = std::isnan(limit_margin)         ? "options.limit_margin"
                    : std::isnan(time_tolerance)     ? "options.time_tolerance"
                    : std::isnan(max_turn_angle_rad) ? "options.max_turn_angle_rad"
                    : std::isnan(vertical_cone_rad)  ? "options.vertical_cone_rad"
                                                     : "options.corner_fraction";
    return Status::invalid(f, std::numeric_limits<double>::quiet_NaN(), "must not be NaN");
  }
  if (!(limit_margin >= 0.0 && limit_margin < 0.5))
    return Status::invalid("options.limit_margin", limit_margin, "must be in [0, 0.5)");
  if (!(time_tolerance > 0.0 && time_tolerance < 0.1))
    return Status::invalid("options.time_tolerance", time_tolerance, "must be in (0, 0.1)");
  if (!(max_turn_angle_rad > 0.0 && max_turn_angle_rad < kPi))
    return Status::invalid("options.max_turn_angle_rad", max_turn_angle_rad, "must be in (0, pi)");
  // A zero cone flew an exactly vertical leg with its heading reference along the thrust:
  // 81 rad/s body rate passed the checks (fuzz reproducer
  // tests/fuzz/corpus/planner/repro-zero-vertical-cone).
  if (!(vertical_cone_rad >= 1e-3 && vertical_cone_rad < 0.5 * kPi))
    return Status::invalid("options.vertical_cone_rad", vertical_cone_rad, "must be in [0.001, pi/2)");
  if (!(corner_fraction > 0.0 && corner_fraction <= 0.5))
    return Status::invalid("options.corner_fraction", corner_fraction, "must be in (0, 0.5]");
  return Status::ok();
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kMaxCoordinateM = 1e7;  // waypoints and start: a local ENU frame
constexpr double kGlX[4] = {0.0694318442029737, 0.3300094782075719, 0.6699905217924281,
                            0.9305681557970263};
constexpr double kGlW[4] = {0.1739274225687269, 0.3260725774312731, 0.3260725774312731,
                            0.1739274225687269};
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

Checks make_checks(const PlannerLimits& l, double m) noexcept {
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

bool state_ok(const Kinematics& k, const FlatState& s, const Checks& c) noexcept {
  if (!(s.thrust_mps2 >= c.f_min && s.thrust_mps2 <= c.f_max)) return false;
  if (!(s.cos_tilt >= c.cos_tilt)) return false;
  const double r2 = c.rate * c.rate;
  if (!(s.body_rate_radps.squaredNorm() <= r2)) return false;
  if (!(s.air_body_rate_radps.squaredNorm() <= r2)) return false;
  if (!(s.heading_conditioning >= kMinConditioning)) return false;
  return all_finite(k.p) && all_finite(k.v);
}

// Thrust vector admissible: |f| in [f_min, f_max] and within the tilt cone.
bool thrust_ok(const Vec3& f, const Checks& c) noexcept {
  const double n = f.norm();
  return n >= c.f_min && n <= c.f_max && f.z() >= n * c.cos_tilt;
}

Vec3 thrust_offset(const DisturbanceEstimate& d, double tau) noexcept {
  return -gravity_enu() - d.drag_accel_at(tau);  // q = -g - s_v: f = a + q
}

// Smallest positive root of A a^2 + B a + C where the quadratic (positive at 0)
// turns negative; infinity when it never does.
double first_exit(double A, double B, double C) noexcept {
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
double ray_exit(const Vec3& g, const Vec3& q, const Checks& c) noexcept {
  const double c2 = c.cos_tilt * c.cos_tilt;
  const double hq = g.dot(q), qq = q.squaredNorm();
  double a = first_exit(-1.0, -2.0 * hq, c.f_max * c.f_max - qq);  // inside the f_max sphere
  a = std::min(a, first_exit(1.0, 2.0 * hq, qq - c.f_min * c.f_min));  // outside the f_min ball
  a = std::min(a, first_exit(g.z() * g.z() - c2, 2.0 * (g.z() * q.z() - c2 * hq),
                             q.z() * q.z() - c2 * qq));  // inside the tilt cone
  return a;
}

double accel_limit(const Vec3& h, const Vec3& q, const Checks& c) noexcept {
  if (!thrust_ok(q, c)) return 0.0;
  const double best = std::min(ray_exit(h, q, c), ray_exit(-h, q, c));
  return std::max(0.0, best * (1.0 - 1e-9));
}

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

double yaw_of(const Vec3& v) noexcept { return std::atan2(v.y(), v.x()); }

Vec3 horizontal_heading(double yaw) noexcept { return Vec3(std::cos(yaw), std::sin(yaw), 0.0); }

// ---- turns -----------------------------------------------------------------

struct TurnLimits {
  double bank_cap;      // phi_max for this corner [rad]
  double rate_budget;   // body-rate budget [rad/s]
  double roll_accel;    // tau_max [rad/s^2]
  double yaw_rate;      // heading-rate cap [rad/s]
  double yaw_accel;     // heading-acceleration cap [rad/s^2]
  double jerk;          // |j| cap [m/s^3] (infinity: none)
  // Trig that does not depend on the trial speed (set with the corner's turn angle).
  double tan_bank_cap;  // tan(bank_cap)
  double tan_half, sin_half, cos_half;  // of delta / 2
};

void set_turn_trig(double delta, TurnLimits* tl) noexcept {
  tl->tan_bank_cap = fast::tan(tl->bank_cap);
  fast::sincos(0.5 * delta, &tl->sin_half, &tl->cos_half);
  tl->tan_half = tl->sin_half / tl->cos_half;
}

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
  const double tan_phi = std::min({tl.tan_bank_cap, v * psi_cap / kGravity,
                                   0.9 * std::sqrt(tl.jerk * v) / kGravity});
  double phi = std::atan(tan_phi);
  auto profile = [&](double ph) {
    return BangCoastBang::make(ph, roll_rate_for(ph, v, tl), tl.roll_accel);
  };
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
  const bool surely_hold =
      b.t3 > 0.0 && kGravity * tan_phi * b.t3 / v <= half * (1.0 - 1e-6);
  if (!surely_hold && bank_heading(phi) > half) {  // a gentle turn: bank in only as far as the half angle needs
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
    s->theta[k] = quintic_min_jerk(dk, th[k][0], th[k][1], th[k][2], th[k + 1][0], th[k + 1][1],
                                   th[k + 1][2]);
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
  const double v_circle =
      std::sqrt(l_max * kGravity * tl.tan_bank_cap / tl.tan_half);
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
  const double u = std::max(std::hypot(al.x(), al.y()) / c.roll_accel, std::abs(al.z()) / c.yaw_accel);
  return std::isfinite(u) ? u : 2.0;
}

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

double segment_limit_use(const Segment& seg, const DisturbanceEstimate& d, const Checks& c,
                         double t) noexcept;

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
bool verify_uniform(const Segment& seg, const DisturbanceEstimate& d, const Checks& c,
                    int points) noexcept {
  const double T = seg.duration();
  auto use = [&](double t) { return segment_full_use(seg, d, c, t); };
  double worst = -1.0, worst_t = 0.0;
  const double step = T / (points - 1);
  for (int n = 0; n < points; ++n) {
    const double u = use(step * n);
    if (u > 1.0) return false;
    if (u > worst) worst = u, worst_t = step * n;
  }
  if (!(T > 0.0)) return true;
  return refine_peak(use, std::max(0.0, worst_t - step), std::min(T, worst_t + step), 12) <= 1.0;
}

double limit_use_of(const CheckState& s, const Checks& c) noexcept {
  if (!(s.heading_conditioning >= kMinConditioning) || !s.finite || !std::isfinite(s.thrust_mps2))
    return 2.0;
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
double turn_use(const Segment& seg, const TurnFrame& fr, const DisturbanceEstimate& d,
                const Checks& c, double t) noexcept {
  const double T = seg.duration();
  const double ta = std::max(0.0, t - kAlphaStepS), tb = std::min(T, t + kAlphaStepS);
  CheckState a, b, m;
  turn_check_state(seg, fr, d, ta, &a);
  turn_check_state(seg, fr, d, tb, &b);
  turn_check_state(seg, fr, d, t, &m);
  return std::max(limit_use_of(m, c), alpha_use(a.body_rate_radps, b.body_rate_radps, tb - ta, c));
}

// A turn at its bank switch times and uniform points (each with its mirror image in the
// second half, from one evaluation of the first half), then a refinement around the
// most used point (as verify_uniform).
bool verify_turn(const Segment& seg, const DisturbanceEstimate& d, const Checks& c) noexcept {
  const TurnShape& s = seg.turn;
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
  return refine_peak(use, std::max(0.0, worst_t - step), std::min(T, worst_t + step), 12) <= 1.0;
}

}  // namespace

double reach_speed_for_test(double v, double d, double a, double j) noexcept {
  return reach_speed(v, d, a, j);
}

// ---- Planner::plan_straight -------------------------------------------------

namespace {

// Acceleration and jerk limits along dir over the time window [t0, t1] of the
// disturbance clock: a from thrust and tilt (eq. 8, 10), j <= omega f_bar with
// the vorticity and the drag rate taken out of the rate budget (eq. 9, 11, ERRATA 1).
void leg_limits(const PlannerLimits& limits, const Checks& c, const DisturbanceEstimate& disturbance,
                const Vec3& dir, double t0, double t1, double* a_out, double* j_out) noexcept {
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
  *j_out = std::min({0.8 * budget * f_low - disturbance.drag_accel_rate_mps3.norm(), j_alpha,
                     limits.max_jerk_mps3});
}

Status solve_straight(const PlannerLimits& limits_, const PlannerOptions& options_, const Vec3& start,
                      const Vec3& dir, double d, double v0, double a0, double vf, double t0,
                      const DisturbanceEstimate& disturbance, double a_cap, double j_cap,
                      Segment* out) noexcept {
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
  if (!(a_lim > 1e-3) || !(j_lim > 1e-3))
    return Status::make(StatusCode::kInfeasible,
                        "straight leg: no acceleration or jerk authority left (a_lim = %g m/s^2, "
                        "j_lim = %g m/s^3) under the thrust, tilt, rate limits and disturbance",
                        a_lim, j_lim);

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
  auto quintic_ok = [&](double T) {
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
  if (!std::isfinite(best_T))
    return Status::make(StatusCode::kInfeasible,
                        "straight leg of %.3f m from %.3f m/s to %.3f m/s: no feasible profile "
                        "within the limits",
                        d, v0, vf);
  out->t1_s = t0 + best_T;
  return Status::ok();
}

}  // namespace

Status Planner::plan_straight(const Vec3& start, const Vec3& dir, double d, double v0, double a0,
                              double vf, double t0, const DisturbanceEstimate& disturbance,
                              Segment* out) noexcept {
  URBANFLIGHT_RETURN_IF_ERROR(limits_.validate());
  out->heading = HeadingMode::kLegDirection;
  return solve_straight(limits_, options_, start, dir, d, v0, a0, vf, t0, disturbance, kInf, kInf, out);
}

// ---- Planner::plan -------------------------------------------------------------

namespace {

Segment hover_segment(const Vec3& p, const Vec3& ev_from, const Vec3& ev_to, double t0,
                      const PlannerLimits& l, double margin, double scale = 1.0 - 1e-3) noexcept {
  Segment s;
  s.kind = SegmentKind::kHoverYaw;
  s.heading = HeadingMode::kYawProfile;
  s.start_m = s.end_m = p;
  s.dir = ev_to;
  s.yaw0_rad = yaw_of(ev_from);
  s.el0_rad = std::asin(std::clamp(ev_from.z(), -1.0, 1.0));
  s.dyaw_rad = wrap_angle(yaw_of(ev_to) - s.yaw0_rad);
  s.del_rad = std::asin(std::clamp(ev_to.z(), -1.0, 1.0)) - s.el0_rad;
  // Minimum-time yaw (eq. 12-14 with the yaw limits, ERRATA 3); the elevation of
  // the heading reference follows the same normalised profile.
  const double span = std::max(std::abs(s.dyaw_rad), std::abs(s.del_rad));
  // (scale < 1 inside the checked limits: in level hover the flown yaw rate and acceleration
  // equal the profile's; a drag-tilted thrust axis and an elevation change of the heading add
  // a little, and the build retries with a smaller scale when the checks fail.)
  s.yaw_profile = BangCoastBang::make(span, l.max_yaw_rate_radps * (1.0 - margin) * scale,
                                      l.max_yaw_accel_radps2 * (1.0 - margin) * scale);
  s.t0_s = t0;
  s.t1_s = t0 + s.yaw_profile.duration();
  return s;
}

// The 3-axis min-jerk primitive from the full start state (ERRATA 8) to
// (target, v_target, 0) over T.
void lateral_primitive(const StartState& st, const Vec3& target, const Vec3& v_target, double T,
                       Segment* s) noexcept {
  s->kind = SegmentKind::kLateralCorrection;
  s->heading = HeadingMode::kBlended;
  s->start_m = st.position_m;
  s->end_m = target;
  s->t0_s = 0.0;
  s->t1_s = T;
  for (int i = 0; i < 3; ++i)
    s->axis[i] = quintic_min_jerk(T, 0.0, st.velocity_mps[i], st.acceleration_mps2[i],
                                  target[i] - st.position_m[i], v_target[i], 0.0);
}

// The replanning primitive: dense points (its heading e_v = (v + beta h)/|...| must
// stay away from zero, where the yaw would flip), refined at the most used point.
bool verify_primitive(const Segment& seg, const DisturbanceEstimate& d, const Checks& c) noexcept {
  constexpr int kPoints = 160, kDense = 2000;
  const double T = seg.duration();
  const double dense = T / (kDense - 1);
  // Cheap dense pass on v, a and j only. e2 = e3 x e_v (eq. 20) is defined by the part
  // of w = v + beta dir perpendicular to the thrust f = a + q (eq. 17, q = -g - s_v):
  // that part must stay clear of zero by more than it can change between two points,
  // else the heading could flip between them (a velocity turning towards the thrust
  // axis, e.g. a fast climb or descent braking, spins the yaw). Its rate is bounded by
  // |w'| <= 2 |a| plus |w| times the thrust direction's rate (<= |j + q'| / |f|); the
  // heading turns fastest where that bound over the perpendicular part peaks.
  double proxy_max = -1.0, proxy_t = 0.0;
  const Vec3 q_rate = -d.drag_accel_rate_mps3;
  for (int n = 0; n < kDense; ++n) {
    double x[4];
    Vec3 v, a, j;
    const double t = dense * n;
    for (int i = 0; i < 3; ++i) {
      seg.axis[i].eval(t, x);
      v[i] = x[1];
      a[i] = x[2];
      j[i] = x[3];
    }
    const double gap = std::max(0.0, 0.1 - v.norm());
    const Vec3 w = v + (gap * gap / 0.1) * seg.dir;  // the blended heading (segment_kinematics)
    const Vec3 f = a + thrust_offset(d, d.time_s + seg.t0_s + t);
    const double f_norm = f.norm();
    if (!(f_norm > 1e-9)) return false;
    const double w_perp = w.cross(f).norm() / f_norm;
    const double w_rate = 2.0 * a.norm() + w.norm() * (j + q_rate).norm() / f_norm;
    if (!(w_perp >= 0.01 + w_rate * dense)) return false;
    const double proxy = w_rate / w_perp;
    if (proxy > proxy_max) proxy_max = proxy, proxy_t = t;
  }
  // The uniform points and the refinement around the most used one, then the
  // point where the heading turns fastest and its neighbourhood, and every 4th dense point
  // for the yaw rate and angular accelerations (the velocity heading can turn sharply
  // between the uniform points).
  if (!verify_uniform(seg, d, c, kPoints)) return false;
  auto use = [&](double t) { return segment_full_use(seg, d, c, t); };
  for (int n = 0; n < kDense; n += 4)
    if (use(dense * n) > 1.0) return false;
  if (use(proxy_t) > 1.0) return false;
  return refine_peak(use, std::max(0.0, proxy_t - 4 * dense), std::min(T, proxy_t + 4 * dense), 10) <= 1.0;
}

// Smallest T in (0, 16 s] with ok(T) (doubling from 1 s, then bisection to the
// relative tolerance); leaves ok() last called with the result. False if none: a
// primitive needing longer is not a sensible way back to the route.
template <class F>
bool min_time(F&& ok, double tolerance) noexcept {
  double hi = -1.0, T = 1.0;
  for (int i = 0; i < 5; ++i, T *= 2.0)
    if (ok(T)) {
      hi = T;
      break;
    }
  if (hi < 0.0) return false;
  double lo = hi == 1.0 ? 0.05 : 0.5 * hi;
  for (int i = 0; i < 40 && (hi - lo) > tolerance * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (ok(mid))
      hi = mid;
    else
      lo = mid;
  }
  return ok(hi);
}

}  // namespace

Status Planner::plan(const Vec3* waypoints, int n, const StartState& start,
                     const DisturbanceEstimate& disturbance, const ObstacleQuery* obstacles,
                     Trajectory* out) noexcept {
  if (out == nullptr) return Status::make(StatusCode::kInvalidInput, "out: must not be null");
  out->clear();
  URBANFLIGHT_RETURN_IF_ERROR(limits_.validate());
  URBANFLIGHT_RETURN_IF_ERROR(options_.validate());
  URBANFLIGHT_RETURN_IF_ERROR(disturbance.validate());
  if (waypoints == nullptr || n < 2)
    return Status::invalid("waypoints.count", n, "at least 2 waypoints are needed");
  if (n > kMaxWaypoints)
    return Status::invalid("waypoints.count", n, "at most Planner::kMaxWaypoints = 100");
  // Coordinates of a local ENU frame: beyond 1e7 m (the Earth's radius is 6.4e6 m) the
  // leg times and positions lose all precision (fuzz reproducer
  // tests/fuzz/corpus/planner/repro-waypoint-1e119: a waypoint at 9e119 m was "passed"
  // 9e119 m away from it).
  for (int i = 0; i < n; ++i) {
    if (!all_finite(waypoints[i]))
      return Status::make(StatusCode::kInvalidInput, "waypoints[%d]: must be finite", i);
    if (waypoints[i].cwiseAbs().maxCoeff() > kMaxCoordinateM)
      return Status::make(StatusCode::kInvalidInput,
                          "waypoints[%d] = (%g, %g, %g): coordinates must be within 1e7 m of the "
                          "origin (local ENU)",
                          i, waypoints[i].x(), waypoints[i].y(), waypoints[i].z());
  }
  for (int i = 1; i < n; ++i)
    if ((waypoints[i] - waypoints[i - 1]).norm() < 1e-6)
      return Status::make(StatusCode::kInvalidInput,
                          "waypoints[%d] repeats waypoints[%d] (closer than 1e-6 m)", i, i - 1);
  URBANFLIGHT_RETURN_IF_ERROR(start.validate());
  if (start.position_m.cwiseAbs().maxCoeff() > kMaxCoordinateM)
    return Status::make(StatusCode::kInvalidInput,
                        "start.position_m = (%g, %g, %g): coordinates must be within 1e7 m of the "
                        "origin (local ENU)",
                        start.position_m.x(), start.position_m.y(), start.position_m.z());
  if (obstacles != nullptr) {
    for (int i = 0; i < n; ++i)
      if (!obstacles->point_free(waypoints[i]))
        return Status::make(StatusCode::kInvalidInput,
                            "waypoints[%d] = (%g, %g, %g) is inside an obstacle", i, waypoints[i].x(),
                            waypoints[i].y(), waypoints[i].z());
    if (!obstacles->point_free(start.position_m))
      return Status::make(StatusCode::kInvalidInput, "start.position_m is inside an obstacle");
  }
  const Checks c = make_checks(limits_, options_.limit_margin);
  if (!thrust_ok(thrust_offset(disturbance, disturbance.time_s), c))
    return Status::make(StatusCode::kInfeasible,
                        "hover is infeasible: the drag estimate needs thrust or tilt beyond the limits");
  if (disturbance.air_angular_velocity_radps.norm() >= 0.9 * c.rate)
    return Status::invalid("disturbance.air_angular_velocity_radps",
                           disturbance.air_angular_velocity_radps.norm(),
                           "must stay below the body-rate limit (eq. 11)");

  dist_ = &disturbance;
  obstacles_ = obstacles;
  start_ = start;
  out->set_disturbance(disturbance);
  has_lateral_ = false;
  first_src_skipped_ = -1;
  start_accel_ = 0.0;
  start_yaw_ = start.yaw_rad;
  start_moving_ = start.velocity_mps.norm() > 1e-6 || start.acceleration_mps2.norm() > 1e-6;

  // Route points: the first node is where the straight-leg planning starts.
  Vec3 first = start.position_m;
  int first_src = -1;
  int next = 1;  // first input waypoint after the first node
  double first_speed = 0.0;
  const Vec3 h01 = (waypoints[1] - waypoints[0]).normalized();
  const double d01 = (waypoints[1] - waypoints[0]).norm();
  if (!start_moving_) {
    if ((start.position_m - waypoints[0]).norm() < 1e-9) {
      first_src = 0;
    } else {
      first_src_skipped_ = 0;
      skipped_start_ = waypoints[0];
      if ((start.position_m - waypoints[1]).norm() < 1e-6) {
        first_src = 1;
        next = 2;
      }
    }
  } else {
    const Vec3 rel = start.position_m - waypoints[0];
    const double s_p = h01.dot(rel);
    const double lat = (rel - s_p * h01).norm();
    const double v_perp = (start.velocity_mps - h01.dot(start.velocity_mps) * h01).norm();
    const double a_perp = (start.acceleration_mps2 - h01.dot(start.acceleration_mps2) * h01).norm();
    const double remaining = d01 - s_p;
    skipped_start_ = waypoints[0];
    // Not at waypoints[0]: ahead of it, off the line, or behind it on the line (s_p < 0;
    // before the fuzz reproducer tests/fuzz/corpus/planner/repro-moving-start-behind-w0
    // that case listed waypoints[0] neither as passed nor as skipped).
    if (std::abs(s_p) > 1e-9 || lat > 1e-9) first_src_skipped_ = 0;
    if (lat < 1e-6 && v_perp < 1e-6 && a_perp < 1e-6 && remaining > 1e-3) {
      // On the line: straight leg with signed projections (ERRATA 8).
      first_speed = h01.dot(start.velocity_mps);
      start_accel_ = h01.dot(start.acceleration_mps2);
      if (first_src_skipped_ < 0) first_src = 0;
    } else {
      // Off the line: a 3-axis primitive absorbs the lateral error and joins the
      // line at J with speed v_j along it and zero acceleration. If no duration
      // works (typically the start moves away from the line, so the velocity would
      // reverse and the zero-side-slip heading flip), stop first with a primitive
      // to rest along the start velocity, then yaw in place and fly to waypoints[1].
      Vec3 target;
      double v_j = 0.0;
      bool to_w1 = false;
      if (remaining > 2.0) {
        const double ahead = std::min(0.5 * remaining,
                                      std::max(1.0, 2.0 * lat + 1.5 * start.velocity_mps.norm()));
        target = waypoints[0] + (s_p + ahead) * h01;
        v_j = std::clamp(h01.dot(start.velocity_mps), 0.0, 0.8 * limits_.max_speed_mps);
      } else {
        target = waypoints[1];
        to_w1 = true;
      }
      const Vec3 v_t = v_j * h01;
      auto join_ok = [&](double T) {
        lateral_primitive(start, target, v_t, T, &lateral_);
        lateral_.dir = h01;
        return verify_primitive(lateral_, disturbance, c);
      };
      const Vec3 v0 = start.velocity_mps, a0 = start.acceleration_mps2;
      // Heading reference of the stop: the start velocity's horizontal direction.
      // A steep start velocity (zero side-slip would put e_v along the thrust) stops
      // in vertical-flight mode instead: roll/pitch from the thrust, yaw held.
      const double cos_cone = std::cos(options_.vertical_cone_rad);
      const Vec3 v0h(v0.x(), v0.y(), 0.0);
      const bool steep_v0 = v0.norm() > 1e-3 && std::abs(v0.z()) > cos_cone * v0.norm();
      const bool steep_leg = std::abs(h01.z()) > cos_cone;
      // Slower than 0.5 m/s the stop holds the start yaw as well: turning the heading
      // round with a velocity that reverses near rest would need an unbounded yaw rate.
      const bool hold_yaw = steep_v0 || v0.norm() < 0.5;
      const Vec3 stop_dir = !hold_yaw && v0h.norm() > 1e-3 ? Vec3(v0h.normalized())
                                                          : horizontal_heading(start.yaw_rad);
      bool hold = hold_yaw;
      auto stop_ok = [&](double T) {
        // The quintic to rest with free end position has velocity
        // (1 - tau)^3 (v0 (1 + 3 tau) + a0 T tau): single-signed along v0 + tau (3 v0 + a0 T),
        // ending along 4 v0 + a0 T, which is the heading reference near rest.
        const Vec3 p_stop = start.position_m + T * (0.4 * v0 + (T / 20.0) * a0);
        lateral_primitive(start, p_stop, Vec3::Zero(), T, &lateral_);
        Vec3 end_dir = 4.0 * v0 + T * a0;
        end_dir.z() = 0.0;
        lateral_.dir = end_dir.norm() > 1e-6 ? Vec3(end_dir.normalized()) : stop_dir;
        if (hold) {
          lateral_.dir = stop_dir;
          lateral_.heading = HeadingMode::kYawProfile;
          lateral_.yaw0_rad = yaw_of(stop_dir);
          if (!verify_uniform(lateral_, disturbance, c, 160)) return false;
          // The yaw rate and angular accelerations at 500 points (a fixed yaw with a thrust
          // axis leaning along it makes omega_z = (e_v.e3) omega_x / |e3 x e_v| peak sharply).
          const double step = T / 499.0;
          for (int i = 0; i < 500; ++i)
            if (segment_full_use(lateral_, disturbance, c, step * i) > 1.0) return false;
          return true;
        }
        return verify_primitive(lateral_, disturbance, c);
      };
      const bool joined = !steep_v0 && !steep_leg && min_time(join_ok, options_.time_tolerance);
      if (joined) {
        first = target;
        first_speed = v_j;
        if (to_w1) {
          first_src = 1;
          next = 2;
        }
      } else if (min_time(stop_ok, options_.time_tolerance) ||
                 (!hold && (hold = true) && min_time(stop_ok, options_.time_tolerance))) {
        // (The second try holds the start yaw: a fast start whose velocity heading cannot
        // turn within the yaw-rate and yaw-acceleration limits stops without turning it.)
        first = lateral_.end_m;
        first_speed = 0.0;
        if ((first - waypoints[1]).norm() < 1e-6) {
          first_src = 1;
          next = 2;
        }
      } else {
        return Status::make(StatusCode::kInfeasible,
                            "replanning: no feasible primitive from the start state to the route");
      }
      has_lateral_ = true;
    }
  }

  // Nodes and legs; collinear interior waypoints merge into one straight leg.
  node_count_ = 0;
  merged_count_ = 0;
  nodes_[0] = Node{};
  nodes_[0].p = first;
  nodes_[0].source = first_src;
  node_count_ = 1;
  for (int i = next; i < n; ++i) {
    const Vec3& prev = nodes_[node_count_ - 1].p;
    if ((waypoints[i] - prev).norm() < 1e-6) continue;  // the start coincides with it
    if (i + 1 < n) {
      const Vec3 a = waypoints[i] - prev, b = waypoints[i + 1] - waypoints[i];
      const Vec3 line = (waypoints[i + 1] - prev).normalized();
      const double off = (a - a.dot(line) * line).norm();
      if (off < 1e-7 && a.dot(b) > 0.0 && node_count_ >= 1) {
        merged_src_[merged_count_] = i;
        merged_leg_[merged_count_] = node_count_ - 1;
        merged_s_[merged_count_] = a.norm();
        ++merged_count_;
        continue;
      }
    }
    Node nd;
    nd.p = waypoints[i];
    nd.source = i;
    nodes_[node_count_++] = nd;
  }
  for (int k = 0; k + 1 < node_count_; ++k) {
    Leg& lg = legs_[k];
    lg = Leg{};
    const Vec3 dvec = nodes_[k + 1].p - nodes_[k].p;
    lg.d = dvec.norm();
    lg.h = dvec / lg.d;
    lg.vertical = std::abs(lg.h.z()) > std::cos(options_.vertical_cone_rad);
  }
  speed_[0] = first_speed;

  Status status;
  // Each failing turn is retried with a lower bank at most 4 times before it becomes a stop,
  // each failing leg at most 6 times: bounded by 5 attempts per node.
  const int max_attempts = 5 * node_count_ + 10;
  for (int attempt = 0; attempt < max_attempts; ++attempt) {
    int which = -1;
    const Outcome o = build(out, &status, &which);
    if (o == Outcome::kOk) {
      // ---- Whole-trajectory clearance hook (planning/clearance.hpp) ----
      // Every segment proven outside the obstacles by the query's swept tests; a blocked
      // turn is retried as a stop at its corner, anything else blocked is infeasible.
      ClearanceReport blocked;
      status = check_clearance(*out, obstacles, &blocked);
      if (status.is_ok()) return status;
      int corner = -1;
      for (int k = 1; k + 1 < node_count_ && blocked.kind == SegmentKind::kTurn; ++k)
        if (nodes_[k].source == blocked.from_waypoint && !nodes_[k].forced_stop) corner = k;
      if (corner < 0) return status;
      nodes_[corner].forced_stop = true;
      out->clear();
      out->set_disturbance(disturbance);
      continue;
      // ---- end of the clearance hook ----
    }
    if (o == Outcome::kFail) return status;
    if (o == Outcome::kRetryTurn) {
      Node& nd = nodes_[which];
      if (nd.bank_scale > 0.3)
        nd.bank_scale *= 0.7;
      else
        nd.forced_stop = true;
    } else {
      Leg& lg = legs_[which];
      lg.accel_scale *= 0.6;
      if (lg.accel_scale < 0.05) return status;
    }
    out->clear();
    out->set_disturbance(disturbance);
  }
  return status.is_ok() ? Status::make(StatusCode::kNotConverged, "plan: retries exhausted") : status;
}

Planner::Outcome Planner::build(Trajectory* out, Status* status, int* which) noexcept {
  const DisturbanceEstimate& dist = *dist_;
  const double m = options_.limit_margin;
  const Checks c = make_checks(limits_, m);
  const int K = node_count_;
  const Vec3 q0 = thrust_offset(dist, dist.time_s);
  const double vort0 = dist.air_angular_velocity_radps.norm();
  const double v_cap = limits_.max_speed_mps;

  // Normal acceleration that keeps thrust and tilt admissible in every normal direction
  // the corner's turn sweeps (turn_normal_accel, set per corner in nd.an_max); each corner
  // scales the bank by its bank_scale.
  auto corner_limits = [&](const Node& nd) {
    TurnLimits tl;
    tl.bank_cap = std::atan(nd.an_max / kGravity) * nd.bank_scale;
    tl.jerk = 0.95 * c.jerk;
    tl.rate_budget = 0.9 * c.rate - vort0 - dist.drag_accel_rate_mps3.norm() / c.f_min;
    // The bank profile's roll and heading accelerations are 10 % inside the checked limits:
    // the flown body angular acceleration adds the coupling of roll and heading rates
    // (omega x omega terms of the body-axis derivative) to phi'' (docs/planner.md).
    tl.roll_accel = 0.9 * c.roll_accel;
    tl.yaw_rate = c.yaw_rate;
    tl.yaw_accel = 0.9 * c.yaw_accel;
    // The roll axis e_v leans out of the body x axis by asin(|e_v . e3|), with
    // |e_v . e3| = |e_v . q| / |f| <= (g |e_v . z| + |s_v|) / |f| (a climbing or descending
    // turn, the along-track drag): that share of the roll rate and acceleration shows on the
    // body z axis, omega_z ~ theta' cos(phi) + sz phi', alpha_z ~ theta'' + sz phi''. The
    // heading rate and acceleration budgets give it room; the roll limits are lowered so that
    // at least 30 % of the yaw budgets remain (sz: the largest |z| of a heading in the turn
    // plane, hypot(u_z, w_z), and the drag over 0.9 g, times 1.05).
    const int k = static_cast<int>(&nd - nodes_);
    if (k >= 1) {
      const double sz = 1.05 * (std::hypot(legs_[k - 1].h.z(), nd.w.z()) +
                                dist.drag_accel_mps2.norm() / (0.9 * kGravity));
      if (sz > 1e-9) {
        tl.roll_accel = std::min(tl.roll_accel, 0.6 * c.yaw_accel / sz);
        tl.rate_budget = std::min(tl.rate_budget, 0.6 * c.yaw_rate / sz);
        tl.yaw_accel = std::max(0.3 * c.yaw_accel, 0.9 * c.yaw_accel - sz * tl.roll_accel);
        tl.yaw_rate = std::max(0.3 * c.yaw_rate, c.yaw_rate - sz * tl.rate_budget);
      }
    }
    set_turn_trig(nd.turn_angle, &tl);
    return tl;
  };

  // Corners: coordinated turn or stop (reversals, vertical legs, no room).
  for (int k = 1; k + 1 < K; ++k) {
    Node& nd = nodes_[k];
    const Vec3& u = legs_[k - 1].h;
    const Vec3& hn = legs_[k].h;
    const double cosd = std::clamp(u.dot(hn), -1.0, 1.0);
    nd.turn_angle = std::acos(cosd);
    nd.stop = nd.forced_stop || nd.turn_angle > options_.max_turn_angle_rad ||
              legs_[k - 1].vertical || legs_[k].vertical;
    const Vec3 wv = hn - cosd * u;
    if (wv.norm() < 1e-12) nd.stop = true;
    if (nd.stop) continue;
    nd.w = wv.normalized();
    // The heading sweeps the arc u -> hn; keep it out of the vertical cone.
    const double th_star = std::atan2(nd.w.z(), u.z());
    const double amp = std::hypot(u.z(), nd.w.z());
    double zmax = std::max(u.z(), hn.z()), zmin = std::min(u.z(), hn.z());
    if (th_star >= 0.0 && th_star <= nd.turn_angle) zmax = amp;
    const double th_neg = std::atan2(-nd.w.z(), -u.z());
    if (th_neg >= 0.0 && th_neg <= nd.turn_angle) zmin = -amp;
    if (std::max(zmax, -zmin) > std::cos(options_.vertical_cone_rad)) {
      nd.stop = true;
      continue;
    }
    double l_max = options_.corner_fraction * std::min(legs_[k - 1].d, legs_[k].d);
    if (obstacles_ != nullptr) {
      int shrinks = 0;
      while (!obstacles_->triangle_free(nd.p - l_max * u, nd.p, nd.p + l_max * hn) && shrinks < 10) {
        l_max *= 0.5;
        ++shrinks;
      }
      if (shrinks == 10) {
        nd.stop = true;
        continue;
      }
    }
    nd.l_max = l_max;
    nd.an_max = turn_normal_accel(u, nd.w, nd.turn_angle, q0, c);
    const TurnLimits tl = corner_limits(nd);
    if (!(tl.bank_cap > 1e-3) || !(tl.rate_budget > 0.05 * c.rate)) {
      nd.stop = true;
      continue;
    }
    // Street grids repeat corners: a previous corner with the same turn angle, room and
    // bank scale (hence the same turn limits) has the same fastest fitting turn.
    int same = -1;
    for (int j = 1; j < k && same < 0; ++j) {
      const Node& o = nodes_[j];
      if (!o.stop && o.turn_angle == nd.turn_angle && o.l_max == l_max && o.bank_scale == nd.bank_scale &&
          o.an_max == nd.an_max)
        same = j;
    }
    if (same > 0) {
      nd.v_turn_max = nodes_[same].v_turn_max;
      nd.shape = nodes_[same].shape;
    } else {
      nd.v_turn_max = max_turn_speed(nd.turn_angle, l_max, v_cap * (1.0 - m), tl, &nd.shape);
    }
    if (nd.v_turn_max < 0.1) nd.stop = true;
  }

  // Corner speeds: forward and backward passes so that no straight part needs a
  // velocity reversal (ERRATA 7, with the jerk-limited stopping distance).
  for (int k = 0; k + 1 < K; ++k) {
    Leg& lg = legs_[k];
    leg_limits(limits_, c, dist, lg.h, 0.0, 0.0, &lg.a_lim, &lg.j_lim);
    lg.a_lim *= lg.accel_scale;
    lg.j_lim *= lg.accel_scale;
    if (!(lg.a_lim > 1e-3) || !(lg.j_lim > 1e-3)) {
      *status = Status::make(StatusCode::kInfeasible,
                             "leg %d: no acceleration authority left under the limits and disturbance", k);
      return Outcome::kFail;
    }
  }
  auto turn_at = [&](int k) { return k > 0 && k + 1 < K && !nodes_[k].stop; };
  auto straight_len = [&](int k) {
    double len = legs_[k].d;
    if (turn_at(k)) len -= nodes_[k].l_max;
    if (turn_at(k + 1)) len -= nodes_[k + 1].l_max;
    return std::max(0.0, len);
  };
  const double start_speed = speed_[0];
  for (int k = 1; k < K; ++k) speed_[k] = turn_at(k) ? std::min(nodes_[k].v_turn_max, v_cap) : 0.0;
  for (int k = K - 2; k >= 1; --k)
    speed_[k] = std::min(speed_[k], reach_speed(speed_[k + 1], straight_len(k), legs_[k].a_lim, legs_[k].j_lim));
  for (int k = 0; k + 1 < K; ++k) {
    const double v_from = k == 0 ? std::max(0.0, start_speed) : speed_[k];
    speed_[k + 1] = std::min(speed_[k + 1], reach_speed(v_from, straight_len(k), legs_[k].a_lim, legs_[k].j_lim));
  }
  speed_[0] = start_speed;

  // Segments in time order.
  double t = 0.0;
  PassedWaypoint pw;
  pw.position_m = start_.position_m;
  pw.kind = WaypointKind::kStart;
  // Not skipped means the start is at waypoints[0] (also when a moving start joins the
  // line from there: fuzz reproducer tests/fuzz/corpus/planner/repro-moving-start-at-w0).
  pw.source_index = first_src_skipped_ < 0 ? 0 : -1;
  pw.time_s = 0.0;
  out->push_passed(pw);
  if (first_src_skipped_ >= 0) {
    PassedWaypoint sk;
    sk.position_m = skipped_start_;
    sk.source_index = first_src_skipped_;
    out->push_skipped(sk);
  }
  Vec3 prev_ev = horizontal_heading(start_yaw_);
  if (has_lateral_) {
    out->push_segment(lateral_);
    t = lateral_.t1_s;
    prev_ev = lateral_.dir;
    PassedWaypoint j;
    j.position_m = lateral_.end_m;
    j.time_s = t;
    j.kind = nodes_[0].source >= 0 ? WaypointKind::kOriginal : WaypointKind::kJoin;
    j.source_index = nodes_[0].source;
    out->push_passed(j);
  } else if (start_moving_ && K > 1) {
    prev_ev = legs_[0].vertical ? horizontal_heading(start_yaw_) : legs_[0].h;
  }
  Vec3 entry = nodes_[0].p;
  double v_entry = speed_[0];
  double a_entry = start_accel_;
  double entry_offset = 0.0;  // distance of the entry from node k along the leg
  for (int k = 0; k + 1 < K; ++k) {
    const Leg& lg = legs_[k];
    const Vec3 ev_leg = lg.vertical ? horizontal_heading(yaw_of(prev_ev)) : lg.h;
    if (v_entry == 0.0 && a_entry == 0.0 && (prev_ev - ev_leg).norm() > 1e-9) {
      // Stop, yaw in place, go.
      Segment hs;
      bool hover_ok = false;
      for (double scale : {1.0 - 1e-3, 0.95, 0.8, 0.6, 0.4}) {
        hs = hover_segment(entry, prev_ev, ev_leg, t, limits_, m, scale);
        if ((hover_ok = verify_uniform(hs, dist, c, 16))) break;
      }
      if (!hover_ok) {
        *status = Status::make(StatusCode::kInfeasible,
                               "hover-yaw at node %d is infeasible (yaw rate / yaw acceleration / "
                               "thrust / tilt under the drag estimate)", k);
        return Outcome::kFail;
      }
      if (!out->push_segment(hs)) goto full;
      t = hs.t1_s;
    }
    {
      const bool turn_next = turn_at(k + 1);
      Vec3 exit = nodes_[k + 1].p;
      const double v_exit = turn_next ? speed_[k + 1] : 0.0;
      // The turn after this leg is built in the planner's scratch segment (no per-leg
      // construction and copies of the large turn shape); only its turn fields and the
      // ones set below are ever written, the rest keep their defaults.
      Segment& ts = turn_seg_;
      TurnShape& shape = ts.turn;
      if (turn_next) {
        const Node& nd = nodes_[k + 1];
        // The turn at the largest fitting speed was designed by max_turn_speed already.
        const bool cached = v_exit == nd.v_turn_max && nd.shape.speed_mps == v_exit;
        if (cached) shape = nd.shape;
        if ((!cached && !design_turn(nd.turn_angle, v_exit, corner_limits(nd), &shape)) ||
            shape.corner_distance_m > nd.l_max * (1.0 + 1e-9)) {
          *which = k + 1;
          return Outcome::kRetryTurn;
        }
        shape.u = lg.h;
        shape.w = nd.w;
        exit = nd.p - shape.corner_distance_m * lg.h;
      }
      const double len = (exit - entry).norm();
      if (len > 1e-9) {
        Segment& seg = leg_seg_;  // scratch as turn_seg_: solve_straight sets the leg's fields
        seg.heading = lg.vertical ? HeadingMode::kYawProfile : HeadingMode::kLegDirection;
        seg.yaw0_rad = yaw_of(ev_leg);
        const Vec3 dir = (exit - entry) / len;
        *status = solve_straight(limits_, options_, entry, dir, len, v_entry, a_entry, v_exit, t, dist,
                                 lg.a_lim, lg.j_lim, &seg);
        if (!status->is_ok()) {
          *which = k;
          return Outcome::kRetryLeg;
        }
        seg.end_m = exit;
        if (!out->push_segment(seg)) goto full;
        // Collinear waypoints merged into this leg: passed at s(t) = their distance.
        for (int i = 0; i < merged_count_; ++i) {
          if (merged_leg_[i] != k) continue;
          PassedWaypoint mw;
          mw.position_m = nodes_[k].p + merged_s_[i] * lg.h;
          mw.source_index = merged_src_[i];
          const double s_local = merged_s_[i] - entry_offset;
          if (s_local < 0.0 || s_local > len) {
            out->push_skipped(mw);
            continue;
          }
          double lo = 0.0, hi = seg.duration(), x[4];
          for (int it = 0; it < 60; ++it) {
            const double mid = 0.5 * (lo + hi);
            seg.profile.eval(mid, x);
            if (x[0] < s_local)
              lo = mid;
            else
              hi = mid;
          }
          mw.time_s = seg.t0_s + hi;
          out->push_passed(mw);
        }
        t = seg.t1_s;
      } else if (v_entry != v_exit) {
        *which = k;
        *status = Status::make(StatusCode::kInfeasible, "leg %d: no room for the speed change", k);
        return Outcome::kRetryLeg;
      }
      if (!turn_next) {
        PassedWaypoint w;
        w.position_m = nodes_[k + 1].p;
        w.time_s = t;
        w.source_index = nodes_[k + 1].source;
        out->push_passed(w);
        v_entry = 0.0;
        entry = nodes_[k + 1].p;
        entry_offset = 0.0;
        if (!lg.vertical) prev_ev = lg.h;
        else prev_ev = ev_leg;
      } else {
        const Node& nd = nodes_[k + 1];
        ts.kind = SegmentKind::kTurn;
        ts.heading = HeadingMode::kVelocity;
        ts.dir = lg.h;
        ts.start_m = exit;
        ts.end_m = nd.p + shape.corner_distance_m * legs_[k + 1].h;
        ts.t0_s = t;
        ts.t1_s = t + 2.0 * shape.half_s;
        if (!verify_turn(ts, dist, c)) {
          *which = k + 1;
          return Outcome::kRetryTurn;
        }
        finalize_turn_positions(&ts.turn);  // sampling only (the checks skip positions)
        if (!out->push_segment(ts)) goto full;
        PassedWaypoint w;
        w.source_index = nd.source;
        w.position_m = ts.start_m;
        w.time_s = ts.t0_s;
        w.kind = WaypointKind::kTurnEntry;
        out->push_passed(w);
        w.position_m = ts.end_m;
        w.time_s = ts.t1_s;
        w.kind = WaypointKind::kTurnExit;
        out->push_passed(w);
        PassedWaypoint corner;
        corner.position_m = nd.p;
        corner.source_index = nd.source;
        corner.time_s = 0.5 * (ts.t0_s + ts.t1_s);
        out->push_skipped(corner);
        t = ts.t1_s;
        entry = ts.end_m;
        entry_offset = shape.corner_distance_m;
        v_entry = v_exit;
        prev_ev = legs_[k + 1].h;
      }
      a_entry = 0.0;
    }
  }
  if (out->segment_count() == 0) {
    // Already at the only remaining waypoint: a zero-length hold.
    Segment hs = hover_segment(entry, prev_ev, prev_ev, t, limits_, m);
    if (!out->push_segment(hs)) goto full;
  }
  *status = Status::ok();
  return Outcome::kOk;
full:
  *status = Status::make(StatusCode::kInvalidInput, "trajectory capacity exceeded");
  return Outcome::kFail;
}

}  // namespace urbanflight::planning
