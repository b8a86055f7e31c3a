#include "urbanflight/environment/city.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace urbanflight {

namespace {

double cross2(const Vec2& a, const Vec2& b) noexcept { return a.x() * b.y() - a.y() * b.x(); }

// Squared distance from p to the segment [a, b].
double point_segment_dist2(const Vec2& p, const Vec2& a, const Vec2& b) noexcept {
  const Vec2 ab = b - a;
  const double l2 = ab.squaredNorm();
  const double t = l2 > 0.0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).squaredNorm();
}

// Squared distance from p to the closed rectangle [lo, hi].
double point_rect_dist2(const Vec2& p, const Vec2& lo, const Vec2& hi) noexcept {
  const double dx = std::max({lo.x() - p.x(), 0.0, p.x() - hi.x()});
  const double dy = std::max({lo.y() - p.y(), 0.0, p.y() - hi.y()});
  return dx * dx + dy * dy;
}

// Whether the segment [a, b] meets the closed rectangle [lo, hi] (Liang-Barsky clip).
bool segment_meets_rect(const Vec2& a, const Vec2& b, const Vec2& lo, const Vec2& hi) noexcept {
  double t0 = 0.0, t1 = 1.0;
  const Vec2 d = b - a;
  for (int k = 0; k < 2; ++k) {
    if (d[k] == 0.0) {
      if (a[k] < lo[k] || a[k] > hi[k]) return false;
      continue;
    }
    double ta = (lo[k] - a[k]) / d[k], tb = (hi[k] - a[k]) / d[k];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

// Calls f(a, b) for every edge of every ring of the footprint.
template <class F>
void for_each_edge(const Building& b, F&& f) noexcept {
  auto ring = [&f](const std::vector<Vec2>& r) {
    const std::size_t n = r.size();
    for (std::size_t i = 0; i < n; ++i) f(r[i], r[(i + 1) % n]);
  };
  ring(b.outer_xy_m);
  for (const auto& h : b.holes_xy_m) ring(h);
}

Status validate_ring(const std::vector<Vec2>& r, const char* name) noexcept {
  if (r.size() < 3)
    return Status::make(StatusCode::kInvalidInput, "%s: has %zu vertices, needs at least 3", name, r.size());
  double area2 = 0.0;
  for (std::size_t i = 0; i < r.size(); ++i) {
    if (!all_finite(r[i]))
      return Status::make(StatusCode::kInvalidInput, "%s[%zu] = (%g, %g): must be finite", name, i, r[i].x(),
                          r[i].y());
    area2 += cross2(r[i], r[(i + 1) % r.size()]);
  }
  if (!(std::abs(area2) > 0.0)) return Status::make(StatusCode::kInvalidInput, "%s: encloses no area", name);
  return Status::ok();
}

}  // namespace

Status Building::validate() const noexcept {
  if (is_polygon()) {
    URBANFLIGHT_RETURN_IF_ERROR(validate_ring(outer_xy_m, "outer_xy_m"));
    for (std::size_t k = 0; k < holes_xy_m.size(); ++k) {
      const Status s = validate_ring(holes_xy_m[k], "hole");
      if (!s.is_ok()) return Status::make(StatusCode::kInvalidInput, "holes_xy_m[%zu].%s", k, s.message());
    }
  } else {
    if (!all_finite(centre_xy_m))
      return Status::invalid("centre_xy_m", centre_xy_m.x() + centre_xy_m.y(), "must be finite");
    URBANFLIGHT_RETURN_IF_ERROR(require_positive("half_size_xy_m.x", half_size_xy_m.x()));
    URBANFLIGHT_RETURN_IF_ERROR(require_positive("half_size_xy_m.y", half_size_xy_m.y()));
    if (!holes_xy_m.empty())
      return Status::make(StatusCode::kInvalidInput,
                          "holes_xy_m: a box building has no holes (give outer_xy_m)");
  }
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("height_m", height_m));
  if (!std::isfinite(min_height_m) || min_height_m < 0.0 || min_height_m >= height_m)
    return Status::invalid("min_height_m", min_height_m, "must be finite, >= 0 and below height_m");
  return Status::ok();
}

bool Building::footprint_contains(double x, double y) const noexcept {
  if (!is_polygon())
    return std::abs(x - centre_xy_m.x()) <= half_size_xy_m.x() &&
           std::abs(y - centre_xy_m.y()) <= half_size_xy_m.y();
  // Even-odd crossing number over all rings (holes toggle back to outside);
  // a point on an edge counts as inside.
  const Vec2 p(x, y);
  bool inside = false, on_edge = false;
  for_each_edge(*this, [&](const Vec2& a, const Vec2& b) {
    if (point_segment_dist2(p, a, b) == 0.0) on_edge = true;
    if ((a.y() > y) != (b.y() > y)) {
      const double xc = a.x() + (y - a.y()) * (b.x() - a.x()) / (b.y() - a.y());
      if (x < xc) inside = !inside;
    }
  });
  return inside || on_edge;
}

