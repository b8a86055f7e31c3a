// Induced velocity of one rotor disc (paper eqs. 25-26) in every working state.
//
// Everything is normalised by the hover induced velocity v_h = sqrt(T / (2 rho A)):
//   lambda = v_i / v_h,  mu_x = V cos(alpha) / v_h (edgewise, >= 0),
//   mu_z = V sin(alpha) / v_h (axial, + climb / flow into the disc from above).
// Momentum theory (eq. 25): lambda^2 (mu_x^2 + (mu_z + lambda)^2) = 1, the quartic (26).
//
// Root choice (ERRATA 11), docs/power.md gives the derivation:
//   * mu_z >= 0: the quartic has exactly one positive root (normal working state).
//   * mu_z <= -2 (windmill brake) and any descent with enough edgewise speed: the
//     smallest positive root, the branch continuous with the axial windmill root
//     lambda = -mu_z/2 - sqrt(mu_z^2/4 - 1); the largest root is the unphysical
//     extension of the normal state.
//   * -2 < mu_z < 0 at low edgewise speed (vortex-ring state): momentum theory is
//     invalid; an empirical axial curve (Leishman, Principles of Helicopter
//     Aerodynamics, 2nd ed., eq. 3.94 / Johnson) rescaled to meet the momentum
//     branches at mu_z = 0 and -2, applied to the axial component and scaled by the
//     edgewise reduction of hover inflow, blended smoothly into momentum theory.
// The result is continuous in (mu_x, mu_z), finite for finite input, never NaN.
#pragma once

#include <cstdint>

#include "urbanflight/core/status.hpp"

namespace urbanflight {

enum class RotorRegime : std::int8_t {
  kNormal = 0,         // climb, hover, forward flight, descent with momentum-valid flow
  kVortexRing = 1,     // -2 v_h < V sin(alpha) < 0 at low edgewise speed: empirical model
  kWindmillBrake = 2,  // V sin(alpha) <= -2 v_h: flow up through the disc
};

const char* to_string(RotorRegime r) noexcept;

// Edgewise speed mu_x up to which the vortex-ring model is used fully, and where
// its blend into momentum theory ends (docs/power.md: the momentum root jumps only
// on a curve inside mu_x < 0.6204, -2 <= mu_z <= -1.7547).
constexpr double kVrsEdgewiseFull = 0.65;
constexpr double kVrsEdgewiseEnd = 1.0;
// Axial speed below -2 over which the empirical windmill curve blends into the
// oblique momentum root.
constexpr double kWindmillBlendEnd = -2.5;

struct InducedVelocityResult {
  double lambda = 0.0;  // v_i / v_h
  RotorRegime regime = RotorRegime::kNormal;
};

// The physical momentum-theory root: the unique positive root for mu_z >= 0, the
// smallest positive root otherwise. Safeguarded Newton (bracketed, bounded loop).
double momentum_root(double mu_x, double mu_z) noexcept;
// The same root with a starting guess for the climb branch (mu_z >= 0), e.g. the previous
// sample's lambda along a profile: the same Newton loop and stopping rule from a closer
// start (fewer steps; the root agrees with momentum_root's to about 1e-15 relative). A
// guess <= 0 (0: none) or above the root's upper bound is ignored; it must not be NaN.
double momentum_root(double mu_x, double mu_z, double lambda_guess) noexcept;

// Empirical axial induced velocity lambda(mu_z), continuous over all mu_z:
// climb momentum root for mu_z >= 0, the rescaled Leishman quartic fit on (-2, 0),
// the windmill root for mu_z <= -2.
double axial_empirical(double mu_z) noexcept;

// The model used everywhere: momentum root blended with the vortex-ring model.
// Requires finite mu_x >= 0 and finite mu_z (not checked: real-time kernel).
InducedVelocityResult induced_velocity_normalized(double mu_x, double mu_z) noexcept;
// With a starting guess for the momentum root (see momentum_root above).
InducedVelocityResult induced_velocity_normalized(double mu_x, double mu_z, double lambda_guess) noexcept;

struct InducedVelocity {
  double induced_velocity_mps = 0.0;
  double hover_induced_velocity_mps = 0.0;  // v_h
  RotorRegime regime = RotorRegime::kNormal;
};

// One rotor with thrust T >= 0 [N], free-stream speed V >= 0 [m/s], sin(alpha) in
// [-1, 1] (eq. 27; +1 axial climb, -1 axial descent), density and disc area > 0.
// T = 0 gives v_i = 0. No validation; use the checked overload for untrusted input.
InducedVelocity induced_velocity_unchecked(double thrust_n, double airspeed_mps, double sin_alpha,
                                           double rho_kgm3, double disc_area_m2) noexcept;

// Checked: returns kInvalidInput naming the field for out-of-domain input.
Status induced_velocity(double thrust_n, double airspeed_mps, double sin_alpha, double rho_kgm3,
                        double disc_area_m2, InducedVelocity* out) noexcept;

}  // namespace urbanflight
