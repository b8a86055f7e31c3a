// Independent check of a planned Trajectory against its PlannerLimits (issue 11):
// samples position and attitude only and differentiates them numerically, so it
// does not trust the planner's derivatives or its flatness code.
//
// At a centre time t the oracle samples t + k h, k = -2..2 (h = 1 ms by default):
//   v = (p1 - p-1) / 2h,  a = (p1 - 2 p0 + p-1) / h^2,
//   j = (p2 - 2 p1 + 2 p-1 - p-2) / 2h^3,
//   omega(t) = log(q-1^-1 q1) / 2h (body axes), omega(t -+ h) likewise from (q-2, q0), (q0, q2),
//   alpha = (omega(t + h) - omega(t - h)) / 2h (body axes: d/dt of the body components of
//   omega is R^T d/dt omega_world, the omega x omega term vanishes).
// Error of the differences. Each position difference above is the true derivative
// averaged against a non-negative B-spline kernel (Peano kernel of a divided difference)
// over the stencil, so a numerical value never exceeds the true maximum over the
// stencil: a violation the oracle reports is real. Against the true value at t the
// truncation error is at most h^2/6 max|p'''| (v), h^2/12 max|p''''| (a), h^2/4 max|p^(5)| (j);
// rounding adds about 2 eps |p| / h^k (k = 1..3; eps = 2.2e-16): 6.6e-4 m/s^3 on the jerk
// at |p| = 1 km, 1e-6 m/s^2 on the acceleration. The attitude differences are second order
// as well (h^2 times the angular jerk / snap), rounding 1e-13 rad/s on omega and 1e-10
// rad/s^2 on alpha. The limit tolerances below (OracleOptions) are far above these.
//
// Quantities checked at each centre (the limit each is checked against):
//   |v| (max_speed_mps or the start speed if larger), |a| (max_accel_mps2), |j| (max_jerk_mps3),
//   thrust f = |a - g - s_v(tau)| (s_v at v and R with a drag model: oracle_drag) in
//   [min_thrust, max_thrust], tilt = angle of the body z axis
//   from up (max_tilt_rad), |omega| and |omega - R^T omega_c| (max_body_rate_radps),
//   |(alpha_x, alpha_y)| (max_roll_accel_radps2), |omega_z| (max_yaw_rate_radps),
//   |alpha_z| (max_yaw_accel_radps2). Yaw rate and yaw acceleration are the body-axis
//   components (what the yaw torque must produce), not the Euler-angle rates.
// Agreement: the sampled velocity, acceleration, jerk and body rate must equal the
// numerical ones (where the stencil does not straddle a discontinuity of the next
// derivative: segment boundaries and the jerk switches of straight-leg pieces).
// Angular acceleration is checked on every stencil, also across segment boundaries and
// piece boundaries (the references are C3: a jump of the body rate there would show as
// jump / 2h in alpha), except across the boundaries of segments that are not C3 by
// construction (exempt_boundary: the replanning primitive, a single-quintic straight leg,
// a constant-jerk S-curve's jerk switches); the largest body-rate jump there is reported.
//
// Junction continuity (check_junctions): at every segment boundary and every piece
// boundary of a straight profile, the sampled position, velocity, acceleration, jerk,
// body rate and attitude at t -+ eps (eps = 1e-7 s) must agree within JunctionOptions'
// tolerances: position, velocity and acceleration after subtracting their trapezoidal
// change over 2 eps (what remains is eps^2 times the next-but-one derivative), jerk, body
// rate and attitude directly (their change over 2 eps is at most 2e-7 times snap, angular
// acceleration and rate: below 1e-4, 1e-5 and 1e-6 here). Exempt boundaries are counted,
// not checked.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "urbanflight/planning/limits.hpp"
#include "urbanflight/planning/trajectory.hpp"

