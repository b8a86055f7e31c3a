// Closed-form 1-D motion pieces of the planner: the minimum-jerk quintic
// (eqs. 6-7), jerk-limited velocity changes (S-curves) and the minimum-time
// bang-coast-bang angle profile (eqs. 12-14 as corrected in ERRATA 2-3).
#pragma once

#include <algorithm>
#include <cmath>

#include "urbanflight/core/types.hpp"

namespace urbanflight {

// s(tau) = sum_k c[k] tau^k on tau in [0, duration_s].
struct PolyPiece {
  double duration_s = 0.0;
  double c[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  // out = {s, s', s'', s'''} at local time tau.
  void eval(double tau, double out[4]) const noexcept;
  // s(tau) alone (the same arithmetic as out[0] of eval).
  double value(double tau) const noexcept {
    const double* k = c;
    return k[0] + tau * (k[1] + tau * (k[2] + tau * (k[3] + tau * (k[4] + tau * k[5]))));
  }
};

// Exact maximum of |d^k s / dt^k| over [0, duration_s] for k = 1, 2, 3 (speed,
// acceleration, jerk of a piece of degree <= 5): the extremes of a polynomial on an
// interval are at its ends or at the real roots of its derivative: in closed form for
// degree <= 2; for a cubic, isolated by the roots of the next derivative and refined by
// bracketed Newton steps (at most 52; the value at an approximate root is second-order
// accurate: the derivative vanishes there). Bounded work, noexcept, no allocation.
double max_abs_derivative(const PolyPiece& p, int k) noexcept;
// The same search: the range [*lo, *hi] of d^k s / dt^k over [0, duration_s].
void derivative_range(const PolyPiece& p, int k, double* lo, double* hi) noexcept;

// Minimum-jerk quintic (eqs. 6-7): the unique quintic with s(0) = s0,
// s'(0) = v0, s''(0) = a0, s(T) = sf, s'(T) = vf, s''(T) = af.
PolyPiece quintic_min_jerk(double T, double s0, double v0, double a0, double sf, double vf,
                           double af) noexcept;

// Constant-jerk piece from (s, v, a) with jerk j over duration.
PolyPiece cubic_piece(double duration, double s, double v, double a, double j) noexcept;

// 15: a snap-limited leg (7 pieces per speed change and a cruise; snap_profile.hpp).
constexpr int kMaxProfilePieces = 15;

// A piecewise-polynomial motion s(t) on [0, duration()].
struct Profile1D {
  int count = 0;
  PolyPiece pieces[kMaxProfilePieces];

  double duration() const noexcept;
  // out = {s, s', s'', s'''}; t is clamped to [0, duration()].
  void eval(double t, double out[4]) const noexcept;
  // Appends a piece; false (and nothing appended) when full. Zero-length pieces are dropped.
  bool append(const PolyPiece& p) noexcept;
};

// Inline: the hot loops of the checks and of sampling evaluate these per point.
inline void PolyPiece::eval(double tau, double out[4]) const noexcept {
  const double* k = c;
  out[0] = k[0] + tau * (k[1] + tau * (k[2] + tau * (k[3] + tau * (k[4] + tau * k[5]))));
  out[1] = k[1] + tau * (2.0 * k[2] + tau * (3.0 * k[3] + tau * (4.0 * k[4] + tau * 5.0 * k[5])));
  out[2] = 2.0 * k[2] + tau * (6.0 * k[3] + tau * (12.0 * k[4] + tau * 20.0 * k[5]));
  out[3] = 6.0 * k[3] + tau * (24.0 * k[4] + tau * 60.0 * k[5]);
}

inline void Profile1D::eval(double t, double out[4]) const noexcept {
  if (count == 0) {
    out[0] = out[1] = out[2] = out[3] = 0.0;
    return;
  }
  if (t < 0.0) t = 0.0;
  int i = 0;
  while (i < count - 1 && t > pieces[i].duration_s) {
    t -= pieces[i].duration_s;
    ++i;
  }
  pieces[i].eval(std::min(t, pieces[i].duration_s), out);
}

// Jerk-limited change of speed from v_a to v_b at zero start and end
// acceleration: jerk +-j for t_j, constant acceleration for t_a, -+j for t_j.
// The velocity curve is point-symmetric, so the distance is (v_a + v_b)/2 * duration.
struct VelocityChange {
  double t_j = 0.0, t_a = 0.0, jerk = 0.0;  // signed jerk of the first phase
  double duration() const noexcept { return 2.0 * t_j + t_a; }
};
VelocityChange velocity_change(double v_a, double v_b, double a_max, double j_max) noexcept;
double velocity_change_distance(double v_a, double v_b, double a_max, double j_max) noexcept;
// Appends the pieces of c starting from (s, v_a); returns false when the profile is full.
bool append_velocity_change(Profile1D* p, const VelocityChange& c, double s, double v_a) noexcept;

// Minimum-time rest-to-rest angle change (ERRATA 2-3): x(0) = 0, x'(0) = 0,
// x(t3) = target, x'(t3) = 0, |x'| <= max_rate, |x''| <= max_accel.
// omega_p = min(max_rate, sqrt(max_accel |target|)), t1 = omega_p / max_accel,
// t2 = |target| / omega_p, t3 = t1 + t2: accelerate on [0, t1], coast on
// [t1, t2], decelerate on [t2, t3]. With omega_p = sqrt(...) t1 = t2 (eq. 13).
struct BangCoastBang {
  double target = 0.0;   // signed final angle [rad]
  double accel = 0.0;    // magnitude of x'' in the bang phases
  double omega_p = 0.0;  // peak |x'|
  double t1 = 0.0, t2 = 0.0, t3 = 0.0;

