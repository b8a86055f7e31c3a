// Sampled segment checks: the use of every limit at a point (thrust, tilt, body rate,
// yaw rate, acceleration, jerk, angular accelerations), uniform and turn check grids with
// a refinement around the most used point (docs/planner.md, "Limits").
#include <algorithm>
#include <cmath>

#include "planner_internal.hpp"

namespace urbanflight::internal {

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
  const double u =
      std::max(std::sqrt(al.x() * al.x() + al.y() * al.y()) / c.roll_accel, std::abs(al.z()) / c.yaw_accel);
  return std::isfinite(u) ? u : 2.0;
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
bool verify_uniform(const Segment& seg, const DisturbanceEstimate& d, const Checks& c, int points) noexcept {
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

namespace {

double limit_use_of(const CheckState& s, const Checks& c) noexcept {
  if (!(s.heading_conditioning >= kMinConditioning) || !s.finite || !std::isfinite(s.thrust_mps2)) return 2.0;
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
double turn_use(const Segment& seg, const TurnFrame& fr, const DisturbanceEstimate& d, const Checks& c,
                double t) noexcept {
  const double T = seg.duration();
  const double ta = std::max(0.0, t - kAlphaStepS), tb = std::min(T, t + kAlphaStepS);
  CheckState a, b, m;
  turn_check_state(seg, fr, d, ta, &a);
  turn_check_state(seg, fr, d, tb, &b);
  turn_check_state(seg, fr, d, t, &m);
  return std::max(limit_use_of(m, c), alpha_use(a.body_rate_radps, b.body_rate_radps, tb - ta, c));
}

}  // namespace

// A turn at its bank switch times and uniform points (each with its mirror image in the
// second half, from one evaluation of the first half), then a refinement around the
// most used point (as verify_uniform).
bool verify_turn(const Segment& seg, const DisturbanceEstimate& d, const Checks& c) noexcept {
  const TurnShape& s = *seg.turn;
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

}  // namespace urbanflight::internal
