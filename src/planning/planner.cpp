// Route orchestration (Planner::plan): input validation, the start, nodes and legs,
// corner speeds and the segment build with its local retries. Turn design is in
// turns.cpp, straight legs in straight.cpp, start primitives in primitives.cpp and the
// segment checks in checks.cpp (shared internals: planner_internal.hpp).
#include "urbanflight/planning/planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include "planner_internal.hpp"
#include "snap_profile.hpp"
#include "urbanflight/planning/clearance.hpp"
#include "urbanflight/core/rotation.hpp"

namespace urbanflight {

using namespace internal;  // NOLINT(google-build-using-namespace): the planner's own internals

Planner::Planner(const PlannerLimits& limits, const PlannerOptions& options, int max_waypoints)
    : limits_(limits), options_(options), max_waypoints_(std::max(2, max_waypoints)) {
  const auto n = static_cast<std::size_t>(max_waypoints_);
  nodes_.resize(n + 1);
  legs_.resize(n + 1);
  speed_.assign(n + 1, 0.0);
  merged_src_.assign(n, 0);
  merged_leg_.assign(n, 0);
  merged_s_.assign(n, 0.0);
  resume_.resize(n + 1);
  prev_speed_.assign(n + 1, 0.0);
  node_dirty_.assign(n + 1, 0);
}

Status PlannerOptions::validate() const noexcept {
  // isnan first: an ordered comparison with NaN raises FE_INVALID (FP-trap tests).
  if (std::isnan(limit_margin) || std::isnan(time_tolerance) || std::isnan(max_turn_angle_rad) ||
      std::isnan(vertical_cone_rad) || std::isnan(corner_fraction)) {
    const char* f = std::isnan(limit_margin)         ? "options.limit_margin"
                    : std::isnan(time_tolerance)     ? "options.time_tolerance"
                    : std::isnan(max_turn_angle_rad) ? "options.max_turn_angle_rad"
                    : std::isnan(vertical_cone_rad)  ? "options.vertical_cone_rad"
                                                     : "options.corner_fraction";
    return Status::invalid(f, std::numeric_limits<double>::quiet_NaN(), "must not be NaN");
  }
  if (!(limit_margin >= 0.0 && limit_margin < 0.5))
    return Status::invalid("options.limit_margin", limit_margin, "must be in [0, 0.5)");
  if (!(time_tolerance > 0.0 && time_tolerance < 0.1))
    return Status::invalid("options.time_tolerance", time_tolerance, "must be in (0, 0.1)");
  if (!(max_turn_angle_rad > 0.0 && max_turn_angle_rad < kPi))
    return Status::invalid("options.max_turn_angle_rad", max_turn_angle_rad, "must be in (0, pi)");
  // A zero cone would fly an exactly vertical leg with its heading reference along the
  // thrust, 81 rad/s of body rate passing the checks (fuzz reproducer
  // tests/fuzz/corpus/planner/repro-zero-vertical-cone).
  if (!(vertical_cone_rad >= 1e-3 && vertical_cone_rad < 0.5 * kPi))
    return Status::invalid("options.vertical_cone_rad", vertical_cone_rad, "must be in [0.001, pi/2)");
  if (!(corner_fraction > 0.0 && corner_fraction <= 0.5))
    return Status::invalid("options.corner_fraction", corner_fraction, "must be in (0, 0.5]");
  return Status::ok();
}

namespace {

constexpr double kMaxCoordinateM = 1e7;  // waypoints and start: a local ENU frame
constexpr int kNameSize = 128;           // a segment's name in a refusal message
// cos(30 deg): a leg closer than 30 deg to the vertical (the former vertical cone) falls back to
// the cone's fixed yaw when its side-slip-free attitude fails.
constexpr double kSteepLegCos = 0.8660254037844387;

}  // namespace

Status Planner::plan(const Vec3* waypoints, int n, const StartState& start,
                     const DisturbanceEstimate& disturbance, const ObstacleQuery* obstacles,
                     Trajectory* out) noexcept {
  const auto t_start = std::chrono::steady_clock::now();
  if (out == nullptr) return Status::make(StatusCode::kInvalidInput, "out: must not be null");
  out->clear();
  URBANFLIGHT_RETURN_IF_ERROR(limits_.validate());
  URBANFLIGHT_RETURN_IF_ERROR(options_.validate());
  URBANFLIGHT_RETURN_IF_ERROR(disturbance.validate());
  if (waypoints == nullptr || n < 2)
    return Status::invalid("waypoints.count", n, "at least 2 waypoints are needed");
  if (n > max_waypoints_)
    return Status::make(StatusCode::kInvalidInput,
                        "waypoints.count = %d: beyond this planner's capacity of %d waypoints "
                        "(Planner(limits, options, max_waypoints) sets it at construction)",
                        n, max_waypoints_);
  if (out->segment_capacity() < 3 * n + 8 || out->passed_capacity() < 2 * n + 8 ||
      out->skipped_capacity() < n + 8)
    return Status::make(StatusCode::kInvalidInput,
                        "out: a Trajectory of %d segments, %d passed and %d skipped points cannot "
                        "hold a route of %d waypoints (Trajectory::for_waypoints(%d))",
                        out->segment_capacity(), out->passed_capacity(), out->skipped_capacity(), n, n);
  // Coordinates of a local ENU frame: beyond 1e7 m (the Earth's radius is 6.4e6 m) the
  // leg times and positions lose all precision (a waypoint at 9e119 m would be "passed"
  // 9e119 m away from it; fuzz reproducer tests/fuzz/corpus/planner/repro-waypoint-1e119).
  for (int i = 0; i < n; ++i) {
    if (!all_finite(waypoints[i]))
      return Status::make(StatusCode::kInvalidInput, "waypoints[%d]: must be finite", i);
    if (waypoints[i].cwiseAbs().maxCoeff() > kMaxCoordinateM)
      return Status::make(StatusCode::kInvalidInput,
                          "waypoints[%d] = (%g, %g, %g): coordinates must be within 1e7 m of the "
                          "origin (local ENU)",
                          i, waypoints[i].x(), waypoints[i].y(), waypoints[i].z());
  }
  for (int i = 1; i < n; ++i)
    if ((waypoints[i] - waypoints[i - 1]).norm() < 1e-6)
      return Status::make(StatusCode::kInvalidInput,
                          "waypoints[%d] repeats waypoints[%d] (closer than 1e-6 m)", i, i - 1);
  URBANFLIGHT_RETURN_IF_ERROR(start.validate());
  if (start.position_m.cwiseAbs().maxCoeff() > kMaxCoordinateM)
    return Status::make(StatusCode::kInvalidInput,
                        "start.position_m = (%g, %g, %g): coordinates must be within 1e7 m of the "
                        "origin (local ENU)",
                        start.position_m.x(), start.position_m.y(), start.position_m.z());
  if (obstacles != nullptr) {
    for (int i = 0; i < n; ++i)
      if (!obstacles->point_free(waypoints[i]))
        return Status::make(StatusCode::kInvalidInput, "waypoints[%d] = (%g, %g, %g) is inside an obstacle",
                            i, waypoints[i].x(), waypoints[i].y(), waypoints[i].z());
    if (!obstacles->point_free(start.position_m))
      return Status::make(StatusCode::kInvalidInput, "start.position_m is inside an obstacle");
  }
  const Checks c = make_checks(limits_, options_.limit_margin);
  // The thrust offset at the start (its velocity, no acceleration; with a drag model the drag there).
  const Vec3 q_start = thrust_offset_at(disturbance, disturbance.time_s, start.velocity_mps,
                                        horizontal_heading(start.yaw_rad));
  if (!thrust_ok(q_start, c)) {
    const Vec3 q = q_start;
    const Limit l = thrust_binding(Vec3::UnitX(), q, c);
    const double value = l == Limit::kTilt ? std::acos(std::clamp(q.z() / q.norm(), -1.0, 1.0)) : q.norm();
    const double bound = l == Limit::kTilt        ? std::acos(c.cos_tilt)
                         : l == Limit::kThrustMax ? c.f_max
                                                  : c.f_min;
    return Status::make(
        StatusCode::kInfeasible,
        "%s: hover under the drag estimate needs %.4g %s %s %.4g (%s = %.4g, limit_margin %.3g)",
        limit_field(l), value, limit_unit(l), l == Limit::kThrustMin ? "<" : ">", bound, limit_field(l),
        l == Limit::kTilt        ? limits_.max_tilt_rad
        : l == Limit::kThrustMax ? limits_.max_thrust_mps2
                                 : limits_.min_thrust_mps2,
        options_.limit_margin);
  }
  if (disturbance.air_angular_velocity_radps.norm() >= 0.9 * c.rate)
    return Status::invalid("disturbance.air_angular_velocity_radps",
                           disturbance.air_angular_velocity_radps.norm(),
                           "must stay below the body-rate limit (eq. 11)");

  dist_ = &disturbance;
  obstacles_ = obstacles;
  start_ = start;
  out->set_disturbance(disturbance);
  has_lateral_ = false;
  first_src_skipped_ = -1;
  start_accel_ = 0.0;
  start_yaw_ = start.yaw_rad;
  start_moving_ = start.velocity_mps.norm() > 1e-6 || start.acceleration_mps2.norm() > 1e-6;

  // Route points: the first node is where the straight-leg planning starts.
  Vec3 first = start.position_m;
  int first_src = -1;
  int next = 1;  // first input waypoint after the first node
  double first_speed = 0.0;
  const Vec3 h01 = (waypoints[1] - waypoints[0]).normalized();
  const double d01 = (waypoints[1] - waypoints[0]).norm();
  if (!start_moving_) {
    if ((start.position_m - waypoints[0]).norm() < 1e-9) {
      first_src = 0;
    } else {
      first_src_skipped_ = 0;
      skipped_start_ = waypoints[0];
      if ((start.position_m - waypoints[1]).norm() < 1e-6) {
        first_src = 1;
        next = 2;
      }
    }
  } else {
    const Vec3 rel = start.position_m - waypoints[0];
    const double s_p = h01.dot(rel);
    const double lat = (rel - s_p * h01).norm();
    const double v_perp = (start.velocity_mps - h01.dot(start.velocity_mps) * h01).norm();
    const double a_perp = (start.acceleration_mps2 - h01.dot(start.acceleration_mps2) * h01).norm();
    const double remaining = d01 - s_p;
    skipped_start_ = waypoints[0];
    // Not at waypoints[0]: ahead of it, off the line, or behind it on the line (s_p < 0;
    // listed as skipped too, fuzz reproducer
    // tests/fuzz/corpus/planner/repro-moving-start-behind-w0).
    if (std::abs(s_p) > 1e-9 || lat > 1e-9) first_src_skipped_ = 0;
    if (lat < 1e-6 && v_perp < 1e-6 && a_perp < 1e-6 && remaining > 1e-3) {
      // On the line: straight leg with signed projections (ERRATA 8).
      first_speed = h01.dot(start.velocity_mps);
      start_accel_ = h01.dot(start.acceleration_mps2);
      if (first_src_skipped_ < 0) first_src = 0;
    } else {
      // Off the line: a 3-axis primitive absorbs the lateral error and joins the line, or
      // stops first (join_route, primitives.cpp).
      RouteEntry e{first, first_speed, first_src, next};
      URBANFLIGHT_RETURN_IF_ERROR(join_route(waypoints, start, disturbance, limits_, options_, c, h01, s_p,
                                             lat, remaining, &lateral_, &e));
      first = e.first;
      first_speed = e.first_speed;
      first_src = e.first_src;
      next = e.next;
      has_lateral_ = true;
    }
  }

  // Nodes and legs; collinear interior waypoints merge into one straight leg.
  node_count_ = 0;
  merged_count_ = 0;
  nodes_[0] = Node{};
  nodes_[0].p = first;
  nodes_[0].source = first_src;
  node_count_ = 1;
  for (int i = next; i < n; ++i) {
    const Vec3& prev = nodes_[node_count_ - 1].p;
    if ((waypoints[i] - prev).norm() < 1e-6) continue;  // the start coincides with it
    if (i + 1 < n) {
      const Vec3 a = waypoints[i] - prev, b = waypoints[i + 1] - waypoints[i];
      const Vec3 line = (waypoints[i + 1] - prev).normalized();
      const double off = (a - a.dot(line) * line).norm();
      if (off < 1e-7 && a.dot(b) > 0.0 && node_count_ >= 1) {
        merged_src_[merged_count_] = i;
        merged_leg_[merged_count_] = node_count_ - 1;
        merged_s_[merged_count_] = a.norm();
        ++merged_count_;
        continue;
      }
    }
    Node nd;
    nd.p = waypoints[i];
    nd.source = i;
    nodes_[node_count_++] = nd;
  }
  for (int k = 0; k + 1 < node_count_; ++k) {
    Leg& lg = legs_[k];
    lg = Leg{};
    const Vec3 dvec = nodes_[k + 1].p - nodes_[k].p;
    lg.d = dvec.norm();
    lg.h = dvec / lg.d;
    lg.vertical = std::abs(lg.h.z()) > std::cos(options_.vertical_cone_rad);
    lg.v_cap = drag_speed_cap(c, disturbance, lg.h, limits_.max_speed_mps);
  }
  speed_[0] = first_speed;

  Status status;
  PlannerDiagnostics diag;
  // The diagnostics of this call (kept with a refusal too); the bindings of an accepted plan.
  auto finish = [&](const Status& s) {
    if (s.is_ok() && options_.explain_bindings) {
      const KinematicCaps caps{std::max(limits_.max_speed_mps, start.velocity_mps.norm()),
                               std::max(limits_.max_accel_mps2, start.acceleration_mps2.norm()),
                               limits_.max_jerk_mps3};
      for (int i = 0; i < out->segment_count(); ++i) {
        Segment& sg = out->segment_mut(i);
        const LimitUse u = explain_segment(sg, disturbance, c, caps, 65);
        sg.binding = u.limit;
        sg.binding_use = u.use;
      }
      diag.bindings = true;
    }
    diag.corners_designed = corners_designed_;
    diag.legs_solved = legs_solved_;
    diag.compute_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    out->set_diagnostics(diag);
    return s;
  };
  // Each failing turn is retried with a lower bank at most 4 times before it becomes a stop,
  // each failing leg at most 6 times (7 for a steep leg that falls back to the fixed yaw):
  // bounded by 6 attempts per node.
  const int max_attempts = 6 * node_count_ + 10;
  full_build_ = true;
  corners_designed_ = legs_solved_ = 0;
  for (int attempt = 0; attempt < max_attempts; ++attempt) {
    int which = -1;
    ++diag.attempts;
    const Outcome o = build(out, &status, &which);
    if (o == Outcome::kOk) {
      // ---- Whole-trajectory clearance hook (planning/clearance.hpp) ----
      // Every segment proven outside the obstacles by the query's swept tests; a blocked
      // turn is retried as a stop at its corner, anything else blocked is infeasible.
      ClearanceReport blocked;
      status = check_clearance(*out, obstacles, &blocked);
      if (status.is_ok()) return finish(status);
      int corner = -1;
      for (int k = 1; k + 1 < node_count_ && blocked.kind == SegmentKind::kTurn; ++k)
        if (nodes_[k].source == blocked.from_waypoint && !nodes_[k].forced_stop) corner = k;
      if (corner < 0) return finish(status);
      nodes_[corner].forced_stop = true;
      ++diag.clearance_retries;
      node_dirty_[corner] = 1;
      dirty_leg_ = std::min(dirty_leg_, corner - 1);
      continue;
      // ---- end of the clearance hook ----
    }
    if (o == Outcome::kFail) return finish(status);
    if (o == Outcome::kRetryTurn) {
      ++diag.turn_retries;
      Node& nd = nodes_[which];
      if (nd.bank_scale > 0.3)
        nd.bank_scale *= 0.7;
      else
        nd.forced_stop = true;
      node_dirty_[which] = 1;
      dirty_leg_ = std::min(dirty_leg_, which - 1);
    } else {
      ++diag.leg_retries;
      Leg& lg = legs_[which];
      // A steep leg (within 30 deg of the vertical, outside the cone) whose side-slip-free
      // attitude fails first flies with the fixed yaw of the cone instead: near the vertical a
      // thrust axis close to the leg direction (|e3 x h| small) makes that attitude
      // ill-conditioned (docs/planner.md, "Vertical flight"). One extra attempt per leg at most.
      // Both its corners become stops (designed again), and the route from the corner before.
      if (!lg.vertical && std::abs(lg.h.z()) > kSteepLegCos) {
        lg.vertical = true;
        node_dirty_[which] = 1;
        node_dirty_[which + 1] = 1;
        dirty_leg_ = std::min(dirty_leg_, std::max(0, which - 1));
      } else {
        lg.accel_scale *= 0.6;
        if (lg.accel_scale < 0.05) return finish(status);
        dirty_leg_ = std::min(dirty_leg_, which);
      }
    }
  }
  return finish(status.is_ok() ? Status::make(StatusCode::kNotConverged, "plan: retries exhausted") : status);
}

Planner::Outcome Planner::build(Trajectory* out, Status* status, int* which) noexcept {
  const DisturbanceEstimate& dist = *dist_;
  const double m = options_.limit_margin;
  const Checks c = make_checks(limits_, m);
  const int K = node_count_;
  const Vec3 q0 = thrust_offset(dist, dist.time_s);
  const double vort0 = dist.air_angular_velocity_radps.norm();
  const double v_cap = limits_.max_speed_mps;

  // Normal acceleration that keeps thrust and tilt admissible in every normal direction
  // the corner's turn sweeps (turn_normal_accel, set per corner in nd.an_max); each corner
  // scales the bank by its bank_scale.
  // Segment names of the refusals: "leg waypoints[a] -> waypoints[b]", "<what> waypoints[i]"
  // (a node without an input waypoint is the start or the join point of the start primitive).
  auto node_ref = [&](int k, char* buf, std::size_t size) {
    if (nodes_[k].source >= 0)
      std::snprintf(buf, size, "waypoints[%d]", nodes_[k].source);
    else
      std::snprintf(buf, size, "%s", has_lateral_ ? "the join point" : "the start");
  };
  auto leg_name = [&](int k, char* buf) {
    char a[32], b[32];
    node_ref(k, a, sizeof a);
    node_ref(k + 1, b, sizeof b);
    std::snprintf(buf, kNameSize, "leg %s -> %s (straight)", a, b);
  };
  auto node_name = [&](const char* what, int k, char* buf) {
    char a[32];
    node_ref(k, a, sizeof a);
    std::snprintf(buf, kNameSize, "%s %s", what, a);
  };
  // A leg's limits: the planner's, with its speed cap (drag_speed_cap).
  auto leg_lims = [&](int k) {
    PlannerLimits l = limits_;
    l.max_speed_mps = std::min(l.max_speed_mps, legs_[k].v_cap);
    return l;
  };
  // The speed cap of corner k: the planner's and its two legs'.
  auto corner_cap = [&](int k) { return std::min({v_cap, legs_[k - 1].v_cap, legs_[k].v_cap}); };
  // The thrust offsets a corner's turn meets: q0 for a held drag; with a drag model the offsets at
  // rest and at the corner's speed cap along the incoming, bisecting and outgoing directions.
  auto corner_offsets = [&](int k, Vec3 qs[4]) {
    if (!dist.has_drag_model()) {
      qs[0] = q0;
      return 1;
    }
    const Vec3& u = legs_[k - 1].h;
    const Vec3& hn = legs_[k].h;
    const Vec3 mid = (u + hn).norm() > 1e-9 ? Vec3((u + hn).normalized()) : u;
    const double vc = std::min(corner_cap(k), kDragSpeedSearchMps);
    qs[0] = thrust_offset_at(dist, dist.time_s, Vec3::Zero(), u);
    qs[1] = thrust_offset_at(dist, dist.time_s, vc * u, u);
    qs[2] = thrust_offset_at(dist, dist.time_s, vc * mid, mid);
    qs[3] = thrust_offset_at(dist, dist.time_s, vc * hn, hn);
    return 4;
  };
  auto corner_limits = [&](const Node& nd) {
    TurnLimits tl;
    tl.bank_cap = std::atan(nd.an_max / kGravity) * nd.bank_scale;
    tl.jerk = 0.95 * c.jerk;
    tl.rate_budget = 0.9 * c.rate - vort0 - dist.drag_accel_rate_mps3.norm() / c.f_min;
    // The bank profile's roll and heading accelerations are 10 % inside the checked limits:
    // the flown body angular acceleration adds the coupling of roll and heading rates
    // (omega x omega terms of the body-axis derivative) to phi'' (docs/planner.md).
    tl.roll_accel = 0.9 * c.roll_accel;
    tl.yaw_rate = c.yaw_rate;
    tl.yaw_accel = 0.9 * c.yaw_accel;
    // The roll axis e_v leans out of the body x axis by asin(|e_v . e3|), with
    // |e_v . e3| = |e_v . q| / |f| <= (g |e_v . z| + |s_v|) / |f| (a climbing or descending
    // turn, the along-track drag): that share of the roll rate and acceleration shows on the
    // body z axis, omega_z ~ theta' cos(phi) + sz phi', alpha_z ~ theta'' + sz phi''. The
    // heading rate and acceleration budgets give it room; the roll limits are lowered so that
    // at least 30 % of the yaw budgets remain (sz: the largest |z| of a heading in the turn
    // plane, hypot(u_z, w_z), and the drag over 0.9 g, times 1.05).
    const int k = static_cast<int>(&nd - nodes_.data());
    if (k >= 1) {
      double drag_norm = dist.drag_accel_mps2.norm();
      if (dist.has_drag_model() && k + 1 < K) {  // the largest modelled drag |q + g| of the turn
        Vec3 qs[4];
        const int nq = corner_offsets(k, qs);
        drag_norm = 0.0;
        for (int i = 0; i < nq; ++i) drag_norm = std::max(drag_norm, (qs[i] + gravity_enu()).norm());
      }
      const double sz = 1.05 * (std::hypot(legs_[k - 1].h.z(), nd.w.z()) + drag_norm / (0.9 * kGravity));
      if (sz > 1e-9) {
        tl.roll_accel = std::min(tl.roll_accel, 0.6 * c.yaw_accel / sz);
        tl.rate_budget = std::min(tl.rate_budget, 0.6 * c.yaw_rate / sz);
        tl.yaw_accel = std::max(0.3 * c.yaw_accel, 0.9 * c.yaw_accel - sz * tl.roll_accel);
        tl.yaw_rate = std::max(0.3 * c.yaw_rate, c.yaw_rate - sz * tl.rate_budget);
      }
    }
    set_turn_trig(nd.turn_angle, &tl);
    return tl;
  };

  // Corners: coordinated turn or stop (reversals, vertical legs, no room).
  for (int k = 1; k + 1 < K; ++k) {
    if (!full_build_ && !node_dirty_[k]) continue;  // designed by an earlier attempt, unchanged
    node_dirty_[k] = 0;
    ++corners_designed_;
    Node& nd = nodes_[k];
    const Vec3& u = legs_[k - 1].h;
    const Vec3& hn = legs_[k].h;
    const double cosd = std::clamp(u.dot(hn), -1.0, 1.0);
    nd.turn_angle = std::acos(cosd);
    nd.stop = nd.forced_stop || nd.turn_angle > options_.max_turn_angle_rad || legs_[k - 1].vertical ||
              legs_[k].vertical;
    const Vec3 wv = hn - cosd * u;
    if (wv.norm() < 1e-12) nd.stop = true;
    if (nd.stop) continue;
    nd.w = wv.normalized();
    // The heading sweeps the arc u -> hn; keep it out of the vertical cone.
    const double th_star = std::atan2(nd.w.z(), u.z());
    const double amp = std::hypot(u.z(), nd.w.z());
    double zmax = std::max(u.z(), hn.z()), zmin = std::min(u.z(), hn.z());
    if (th_star >= 0.0 && th_star <= nd.turn_angle) zmax = amp;
    const double th_neg = std::atan2(-nd.w.z(), -u.z());
    if (th_neg >= 0.0 && th_neg <= nd.turn_angle) zmin = -amp;
    if (std::max(zmax, -zmin) > std::cos(options_.vertical_cone_rad)) {
      nd.stop = true;
      continue;
    }
    double l_max = options_.corner_fraction * std::min(legs_[k - 1].d, legs_[k].d);
    if (obstacles_ != nullptr) {
      int shrinks = 0;
      while (!obstacles_->triangle_free(nd.p - l_max * u, nd.p, nd.p + l_max * hn) && shrinks < 10) {
        l_max *= 0.5;
        ++shrinks;
      }
      if (shrinks == 10) {
        nd.stop = true;
        continue;
      }
    }
    nd.l_max = l_max;
    {
      Vec3 qs[4];
      const int nq = corner_offsets(k, qs);
      nd.an_max = kInf;
      for (int i = 0; i < nq; ++i)
        nd.an_max = std::min(nd.an_max, turn_normal_accel(u, nd.w, nd.turn_angle, qs[i], c));
    }
    const TurnLimits tl = corner_limits(nd);
    if (!(tl.bank_cap > 1e-3) || !(tl.rate_budget > 0.05 * c.rate)) {
      nd.stop = true;
      continue;
    }
    // Street grids repeat corners: a previous corner with the same turn angle, room and
    // bank scale (hence the same turn limits) has the same fastest fitting turn.
    int same = -1;
    // (The 16 corners before it: a bounded search keeps the build linear in the route length.)
    for (int j = std::max(1, k - 16); j < k && same < 0; ++j) {
      const Node& o = nodes_[j];
      if (!o.stop && o.turn_angle == nd.turn_angle && o.l_max == l_max && o.bank_scale == nd.bank_scale &&
          o.an_max == nd.an_max && corner_cap(j) == corner_cap(k))
        same = j;
    }
    if (same > 0) {
      nd.v_turn_max = nodes_[same].v_turn_max;
      nd.shape = nodes_[same].shape;
    } else {
      nd.v_turn_max = max_turn_speed(nd.turn_angle, l_max, corner_cap(k) * (1.0 - m), tl, &nd.shape);
    }
    if (nd.v_turn_max < 0.1) nd.stop = true;
  }

  // Corner speeds: forward and backward passes so that no straight part needs a
  // velocity reversal (ERRATA 7, with the jerk-limited stopping distance).
  for (int k = 0; k + 1 < K; ++k) {
    Leg& lg = legs_[k];
    leg_limits(leg_lims(k), c, dist, lg.h, 0.0, 0.0, &lg.a_lim, &lg.j_lim, &lg.s_lim);
    lg.a_lim *= lg.accel_scale;
    lg.j_lim *= lg.accel_scale;
    lg.s_lim *= lg.accel_scale;
    if (!(lg.a_lim > 1e-3) || !(lg.j_lim > 1e-3)) {
      LegBinding why;
      double a_raw, j_raw, s_raw;
      leg_limits(leg_lims(k), c, dist, lg.h, 0.0, 0.0, &a_raw, &j_raw, &s_raw, &why);
      const bool accel = !(lg.a_lim > 1e-3);
      char name[kNameSize];
      leg_name(k, name);
      *status = Status::make(StatusCode::kInfeasible,
                             "%s: %s leaves %.3g %s of %s authority (at least 0.001 needed) under the "
                             "limits and the disturbance estimate",
                             limit_field(accel ? why.accel : why.jerk), name, accel ? lg.a_lim : lg.j_lim,
                             accel ? "m/s^2" : "m/s^3", accel ? "acceleration" : "jerk");
      return Outcome::kFail;
    }
  }
  auto turn_at = [&](int k) { return k > 0 && k + 1 < K && !nodes_[k].stop; };
  auto straight_len = [&](int k) {
    double len = legs_[k].d;
    if (turn_at(k)) len -= nodes_[k].l_max;
    if (turn_at(k + 1)) len -= nodes_[k + 1].l_max;
    return std::max(0.0, len);
  };
  const double start_speed = speed_[0];
  for (int k = 1; k < K; ++k) speed_[k] = turn_at(k) ? std::min(nodes_[k].v_turn_max, corner_cap(k)) : 0.0;
  for (int k = K - 2; k >= 1; --k)
    speed_[k] = std::min(speed_[k], snap_reach_speed(speed_[k + 1], straight_len(k), legs_[k].a_lim,
                                                     legs_[k].j_lim, legs_[k].s_lim));
  for (int k = 0; k + 1 < K; ++k) {
    const double v_from = k == 0 ? std::max(0.0, start_speed) : speed_[k];
    speed_[k + 1] = std::min(speed_[k + 1], snap_reach_speed(v_from, straight_len(k), legs_[k].a_lim,
                                                             legs_[k].j_lim, legs_[k].s_lim));
  }
  speed_[0] = start_speed;
  // The first leg to emit: every leg before it has the inputs of the last build (its entry
  // and exit speeds, its limits, the turn after it), so it would come out the same.
  int k0 = 0;
  if (!full_build_) {
    k0 = std::min(std::max(0, dirty_leg_), emitted_legs_);
    for (int k = 1; k < K && k - 1 < k0; ++k)
      if (speed_[k] != prev_speed_[k]) k0 = std::min(k0, k - 1);
    k0 = std::max(0, k0);
  }
  for (int k = 0; k < K; ++k) prev_speed_[k] = speed_[k];
  full_build_ = false;
  dirty_leg_ = K;

  // Segments in time order.
  double t = 0.0;
  Vec3 prev_ev = horizontal_heading(start_yaw_);
  if (k0 == 0) {
    out->clear();
    out->set_disturbance(dist);
    PassedWaypoint pw;
    pw.position_m = start_.position_m;
    pw.kind = WaypointKind::kStart;
    // Not skipped means the start is at waypoints[0] (also when a moving start joins the
    // line from there: fuzz reproducer tests/fuzz/corpus/planner/repro-moving-start-at-w0).
    pw.source_index = first_src_skipped_ < 0 ? 0 : -1;
    pw.time_s = 0.0;
    out->push_passed(pw);
    if (first_src_skipped_ >= 0) {
      PassedWaypoint sk;
      sk.position_m = skipped_start_;
      sk.source_index = first_src_skipped_;
      out->push_skipped(sk);
    }
    prev_ev = horizontal_heading(start_yaw_);
    if (has_lateral_) {
      out->push_segment(lateral_);
      t = lateral_.t1_s;
      prev_ev = lateral_.dir;
      PassedWaypoint j;
      j.position_m = lateral_.end_m;
      j.time_s = t;
      j.kind = nodes_[0].source >= 0 ? WaypointKind::kOriginal : WaypointKind::kJoin;
      j.source_index = nodes_[0].source;
      out->push_passed(j);
    } else if (start_moving_ && K > 1) {
      prev_ev = legs_[0].vertical ? horizontal_heading(start_yaw_) : legs_[0].h;
    }
  }
  Vec3 entry = nodes_[0].p;
  double v_entry = speed_[0];
  double a_entry = start_accel_;
  double entry_offset = 0.0;  // distance of the entry from node k along the leg
  if (k0 > 0) {
    const Resume& r = resume_[k0];
    out->truncate(r.segments, r.passed, r.skipped);
    t = r.t, v_entry = r.v_entry, a_entry = r.a_entry, entry_offset = r.entry_offset;
    entry = r.entry, prev_ev = r.prev_ev;
  }
  for (int k = k0; k + 1 < K; ++k) {
    Resume& r = resume_[k];
    r.segments = out->segment_count(), r.passed = out->passed_count(), r.skipped = out->skipped_count();
    r.t = t, r.v_entry = v_entry, r.a_entry = a_entry, r.entry_offset = entry_offset;
    r.entry = entry, r.prev_ev = prev_ev;
    emitted_legs_ = k;
    const Leg& lg = legs_[k];
    const Vec3 ev_leg = lg.vertical ? horizontal_heading(yaw_of(prev_ev)) : lg.h;
    if (v_entry == 0.0 && a_entry == 0.0 && (prev_ev - ev_leg).norm() > 1e-9) {
      // Stop, yaw in place, go.
      Segment hs;
      bool hover_ok = false;
      for (double scale : {1.0 - 1e-3, 0.95, 0.8, 0.6, 0.4}) {
        hs = hover_toward(entry, prev_ev, ev_leg, t, dist, limits_, m, scale);
        if ((hover_ok = verify_uniform(hs, dist, c, 16))) break;
      }
      if (!hover_ok) {
        char name[kNameSize];
        node_name("hover_yaw at", k, name);
        const LimitUse u = explain_segment(
            hs, dist, c, KinematicCaps{limits_.max_speed_mps, limits_.max_accel_mps2, limits_.max_jerk_mps3});
        *status = refusal(u, name, limits_, m);
        return Outcome::kFail;
      }
      if (!out->push_segment(hs)) goto full;
      t = hs.t1_s;
    }
    {
      const bool turn_next = turn_at(k + 1);
      Vec3 exit = nodes_[k + 1].p;
      const double v_exit = turn_next ? speed_[k + 1] : 0.0;
      // The turn after this leg is built in the planner's scratch segment (no per-leg
      // construction and copies of the large turn shape); only its turn fields and the
      // ones set below are ever written, the rest keep their defaults.
      Segment& ts = turn_seg_;
      TurnShape& shape = turn_shape_;  // push_segment copies it into the trajectory's turn pool
      ts.turn = &shape;
      if (turn_next) {
        const Node& nd = nodes_[k + 1];
        // The turn at the largest fitting speed was designed by max_turn_speed already.
        const bool cached = v_exit == nd.v_turn_max && nd.shape.speed_mps == v_exit;
        if (cached) shape = nd.shape;
        if ((!cached && !design_turn(nd.turn_angle, v_exit, corner_limits(nd), &shape)) ||
            shape.corner_distance_m > nd.l_max * (1.0 + 1e-9)) {
          *which = k + 1;
          return Outcome::kRetryTurn;
        }
        shape.u = lg.h;
        shape.w = nd.w;
        exit = nd.p - shape.corner_distance_m * lg.h;
      }
      const double len = (exit - entry).norm();
      if (len > 1e-9) {
        Segment& seg = leg_seg_;  // scratch as turn_seg_: solve_straight sets the leg's fields
        seg.heading = lg.vertical ? HeadingMode::kYawProfile : HeadingMode::kLegDirection;
        seg.yaw0_rad = yaw_of(ev_leg);
        const Vec3 dir = (exit - entry) / len;
        char name[kNameSize];
        leg_name(k, name);
        ++legs_solved_;
        *status = solve_straight(leg_lims(k), options_, entry, dir, len, v_entry, a_entry, v_exit, t, dist,
                                 lg.a_lim, lg.j_lim, lg.s_lim, name, &seg);
        if (!status->is_ok()) {
          *which = k;
          return Outcome::kRetryLeg;
        }
        seg.end_m = exit;
        if (!out->push_segment(seg)) goto full;
        // Collinear waypoints merged into this leg: passed at s(t) = their distance.
        // (merged_leg_ is sorted: the ones of leg k are a contiguous run.)
        const int first_merged =
            static_cast<int>(std::lower_bound(merged_leg_.begin(), merged_leg_.begin() + merged_count_, k) -
                             merged_leg_.begin());
        for (int i = first_merged; i < merged_count_ && merged_leg_[i] == k; ++i) {
          PassedWaypoint mw;
          mw.position_m = nodes_[k].p + merged_s_[i] * lg.h;
          mw.source_index = merged_src_[i];
          const double s_local = merged_s_[i] - entry_offset;
          if (s_local < 0.0 || s_local > len) {
            out->push_skipped(mw);
            continue;
          }
          double lo = 0.0, hi = seg.duration(), x[4];
          for (int it = 0; it < 60; ++it) {
            const double mid = 0.5 * (lo + hi);
            seg.profile.eval(mid, x);
            if (x[0] < s_local)
              lo = mid;
            else
              hi = mid;
          }
          mw.time_s = seg.t0_s + hi;
          out->push_passed(mw);
        }
        t = seg.t1_s;
      } else if (v_entry != v_exit) {
        *which = k;
        char name[kNameSize];
        leg_name(k, name);
        *status =
            Status::make(StatusCode::kInfeasible, "%s: no room for the speed change between its turns", name);
        return Outcome::kRetryLeg;
      }
      if (!turn_next) {
        PassedWaypoint w;
        w.position_m = nodes_[k + 1].p;
        w.time_s = t;
        w.source_index = nodes_[k + 1].source;
        out->push_passed(w);
        v_entry = 0.0;
        entry = nodes_[k + 1].p;
        entry_offset = 0.0;
        if (!lg.vertical)
          prev_ev = lg.h;
        else
          prev_ev = ev_leg;
      } else {
        const Node& nd = nodes_[k + 1];
        ts.kind = SegmentKind::kTurn;
        ts.heading = HeadingMode::kVelocity;
        ts.dir = lg.h;
        ts.start_m = exit;
        ts.end_m = nd.p + shape.corner_distance_m * legs_[k + 1].h;
        ts.t0_s = t;
        ts.t1_s = t + 2.0 * shape.half_s;
        if (!verify_turn(ts, dist, c)) {
          *which = k + 1;
          return Outcome::kRetryTurn;
        }
        finalize_turn_positions(&shape);  // sampling only (the checks skip positions)
        if (!out->push_segment(ts)) goto full;
        PassedWaypoint w;
        w.source_index = nd.source;
        w.position_m = ts.start_m;
        w.time_s = ts.t0_s;
        w.kind = WaypointKind::kTurnEntry;
        out->push_passed(w);
        w.position_m = ts.end_m;
        w.time_s = ts.t1_s;
        w.kind = WaypointKind::kTurnExit;
        out->push_passed(w);
        PassedWaypoint corner;
        corner.position_m = nd.p;
        corner.source_index = nd.source;
        corner.time_s = 0.5 * (ts.t0_s + ts.t1_s);
        out->push_skipped(corner);
        t = ts.t1_s;
        entry = ts.end_m;
        entry_offset = shape.corner_distance_m;
        v_entry = v_exit;
        prev_ev = legs_[k + 1].h;
      }
      a_entry = 0.0;
    }
  }
  if (out->segment_count() == 0) {
    // Already at the only remaining waypoint: a zero-length hold.
    Segment hs = hover_segment(entry, prev_ev, prev_ev, t, limits_, m);
    if (!out->push_segment(hs)) goto full;
  }
  *status = Status::ok();
  return Outcome::kOk;
full:
  *status = Status::make(StatusCode::kInvalidInput, "trajectory capacity exceeded");
  return Outcome::kFail;
}

}  // namespace urbanflight
