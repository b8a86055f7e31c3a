// Start and replanning primitives: the hover yaw segment, the 3-axis lateral
// correction / join primitive from a moving, off-line start and its checks (ERRATA 8).
#include <algorithm>
#include <cmath>

#include "planner_internal.hpp"
#include "urbanflight/core/rotation.hpp"

namespace urbanflight::internal {

Segment hover_segment(const Vec3& p, const Vec3& ev_from, const Vec3& ev_to, double t0,
                      const PlannerLimits& l, double margin, double scale, double min_span) noexcept {
  Segment s;
  s.kind = SegmentKind::kHoverYaw;
  s.heading = HeadingMode::kYawProfile;
  s.start_m = s.end_m = p;
  s.dir = ev_to;
  s.yaw0_rad = yaw_of(ev_from);
  s.el0_rad = std::asin(std::clamp(ev_from.z(), -1.0, 1.0));
  s.dyaw_rad = wrap_angle(yaw_of(ev_to) - s.yaw0_rad);
  s.del_rad = std::asin(std::clamp(ev_to.z(), -1.0, 1.0)) - s.el0_rad;
  // Minimum-time yaw (eq. 12-14 with the yaw limits, ERRATA 3); the elevation of
  // the heading reference follows the same normalised profile.
  const double span = std::max({std::abs(s.dyaw_rad), std::abs(s.del_rad), min_span});
  // (scale < 1 inside the checked limits: in level hover the flown yaw rate and acceleration
  // equal the profile's; a drag-tilted thrust axis and an elevation change of the heading add
  // a little, and the build retries with a smaller scale when the checks fail.)
  s.yaw_profile = BangCoastBang::make(span, l.max_yaw_rate_radps * (1.0 - margin) * scale,
                                      l.max_yaw_accel_radps2 * (1.0 - margin) * scale);
  s.t0_s = t0;
  s.t1_s = t0 + s.yaw_profile.duration();
  return s;
}

Vec3 hover_heading(const Vec3& ev, const DisturbanceEstimate& d, double t) noexcept {
  const Vec3 f = thrust_offset_at(d, d.time_s + t, Vec3::Zero(), ev);  // hover: v = a = 0
  const double fn = f.norm();
  if (!(fn > 1e-9)) return ev;
  const Vec3 e3 = f / fn;
  const Vec3 p = ev - ev.dot(e3) * e3;
  const double n = p.norm();
  return n > 1e-3 ? Vec3(p / n) : ev;
}

namespace {

// ev / |P ev| - heading (P = I - e3 e3^T at time t), the part of the scaled ev along e3
// when heading is ev's hover heading; zero when hover_heading fell back to ev itself.
Vec3 hover_offset(const Vec3& ev, const Vec3& heading, const DisturbanceEstimate& d, double t) noexcept {
  const Vec3 f = thrust_offset_at(d, d.time_s + t, Vec3::Zero(), ev);  // hover: v = a = 0
  const double fn = f.norm();
  if (!(fn > 1e-9)) return Vec3::Zero();
  const Vec3 e3 = f / fn;
  const double n = (ev - ev.dot(e3) * e3).norm();
  if (!(n > 1e-3)) return Vec3::Zero();
  return ev / n - heading;
}

}  // namespace

Segment hover_toward(const Vec3& p, const Vec3& ev_from, const Vec3& ev_to, double t0,
                     const DisturbanceEstimate& d, const PlannerLimits& l, double margin,
                     double scale) noexcept {
  // In still air or a constant drag e3 is constant and the first profile is exact. With a drag
  // rate the end heading depends on the end time: once the profile's span is held fixed (2 %
  // above the heading change it must cover) the end time no longer moves, and the end heading
  // computed at it is consistent; the span grows by 5 % when the heading change exceeds it.
  const Vec3 from = hover_heading(ev_from, d, t0);
  Vec3 to = hover_heading(ev_to, d, t0);
  double min_span = 0.0;
  Segment s = hover_segment(p, from, to, t0, l, margin, scale, min_span);
  for (int it = 0; it < 8; ++it) {
    const Vec3 to_end = hover_heading(ev_to, d, s.t1_s);
    if ((to_end - to).norm() <= 1e-15) break;
    to = to_end;
    const double span = std::abs(s.yaw_profile.target);
    min_span = min_span == 0.0 ? 1.02 * span : (span > min_span ? 1.05 * span : min_span);
    s = hover_segment(p, from, to, t0, l, margin, scale, min_span);
  }
  // The neighbours fly e_v = ev_from (up to t0) and ev_to (from t1) with e_v' = 0 there; the
  // profile ends at their hover headings with zero rate. Adding ev's part along e3 back at
  // each end (offsets blended by sigma, whose rate vanishes at both ends) makes e_v at t0 and
  // t1 equal to ev_from / a0 and ev_to / a1 (a = |P ev|, the same attitude) with e_v' = 0,
  // so omega_z = ((e_v.e3) omega_x + e2.e_v') / cn is the neighbour's: with a turning thrust
  // axis (omega_x != 0) the term (e_v.e3) omega_x / cn, up to cot(5 deg) omega_x on a steep
  // leg, would otherwise jump at the junction (an unbounded yaw acceleration).
  s.ev_offset0 = hover_offset(ev_from, from, d, t0);
  s.ev_offset1 = hover_offset(ev_to, to, d, s.t1_s);
  return s;
}

// The 3-axis min-jerk primitive from the full start state (ERRATA 8) to
// (target, v_target, 0) over T.
void lateral_primitive(const StartState& st, const Vec3& target, const Vec3& v_target, double T,
                       Segment* s) noexcept {
  s->kind = SegmentKind::kLateralCorrection;
  s->heading = HeadingMode::kBlended;
  s->start_m = st.position_m;
  s->end_m = target;
  s->t0_s = 0.0;
  s->t1_s = T;
  for (int i = 0; i < 3; ++i)
    s->axis[i] = quintic_min_jerk(T, 0.0, st.velocity_mps[i], st.acceleration_mps2[i],
                                  target[i] - st.position_m[i], v_target[i], 0.0);
}

bool primitive_kinematics_ok(const Segment& seg, const PlannerLimits& l, double v_start) noexcept {
  // On [t_n, t_n + h]: x(t_n + tau) = x_n + tau x'_n + R with |R| <= tau^2 / 2 max|x''| (Taylor
  // with integral remainder), and |x_n + tau x'_n| is convex in tau, hence at most its value
  // at tau = 0 or h. With the bounds of |v''| = |j|, |a''| = |s| (snap) and |j''| (crackle)
  // from the exact per-axis extremes (derivative_range), the check is continuous in time.
  constexpr int kPoints = 512;
  const double T = seg.duration();
  if (!(T > 0.0)) return false;
  double jmax2 = 0.0, smax2 = 0.0, cmax2 = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double jm = max_abs_derivative(seg.axis[i], 3), sm = max_abs_derivative(seg.axis[i], 4);
    const double cm = std::abs(120.0 * seg.axis[i].c[5]);
    jmax2 += jm * jm, smax2 += sm * sm, cmax2 += cm * cm;
  }
  const double h = T / (kPoints - 1);
  const double r2 = 0.5 * h * h;
  const double dv = r2 * std::sqrt(jmax2), da = r2 * std::sqrt(smax2), dj = r2 * std::sqrt(cmax2);
  const double v_cap = std::max(l.max_speed_mps, v_start) * (1.0 + 1e-9);
  const double a_cap = l.max_accel_mps2 * (1.0 + 1e-9), j_cap = l.max_jerk_mps3 * (1.0 + 1e-9);
  for (int n = 0; n < kPoints; ++n) {
    const double t = h * n;
    double x[4];
    Vec3 v, a, j, s;
    for (int i = 0; i < 3; ++i) {
      const PolyPiece& pc = seg.axis[i];
      pc.eval(t, x);
      v[i] = x[1];
      a[i] = x[2];
      j[i] = x[3];
      s[i] = 24.0 * pc.c[4] + 120.0 * pc.c[5] * t;
    }
    const double hn = n + 1 < kPoints ? h : 0.0;  // the last point closes the grid
    if (!(std::max(v.norm(), (v + hn * a).norm()) + dv <= v_cap)) return false;
    if (!(std::max(a.norm(), (a + hn * j).norm()) + da <= a_cap)) return false;
    if (!(std::max(j.norm(), (j + hn * s).norm()) + dj <= j_cap)) return false;
  }
  return true;
}

