#include "urbanflight/environment/occupancy.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace urbanflight {

Status OccupancyParams::validate() const noexcept {
  if (!std::isfinite(resolution_m) || resolution_m <= 0.05 || resolution_m > 50.0)
    return Status::invalid("occupancy.resolution_m", resolution_m, "must be in (0.05, 50] m");
  URBANFLIGHT_RETURN_IF_ERROR(require_nonnegative("occupancy.inflation_m", inflation_m));
  URBANFLIGHT_RETURN_IF_ERROR(require_nonnegative("occupancy.ground_clearance_m", ground_clearance_m));
  if (!std::isfinite(ceiling_m) || ceiling_m <= ground_clearance_m)
    return Status::invalid("occupancy.ceiling_m", ceiling_m, "must be finite and above ground_clearance_m");
  URBANFLIGHT_RETURN_IF_ERROR(require_nonnegative("occupancy.map_margin_m", map_margin_m));
  return Status::ok();
}

Status OccupancyMap::build(const City& city, const OccupancyParams& params) {
  URBANFLIGHT_RETURN_IF_ERROR(params.validate());
  params_ = params;
  const CityBounds& b = city.bounds();
  const double r = params.resolution_m;
  const Vec2 lo = b.min_xy_m - Vec2::Constant(params.map_margin_m);
  const Vec2 hi = b.max_xy_m + Vec2::Constant(params.map_margin_m);
  const long nx = std::lround(std::ceil((hi.x() - lo.x()) / r));
  const long ny = std::lround(std::ceil((hi.y() - lo.y()) / r));
  if (nx < 1 || ny < 1 || nx * ny > 50'000'000L)
    return Status::make(StatusCode::kInvalidInput,
                        "occupancy.resolution_m = %g: gives a %ld x %ld map (at most 5e7 cells)", r, nx, ny);
  min_xy_ = lo;
  nx_ = int(nx);
  ny_ = int(ny);
  heights_.assign(std::size_t(nx) * std::size_t(ny), 0.0);
  // Box buildings: a cell is blocked if any point of it lies within the
  // inflation of the footprint; tested at the cell centre against inflation +
  // half the cell diagonal (a superset of the touching cells).
  // Polygon buildings: exactly the cells that the inflated polygon touches,
  // i.e. whose closed square is within inflation_m of the footprint.
  const double reach = params.inflation_m + 0.5 * std::sqrt(2.0) * r;
  for (const Building& bd : city.buildings()) {
    const double grow = bd.is_polygon() ? params.inflation_m : reach;
    const Vec2 bl = bd.centre_xy_m - bd.half_size_xy_m - Vec2::Constant(grow);
    const Vec2 bh = bd.centre_xy_m + bd.half_size_xy_m + Vec2::Constant(grow);
    const int pad = bd.is_polygon() ? 1 : 0;  // a cell whose edge lies on bl touches it
    const int i0 = std::max(0, int(std::floor((bl.x() - lo.x()) / r)) - pad);
    const int i1 = std::min(nx_ - 1, int(std::floor((bh.x() - lo.x()) / r)));
    const int j0 = std::max(0, int(std::floor((bl.y() - lo.y()) / r)) - pad);
    const int j1 = std::min(ny_ - 1, int(std::floor((bh.y() - lo.y()) / r)));
    const double top = bd.height_m + params.inflation_m;
    for (int i = i0; i <= i1; ++i) {
      const double x = lo.x() + (i + 0.5) * r;
      for (int j = j0; j <= j1; ++j) {
        const double y = lo.y() + (j + 0.5) * r;
        double& h = heights_[std::size_t(i) * std::size_t(ny_) + std::size_t(j)];
        if (h >= top) continue;
        const bool blocked = bd.is_polygon() ? bd.footprint_rect_distance_m(
                                                   lo + Vec2(i * r, j * r),
                                                   lo + Vec2((i + 1) * r, (j + 1) * r)) <= params.inflation_m
                                             : bd.footprint_distance_m(x, y) <= reach;
        if (blocked) h = top;
      }
    }
  }
  return Status::ok();
}

int OccupancyMap::cell_index(double x, double y) const noexcept {
  const double r = params_.resolution_m;
  const double fx = (x - min_xy_.x()) / r, fy = (y - min_xy_.y()) / r;
  if (!(fx >= 0.0 && fy >= 0.0 && fx < nx_ && fy < ny_)) return -1;
  return int(fx) * ny_ + int(fy);
}

double OccupancyMap::blocked_height_m(double x, double y) const noexcept {
  const int k = cell_index(x, y);
  return k < 0 ? std::numeric_limits<double>::infinity() : heights_[std::size_t(k)];
}

bool OccupancyMap::occupied(const Vec3& p) const noexcept {
  if (!all_finite(p) || nx_ == 0) return true;
  if (p.z() < params_.ground_clearance_m || p.z() > params_.ceiling_m) return true;
  const int k = cell_index(p.x(), p.y());
  return k < 0 || p.z() < heights_[std::size_t(k)];
}

bool OccupancyMap::triangle_free(const Vec3& a, const Vec3& b, const Vec3& c) const noexcept {
  if (!all_finite(a) || !all_finite(b) || !all_finite(c)) return false;
  const double span = std::max({(b - a).norm(), (c - a).norm(), (c - b).norm()});
  const int n = std::max(1, int(std::ceil(span / (0.25 * params_.resolution_m))));
  if (n > 20'000) return false;
  // Barycentric lattice with spacing span / n covers the triangle densely.
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n - i; ++j) {
      const double u = double(i) / n, v = double(j) / n;
      if (occupied(a + u * (b - a) + v * (c - a))) return false;
    }
  return true;
}

}  // namespace urbanflight
