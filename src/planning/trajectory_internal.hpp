// Internals of the trajectory shared with the planner's checks: turn-shape set-up, the
// kinematics without position and the parts of flatness the checks evaluate (eqs. 17-22).
// Not installed; not part of the API. All functions are noexcept, allocation free and pure
// (safe to call concurrently) except through their out pointers.
#pragma once

#include "urbanflight/planning/trajectory.hpp"

namespace urbanflight {

// The knot times of a bank-in profile: symmetric about t3 / 2, with t1 and t2 among them.
void bank_knot_times(const BangCoastBang& b, double knot_t[kTurnKnots + 1]) noexcept;

// Fills the position pieces of a designed turn (the planner calls it for the turns it
// keeps). They interpolate the quadrature positions at the knots; in between they are
// within about 1e-8 m of the quadrature (benchmark route).
void finalize_turn_positions(TurnShape* s) noexcept;

// The same, but a turn skips its position quadrature (k->p = s.start_m): all the
// planner's feasibility checks need.
void segment_kinematics_no_position(const Segment& s, double t_local, Kinematics* k) noexcept;
// The part of flatness the planner's checks need (no Euler angles or quaternion).
struct FlatState {
  Mat3 world_R_body = Mat3::Identity();
  Vec3 body_rate_radps = Vec3::Zero(), air_body_rate_radps = Vec3::Zero();
  double thrust_mps2 = 0.0, cos_tilt = 1.0, heading_conditioning = 1.0;
};
void flatness_core(const Kinematics& k, const DisturbanceEstimate& d, double tau, FlatState* out) noexcept;
// What the planner's turn checks use of flatness at one point (rates squared).
struct CheckState {
  double thrust_mps2 = 0.0, cos_tilt = 1.0, heading_conditioning = 1.0;
  double rate_sq = 0.0, air_rate_sq = 0.0;   // |omega|^2, |omega - R^T omega_c|^2 (eq. 11)
  Vec3 body_rate_radps = Vec3::Zero();       // omega (body axes)
  double accel_mps2 = 0.0, jerk_mps3 = 0.0;  // |a|, |j|
  bool finite = true;                        // velocity and rates finite
};
// A turn's frame (u, w, b = u x w) with the disturbance and the vertical in its
// coordinates: q = -g - s_v (eq. 17) and omega_c (eq. 11) at the turn's start and their rates.
struct TurnFrame {
  Vec3 q0 = Vec3::Zero(), q_rate = Vec3::Zero(), wc0 = Vec3::Zero(), wc_rate = Vec3::Zero();
  Vec3 up = Vec3::UnitZ();
};
TurnFrame turn_frame(const Segment& turn, const DisturbanceEstimate& d) noexcept;
// A turn segment at local time t: the equations of segment_kinematics_no_position and
// flatness_core, evaluated in the turn's frame (the planner's turn checks).
void turn_check_state(const Segment& turn, const TurnFrame& frame, const DisturbanceEstimate& d,
                      double t_local, CheckState* out) noexcept;
// The states at t_local in [0, half_s] and at its mirror image duration() - t_local, from
// one evaluation of the first half's heading.
void turn_check_pair(const Segment& turn, const TurnFrame& frame, const DisturbanceEstimate& d,
                     double t_local, CheckState* first, CheckState* mirrored) noexcept;

}  // namespace urbanflight
