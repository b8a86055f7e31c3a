// Trig for the planner's hot loops (turn design, turn kinematics, sampled Euler
// angles): fdlibm's polynomial kernels (Sun Microsystems, freely redistributable)
// inlined, without the checks and the slow paths of glibc's correctly rounded
// functions. sincos: within 1 ulp for |x| <= pi/4 and 1.2e-16 absolute up to |x| = 8
// (libm beyond); tan(x) = sin/cos within 3 ulp for |x| < 1.5; atan2 within 2 ulp;
// acos (the sampled tilt) within 1 ulp
// (checked offline on 20 M random arguments each; tests/cpp/test_planning_fast_math.cpp).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

namespace urbanflight::fast {

// |x| <= pi/4 kernels (fdlibm k_sin.c / k_cos.c coefficients, tail term omitted).
inline double kernel_sin(double x) noexcept {
  constexpr double S1 = -1.66666666666666324348e-01, S2 = 8.33333333332248946124e-03,
                   S3 = -1.98412698298579493134e-04, S4 = 2.75573137070700676789e-06,
                   S5 = -2.50507602534068634195e-08, S6 = 1.58969099521155010221e-10;
  const double z = x * x, v = z * x;
  const double r = S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)));
  return x + v * (S1 + z * r);
}
inline double kernel_cos(double x) noexcept {
  constexpr double C1 = 4.16666666666666019037e-02, C2 = -1.38888888888741095749e-03,
                   C3 = 2.48015872894767294178e-05, C4 = -2.75573143513906633035e-07,
                   C5 = 2.08757232129817482790e-09, C6 = -1.13596475577881948265e-11;
  const double z = x * x, w = z * z;
  const double r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
  const double hz = 0.5 * z, u = 1.0 - hz;
  return u + (((1.0 - u) - hz) + z * r);
}
// sin and cos of x; |x| <= 8 (pi/2 steps reduced with a two-part pi/2), else libm.
inline void sincos(double x, double* s, double* c) noexcept {
  constexpr double pio4 = 7.85398163397448278999e-01;
  if (std::abs(x) <= pio4) {
    *s = kernel_sin(x);
    *c = kernel_cos(x);
    return;
  }
  if (!(std::abs(x) <= 8.0)) {
    *s = std::sin(x);
    *c = std::cos(x);
    return;
  }
  constexpr double invpio2 = 6.36619772367581382433e-01, pio2_1 = 1.57079632673412561417e+00,
                   pio2_1t = 6.07710050650619224932e-11;
  const int n = static_cast<int>(x * invpio2 + (x >= 0.0 ? 0.5 : -0.5));  // nearest, |n| <= 5
  const double fn = static_cast<double>(n);
  const double r = (x - fn * pio2_1) - fn * pio2_1t;  // x - fn pi/2 exact to ~1e-26
  const double sr = kernel_sin(r), cr = kernel_cos(r);
  switch (n & 3) {
    case 0:
      *s = sr, *c = cr;
      break;
    case 1:
      *s = cr, *c = -sr;
      break;
    case 2:
      *s = -sr, *c = -cr;
      break;
    default:
      *s = -cr, *c = sr;
      break;
  }
}
inline double tan(double x) noexcept {
  double s, c;
  sincos(x, &s, &c);
  return s / c;
}