namespace urbanflight::oracle {

struct OracleOptions {
  double h_s = 1e-3;            // stencil step
  double centre_step_s = 1e-3;  // spacing of the centres in dense mode
  // Relative tolerance on every limit, plus an absolute one per quantity (covers the
  // difference errors above with a wide margin).
  double rel_tol = 1e-6;
  double abs_speed = 1e-6, abs_accel = 1e-4, abs_jerk = 2e-2, abs_thrust = 1e-4, abs_tilt = 1e-6,
         abs_rate = 1e-5, abs_ang_accel = 2e-2;
  // Agreement tolerances (sampled vs numerical).
  // Where the next derivative has a kink (a jump of the one after it, e.g. the angular
  // acceleration at a bank switch) a central difference is off by up to h times that jump / 4:
  // 4e-3 rad/s for a 16 rad/s^2 jump at h = 1 ms. A turn's sampled position comes from
  // quintic pieces within ~1e-8 m of the integral of its velocity; at h = 1 ms a position
  // error e shows as up to 4 e / h^2 in the acceleration (4e-2 m/s^2 per 1e-8 m).
  // The measured deviation is below 5e-8 m, hence the velocity and jerk tolerances.
  double agree_v = 5e-5, agree_a = 2e-2, agree_j = 0.2, agree_omega = 5e-3;
  double speed_limit_mps = -1.0;   // < 0: limits.max_speed_mps
  double accel_limit_mps2 = -1.0;  // < 0: limits.max_accel_mps2
};

struct JunctionOptions {
  double eps_s = 1e-7;
  double tol_p = 1e-6, tol_v = 1e-5, tol_a = 1e-4, tol_j = 1e-2, tol_omega = 1e-3, tol_att = 1e-5;
};

struct JunctionReport {
  int checked = 0, exempt = 0, jumps = 0;
  // Largest jump of position, velocity, acceleration, jerk, body rate, attitude angle at
  // checked boundaries; and of the body rate at exempt ones.
  double max_jump[6] = {0, 0, 0, 0, 0, 0};
  double max_exempt_rate_jump = 0.0;
  std::string first;
};

struct Worst {
  double use = 0.0;  // value / limit
  double value = 0.0, limit = 0.0, t = 0.0;
  int segment = -1;
};

struct OracleReport {
  Worst speed, accel, jerk, thrust_hi, thrust_lo, tilt, rate, air_rate, roll_accel, yaw_rate, yaw_accel;
  double agree_v = 0.0, agree_a = 0.0, agree_j = 0.0, agree_omega = 0.0;
  double max_rate_jump = 0.0;  // across exempt boundaries (no alpha check there)
  int centres = 0;
  int violations = 0;
  std::string first_violation;
};

inline const char* kind_name(const Trajectory& tr, int i) {
  return i >= 0 && i < tr.segment_count() ? to_string(tr.segment(i).kind) : "?";
}

// Segments whose jerk is not continuous by construction (structure only, not measured):
// the replanning primitive (a 3-axis quintic ending with non-zero jerk), and straight legs
// that are one quintic (the paper's fallback: non-zero end jerk). A straight leg of constant-jerk
// pieces without any snap piece (the former S-curve) has jerk switches inside it.
inline bool quintic_segment(const Segment& s) {
  if (s.kind == SegmentKind::kLateralCorrection) return true;
  if (s.kind != SegmentKind::kStraight) return false;
  // The paper's single min-jerk quintic (use_scurve = false); the default fallback, a C3 pair
  // of quintics with zero end jerk, is checked like any other leg.
  return s.profile.count == 1 && s.profile.pieces[0].c[5] != 0.0;
}
inline bool jerk_switching_profile(const Segment& s) {
  if (s.kind != SegmentKind::kStraight) return false;
  bool snap = false, jerk = false;
  for (int k = 0; k < s.profile.count; ++k) {
    snap = snap || s.profile.pieces[k].c[4] != 0.0;
    jerk = jerk || s.profile.pieces[k].c[3] != 0.0;
  }
  return jerk && !snap;
}

struct Boundary {
  double t;
  int left, right;  // segment indices on each side (equal for a piece boundary)
  bool exempt;
};

// Segment boundaries (not the trajectory's ends) and the piece boundaries of straight legs.
inline std::vector<Boundary> boundaries(const Trajectory& tr) {
  std::vector<Boundary> bs;
  for (int i = 0; i < tr.segment_count(); ++i) {
    const Segment& s = tr.segment(i);
    if (i > 0) {
      const Segment& p = tr.segment(i - 1);
      bs.push_back({s.t0_s, i - 1, i, quintic_segment(p) || quintic_segment(s)});
    }
    if (s.kind == SegmentKind::kStraight) {
      double t = s.t0_s;
      for (int k = 0; k + 1 < s.profile.count; ++k) {
        t += s.profile.pieces[k].duration_s;
        bs.push_back({t, i, i, quintic_segment(s) || jerk_switching_profile(s)});
      }
    }
  }
  std::sort(bs.begin(), bs.end(), [](const Boundary& a, const Boundary& b) { return a.t < b.t; });
  return bs;
}

// Boundary times: all of them (where the snap, hence the angular acceleration, may jump:
// the sampled-vs-numerical agreement of jerk and body rate is not asked across them), or
// only the exempt ones (where the jerk may jump by construction: no angular acceleration
// check across them).
inline std::vector<double> boundary_times(const Trajectory& tr, bool exempt_only) {
  std::vector<double> ts;
  for (const Boundary& b : boundaries(tr))
    if (b.exempt || !exempt_only) ts.push_back(b.t);
  return ts;
}

inline Vec3 log_rel(const Quat& a, const Quat& b) {
  Quat r = a.conjugate() * b;
  if (r.w() < 0.0) r.coeffs() = -r.coeffs();
  const double s = r.vec().norm();
  if (s < 1e-300) return Vec3::Zero();
  const double ang = 2.0 * std::atan2(s, r.w());
  return (ang / s) * r.vec();
}

// The disturbance's drag at velocity v and attitude R, written out here (not the library's):
// the held estimate s_hat(tau), plus with a drag model (docs/planner.md, "Drag at the planned air
// velocity") R (-c o u |u|) - m_ref, u = R^T (v - w_hat(tau)).
inline Vec3 oracle_drag(const DisturbanceEstimate& d, double tau, const Vec3& v, const Mat3& R) {
  const double dt = tau - d.time_s;
  Vec3 s = d.drag_accel_mps2 + dt * d.drag_accel_rate_mps3;
  const Vec3& c = d.drag_coeff_per_m;
  if (c.x() == 0.0 && c.y() == 0.0 && c.z() == 0.0) return s;
  const Vec3 u = R.transpose() * (v - d.wind_mps - dt * d.wind_rate_mps2);
  const Vec3 sb(-c.x() * u.x() * std::abs(u.x()), -c.y() * u.y() * std::abs(u.y()),
                -c.z() * u.z() * std::abs(u.z()));
  return s - d.drag_model_ref_mps2 + R * sb;
}

class Oracle {
 public:
  Oracle(const Trajectory& tr, const PlannerLimits& l, const OracleOptions& o = OracleOptions{})
      : tr_(tr), l_(l), o_(o), switches_(boundary_times(tr, false)), exempt_(boundary_times(tr, true)) {
    v_lim_ = o.speed_limit_mps >= 0.0 ? o.speed_limit_mps : l.max_speed_mps;
    a_lim_ = o.accel_limit_mps2 >= 0.0 ? o.accel_limit_mps2 : l.max_accel_mps2;
  }