// The replanning primitive: dense points (its heading e_v = (v + beta h)/|...| must
// stay away from zero, where the yaw would flip), refined at the most used point.
bool verify_primitive(const Segment& seg, const DisturbanceEstimate& d, const Checks& c) noexcept {
  constexpr int kPoints = 160, kDense = 2000;
  const double T = seg.duration();
  const double dense = T / (kDense - 1);
  // Cheap dense pass on v, a and j only. e2 = e3 x e_v (eq. 20) is defined by the part
  // of w = v + beta dir perpendicular to the thrust f = a + q (eq. 17, q = -g - s_v):
  // that part must stay clear of zero by more than it can change between two points,
  // else the heading could flip between them (a velocity turning towards the thrust
  // axis, e.g. a fast climb or descent braking, spins the yaw). Its rate is bounded by
  // |w'| <= 2 |a| plus |w| times the thrust direction's rate (<= |j + q'| / |f|); the
  // heading turns fastest where that bound over the perpendicular part peaks.
  double proxy_max = -1.0, proxy_t = 0.0;
  const Vec3 q_rate = -d.drag_accel_rate_mps3;
  for (int n = 0; n < kDense; ++n) {
    double x[4];
    Vec3 v, a, j;
    const double t = dense * n;
    for (int i = 0; i < 3; ++i) {
      seg.axis[i].eval(t, x);
      v[i] = x[1];
      a[i] = x[2];
      j[i] = x[3];
    }
    const double gap = std::max(0.0, 0.1 - v.norm());
    const Vec3 w = v + (gap * gap / 0.1) * seg.dir;  // the blended heading (segment_kinematics)
    const Vec3 f =
        thrust_vector_at(d, d.time_s + seg.t0_s + t, v, a, w.norm() > 1e-9 ? Vec3(w.normalized()) : seg.dir);
    const double f_norm = f.norm();
    if (!(f_norm > 1e-9)) return false;
    const double w_perp = w.cross(f).norm() / f_norm;
    const double w_rate = 2.0 * a.norm() + w.norm() * (j + q_rate).norm() / f_norm;
    if (!(w_perp >= 0.01 + w_rate * dense)) return false;
    const double proxy = w_rate / w_perp;
    if (proxy > proxy_max) proxy_max = proxy, proxy_t = t;
  }
  // The uniform points and the refinement around the most used one, then the
  // point where the heading turns fastest and its neighbourhood, and every 4th dense point
  // for the yaw rate and angular accelerations (the velocity heading can turn sharply
  // between the uniform points).
  if (!verify_uniform(seg, d, c, kPoints)) return false;
  auto use = [&](double t) { return segment_full_use(seg, d, c, t); };
  for (int n = 0; n < kDense; n += 4)
    if (use(dense * n) > 1.0) return false;
  if (use(proxy_t) > 1.0) return false;
  return refine_peak(use, std::max(0.0, proxy_t - 4 * dense), std::min(T, proxy_t + 4 * dense), 10) <= 1.0;
}

