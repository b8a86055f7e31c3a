#include "urbanflight/planning/profiles.hpp"

#include <algorithm>
#include <cmath>

namespace urbanflight::planning {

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