  // Checks every centre t = k centre_step in [2h, T - 2h].
  void check_dense() {
    const double T = tr_.duration();
    for (double t = 2.0 * o_.h_s; t <= T - 2.0 * o_.h_s; t += o_.centre_step_s) check_at(t);
  }
  // Checks the given centres (clamped into [2h, T - 2h]).
  void check_times(const std::vector<double>& ts) {
    const double T = tr_.duration();
    for (double t : ts) {
      if (T < 4.0 * o_.h_s) return;
      check_at(std::clamp(t, 2.0 * o_.h_s, T - 2.0 * o_.h_s));
    }
  }

  void check_at(double t) {
    const double h = o_.h_s;
    TrajectorySample s[5];
    for (int k = 0; k < 5; ++k) tr_.sample(t + (k - 2) * h, &s[k]);
    const TrajectorySample& c = s[2];
    ++rep_.centres;
    const int seg = c.segment_index;
    const Vec3 p[5] = {s[0].position_m, s[1].position_m, s[2].position_m, s[3].position_m, s[4].position_m};
    const Vec3 v = (p[3] - p[1]) / (2.0 * h);
    const Vec3 a = (p[3] - 2.0 * p[2] + p[1]) / (h * h);
    const Vec3 j = (p[4] - 2.0 * p[3] + 2.0 * p[1] - p[0]) / (2.0 * h * h * h);
    const Vec3 w = log_rel(s[1].attitude, s[3].attitude) / (2.0 * h);
    const Vec3 w_m = log_rel(s[0].attitude, s[2].attitude) / (2.0 * h);
    const Vec3 w_p = log_rel(s[2].attitude, s[4].attitude) / (2.0 * h);
    const Vec3 alpha = (w_p - w_m) / (2.0 * h);
    const DisturbanceEstimate& d = tr_.disturbance();
    const double tau = d.time_s + t;
    const Mat3 R = c.attitude.toRotationMatrix();
    const Vec3 f = a + Vec3(0.0, 0.0, kGravity) - oracle_drag(d, tau, v, R);
    const double tilt = std::acos(std::clamp(R(2, 2), -1.0, 1.0));
    const Vec3 wc_body = R.transpose() * d.air_angular_velocity_at(tau);

    const bool straddles = in_window(switches_, t - 2.0 * h, t + 2.0 * h);
    const bool straddles_exempt = in_window(exempt_, t - 2.0 * h, t + 2.0 * h);
    upper("speed", &rep_.speed, v.norm(), v_lim_, o_.abs_speed, t, seg);
    upper("accel", &rep_.accel, a.norm(), a_lim_, o_.abs_accel, t, seg);
    upper("jerk", &rep_.jerk, j.norm(), l_.max_jerk_mps3, o_.abs_jerk, t, seg);
    upper("thrust_max", &rep_.thrust_hi, f.norm(), l_.max_thrust_mps2, o_.abs_thrust, t, seg);
    lower("thrust_min", &rep_.thrust_lo, f.norm(), l_.min_thrust_mps2, o_.abs_thrust, t, seg);
    upper("tilt", &rep_.tilt, tilt, l_.max_tilt_rad, o_.abs_tilt, t, seg);
    upper("body_rate", &rep_.rate, w.norm(), l_.max_body_rate_radps, o_.abs_rate, t, seg);
    upper("air_body_rate", &rep_.air_rate, (w - wc_body).norm(), l_.max_body_rate_radps, o_.abs_rate, t, seg);
    upper("yaw_rate", &rep_.yaw_rate, std::abs(w.z()), l_.max_yaw_rate_radps, o_.abs_rate, t, seg);
    if (!straddles_exempt) {
      upper("roll_accel", &rep_.roll_accel, std::hypot(alpha.x(), alpha.y()), l_.max_roll_accel_radps2,
            o_.abs_ang_accel, t, seg);
      upper("yaw_accel", &rep_.yaw_accel, std::abs(alpha.z()), l_.max_yaw_accel_radps2, o_.abs_ang_accel, t,
            seg);
    } else {
      rep_.max_rate_jump = std::max(rep_.max_rate_jump, (s[4].body_rate_radps - s[0].body_rate_radps).norm());
    }
    // Agreement with the sampled derivatives (not across a discontinuity of the next one;
    // the velocity and acceleration are continuous everywhere, C2).
    rep_.agree_v = std::max(rep_.agree_v, (v - c.velocity_mps).norm());
    rep_.agree_a = std::max(rep_.agree_a, (a - c.acceleration_mps2).norm());
    if (!straddles) {
      rep_.agree_j = std::max(rep_.agree_j, (j - c.jerk_mps3).norm());
      rep_.agree_omega = std::max(rep_.agree_omega, (w - c.body_rate_radps).norm());
    }
  }

