#include "urbanflight/power/induced_velocity.hpp"

#include <algorithm>
#include <cmath>

namespace urbanflight {
namespace {

// Leishman, Principles of Helicopter Aerodynamics (2nd ed., 2006), eq. (3.94):
// v_i / v_h = kappa + k1 x + k2 x^2 + k3 x^3 + k4 x^4, x = V_c / v_h in [-2, 0],
// a fit to measured axial-descent inflow that includes the induced power factor
// kappa = 1.15. It gives 1.15 at x = 0 and 1.176 at x = -2 where momentum theory
// gives 1, so it is divided by kappa (our figure of merit carries the non-ideal
// losses) and a linear term removes the remaining 2.3 % mismatch at x = -2.
constexpr double kKappa = 1.15;
constexpr double kK1 = -1.125;
constexpr double kK2 = -1.372;
constexpr double kK3 = -1.718;
constexpr double kK4 = -0.655;

constexpr double leishman_fit(double x) noexcept {
  return kKappa + x * (kK1 + x * (kK2 + x * (kK3 + x * kK4)));
}
constexpr double kFitEndCorrection = 1.0 - leishman_fit(-2.0) / kKappa;  // ~ -0.0226

// Momentum equation (26) in normalised form, f(lambda) = 0, and its derivative.
inline double quartic(double lam, double mx2, double mz) noexcept {
  const double u = mz + lam;
  return lam * lam * (mx2 + u * u) - 1.0;
}
inline double quartic_slope(double lam, double mx2, double mz) noexcept {
  const double u = mz + lam;
  return 2.0 * lam * (mx2 + u * u) + 2.0 * lam * lam * u;
}

// C1 smoothstep on [0, 1].
inline double smoothstep(double s) noexcept {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * (3.0 - 2.0 * s);
}

// Hover inflow reduction by edgewise flow, lambda_G(mu_x, 0) = sqrt(2 / (mu_x^2 + sqrt(mu_x^4 + 4))).
inline double edgewise_factor(double mu_x) noexcept {
  if (mu_x > 1e6) return 1.0 / mu_x;
  const double m2 = mu_x * mu_x;
  return std::sqrt(2.0 / (m2 + std::sqrt(m2 * m2 + 4.0)));
}

// Bracketed Newton on [lo, hi] where f(lo) < 0 <= f(hi) and f increases: bounded loop,
// falls back to bisection whenever Newton leaves the bracket.
double bracketed_root(double lo, double hi, double start, double mx2, double mz) noexcept {
  double lam = start;
  for (int it = 0; it < 200; ++it) {
    const double f = quartic(lam, mx2, mz);
    if (f == 0.0) return lam;
    if (f < 0.0)
      lo = lam;
    else
      hi = lam;
    const double df = quartic_slope(lam, mx2, mz);
    double next = (df > 0.0) ? lam - f / df : 0.5 * (lo + hi);
    const bool newton = next > lo && next < hi;
    if (!newton) next = 0.5 * (lo + hi);
    // A Newton step of 1e-9 relative leaves ~1e-18 in the quadratic regime (and ~1e-9
    // only at an exact double root, where the root itself is ill-conditioned).
    if ((newton && std::abs(next - lam) <= 1e-9 * lam) || hi - lo <= 1e-15 * hi) return next;
    lam = next;
  }
  return lam;
}

// Start of the Newton iterations near hover inflow: the exact root at mu_z = 0,
// lambda_0^2 = 2 / (mu_x^2 + sqrt(mu_x^4 + 4)) (Glauert with purely edgewise flow), moved
// to first order in mu_z by implicit differentiation of (26) at mu_z = 0:
// d lambda / d mu_z = -lambda_0^2 / (mu_x^2 + 2 lambda_0^2). Its error is O(mu_z^2), so
// two or three Newton steps reach the 1e-8 step criterion where ~5-8 were needed from
// the upper bound.
inline double glauert_guess(double mx2, double mu_z) noexcept {
  const double l2 = 2.0 / (mx2 + std::sqrt(mx2 * mx2 + 4.0));
  const double l0 = std::sqrt(l2);
  return l0 - mu_z * l2 / (mx2 + 2.0 * l2);
}

}  // namespace

const char* to_string(RotorRegime r) noexcept {
  switch (r) {
    case RotorRegime::kNormal:
      return "normal";
    case RotorRegime::kVortexRing:
      return "vortex_ring";
    case RotorRegime::kWindmillBrake:
      return "windmill_brake";
  }
  return "unknown";
}

double momentum_root(double mu_x, double mu_z) noexcept { return momentum_root(mu_x, mu_z, 0.0); }

double momentum_root(double mu_x, double mu_z, double lambda_guess) noexcept {
  // Far from hover the root is 1/|mu| to relative order |mu|^-3. (sqrt, not hypot: it
  // is several times faster, and an overflow to inf still gives the right limit 0.
  // |mu| itself is only needed there and for the climb bound 1/|mu| when |mu| > 1.)
  // Beyond 1e150 the squares would overflow (FE_OVERFLOW under FP traps; the limit was
  // right, but only through inf): hypot there, which is exact and slow but rare.
  if (std::abs(mu_x) > 1e150 || std::abs(mu_z) > 1e150) return 1.0 / std::hypot(mu_x, mu_z);
  const double mx2 = mu_x * mu_x;
  const double m2 = mx2 + mu_z * mu_z;
  if (m2 > 1e12) return 1.0 / std::sqrt(m2);
  if (mu_z >= 0.0) {
    // f is increasing and convex on lambda > 0. Bounds: the axial root lambda_a (edgewise
    // flow only lowers inflow, f(lambda_a) = lambda_a^2 mu_x^2 >= 0) and 1/|mu|
    // (f(1/|mu|) >= 0) from above; the Glauert step 1/U(upper) from below. Newton from the
    // upper bound then decreases monotonically; the loop stops once the step is 1e-8
    // relative, leaving an error of order 1e-16 (quadratic convergence).
    const double h = 0.5 * mu_z;
    const double lam_axial = h > 1e150 ? 1.0 / mu_z : 1.0 / (h + std::sqrt(h * h + 1.0));
    if (mu_x == 0.0) return lam_axial;
    const double upper = (m2 > 1.0) ? std::min(lam_axial, 1.0 / std::sqrt(m2)) : lam_axial;
    // Near hover the first-order Glauert start is within O(mu_z^2) of the root; a start
    // below the root is fine too (the first Newton step of a convex increasing f lands
    // above it), and no iterate is allowed above the upper bound.
    const bool hinted = lambda_guess > 0.0 && lambda_guess < upper;
    const double guess = hinted ? lambda_guess : glauert_guess(mx2, mu_z);
    double lam = (guess > 0.0 && guess < upper) ? guess : upper;
    for (int it = 0; it < 100; ++it) {
      const double step = quartic(lam, mx2, mu_z) / quartic_slope(lam, mx2, mu_z);
      double next = lam - step;
      if (!(next > 0.0)) {
        lam *= 0.5;
        continue;
      }
      if (next > upper) next = upper;
      lam = next;
      if (std::abs(step) <= 1e-8 * lam) break;
    }
    return lam;
  }
  if (mu_x == 0.0) {
    // Axial descent: the smallest positive root of lambda (lambda + mu_z) = +-1.
    if (mu_z <= -2.0) {
      const double hh = -0.5 * mu_z;
      return 1.0 / (hh + std::sqrt((hh - 1.0) * (hh + 1.0)));
    }
    return 0.5 * (-mu_z + std::sqrt(mu_z * mu_z + 4.0));
  }
  // Descent: the smallest positive root. f' = 0 where u = mu_z + lambda solves
  // 2 u^2 - mu_z u + mu_x^2 = 0 (a local maximum then a minimum of f when D > 0).
  double hi = 1.0 - mu_z;                         // f(1 + |mu_z|) >= 0
  if (mu_x > 0.0) hi = std::min(hi, 1.0 / mu_x);  // f(1/mu_x) >= 0
  double lo = 0.0;
  const double disc = mu_z * mu_z - 8.0 * mx2;
  if (disc > 0.0) {
    const double sq = std::sqrt(disc);
    const double lam_max = (mu_z - sq) * 0.25 - mu_z;  // local maximum of f
    if (quartic(lam_max, mx2, mu_z) >= 0.0) {
      hi = std::min(hi, lam_max);  // the smallest root lies on the first rising branch
    } else {
      lo = (mu_z + sq) * 0.25 - mu_z;  // only root: beyond the local minimum
    }
  }
  if (lo >= hi) return hi;
  // Start from the hover inflow reduced by edgewise flow and moved to first order in
  // mu_z (glauert_guess), good at small |mu_z|; else from the plain edgewise value.
  double guess = glauert_guess(mx2, mu_z);
  if (!(guess > lo && guess < hi)) guess = edgewise_factor(mu_x);
  return bracketed_root(lo, hi, (guess > lo && guess < hi) ? guess : hi, mx2, mu_z);
}

double axial_empirical(double mu_z) noexcept {
  if (mu_z >= 0.0) {
    // Axial climb: -mu_z/2 + sqrt(mu_z^2/4 + 1), written without cancellation.
    const double h = 0.5 * mu_z;
    if (h > 1e150) return 1.0 / mu_z;
    return 1.0 / (h + std::sqrt(h * h + 1.0));
  }
  if (mu_z <= -2.0) {
    // Windmill brake: -mu_z/2 - sqrt(mu_z^2/4 - 1) = 1 / (-mu_z/2 + sqrt(mu_z^2/4 - 1)).
    const double h = -0.5 * mu_z;
    return 1.0 / (h + std::sqrt((h - 1.0) * (h + 1.0)));
  }
  return leishman_fit(mu_z) / kKappa + kFitEndCorrection * (-0.5 * mu_z);
}

InducedVelocityResult induced_velocity_normalized(double mu_x, double mu_z) noexcept {
  return induced_velocity_normalized(mu_x, mu_z, 0.0);
}

InducedVelocityResult induced_velocity_normalized(double mu_x, double mu_z, double lambda_guess) noexcept {
  InducedVelocityResult r;
  if (mu_z >= 0.0) {
    r.regime = RotorRegime::kNormal;
  } else if (mu_z <= -2.0) {
    r.regime = RotorRegime::kWindmillBrake;
  } else {
    r.regime = (mu_x < kVrsEdgewiseEnd) ? RotorRegime::kVortexRing : RotorRegime::kNormal;
  }
  if (mu_z >= 0.0 || mu_z <= kWindmillBlendEnd || mu_x >= kVrsEdgewiseEnd) {
    r.lambda = momentum_root(mu_x, mu_z, lambda_guess);
    return r;
  }
  const double w_edge = mu_x <= kVrsEdgewiseFull
                            ? 1.0
                            : smoothstep((kVrsEdgewiseEnd - mu_x) / (kVrsEdgewiseEnd - kVrsEdgewiseFull));
  const double w_axial =
      mu_z >= -2.0 ? 1.0 : smoothstep((mu_z - kWindmillBlendEnd) / (-2.0 - kWindmillBlendEnd));
  const double w = w_edge * w_axial;
  const double empirical = axial_empirical(mu_z) * edgewise_factor(mu_x);
  r.lambda = (w >= 1.0) ? empirical : (1.0 - w) * momentum_root(mu_x, mu_z, lambda_guess) + w * empirical;
  return r;
}

InducedVelocity induced_velocity_unchecked(double thrust_n, double airspeed_mps, double sin_alpha,
                                           double rho_kgm3, double disc_area_m2) noexcept {
  InducedVelocity out;
  if (!(thrust_n > 0.0)) return out;  // no thrust, no induced flow
  const double vh = std::sqrt(thrust_n) / std::sqrt(2.0 * rho_kgm3 * disc_area_m2);
  if (!(vh > 0.0)) return out;  // thrust underflowed
  const double s = std::clamp(sin_alpha, -1.0, 1.0);
  const double c = std::sqrt(std::max(0.0, (1.0 - s) * (1.0 + s)));
  // |mu| = airspeed / v_h capped at 1e100 (beyond, lambda ~ 1/|mu| is below 1e-100 either
  // way): an airspeed of 1e300 m/s over a subnormal v_h used to overflow to inf, which gave
  // the right limit but raised FE_OVERFLOW (FP-trap tests).
  const double mu = airspeed_mps / 1e100 > vh ? 1e100 : airspeed_mps / vh;
  const InducedVelocityResult n = induced_velocity_normalized(mu * c, mu * s);
  out.hover_induced_velocity_mps = vh;
  out.induced_velocity_mps = n.lambda * vh;
  out.regime = n.regime;
  return out;
}

Status induced_velocity(double thrust_n, double airspeed_mps, double sin_alpha, double rho_kgm3,
                        double disc_area_m2, InducedVelocity* out) noexcept {
  URBANFLIGHT_RETURN_IF_ERROR(require_nonnegative("thrust_n", thrust_n));
  URBANFLIGHT_RETURN_IF_ERROR(require_nonnegative("airspeed_mps", airspeed_mps));
  if (!std::isfinite(sin_alpha) || sin_alpha < -1.0 || sin_alpha > 1.0)
    return Status::invalid("sin_alpha", sin_alpha, "must be in [-1, 1]");
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("rho_kgm3", rho_kgm3));
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("disc_area_m2", disc_area_m2));
  *out = induced_velocity_unchecked(thrust_n, airspeed_mps, sin_alpha, rho_kgm3, disc_area_m2);
  return Status::ok();
}

}  // namespace urbanflight