namespace {

// Smallest T in (0, 16 s] with ok(T) (doubling from 1 s, then bisection to the
// relative tolerance); leaves ok() last called with the result. False if none: a
// primitive needing longer is not a sensible way back to the route. The feasible
// durations need not reach 16 s: a start accelerating along its velocity overshoots the
// speed cap when T is long and the rates when T is short, leaving a window between the
// doubling points. Without a feasible doubling point, a grid of ratio 2^(1/4) searches it.
template <class F>
bool min_time(F&& ok, double tolerance) noexcept {
  double hi = -1.0, T = 1.0, lo = 0.05;
  for (int i = 0; i < 5; ++i, T *= 2.0)
    if (ok(T)) {
      hi = T;
      if (i > 0) lo = 0.5 * hi;
      break;
    }
  if (hi < 0.0) {
    constexpr double kStep = 1.189207115002721;  // 2^(1/4)
    T = 1.0;
    for (int i = 0; i < 16 && hi < 0.0; ++i) {
      lo = T;
      T *= kStep;
      if (i % 4 != 3 && ok(T)) hi = T;  // (every 4th grid point is a doubling point: failed)
    }
  }
  if (hi < 0.0) return false;
  for (int i = 0; i < 40 && (hi - lo) > tolerance * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (ok(mid))
      hi = mid;
    else
      lo = mid;
  }
  return ok(hi);
}

}  // namespace

