// Swept queries of the occupancy height map (docs/planner.md "Obstacle clearance"):
// the exact test of a straight segment and the conservative test of a box, both
// allocation-free and bounded by the number of map cells they touch.
#include <algorithm>
#include <cmath>

#include "urbanflight/environment/occupancy.hpp"

namespace urbanflight {

namespace {

// Cell-coordinate slack: a segment or box this close to a cell border (in cells) counts
// as touching the cell on the other side too, so rounding never skips a cell.
constexpr double kBorderSlack = 1e-9;

bool report(Vec3* out, const Vec3& p) noexcept {
  if (out != nullptr) *out = p;
  return false;
}

}  // namespace

bool OccupancyMap::segment_free(const Vec3& a, const Vec3& b) const noexcept {
  return swept_segment_free(a, b, nullptr);
}

bool OccupancyMap::swept_segment_free(const Vec3& a, const Vec3& b, Vec3* obstacle_m) const noexcept {
  if (!all_finite(a) || !all_finite(b) || nx_ == 0) return report(obstacle_m, a);
  const OccupancyParams& pr = params_;
  // The altitude is linear along the segment: its extremes are at the ends.
  if (a.z() < pr.ground_clearance_m || a.z() > pr.ceiling_m) return report(obstacle_m, a);
  if (b.z() < pr.ground_clearance_m || b.z() > pr.ceiling_m) return report(obstacle_m, b);
  const double r = pr.resolution_m;
  const double fx0 = (a.x() - min_xy_.x()) / r, fy0 = (a.y() - min_xy_.y()) / r;
  const double fx1 = (b.x() - min_xy_.x()) / r, fy1 = (b.y() - min_xy_.y()) / r;
  // The map is a rectangle: the segment is inside when both ends are (as cell_index).
  if (!(fx0 >= 0.0 && fy0 >= 0.0 && fx0 < nx_ && fy0 < ny_)) return report(obstacle_m, a);
  if (!(fx1 >= 0.0 && fy1 >= 0.0 && fx1 < nx_ && fy1 < ny_)) return report(obstacle_m, b);
  const double dfx = fx1 - fx0, dfy = fy1 - fy0, dz = b.z() - a.z();
  const int i0 = std::max(0, int(std::floor(std::min(fx0, fx1) - kBorderSlack)));
  const int i1 = std::min(nx_ - 1, int(std::floor(std::max(fx0, fx1) + kBorderSlack)));
  for (int i = i0; i <= i1; ++i) {
    // The parameter interval [la, lb] of the segment over column i (x in [i, i + 1]).
    double la = 0.0, lb = 1.0;
    if (std::abs(dfx) > 0.0) {
      const double l1 = (i - kBorderSlack - fx0) / dfx, l2 = (i + 1 + kBorderSlack - fx0) / dfx;
      la = std::max(0.0, std::min(l1, l2));
      lb = std::min(1.0, std::max(l1, l2));
      if (la > lb) la = lb = std::clamp(0.5 * (la + lb), 0.0, 1.0);
    }
    const double ya = fy0 + la * dfy, yb = fy0 + lb * dfy;
    const double z_low = std::min(a.z() + la * dz, a.z() + lb * dz);  // linear in the parameter
    const int j0 = std::max(0, int(std::floor(std::min(ya, yb) - kBorderSlack)));
    const int j1 = std::min(ny_ - 1, int(std::floor(std::max(ya, yb) + kBorderSlack)));
    for (int j = j0; j <= j1; ++j) {
      const double h = heights_[std::size_t(i) * std::size_t(ny_) + std::size_t(j)];
      if (z_low < h)
        return report(obstacle_m, Vec3(min_xy_.x() + (i + 0.5) * r, min_xy_.y() + (j + 0.5) * r, h));
    }
  }
  return true;
}

bool OccupancyMap::box_free(const Vec3& lo, const Vec3& hi, Vec3* obstacle_m) const noexcept {
  if (!all_finite(lo) || !all_finite(hi) || nx_ == 0) return report(obstacle_m, lo);
  const OccupancyParams& pr = params_;
  if (lo.z() < pr.ground_clearance_m) return report(obstacle_m, lo);
  if (hi.z() > pr.ceiling_m) return report(obstacle_m, hi);
  const double r = pr.resolution_m;
  const double fx0 = (lo.x() - min_xy_.x()) / r, fy0 = (lo.y() - min_xy_.y()) / r;
  const double fx1 = (hi.x() - min_xy_.x()) / r, fy1 = (hi.y() - min_xy_.y()) / r;
  if (!(fx0 >= 0.0 && fy0 >= 0.0 && fx0 < nx_ && fy0 < ny_)) return report(obstacle_m, lo);
  if (!(fx1 >= 0.0 && fy1 >= 0.0 && fx1 < nx_ && fy1 < ny_)) return report(obstacle_m, hi);
  const int i0 = std::max(0, int(std::floor(std::min(fx0, fx1) - kBorderSlack)));
  const int i1 = std::min(nx_ - 1, int(std::floor(std::max(fx0, fx1) + kBorderSlack)));
  const int j0 = std::max(0, int(std::floor(std::min(fy0, fy1) - kBorderSlack)));
  const int j1 = std::min(ny_ - 1, int(std::floor(std::max(fy0, fy1) + kBorderSlack)));
  const double z_low = std::min(lo.z(), hi.z());
  for (int i = i0; i <= i1; ++i)
    for (int j = j0; j <= j1; ++j) {
      const double h = heights_[std::size_t(i) * std::size_t(ny_) + std::size_t(j)];
      if (z_low < h)
        return report(obstacle_m, Vec3(min_xy_.x() + (i + 0.5) * r, min_xy_.y() + (j + 0.5) * r, h));
    }
  return true;
}

}  // namespace urbanflight
