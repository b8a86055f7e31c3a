// Refusal reasons: which PlannerLimits field a segment exceeds, where and by how much
// (the InfeasibleError messages), and which limit binds an accepted segment
// (PlannerDiagnostics). Evaluated only when a refusal or the diagnostics need it.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "planner_internal.hpp"

namespace urbanflight {

const char* to_string(LimitId l) noexcept {
  switch (l) {
    case LimitId::kNone:
      return "none";
    case LimitId::kSpeed:
      return "max_speed_mps";
    case LimitId::kAccel:
      return "max_accel_mps2";
    case LimitId::kJerk:
      return "max_jerk_mps3";
    case LimitId::kThrustMax:
      return "max_thrust_mps2";
    case LimitId::kThrustMin:
      return "min_thrust_mps2";
    case LimitId::kTilt:
      return "max_tilt_rad";
    case LimitId::kBodyRate:
      return "max_body_rate_radps";
    case LimitId::kAirBodyRate:
      return "max_body_rate_radps (air-relative, eq. 11)";
    case LimitId::kRollAccel:
      return "max_roll_accel_radps2";
    case LimitId::kYawRate:
      return "max_yaw_rate_radps";
    case LimitId::kYawAccel:
      return "max_yaw_accel_radps2";
    case LimitId::kConditioning:
      return "heading conditioning |e3 x e_v|";
    case LimitId::kNotFinite:
      return "finite values";
  }
  return "unknown";
}

}  // namespace urbanflight

