#include "urbanflight/environment/city.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace urbanflight {

Status Building::validate() const noexcept {
  if (!all_finite(centre_xy_m)) return Status::invalid("centre_xy_m", centre_xy_m.x() + centre_xy_m.y(), "must be finite");
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("half_size_xy_m.x", half_size_xy_m.x()));
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("half_size_xy_m.y", half_size_xy_m.y()));
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("height_m", height_m));
  return Status::ok();
}

double Building::footprint_distance_m(double x, double y) const noexcept {
  const double dx = std::max(std::abs(x - centre_xy_m.x()) - half_size_xy_m.x(), 0.0);
  const double dy = std::max(std::abs(y - centre_xy_m.y()) - half_size_xy_m.y(), 0.0);
  return std::hypot(dx, dy);
}

Status City::create(std::vector<Building> buildings, City* out) {
  for (std::size_t i = 0; i < buildings.size(); ++i) {
    const Status s = buildings[i].validate();
    if (!s.is_ok()) return Status::make(StatusCode::kInvalidInput, "buildings[%zu].%s", i, s.message());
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
            out.push_back({Vec2(cx + sx * (wx + 0.5 * kGap_m), cy + sy * (wy + 0.5 * kGap_m)), Vec2(wx, wy),
                           height()});
      }
    }
  }
  City c;
  (void)create(std::move(out), &c);  // valid by construction
  return c;
}

bool City::contains(const Vec3& p, double margin_m) const noexcept {
  for (const Building& b : buildings_) {
    if (std::abs(p.x() - b.centre_xy_m.x()) <= b.half_size_xy_m.x() + margin_m &&
        std::abs(p.y() - b.centre_xy_m.y()) <= b.half_size_xy_m.y() + margin_m && p.z() <= b.height_m + margin_m)
      return true;
  }
  return false;
}

double City::height_at(double x_m, double y_m) const noexcept {
  double h = 0.0;
  for (const Building& b : buildings_)
    if (std::abs(x_m - b.centre_xy_m.x()) <= b.half_size_xy_m.x() &&
        std::abs(y_m - b.centre_xy_m.y()) <= b.half_size_xy_m.y())
      h = std::max(h, b.height_m);
  return h;
}

double City::distance_to_nearest_building(const Vec3& p) const noexcept {
  double best2 = std::numeric_limits<double>::infinity();
  for (const Building& b : buildings_) {
    const double dx = std::max(std::abs(p.x() - b.centre_xy_m.x()) - b.half_size_xy_m.x(), 0.0);
    const double dy = std::max(std::abs(p.y() - b.centre_xy_m.y()) - b.half_size_xy_m.y(), 0.0);
    const double dz = p.z() > b.height_m ? p.z() - b.height_m : (p.z() < 0.0 ? -p.z() : 0.0);
    best2 = std::min(best2, dx * dx + dy * dy + dz * dz);
  }
  return std::sqrt(best2);
}

}  // namespace urbanflight