Status join_route(const Vec3* waypoints, const StartState& start, const DisturbanceEstimate& disturbance,
                  const PlannerLimits& limits_, const PlannerOptions& options_, const Checks& c,
                  const Vec3& h01, double s_p, double lat, double remaining, Segment* lateral,
                  RouteEntry* entry) noexcept {
  Segment& lateral_ = *lateral;
  Vec3& first = entry->first;
  double& first_speed = entry->first_speed;
  int& first_src = entry->first_src;
  int& next = entry->next;
  // Off the line: a 3-axis primitive absorbs the lateral error and joins the
  // line at J with speed v_j along it and zero acceleration. If no duration
  // works (typically the start moves away from the line, so the velocity would
  // reverse and the zero-side-slip heading flip), stop first with a primitive
  // to rest along the start velocity, then yaw in place and fly to waypoints[1].
  Vec3 target;
  double v_j = 0.0;
  bool to_w1 = false;
  if (remaining > 2.0) {
    const double ahead =
        std::min(0.5 * remaining, std::max(1.0, 2.0 * lat + 1.5 * start.velocity_mps.norm()));
    target = waypoints[0] + (s_p + ahead) * h01;
    v_j = std::clamp(h01.dot(start.velocity_mps), 0.0, 0.8 * limits_.max_speed_mps);
  } else {
    target = waypoints[1];
    to_w1 = true;
  }
  const Vec3 v_t = v_j * h01;
  const double v_start = start.velocity_mps.norm();
  auto join_ok = [&](double T) {
    lateral_primitive(start, target, v_t, T, &lateral_);
    lateral_.dir = h01;
    if (!primitive_kinematics_ok(lateral_, limits_, v_start)) return false;
    return verify_primitive(lateral_, disturbance, c);
  };
  const Vec3 v0 = start.velocity_mps, a0 = start.acceleration_mps2;
  // Heading reference of the stop: the start velocity's horizontal direction.
  // A steep start velocity (zero side-slip would put e_v along the thrust) stops
  // in vertical-flight mode instead: roll/pitch from the thrust, yaw held.
  const double cos_cone = std::cos(options_.vertical_cone_rad);
  const Vec3 v0h(v0.x(), v0.y(), 0.0);
  const bool steep_v0 = v0.norm() > 1e-3 && std::abs(v0.z()) > cos_cone * v0.norm();
  const bool steep_leg = std::abs(h01.z()) > cos_cone;
  // Slower than 0.5 m/s the stop holds the start yaw as well: turning the heading
  // round with a velocity that reverses near rest would need an unbounded yaw rate.
  const bool hold_yaw = steep_v0 || v0.norm() < 0.5;
  const Vec3 stop_dir =
      !hold_yaw && v0h.norm() > 1e-3 ? Vec3(v0h.normalized()) : horizontal_heading(start.yaw_rad);
  bool hold = hold_yaw;
  auto stop_ok = [&](double T) {
    // The quintic to rest with free end position has velocity
    // (1 - tau)^3 (v0 (1 + 3 tau) + a0 T tau): single-signed along v0 + tau (3 v0 + a0 T),
    // ending along 4 v0 + a0 T, which is the heading reference near rest.
    const Vec3 p_stop = start.position_m + T * (0.4 * v0 + (T / 20.0) * a0);
    lateral_primitive(start, p_stop, Vec3::Zero(), T, &lateral_);
    if (!primitive_kinematics_ok(lateral_, limits_, v_start)) return false;
    Vec3 end_dir = 4.0 * v0 + T * a0;
    end_dir.z() = 0.0;
    lateral_.dir = end_dir.norm() > 1e-6 ? Vec3(end_dir.normalized()) : stop_dir;
    if (hold) {
      lateral_.dir = stop_dir;
      lateral_.heading = HeadingMode::kYawProfile;
      lateral_.yaw0_rad = yaw_of(stop_dir);
      if (!verify_uniform(lateral_, disturbance, c, 160)) return false;
      // The yaw rate and angular accelerations at 500 points (a fixed yaw with a thrust
      // axis leaning along it makes omega_z = (e_v.e3) omega_x / |e3 x e_v| peak sharply).
      const double step = T / 499.0;
      for (int i = 0; i < 500; ++i)
        if (segment_full_use(lateral_, disturbance, c, step * i) > 1.0) return false;
      return true;
    }
    return verify_primitive(lateral_, disturbance, c);
  };
  const bool joined = !steep_v0 && !steep_leg && min_time(join_ok, options_.time_tolerance);
  if (joined) {
    first = target;
    first_speed = v_j;
    if (to_w1) {
      first_src = 1;
      next = 2;
    }
  } else if (min_time(stop_ok, options_.time_tolerance) ||
             (!hold && (hold = true) && min_time(stop_ok, options_.time_tolerance))) {
    // (The second try holds the start yaw: a fast start whose velocity heading cannot
    // turn within the yaw-rate and yaw-acceleration limits stops without turning it.)
    first = lateral_.end_m;
    first_speed = 0.0;
    if ((first - waypoints[1]).norm() < 1e-6) {
      first_src = 1;
      next = 2;
    }
  } else {
    // The last primitive tried, explained (the stop with the start yaw held).
    const LimitUse u = explain_segment(lateral_, disturbance, c,
                                       KinematicCaps{std::max(limits_.max_speed_mps, v_start),
                                                     limits_.max_accel_mps2, limits_.max_jerk_mps3});
    return refusal(u, "the start primitive (lateral_correction to the route)", limits_,
                   options_.limit_margin);
  }
  return Status::ok();
}

}  // namespace urbanflight::internal