  const OracleReport& report() const { return rep_; }

  // Junction continuity at every boundary (see the header comment).
  JunctionReport check_junctions(const JunctionOptions& jo = JunctionOptions{}) const {
    JunctionReport jr;
    const double tol[6] = {jo.tol_p, jo.tol_v, jo.tol_a, jo.tol_j, jo.tol_omega, jo.tol_att};
    static const char* names[6] = {"position", "velocity", "acceleration", "jerk", "body rate", "attitude"};
    for (const Boundary& b : boundaries(tr_)) {
      TrajectorySample l, r;
      tr_.sample(b.t - jo.eps_s, &l);
      tr_.sample(b.t + jo.eps_s, &r);
      // Position, velocity and acceleration less their trapezoidal change over 2 eps.
      const double e2 = 2.0 * jo.eps_s;
      const double jump[6] = {
          (r.position_m - l.position_m - 0.5 * e2 * (l.velocity_mps + r.velocity_mps)).norm(),
          (r.velocity_mps - l.velocity_mps - 0.5 * e2 * (l.acceleration_mps2 + r.acceleration_mps2)).norm(),
          (r.acceleration_mps2 - l.acceleration_mps2 - 0.5 * e2 * (l.jerk_mps3 + r.jerk_mps3)).norm(),
          (l.jerk_mps3 - r.jerk_mps3).norm(),
          (l.body_rate_radps - r.body_rate_radps).norm(),
          log_rel(l.attitude, r.attitude).norm()};
      if (b.exempt) {
        ++jr.exempt;
        jr.max_exempt_rate_jump = std::max(jr.max_exempt_rate_jump, jump[4]);
        continue;
      }
      ++jr.checked;
      bool bad = false;
      for (int m = 0; m < 6; ++m) {
        jr.max_jump[m] = std::max(jr.max_jump[m], jump[m]);
        if (!(jump[m] <= tol[m])) {
          bad = true;
          if (jr.first.empty()) {
            char buf[256];
            std::snprintf(buf, sizeof buf, "%s jumps by %.3g at t = %.6f s (%s -> %s)", names[m], jump[m],
                          b.t, kind_name(tr_, b.left), kind_name(tr_, b.right));
            jr.first = buf;
          }
        }
      }
      if (bad) ++jr.jumps;
    }
    return jr;
  }

