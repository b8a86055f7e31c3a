#include "urbanflight/planning/profiles.hpp"

#include <algorithm>
#include <cmath>

namespace urbanflight::planning {

// Eqs. (6)-(7): the minimiser of int u^2 with s''' = u is a quintic; its last three
// coefficients follow from the end conditions (Mueller, Hehn, D'Andrea 2015).
PolyPiece quintic_min_jerk(double T, double s0, double v0, double a0, double sf, double vf,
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

PolyPiece cubic_piece(double duration, double s, double v, double a, double j) noexcept {
  PolyPiece p;
  p.duration_s = duration;
  p.c[0] = s;
  p.c[1] = v;
  p.c[2] = 0.5 * a;
  p.c[3] = j / 6.0;
  return p;
}

double Profile1D::duration() const noexcept {
  double t = 0.0;
  for (int i = 0; i < count; ++i) t += pieces[i].duration_s;
  return t;
}

bool Profile1D::append(const PolyPiece& p) noexcept {
  if (!(p.duration_s > 0.0)) return true;
  if (count >= kMaxProfilePieces) return false;
  pieces[count++] = p;
  return true;
}

bool append_velocity_change(Profile1D* p, const VelocityChange& c, double s, double v_a) noexcept {
  if (c.duration() <= 0.0) return true;
  PolyPiece a = cubic_piece(c.t_j, s, v_a, 0.0, c.jerk);
  double x[4];
  a.eval(c.t_j, x);
  PolyPiece b = cubic_piece(c.t_a, x[0], x[1], x[2], 0.0);
  if (c.t_a > 0.0) b.eval(c.t_a, x);
  PolyPiece d = cubic_piece(c.t_j, x[0], x[1], x[2], -c.jerk);
  return p->append(a) && p->append(b) && p->append(d);
}

BangCoastBang BangCoastBang::make(double target, double max_rate, double max_accel) noexcept {
  BangCoastBang b;
  b.target = target;
  const double x = std::abs(target);
  if (!(x > 0.0) || !(max_rate > 0.0) || !(max_accel > 0.0)) return b;
  b.accel = max_accel;
  b.omega_p = std::min(max_rate, std::sqrt(max_accel * x));  // ERRATA 3
  b.t1 = b.omega_p / max_accel;
  b.t2 = x / b.omega_p;
  b.t3 = b.t1 + b.t2;
  return b;
}

}  // namespace urbanflight::planning