double Building::footprint_distance_m(double x, double y) const noexcept {
  if (!is_polygon()) {
    const double dx = std::max(std::abs(x - centre_xy_m.x()) - half_size_xy_m.x(), 0.0);
    const double dy = std::max(std::abs(y - centre_xy_m.y()) - half_size_xy_m.y(), 0.0);
    return std::hypot(dx, dy);
  }
  if (footprint_contains(x, y)) return 0.0;
  const Vec2 p(x, y);
  double best2 = std::numeric_limits<double>::infinity();
  for_each_edge(*this,
                [&](const Vec2& a, const Vec2& b) { best2 = std::min(best2, point_segment_dist2(p, a, b)); });
  return std::sqrt(best2);
}

double Building::footprint_rect_distance_m(const Vec2& lo, const Vec2& hi) const noexcept {
  if (!is_polygon()) {
    const Vec2 blo = centre_xy_m - half_size_xy_m, bhi = centre_xy_m + half_size_xy_m;
    const double dx = std::max({blo.x() - hi.x(), 0.0, lo.x() - bhi.x()});
    const double dy = std::max({blo.y() - hi.y(), 0.0, lo.y() - bhi.y()});
    return std::hypot(dx, dy);
  }
  // Touching: an edge meets the rectangle, or the rectangle lies inside the
  // footprint (its centre is inside and no edge crosses it).
  bool touches = false;
  for_each_edge(*this,
                [&](const Vec2& a, const Vec2& b) { touches = touches || segment_meets_rect(a, b, lo, hi); });
  const Vec2 mid = 0.5 * (lo + hi);
  if (touches || footprint_contains(mid.x(), mid.y())) return 0.0;
  // Apart: the distance of two disjoint convex sets (rectangle, edge) is
  // attained at a vertex of one of them.
  const Vec2 corners[4] = {lo, Vec2(hi.x(), lo.y()), hi, Vec2(lo.x(), hi.y())};
  double best2 = std::numeric_limits<double>::infinity();
  for_each_edge(*this, [&](const Vec2& a, const Vec2& b) {
    best2 = std::min({best2, point_rect_dist2(a, lo, hi), point_rect_dist2(b, lo, hi)});
    for (const Vec2& c : corners) best2 = std::min(best2, point_segment_dist2(c, a, b));
  });
  return std::sqrt(best2);
}