// atan2 after fdlibm's e_atan2.c / s_atan.c (Sun
// Microsystems, freely redistributable): range reduction of |y/x| to below 7/16 around
// atan(0.5), atan(1), atan(1.5), atan(inf) and an odd polynomial of degree 23. Within
// 2 ulp of libm's correctly rounded atan2 (20 M random arguments), a third of its cost;
// same results at +-0, +-pi, NaN; infinities go to libm.
inline double atan_pos(double x) noexcept {  // x >= 0 or NaN
  static constexpr double atanhi[4] = {4.63647609000806093515e-01, 7.85398163397448278999e-01,
                                       9.82793723247329054082e-01, 1.57079632679489655800e+00};
  static constexpr double atanlo[4] = {2.26987774529616870924e-17, 3.06161699786838301793e-17,
                                       1.39033110312309984516e-17, 6.12323399573676603587e-17};
  static constexpr double aT[11] = {
      3.33333333333329318027e-01,  -1.99999999998764832476e-01, 1.42857142725034663711e-01,
      -1.11111104054623557880e-01, 9.09088713343650656196e-02,  -7.69187620504482999495e-02,
      6.66107313738753120669e-02,  -5.83357013379057348645e-02, 4.97687799461593236017e-02,
      -3.65315727442169155270e-02, 1.62858201153657823623e-02};
  int id;
  if (x < 0.4375) {
    if (x < 0x1p-27) return x;
    id = -1;
  } else if (x < 1.1875) {
    if (x < 0.6875) {
      id = 0;
      x = (2.0 * x - 1.0) / (2.0 + x);
    } else {
      id = 1;
      x = (x - 1.0) / (x + 1.0);
    }
  } else if (x < 2.4375) {
    id = 2;
    x = (x - 1.5) / (1.0 + 1.5 * x);
  } else if (x < 0x1p66) {
    id = 3;
    x = -1.0 / x;
  } else if (x == x) {
    return atanhi[3] + atanlo[3];
  } else {
    return x;
  }
  const double z = x * x, w = z * z;
  const double s1 = z * (aT[0] + w * (aT[2] + w * (aT[4] + w * (aT[6] + w * (aT[8] + w * aT[10])))));
  const double s2 = w * (aT[1] + w * (aT[3] + w * (aT[5] + w * (aT[7] + w * aT[9]))));
  if (id < 0) return x - x * (s1 + s2);
  return atanhi[id] - ((x * (s1 + s2) - atanlo[id]) - x);
}
inline double atan2(double y, double x) noexcept {
  constexpr double pi = 3.1415926535897931160e+00, pi_lo = 1.2246467991473531772e-16;
  constexpr double pi_o_2 = 1.5707963267948965580e+00;
  const bool yneg = std::signbit(y);
  const double ax = std::abs(x), ay = std::abs(y);
  constexpr double kMax = 1.7976931348623157e308;
  if (ax > 0.0 && ay > 0.0 && ax <= kMax && ay <= kMax) {  // finite, non-zero: the common case
    double z = atan_pos(ay / ax);
    if (!std::signbit(x)) return yneg ? -z : z;
    z = pi - (z - pi_lo);
    return yneg ? -z : z;
  }
  if (!(x == x) || !(y == y)) return x + y;
  if (ay == 0.0) {
    if (std::signbit(x)) return yneg ? -pi : pi;
    return y;  // +-0
  }
  if (ax == 0.0) return yneg ? -pi_o_2 : pi_o_2;
  return std::atan2(y, x);  // an infinity (rare): libm
}

// acos after fdlibm's e_acos.c: rational approximation of asin on [0, 0.5] and the
// half-angle identities beyond.
inline double acos(double x) noexcept {
  constexpr double pio2_hi = 1.57079632679489655800e+00, pio2_lo = 6.12323399573676603587e-17,
                   pi = 3.14159265358979311600e+00;
  constexpr double pS0 = 1.66666666666666657415e-01, pS1 = -3.25565818622400915405e-01,
                   pS2 = 2.01212532134862925881e-01, pS3 = -4.00555345006794114027e-02,
                   pS4 = 7.91534994289814532176e-04, pS5 = 3.47933107596021167570e-05,
                   qS1 = -2.40339491173441421878e+00, qS2 = 2.02094576023350569471e+00,
                   qS3 = -6.88283971605453293030e-01, qS4 = 7.70381505559019352791e-02;
  auto rational = [&](double z) {
    const double p = z * (pS0 + z * (pS1 + z * (pS2 + z * (pS3 + z * (pS4 + z * pS5)))));
    const double q = 1.0 + z * (qS1 + z * (qS2 + z * (qS3 + z * qS4)));
    return p / q;
  };
  const double ax = std::abs(x);
  if (!(ax < 1.0)) {
    if (x == 1.0) return 0.0;
    if (x == -1.0) return pi + 2.0 * pio2_lo;
    return std::acos(x);  // NaN or |x| > 1: libm
  }
  if (ax < 0.5) {
    if (ax <= 0x1p-57) return pio2_hi + pio2_lo;
    const double r = rational(x * x);
    return pio2_hi - (x - (pio2_lo - x * r));
  }
  if (x < 0.0) {
    const double z = (1.0 + x) * 0.5, s = std::sqrt(z);
    const double w = rational(z) * s - pio2_lo;
    return pi - 2.0 * (s + w);
  }
  const double z = (1.0 - x) * 0.5, s = std::sqrt(z);
  std::uint64_t bits;
  std::memcpy(&bits, &s, sizeof bits);
  bits &= 0xffffffff00000000ULL;
  double df;
  std::memcpy(&df, &bits, sizeof df);
  const double c = (z - df * df) / (s + df);
  const double w = rational(z) * s + c;
  return 2.0 * (df + w);
}

}  // namespace urbanflight::fast