  bool agreement_ok() const {
    return rep_.agree_v <= o_.agree_v && rep_.agree_a <= o_.agree_a && rep_.agree_j <= o_.agree_j &&
           rep_.agree_omega <= o_.agree_omega;
  }

  std::string summary() const {
    char buf[1024];
    auto w = [](const Worst& x) { return x.use; };
    std::snprintf(buf, sizeof buf,
                  "centres %d violations %d | use: speed %.4f accel %.4f jerk %.4f thrust %.4f/%.4f "
                  "tilt %.4f rate %.4f air %.4f roll_acc %.4f yaw_rate %.4f yaw_acc %.4f | agree v "
                  "%.1e a %.1e j %.1e w %.1e | rate jump %.3f | %s",
                  rep_.centres, rep_.violations, w(rep_.speed), w(rep_.accel), w(rep_.jerk),
                  w(rep_.thrust_hi), w(rep_.thrust_lo), w(rep_.tilt), w(rep_.rate), w(rep_.air_rate),
                  w(rep_.roll_accel), w(rep_.yaw_rate), w(rep_.yaw_accel), rep_.agree_v, rep_.agree_a,
                  rep_.agree_j, rep_.agree_omega, rep_.max_rate_jump, rep_.first_violation.c_str());
    return buf;
  }

 private:
  static bool in_window(const std::vector<double>& ts, double a, double b) {
    auto it = std::lower_bound(ts.begin(), ts.end(), a);
    return it != ts.end() && *it <= b;
  }
  void note(const char* name, const Worst& x) {
    ++rep_.violations;
    if (rep_.first_violation.empty()) {
      char buf[256];
      std::snprintf(buf, sizeof buf, "%s = %.6g against %.6g at t = %.4f s (segment %d, %s)", name, x.value,
                    x.limit, x.t, x.segment, kind_name(tr_, x.segment));
      rep_.first_violation = buf;
    }
  }
  void upper(const char* name, Worst* wst, double x, double lim, double abs_tol, double t, int seg) {
    const double use = std::isfinite(lim) ? x / lim : 0.0;  // no cap: the value is still recorded
    if (!std::isfinite(lim)) {
      if (x > wst->value || wst->segment < 0) *wst = Worst{use, x, lim, t, seg};
      return;
    }
    if (use > wst->use || wst->segment < 0) *wst = Worst{use, x, lim, t, seg};
    if (!(x <= lim * (1.0 + o_.rel_tol) + abs_tol)) note(name, Worst{use, x, lim, t, seg});
  }
  void lower(const char* name, Worst* wst, double x, double lim, double abs_tol, double t, int seg) {
    const double use = lim > 0.0 ? lim / std::max(x, 1e-12) : 0.0;
    if (use > wst->use || wst->segment < 0) *wst = Worst{use, x, lim, t, seg};
    if (!(x >= lim * (1.0 - o_.rel_tol) - abs_tol)) note(name, Worst{use, x, lim, t, seg});
  }

  const Trajectory& tr_;
  PlannerLimits l_;
  OracleOptions o_;
  std::vector<double> switches_, exempt_;
  double v_lim_ = 0.0, a_lim_ = 0.0;
  OracleReport rep_;
};

}  // namespace urbanflight::oracle