Status City::create(std::vector<Building> buildings, City* out) {
  for (std::size_t i = 0; i < buildings.size(); ++i) {
    const Status s = buildings[i].validate();
    if (!s.is_ok()) return Status::make(StatusCode::kInvalidInput, "buildings[%zu].%s", i, s.message());
  }
  for (Building& b : buildings) {
    if (!b.is_polygon()) continue;
    Vec2 lo = b.outer_xy_m.front(), hi = lo;
    for (const Vec2& v : b.outer_xy_m) {
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
    b.centre_xy_m = 0.5 * (lo + hi);
    b.half_size_xy_m = 0.5 * (hi - lo);
  }
  City c;
  c.buildings_ = std::move(buildings);
  if (!c.buildings_.empty()) {
    c.bounds_.min_xy_m = Vec2::Constant(std::numeric_limits<double>::infinity());
    c.bounds_.max_xy_m = -c.bounds_.min_xy_m;
    for (const Building& b : c.buildings_) {
      c.bounds_.min_xy_m = c.bounds_.min_xy_m.cwiseMin(b.centre_xy_m - b.half_size_xy_m);
      c.bounds_.max_xy_m = c.bounds_.max_xy_m.cwiseMax(b.centre_xy_m + b.half_size_xy_m);
      c.bounds_.max_height_m = std::max(c.bounds_.max_height_m, b.height_m);
    }
  }
  *out = std::move(c);
  return Status::ok();
}

namespace {

// Fixed 64-bit LCG (Knuth MMIX constants): the default city must not depend on
// the standard library's distributions.
struct Lcg {
  std::uint64_t state;
  double uniform() noexcept {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(state >> 11) * 0x1.0p-53;
  }
};

}  // namespace

City City::default_city() {
  // 5 x 5 blocks on an 80 m pitch (centres -160 ... 160). Each block is at most
  // 60 m square and shrinks by up to 2 m per side, so streets are 16-24 m wide
  // and their centre lines are x, y = +-40, +-120 (docs/wind.md).
  constexpr int kBlocks = 5;
  constexpr double kPitch_m = 80.0;
  constexpr double kBlockHalf_m = 30.0;
  constexpr double kGap_m = 4.0;  // passage between buildings of one block
  Lcg rng{0x5EEDC17EULL};
  std::vector<Building> out;
  for (int i = 0; i < kBlocks; ++i) {
    for (int j = 0; j < kBlocks; ++j) {
      const double cx = (i - 2) * kPitch_m;
      const double cy = (j - 2) * kPitch_m;
      const double shrink_x = 2.0 * rng.uniform();
      const double shrink_y = 2.0 * rng.uniform();
      const double layout = rng.uniform();
      // Open squares: the central block and one to the north-west.
      if ((i == 2 && j == 2) || (i == 1 && j == 3)) continue;
      const double hx = kBlockHalf_m - shrink_x;
      const double hy = kBlockHalf_m - shrink_y;
      auto height = [&rng]() {
        const double u = rng.uniform();
        return 10.0 + 50.0 * u * u;  // 10-60 m, most buildings low
      };
      if (layout < 0.3) {  // one large building
        out.push_back({Vec2(cx, cy), Vec2(hx, hy), height()});
      } else if (layout < 0.6) {  // two slabs split along x
        const double w = 0.5 * (hx - 0.5 * kGap_m);
        for (int s = -1; s <= 1; s += 2)
          out.push_back({Vec2(cx + s * (w + 0.5 * kGap_m), cy), Vec2(w, hy), height()});
      } else {  // four towers
        const double wx = 0.5 * (hx - 0.5 * kGap_m);
        const double wy = 0.5 * (hy - 0.5 * kGap_m);
        for (int sx = -1; sx <= 1; sx += 2)
          for (int sy = -1; sy <= 1; sy += 2)
            out.push_back(
                {Vec2(cx + sx * (wx + 0.5 * kGap_m), cy + sy * (wy + 0.5 * kGap_m)), Vec2(wx, wy), height()});
      }
    }
  }
  City c;
  (void)create(std::move(out), &c);  // valid by construction
  return c;
}

bool City::contains(const Vec3& p, double margin_m) const noexcept {
  for (const Building& b : buildings_) {
    if (p.z() > b.height_m + margin_m) continue;
    if (b.min_height_m > 0.0 && p.z() < b.min_height_m - margin_m) continue;
    if (!b.is_polygon()) {
      if (std::abs(p.x() - b.centre_xy_m.x()) <= b.half_size_xy_m.x() + margin_m &&
          std::abs(p.y() - b.centre_xy_m.y()) <= b.half_size_xy_m.y() + margin_m)
        return true;
    } else if (std::abs(p.x() - b.centre_xy_m.x()) <= b.half_size_xy_m.x() + margin_m &&
               std::abs(p.y() - b.centre_xy_m.y()) <= b.half_size_xy_m.y() + margin_m &&
               b.footprint_distance_m(p.x(), p.y()) <= margin_m) {
      return true;
    }
  }
  return false;
}

double City::height_at(double x_m, double y_m) const noexcept {
  double h = 0.0;
  for (const Building& b : buildings_)
    if (b.height_m > h && b.footprint_contains(x_m, y_m)) h = b.height_m;
  return h;
}

double City::distance_to_nearest_building(const Vec3& p) const noexcept {
  double best2 = std::numeric_limits<double>::infinity();
  for (const Building& b : buildings_) {
    // The solid is footprint x [min_height, height]: the distance splits into
    // a horizontal and a vertical part.
    const double dz =
        p.z() > b.height_m ? p.z() - b.height_m : (p.z() < b.min_height_m ? b.min_height_m - p.z() : 0.0);
    if (dz * dz >= best2) continue;
    // The bounding box is a lower bound of a polygon's distance: skip the edges when it is far.
    const double bx = std::max(std::abs(p.x() - b.centre_xy_m.x()) - b.half_size_xy_m.x(), 0.0);
    const double by = std::max(std::abs(p.y() - b.centre_xy_m.y()) - b.half_size_xy_m.y(), 0.0);
    if (b.is_polygon() && bx * bx + by * by + dz * dz >= best2) continue;
    const double dxy = b.footprint_distance_m(p.x(), p.y());
    best2 = std::min(best2, dxy * dxy + dz * dz);
  }
  return std::sqrt(best2);
}

}  // namespace urbanflight
