#include "urbanflight/planning/profiles.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace urbanflight {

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

namespace {

// q(t) = sum_i a[i] t^i, degree n <= 4.
double poly_value(const double* a, int n, double t) noexcept {
  double v = a[n];
  for (int i = n - 1; i >= 0; --i) v = v * t + a[i];
  return v;
}

// Real roots of a[0] + a[1] t + a[2] t^2 (a[2] != 0) strictly inside (0, D), ascending, in
// closed form without cancellation: q = -(b + sign(b) sqrt(b^2 - 4 a c)) / 2, roots q / a and
// c / q. A double root is returned once.
int quadratic_roots_in(const double* a, double D, double* out) noexcept {
  const double c = a[0], b = a[1], q2 = a[2];
  const double disc = b * b - 4.0 * q2 * c;
  if (!(disc >= 0.0)) return 0;
  const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
  double r[2];
  int n = 0;
  r[n++] = q / q2;
  if (q != 0.0) r[n++] = c / q;
  if (n == 2 && r[1] < r[0]) std::swap(r[0], r[1]);
  int count = 0;
  for (int i = 0; i < n; ++i)
    if (r[i] > 0.0 && r[i] < D && (count == 0 || r[i] > out[count - 1])) out[count++] = r[i];
  return count;
}

// Real roots of a[0] + a[1] t + ... + a[n] t^n (n <= 3) strictly inside (0, D), ascending.
// Degree 1 and 2 in closed form; a cubic on each monotone bracket between the roots of its
// derivative by Newton steps kept inside the bracket (a bisection step when one leaves it),
// to the same 1e-15 D as a bisection (52 halvings at most), in a handful of steps.
int roots_in(const double* a, int n, double D, double* out) noexcept {
  while (n > 0 && a[n] == 0.0) --n;
  if (n == 0) return 0;
  if (n == 1) {
    const double r = -a[0] / a[1];
    if (r > 0.0 && r < D) {
      out[0] = r;
      return 1;
    }
    return 0;
  }
  if (n == 2) return quadratic_roots_in(a, D, out);
  // Monotone brackets between the roots of the derivative.
  double da[3];
  for (int i = 1; i <= n; ++i) da[i - 1] = i * a[i];
  double crit[3];
  const int nc = roots_in(da, n - 1, D, crit);
  double ends[5];
  int ne = 0;
  ends[ne++] = 0.0;
  for (int i = 0; i < nc; ++i) ends[ne++] = crit[i];
  ends[ne++] = D;
  int count = 0;
  for (int i = 0; i + 1 < ne; ++i) {
    double lo = ends[i], hi = ends[i + 1];
    double flo = poly_value(a, n, lo), fhi = poly_value(a, n, hi);
    if (flo == 0.0 && lo > 0.0) {
      out[count++] = lo;
      continue;
    }
    if ((flo < 0.0) == (fhi < 0.0) || fhi == 0.0) continue;
    double x = 0.5 * (lo + hi);
    for (int it = 0; it < 52 && hi - lo > 1e-15 * D; ++it) {
      const double fx = poly_value(a, n, x);
      if (fx == 0.0) break;
      if ((fx < 0.0) == (flo < 0.0))
        lo = x;
      else
        hi = x;
      double next = x - fx / poly_value(da, n - 1, x);
      if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
      const bool converged = std::abs(next - x) <= 1e-15 * D;
      x = next;
      if (converged) break;
    }
    out[count++] = x;
  }
  return count;
}

}  // namespace

void derivative_range(const PolyPiece& p, int k, double* lo, double* hi) noexcept {
  // Coefficients of the k-th derivative (degree 5 - k), then the extremes at the ends and
  // at the roots of the (k+1)-th.
  double d[6] = {0, 0, 0, 0, 0, 0};
  const int n = 5 - k;
  *lo = *hi = 0.0;
  if (n < 0 || k < 0) return;
  for (int i = 0; i <= n; ++i) {
    double f = 1.0;
    for (int m = 0; m < k; ++m) f *= static_cast<double>(i + k - m);
    d[i] = f * p.c[i + k];
  }
  const double D = std::max(0.0, p.duration_s);
  const double a = poly_value(d, n, 0.0), b = poly_value(d, n, D);
  *lo = std::min(a, b);
  *hi = std::max(a, b);
  if (n >= 1 && D > 0.0) {
    double dd[5];
    for (int i = 1; i <= n; ++i) dd[i - 1] = i * d[i];
    double r[4];
    const int nr = roots_in(dd, n - 1, D, r);
    for (int i = 0; i < nr; ++i) {
      const double x = poly_value(d, n, r[i]);
      *lo = std::min(*lo, x);
      *hi = std::max(*hi, x);
    }
  }
}

double max_abs_derivative(const PolyPiece& p, int k) noexcept {
  double lo, hi;
  derivative_range(p, k, &lo, &hi);
  return std::max(-lo, hi);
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

}  // namespace urbanflight
