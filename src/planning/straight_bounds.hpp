// Bounds over a whole straight-leg piece (issue 11, the between-check bound; docs/planner.md
// "Between check points"): for p(t) = start + s(t) h with a piece s of degree <= 5 and the
// heading reference e_v = h, every flatness quantity the planner limits is bounded over the
// piece's whole time interval in closed form, not at sample points. Used to accept straight
// legs (snap-limited S-curves and quintic fallbacks): a piece is accepted only when each
// bound is within its limit, so the limits hold continuously.
//
// Free function, noexcept, no allocation, bounded work (a fixed number of closed-form root
// isolations per piece).
#pragma once

#include "urbanflight/core/types.hpp"
#include "urbanflight/planning/profiles.hpp"

namespace urbanflight {

// The limits a piece is held to (the planner's checked limits, already shrunk by its margin).
struct PieceLimits {
  double f_min = 0.0, f_max = 0.0, cos_tilt = 0.0, rate = 0.0;
  double yaw_rate = 0.0, roll_accel = 0.0, yaw_accel = 0.0;
  double min_conditioning = 0.05;  // |e3 x e_v| >= this
};

// What a piece needs of the disturbance: q0 = -g - s_v at the piece's start (eq. 17; f = s'' h
// + q0 - r t), r = d/dt s_v, and omega_c (eq. 11) at the piece's start and end (linear in t).
struct PieceDisturbance {
  Vec3 q0 = Vec3::Zero(), r = Vec3::Zero(), wc0 = Vec3::Zero(), wc1 = Vec3::Zero();
};

// Upper (and the lower thrust) bounds over the piece.
struct PieceBounds {
  double f_lo = 0.0, f_hi = 0.0;  // thrust range (f_hi: also max |Bezier control point|)
  bool in_tilt_cone = false;      // every Bezier control point of f inside the tilt cone
  double tilt_hi = 0.0;  // largest tilt of a Bezier control point (>= the tilt over the piece; with out only)
  double conditioning_lo = 0.0;                       // min |e3 x h|
  double rate = 0.0, air_rate = 0.0, yaw_rate = 0.0;  // |omega|, |omega - R^T omega_c|, |omega_z|
  double roll_accel = 0.0, yaw_accel = 0.0;           // |(alpha_x, alpha_y)|, |alpha_z|
};

// Bounds of one piece; true when every bound is inside `lim` with relative slack 1e-9. A piece
// whose whole-interval bounds fail is halved (each half bounded the same way), up to 2 times
// for degree <= 4 and 5 times for a quintic. With out == nullptr the search stops at the first failure; else
// every sub-interval is bounded and *out covers the whole piece.
bool bound_straight_piece(const PolyPiece& piece, const Vec3& h, const PieceDisturbance& d,
                          const PieceLimits& lim, PieceBounds* out) noexcept;

// The piece p re-expanded about its local time a (a Taylor shift), on [0, b - a]:
// q(tau) = p(a + tau).
PolyPiece shift_piece(const PolyPiece& p, double a, double b) noexcept;

}  // namespace urbanflight
