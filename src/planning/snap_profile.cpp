#include "snap_profile.hpp"

#include <algorithm>
#include <cmath>

#include "straight_bounds.hpp"

namespace urbanflight {

namespace {

// Rise of the acceleration from 0 to a_p with |a'| <= J, |a''| <= S (a jerk-limited "speed
// change" in acceleration space): snap phase t_s, constant-jerk phase t_j.
void accel_ramp(double a_p, double J, double S, double* t_s, double* t_j) noexcept {
  if (a_p * S >= J * J) {  // the jerk limit is reached
    *t_s = J / S;
    *t_j = a_p / J - *t_s;
  } else {
    *t_s = std::sqrt(a_p / S);
    *t_j = 0.0;
  }
}

// Largest x in [lo, hi] with g(x) <= 0 for an increasing g with g(lo) = glo <= 0 < g(hi) = ghi:
// Illinois-safeguarded regula falsi, bounded iterations; stops when g(lo) is within tol of 0
// or the bracket is at rounding level. Returns a point where g <= 0.
template <class G>
double largest_feasible(G&& g, double lo, double hi, double glo, double ghi, double tol) noexcept {
  int side = 0;
  for (int it = 0; it < 100; ++it) {
    if (-glo <= tol || hi - lo <= 1e-14 * std::max(std::abs(hi), 1e-300)) break;
    double x = hi - ghi * (hi - lo) / (ghi - glo);
    if (!(x > lo && x < hi)) x = 0.5 * (lo + hi);
    const double gx = g(x);
    if (gx <= 0.0) {
      lo = x, glo = gx;
      if (side == -1) ghi *= 0.5;
      side = -1;
    } else {
      hi = x, ghi = gx;
      if (side == 1) glo *= 0.5;
      side = 1;
    }
  }
  return lo;
}

}  // namespace

PolyPiece quartic_piece(double duration, double s, double v, double a, double j, double snap) noexcept {
  PolyPiece p;
  p.duration_s = duration;
  p.c[0] = s;
  p.c[1] = v;
  p.c[2] = 0.5 * a;
  p.c[3] = j / 6.0;
  p.c[4] = snap / 24.0;
  return p;
}

SnapVelocityChange snap_velocity_change(double v_a, double v_b, double A, double J, double S) noexcept {
  SnapVelocityChange c;
  const double dv = std::abs(v_b - v_a);
  if (!(dv > 0.0) || !(A > 0.0) || !(J > 0.0) || !(S > 0.0)) return c;
  const double sign = v_b > v_a ? 1.0 : -1.0;
  double t_s, t_j;
  accel_ramp(A, J, S, &t_s, &t_j);
  double a_p = A;
  if (A * (2.0 * t_s + t_j) <= dv) {  // the acceleration limit is reached
    c.t_a = dv / A - (2.0 * t_s + t_j);
  } else {
    // a_p R(a_p) = dv with the ramp time R: R = a_p / J + J / S when the jerk limit is
    // reached (a_p^2 + a_p J^2 / S - dv J = 0), else R = 2 sqrt(a_p / S).
    const double b = J * J / S;
    a_p = 0.5 * (-b + std::sqrt(b * b + 4.0 * dv * J));
    if (!(a_p * S >= J * J)) a_p = std::cbrt(0.25 * dv * dv * S);  // (dv sqrt(S) / 2)^(2/3)
    a_p = std::min(a_p, A);
    accel_ramp(a_p, J, S, &t_s, &t_j);
    c.t_a = 0.0;
  }
  c.t_s = t_s;
  c.t_j = t_j;
  c.snap = sign * S;
  c.a_peak = sign * a_p;
  return c;
}

double snap_velocity_change_distance(double v_a, double v_b, double A, double J, double S) noexcept {
  return 0.5 * (v_a + v_b) * snap_velocity_change(v_a, v_b, A, J, S).duration();
}

bool append_snap_velocity_change(Profile1D* p, const SnapVelocityChange& c, double s, double v_a) noexcept {
  if (!(c.duration() > 0.0)) return true;
  const double S = c.snap;
  // Phases: snap +S, 0, -S (acceleration up), 0 (constant acceleration), -S, 0, +S (down).
  const double dur[7] = {c.t_s, c.t_j, c.t_s, c.t_a, c.t_s, c.t_j, c.t_s};
  const double snap[7] = {S, 0.0, -S, 0.0, -S, 0.0, S};
  double x[4] = {s, v_a, 0.0, 0.0};
  for (int i = 0; i < 7; ++i) {
    if (!(dur[i] > 0.0)) continue;
    const PolyPiece q = quartic_piece(dur[i], x[0], x[1], x[2], x[3], snap[i]);
    if (!p->append(q)) return false;
    q.eval(dur[i], x);
    // Exact zeros where the profile has them: acceleration and jerk after the ramps.
    if (i == 2 || i == 6) x[3] = 0.0;
    if (i == 6) x[2] = 0.0;
  }
  return true;
}

double snap_reach_speed(double v, double d, double A, double J, double S) noexcept {
  if (!(d > 0.0)) return v;
  // Without the jerk and snap limits the change would need (v + x / 2) x / A <= its true
  // distance, so the root of that is an upper bracket of the true one.
  const double hi = -v + std::sqrt(v * v + 2.0 * A * d);
  auto g = [&](double x) { return snap_velocity_change_distance(v, v + x, A, J, S) - d; };
  const double ghi = g(hi);
  if (!(ghi > 0.0)) return v + hi;
  return v + largest_feasible(g, 0.0, hi, -d, ghi, 1e-12 * d);
}

bool snap_scurve_profile(double d, double v0, double vf, double v_cap, double A, double J, double S,
                         Profile1D* p) noexcept {
  const double v_lo = std::max(v0, vf);
  const double v_hi = std::max(v_cap, v_lo);
  auto dist = [&](double vc) {
    return snap_velocity_change_distance(v0, vc, A, J, S) + snap_velocity_change_distance(vc, vf, A, J, S);
  };
  const double g_lo = dist(v_lo) - d;
  if (g_lo > d * 1e-12 + 1e-12) return false;
  double vc = v_hi;
  const double g_hi = dist(v_hi) - d;
  if (g_hi > 0.0) {
    vc = g_lo >= 0.0
             ? v_lo
             : largest_feasible([&](double x) { return dist(x) - d; }, v_lo, v_hi, g_lo, g_hi, 1e-12 * d);
  }
  p->count = 0;
  const SnapVelocityChange up = snap_velocity_change(v0, vc, A, J, S);
  const SnapVelocityChange down = snap_velocity_change(vc, vf, A, J, S);
  const double d_up = 0.5 * (v0 + vc) * up.duration();
  const double d_down = 0.5 * (vc + vf) * down.duration();
  const double cruise = std::max(0.0, d - d_up - d_down);
  // Each phase starts from the previous one's end state (continuity to rounding).
  double x[4] = {0.0, v0, 0.0, 0.0};
  if (!append_snap_velocity_change(p, up, 0.0, v0)) return false;
  if (p->count > 0) p->eval(p->duration(), x);
  if (vc > 0.0 && cruise > 0.0) {
    const PolyPiece q = quartic_piece(cruise / vc, x[0], vc, 0.0, 0.0, 0.0);
    if (!p->append(q)) return false;
    x[0] += cruise;
  }
  if (!append_snap_velocity_change(p, down, x[0], vc)) return false;
  if (p->count == 0) return false;
  // Close the tiny rounding gap so the leg ends exactly at distance d.
  p->eval(p->duration(), x);
  p->pieces[p->count - 1].c[0] += d - x[0];
  return true;
}

SnapAccelSettle snap_accel_settle(double a0, double J, double S) noexcept {
  SnapAccelSettle c;
  c.a0 = a0;
  const double a = std::abs(a0);
  if (!(a > 0.0) || !(J > 0.0) || !(S > 0.0)) return c;
  c.snap = a0 > 0.0 ? -S : S;
  if (a >= J * J / S) {  // the jerk reaches J: a trapezoid
    c.t_s = J / S;
    c.t_j = a / J - J / S;
  } else {  // a triangle of peak sqrt(a S) < J
    c.t_s = std::sqrt(a / S);
  }
  return c;
}

bool snap_scurve_profile_from(double d, double v0, double a0, double vf, double v_cap, double A, double J,
                              double S, Profile1D* p) noexcept {
  if (a0 == 0.0) return snap_scurve_profile(d, v0, vf, v_cap, A, J, S, p);
  const SnapAccelSettle st = snap_accel_settle(a0, J, S);
  const double v1 = v0 + st.speed_change();
  if (!(v1 >= 0.0)) return false;
  p->count = 0;
  double x[4] = {0.0, v0, a0, 0.0};
  const double dur[3] = {st.t_s, st.t_j, st.t_s};
  const double snap[3] = {st.snap, 0.0, -st.snap};
  for (int i = 0; i < 3; ++i) {
    if (!(dur[i] > 0.0)) continue;
    const PolyPiece q = quartic_piece(dur[i], x[0], x[1], x[2], x[3], snap[i]);
    if (!p->append(q)) return false;
    q.eval(dur[i], x);
  }
  const double s1 = x[0];  // the settle's distance
  Profile1D rest;
  if (!(s1 < d) || !snap_scurve_profile(d - s1, v1, vf, std::max(v_cap, v1), A, J, S, &rest)) return false;
  // The S-curve from the settle's end (its exact zeros of acceleration and jerk), moved to start there.
  for (int i = 0; i < rest.count; ++i) {
    PolyPiece q = rest.pieces[i];
    q.c[0] += s1;
    if (!p->append(q)) return false;
  }
  p->eval(p->duration(), x);
  p->pieces[p->count - 1].c[0] += d - x[0];
  return p->count > 0;
}

bool c3_quintic_profile(double T, double v0, double a0, double d, double vf, Profile1D* out) noexcept {
  // Two quintic pieces of length h = T / 2 (docs/planner.md, "C3 quintic fallback"):
  // p1(tau) = v0 tau + a0 tau^2 / 2 + A tau^4 + B tau^5 (s(0) = 0, zero start jerk),
  // p2(sigma) = d - vf sigma + C sigma^4 - D sigma^5 with sigma = T - t (zero end
  // acceleration and jerk), matched in s, s', s'', s''' at t = h. With a = A h^4,
  // b = B h^5, c = C h^4, e = D h^5 the four conditions decouple into u = a - c, w = b + e
  // and x = a + c, y = b - e.
  if (!(T > 0.0) || out->count + 2 > kMaxProfilePieces) return false;
  const double h = 0.5 * T;
  const double P0 = v0 * h + 0.5 * a0 * h * h, P1 = v0 + a0 * h, P2 = a0, P3 = 0.0;
  const double Q0 = d - vf * h, Q1 = -vf, Q2 = 0.0, Q3 = 0.0;
  const double r0 = Q0 - P0, r1 = -h * (Q1 + P1), r2 = h * h * (Q2 - P2), r3 = -h * h * h * (Q3 + P3);
  const double w = (r2 - 12.0 * r0) / 8.0, uu = r0 - w;
  const double y = (r3 - 6.0 * r1) / 30.0, x = (r1 - 5.0 * y) / 4.0;
  const double a = 0.5 * (uu + x), c = 0.5 * (x - uu), b = 0.5 * (w + y), e = 0.5 * (w - y);
  const double h2 = h * h, h4 = h2 * h2, h5 = h4 * h;
  PolyPiece p1;
  p1.duration_s = h;
  p1.c[1] = v0;
  p1.c[2] = 0.5 * a0;
  p1.c[4] = a / h4;
  p1.c[5] = b / h5;
  // p2 in sigma, re-expanded about sigma = h and reflected (tau2 = h - sigma).
  PolyPiece q;
  q.duration_s = h;
  q.c[0] = d;
  q.c[1] = -vf;
  q.c[4] = c / h4;
  q.c[5] = -e / h5;
  PolyPiece p2 = shift_piece(q, h, 2.0 * h);  // coefficients about sigma = h
  for (int k = 1; k < 6; k += 2) p2.c[k] = -p2.c[k];
  p2.duration_s = h;
  return out->append(p1) && out->append(p2);
}

}  // namespace urbanflight