namespace urbanflight::internal {

const char* limit_unit(Limit l) noexcept {
  switch (l) {
    case Limit::kSpeed:
      return "m/s";
    case Limit::kAccel:
    case Limit::kThrustMax:
    case Limit::kThrustMin:
      return "m/s^2";
    case Limit::kJerk:
      return "m/s^3";
    case Limit::kTilt:
      return "rad";
    case Limit::kBodyRate:
    case Limit::kAirBodyRate:
    case Limit::kYawRate:
      return "rad/s";
    case Limit::kRollAccel:
    case Limit::kYawAccel:
      return "rad/s^2";
    default:
      return "";
  }
}

double user_limit(Limit l, const PlannerLimits& p) noexcept {
  switch (l) {
    case Limit::kSpeed:
      return p.max_speed_mps;
    case Limit::kAccel:
      return p.max_accel_mps2;
    case Limit::kJerk:
      return p.max_jerk_mps3;
    case Limit::kThrustMax:
      return p.max_thrust_mps2;
    case Limit::kThrustMin:
      return p.min_thrust_mps2;
    case Limit::kTilt:
      return p.max_tilt_rad;
    case Limit::kBodyRate:
    case Limit::kAirBodyRate:
      return p.max_body_rate_radps;
    case Limit::kRollAccel:
      return p.max_roll_accel_radps2;
    case Limit::kYawRate:
      return p.max_yaw_rate_radps;
    case Limit::kYawAccel:
      return p.max_yaw_accel_radps2;
    case Limit::kConditioning:
      return kMinConditioning;
    default:
      return 0.0;
  }
}

namespace {

void consider(LimitUse* best, Limit l, double value, double bound, bool lower, double t) noexcept {
  double u = lower ? bound / std::max(value, 1e-300) : value / bound;
  if (!std::isfinite(value)) u = kInf;
  if (u > best->use || best->limit == Limit::kNone) {
    best->limit = l;
    best->use = u;
    best->value = value;
    best->bound = bound;
    best->t = t;
  }
}

}  // namespace

void explain_point(const Kinematics& k, const FlatState& s, const Vec3& w0, const Vec3& w1, double dt,
                   const Checks& c, const KinematicCaps& caps, double t, LimitUse* best) noexcept {
  if (!all_finite(k.v) || !std::isfinite(s.thrust_mps2)) {
    consider(best, Limit::kNotFinite, kInf, 0.0, false, t);
    return;
  }
  consider(best, Limit::kSpeed, k.v.norm(), caps.speed, false, t);
  consider(best, Limit::kAccel, k.a.norm(), caps.accel, false, t);
  consider(best, Limit::kJerk, k.j.norm(), caps.jerk, false, t);
  consider(best, Limit::kThrustMax, s.thrust_mps2, c.f_max, false, t);
  consider(best, Limit::kThrustMin, s.thrust_mps2, c.f_min, true, t);
  // Tilt as an angle (the checks compare its cosine).
  consider(best, Limit::kTilt, std::acos(std::clamp(s.cos_tilt, -1.0, 1.0)),
           std::acos(std::clamp(c.cos_tilt, -1.0, 1.0)), false, t);
  consider(best, Limit::kBodyRate, s.body_rate_radps.norm(), c.rate, false, t);
  consider(best, Limit::kAirBodyRate, s.air_body_rate_radps.norm(), c.rate, false, t);
  consider(best, Limit::kYawRate, std::abs(s.body_rate_radps.z()), c.yaw_rate, false, t);
  consider(best, Limit::kConditioning, s.heading_conditioning, kMinConditioning, true, t);
  if (dt > 0.0) {
    const Vec3 al = (w1 - w0) / dt;
    consider(best, Limit::kRollAccel, std::hypot(al.x(), al.y()), c.roll_accel, false, t);
    consider(best, Limit::kYawAccel, std::abs(al.z()), c.yaw_accel, false, t);
  }
}

LimitUse explain_segment(const Segment& seg, const DisturbanceEstimate& d, const Checks& c,
                         const KinematicCaps& caps, int points) noexcept {
  const int kPoints = std::max(2, points);
  LimitUse best;
  const double T = seg.duration();
  // The angular accelerations from the one-sided difference of the smaller magnitude: the
  // body rate still jumps at jerk switches (S-curve pieces, junctions), and a difference
  // across a jump is not an angular acceleration the checks bound; one side never
  // straddles a switch at a check point.
  auto at = [&](double t) {
    // A straight profile's differences stay inside the piece of t (pieces can be shorter
    // than the step).
    double lo = 0.0, hi = T;
    if (seg.kind == SegmentKind::kStraight) {
      double t_piece = 0.0;
      for (int i = 0; i < seg.profile.count; ++i) {
        const double e = t_piece + seg.profile.pieces[i].duration_s;
        if (t <= e || i + 1 == seg.profile.count) {
          lo = t_piece, hi = std::min(T, e);
          break;
        }
        t_piece = e;
      }
    }
    const double ta = std::max(lo, t - kAlphaStepS), tb = std::min(hi, t + kAlphaStepS);
    Kinematics k;
    FlatState fa, fb, fm;
    segment_kinematics_no_position(seg, ta, &k);
    flatness_core(k, d, d.time_s + seg.t0_s + ta, &fa);
    segment_kinematics_no_position(seg, tb, &k);
    flatness_core(k, d, d.time_s + seg.t0_s + tb, &fb);
    segment_kinematics_no_position(seg, t, &k);
    flatness_core(k, d, d.time_s + seg.t0_s + t, &fm);
    // (A side shorter than half the step, at a piece end, is not used: rounding.)
    const double kMinSide = 0.5 * kAlphaStepS;
    const Vec3 back = t - ta >= kMinSide ? Vec3((fm.body_rate_radps - fa.body_rate_radps) / (t - ta))
                                         : Vec3(kInf, kInf, kInf);
    const Vec3 fwd = tb - t >= kMinSide ? Vec3((fb.body_rate_radps - fm.body_rate_radps) / (tb - t))
                                        : Vec3(kInf, kInf, kInf);
    const Vec3 al = fwd.squaredNorm() < back.squaredNorm() ? fwd : back;
    const bool have = std::isfinite(al.squaredNorm());
    explain_point(k, fm, Vec3::Zero(), have ? al : Vec3::Zero(), have ? 1.0 : 0.0, c, caps, t, &best);
  };
  if (!(T > 0.0)) {
    at(0.0);
    return best;
  }
  for (int n = 0; n < kPoints; ++n) at(T * n / (kPoints - 1));
  return best;
}

Status refusal(const LimitUse& u, const char* what, const PlannerLimits& l, double margin,
               const char* detail) noexcept {
  const char* field = limit_field(u.limit);
  const char* unit = limit_unit(u.limit);
  if (u.limit == Limit::kNone || u.limit == Limit::kNotFinite || u.limit == Limit::kConditioning)
    return Status::make(
        StatusCode::kInfeasible, "%s: %s has no feasible profile (%s)", field, what,
        u.limit == Limit::kConditioning ? "the attitude is ill defined" : "a value is not finite");
  const bool lower = u.limit == Limit::kThrustMin;
  // 4 significant digits, more (up to 9) while the value and the bound would print alike.
  int digits = 4;
  char vs[32], bs[32];
  for (;; ++digits) {
    std::snprintf(vs, sizeof vs, "%.*g", digits, u.value);
    std::snprintf(bs, sizeof bs, "%.*g", digits, u.bound);
    if (digits >= 9 || std::strcmp(vs, bs) != 0) break;
  }
  return Status::make(StatusCode::kInfeasible, "%s: %s needs %s %s %s %s (%s = %.4g, limit_margin %.3g)%s%s",
                      field, what, vs, unit, lower ? "<" : ">", bs, field, user_limit(u.limit, l), margin,
                      detail != nullptr ? "; " : "", detail != nullptr ? detail : "");
}

}  // namespace urbanflight::internal