  static BangCoastBang make(double target, double max_rate, double max_accel) noexcept;
  double duration() const noexcept { return t3; }
  // out = {x, x', x''}; t clamped to [0, t3].
  void eval(double t, double out[3]) const noexcept;
};

// Inline (evaluated in the planner's searches).
inline VelocityChange velocity_change(double v_a, double v_b, double a_max, double j_max) noexcept {
  VelocityChange c;
  const double dv = std::abs(v_b - v_a);
  if (dv <= 0.0) return c;
  const double sign = v_b > v_a ? 1.0 : -1.0;
  if (dv * j_max >= a_max * a_max) {  // the acceleration limit is reached
    c.t_j = a_max / j_max;
    c.t_a = dv / a_max - c.t_j;
  } else {
    c.t_j = std::sqrt(dv / j_max);
    c.t_a = 0.0;
  }
  c.jerk = sign * j_max;
  return c;
}

inline double velocity_change_distance(double v_a, double v_b, double a_max, double j_max) noexcept {
  return 0.5 * (v_a + v_b) * velocity_change(v_a, v_b, a_max, j_max).duration();
}

inline void BangCoastBang::eval(double t, double out[3]) const noexcept {
  const double sign = target < 0.0 ? -1.0 : 1.0;
  const double x = std::abs(target);
  double p, r, a;
  if (t3 <= 0.0 || t >= t3) {
    p = x, r = 0.0, a = 0.0;
  } else if (t <= 0.0) {
    p = r = a = 0.0;
  } else if (t < t1) {
    p = 0.5 * accel * t * t, r = accel * t, a = accel;
  } else if (t < t2) {
    p = 0.5 * accel * t1 * t1 + omega_p * (t - t1), r = omega_p, a = 0.0;
  } else {
    const double u = t3 - t;
    p = x - 0.5 * accel * u * u, r = accel * u, a = -accel;
  }
  out[0] = sign * p;
  out[1] = sign * r;
  out[2] = sign * a;
}

// Eqs. (6)-(7): the minimiser of int u^2 with s''' = u is a quintic; its last three
// coefficients follow from the end conditions (Mueller, Hehn, D'Andrea 2015).
inline PolyPiece quintic_min_jerk(double T, double s0, double v0, double a0, double sf, double vf,
                                  double af) noexcept {
  PolyPiece p;
  p.duration_s = T;
  p.c[0] = s0;
  p.c[1] = v0;
  p.c[2] = 0.5 * a0;
  const double ds = sf - s0 - v0 * T - 0.5 * a0 * T * T;
  const double dv = vf - v0 - a0 * T;
  const double da = af - a0;
  const double T2 = T * T, T3 = T2 * T;
  p.c[3] = (10.0 * ds - 4.0 * dv * T + 0.5 * da * T2) / T3;
  p.c[4] = (-15.0 * ds + 7.0 * dv * T - da * T2) / (T3 * T);
  p.c[5] = (6.0 * ds - 3.0 * dv * T + 0.5 * da * T2) / (T3 * T2);
  return p;
}

}  // namespace urbanflight
