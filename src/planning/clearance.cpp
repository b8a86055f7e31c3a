// Whole-trajectory clearance: covering sets per segment and the swept tests
// (include/urbanflight/planning/clearance.hpp, docs/planner.md "Obstacle clearance").
#include "urbanflight/planning/clearance.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace urbanflight {

namespace {

constexpr int kDegree = 5;
constexpr double kBinom[6][6] = {{1, 0, 0, 0, 0, 0}, {1, 1, 0, 0, 0, 0}, {1, 2, 1, 0, 0, 0},
                                 {1, 3, 3, 1, 0, 0}, {1, 4, 6, 4, 1, 0}, {1, 5, 10, 10, 5, 1}};

// Range enclosure of p(tau) = sum c[k] tau^k over tau in [a, a + h]: the coefficients of
// q(u) = p(a + h u) in the Bernstein basis of degree 5 on [0, 1] bound q (convex hull
// property). *lo, *hi are widened by a rounding allowance.
void bernstein_range(const double c[6], double a, double h, double* lo, double* hi, double* end_lo = nullptr,
                     double* end_hi = nullptr) noexcept {
  double q[6];
  double hp = 1.0;
  for (int j = 0; j <= kDegree; ++j) {
    double s = 0.0, ap = 1.0;
    for (int k = j; k <= kDegree; ++k) {
      s += kBinom[k][j] * c[k] * ap;
      ap *= a;
    }
    q[j] = s * hp;
    hp *= h;
  }
  double mn = 0.0, mx = 0.0, scale = 0.0;
  for (int i = 0; i <= kDegree; ++i) {
    double b = 0.0;
    for (int k = 0; k <= i; ++k) b += kBinom[i][k] / kBinom[kDegree][k] * q[k];
    if (i == 0 || b < mn) mn = b;
    if (i == 0 || b > mx) mx = b;
    if (i == 0 && end_lo != nullptr) *end_lo = b;
    if (i == kDegree && end_hi != nullptr) *end_hi = b;
    scale = std::max(scale, std::abs(b));
  }
  for (double v : q) scale = std::max(scale, std::abs(v));
  const double slack = 1e-12 * scale + 1e-12;
  *lo = mn - slack;
  *hi = mx + slack;
}

// Bernstein range over [a, a + h], bisected (to depth) where the enclosure is wider than
// the hull of the end values by more than tol: a tight, still rigorous, bound.
void tight_range(const double c[6], double a, double h, double tol, int depth, double* lo,
                 double* hi) noexcept {
  double l, u, e0, e1;
  bernstein_range(c, a, h, &l, &u, &e0, &e1);
  if (depth <= 0 || (l >= std::min(e0, e1) - tol && u <= std::max(e0, e1) + tol)) {
    *lo = l;
    *hi = u;
    return;
  }
  double l1, u1, l2, u2;
  tight_range(c, a, 0.5 * h, tol, depth - 1, &l1, &u1);
  tight_range(c, a + 0.5 * h, 0.5 * h, tol, depth - 1, &l2, &u2);
  *lo = std::min(l1, l2);
  *hi = std::max(u1, u2);
}

int piece_count(double extent_m, double piece_m) noexcept {
  const double n = std::ceil(extent_m / piece_m);
  if (!(n >= 1.0)) return 1;
  return n > kMaxPiecesPerSegment ? kMaxPiecesPerSegment : int(n);
}

bool blocked(ClearanceReport* r, const Segment& s, double t_local, const Vec3& p,
             const Vec3& obstacle) noexcept {
  if (r != nullptr) {
    r->clear = false;
    r->kind = s.kind;
    r->time_s = s.t0_s + t_local;
    r->path_m = p;
    r->obstacle_m = obstacle;
  }
  return false;
}

bool straight_clear(const Segment& s, const ObstacleQuery& q, ClearanceReport* r) noexcept {
  // s(t) over all pieces; the path is start + s dir for s in that range.
  double s_lo = 0.0, s_hi = 0.0;
  const Profile1D& prof = s.profile;
  for (int i = 0; i < prof.count; ++i) {
    double lo, hi;
    tight_range(prof.pieces[i].c, 0.0, prof.pieces[i].duration_s, 1e-6, 12, &lo, &hi);
    s_lo = i == 0 ? lo : std::min(s_lo, lo);
    s_hi = i == 0 ? hi : std::max(s_hi, hi);
  }
  const Vec3 a = s.start_m + s_lo * s.dir, b = s.start_m + s_hi * s.dir;
  Vec3 obstacle = Vec3::Zero();
  if (r != nullptr) ++r->swept_tests;
  if (q.swept_segment_free(a, b, &obstacle)) return true;
  // Where along the leg: the point of the segment nearest the obstacle's column.
  const Vec3 d = b - a;
  const double dd = d.head<2>().squaredNorm();
  const double lam = dd > 0.0 ? std::clamp((obstacle - a).head<2>().dot(d.head<2>()) / dd, 0.0, 1.0) : 0.0;
  const Vec3 p = a + lam * d;
  // Time of that point (s(t) monotone on a leg that does not reverse; else the start).
  double t_hit = 0.0;
  const double s_hit = s_lo + lam * (s_hi - s_lo);
  double x[4];
  double lo = 0.0, hi = s.duration();
  prof.eval(hi, x);
  if (x[0] >= s_hit) {
    for (int it = 0; it < 50; ++it) {
      const double mid = 0.5 * (lo + hi);
      prof.eval(mid, x);
      (x[0] < s_hit ? lo : hi) = mid;
    }
    t_hit = hi;
  }
  return blocked(r, s, t_hit, p, obstacle);
}

bool lateral_clear(const Segment& s, const ObstacleQuery& q, double piece_m, ClearanceReport* r) noexcept {
  const double T = s.duration();
  Vec3 lo, hi;
  for (int i = 0; i < 3; ++i) bernstein_range(s.axis[i].c, 0.0, T, &lo[i], &hi[i]);
  const int n = piece_count((hi - lo).norm(), piece_m);
  const double h = T / n;
  for (int k = 0; k < n; ++k) {
    for (int i = 0; i < 3; ++i) bernstein_range(s.axis[i].c, k * h, h, &lo[i], &hi[i]);
    Vec3 obstacle = Vec3::Zero();
    if (r != nullptr) ++r->swept_tests;
    if (!q.box_free(s.start_m + lo, s.start_m + hi, &obstacle))
      return blocked(r, s, k * h, s.start_m + 0.5 * (lo + hi), obstacle);
  }
  return true;
}

// Largest |theta'| of a turn: the Bernstein bound of each bank-in heading piece's
// derivative, and the arc rate (the second half mirrors the first).
double max_heading_rate(const TurnShape& ts) noexcept {
  double m = std::abs(ts.arc_rate_radps);
  const double dk = ts.bank.t3 / kTurnKnots;
  if (ts.bank.t3 > 0.0) {
    for (int k = 0; k < kTurnKnots; ++k) {
      double d[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
      for (int j = 0; j < kDegree; ++j) d[j] = (j + 1) * ts.theta[k].c[j + 1];
      double lo, hi;
      bernstein_range(d, 0.0, dk, &lo, &hi);
      m = std::max({m, std::abs(lo), std::abs(hi)});
    }
  }
  return m;
}

bool turn_clear(const Segment& s, const ObstacleQuery& q, double piece_m, ClearanceReport* r) noexcept {
  const double D = s.duration();
  const double v = s.turn->speed_mps;
  const double accel = v * max_heading_rate(*s.turn);  // |p''| = v |theta'| at constant speed
  const int n = piece_count(v * D, piece_m);
  const double h = D / n;
  const double dev = accel * h * h / 8.0 + kTurnPositionSlack_m;  // chord deviation bound
  if (!std::isfinite(dev)) return blocked(r, s, 0.0, s.start_m, s.start_m);
  const Vec3 grow = Vec3::Constant(dev);
  Kinematics k0, k1;
  segment_kinematics(s, 0.0, &k0);
  for (int k = 0; k < n; ++k) {
    segment_kinematics(s, k + 1 == n ? D : (k + 1) * h, &k1);
    const Vec3 lo = k0.p.cwiseMin(k1.p) - grow, hi = k0.p.cwiseMax(k1.p) + grow;
    Vec3 obstacle = Vec3::Zero();
    if (r != nullptr) ++r->swept_tests;
    if (!q.box_free(lo, hi, &obstacle)) return blocked(r, s, k * h, k0.p, obstacle);
    k0 = k1;
  }
  return true;
}

int print_point(char* buf, int cap, int source, WaypointKind kind) noexcept {
  if (source >= 0) return std::snprintf(buf, std::size_t(cap), "waypoints[%d]", source);
  return std::snprintf(buf, std::size_t(cap), "%s",
                       kind == WaypointKind::kJoin ? "the join point" : "the start");
}

}  // namespace

bool segment_clear(const Segment& s, const ObstacleQuery& q, ClearanceReport* report) noexcept {
  const double piece_m = std::max(1e-3, q.swept_piece_m());
  switch (s.kind) {
    case SegmentKind::kStraight:
      return straight_clear(s, q, report);
    case SegmentKind::kHoverYaw: {
      Vec3 obstacle = Vec3::Zero();
      if (report != nullptr) ++report->swept_tests;
      return q.swept_segment_free(s.start_m, s.start_m, &obstacle) ||
             blocked(report, s, 0.0, s.start_m, obstacle);
    }
    case SegmentKind::kLateralCorrection:
      return lateral_clear(s, q, piece_m, report);
    case SegmentKind::kTurn:
      return turn_clear(s, q, piece_m, report);
  }
  return blocked(report, s, 0.0, s.start_m, s.start_m);
}

Status check_clearance(const Trajectory& t, const ObstacleQuery* q, ClearanceReport* report) noexcept {
  ClearanceReport local;
  ClearanceReport* r = report != nullptr ? report : &local;
  *r = ClearanceReport{};
  if (q == nullptr || !q->supports_swept()) return Status::ok();
  for (int i = 0; i < t.segment_count(); ++i) {
    const Segment& s = t.segment(i);
    if (segment_clear(s, *q, r)) continue;
    r->segment_index = i;
    // The passed points around the segment name the leg: the latest at or before its
    // start, the earliest at or after its end (merged points are pushed out of order).
    double t_from = -1e300, t_to = 1e300;
    for (int k = 0; k < t.passed_count(); ++k) {
      const PassedWaypoint& w = t.passed(k);
      if (w.time_s <= s.t0_s + 1e-9 && w.time_s >= t_from) {
        t_from = w.time_s;
        r->from_waypoint = w.source_index;
        r->from_kind = w.kind;
      }
      if (w.time_s >= s.t1_s - 1e-9 && w.time_s < t_to) {
        t_to = w.time_s;
        r->to_waypoint = w.source_index;
        r->to_kind = w.kind;
      }
    }
    char from[32], to[32], leg[96];
    print_point(from, sizeof from, r->from_waypoint, r->from_kind);
    print_point(to, sizeof to, r->to_waypoint, r->to_kind);
    if (s.kind == SegmentKind::kTurn)
      std::snprintf(leg, sizeof leg, "the turn at %s", from);
    else
      std::snprintf(leg, sizeof leg, "leg %s -> %s", from, to);
    return Status::make(StatusCode::kInfeasible,
                        "clearance: %s (segment %d, %s, t = %.2f s) is blocked: the path at "
                        "(%.1f, %.1f, %.1f) m meets the inflated occupancy at (%.1f, %.1f, %.1f) m",
                        leg, i, to_string(s.kind), r->time_s, r->path_m.x(), r->path_m.y(), r->path_m.z(),
                        r->obstacle_m.x(), r->obstacle_m.y(), r->obstacle_m.z());
  }
  return Status::ok();
}

}  // namespace urbanflight
