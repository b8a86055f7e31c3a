// Polygon footprints: City queries and the exact occupancy rasterisation of a
// rotated, a concave (L-shaped) and a holed footprint, each against a closed
// form of the same shape (union / difference of rectangles, a diamond).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>

#include "urbanflight/environment/city.hpp"
#include "urbanflight/environment/occupancy.hpp"
#include "urbanflight/wind/urban.hpp"

namespace urbanflight {
namespace {

struct Rect {
  Vec2 lo, hi;
};
// Closed rectangles a and b share a point.
bool touch(const Rect& a, const Rect& b) {
  return a.lo.x() <= b.hi.x() && b.lo.x() <= a.hi.x() && a.lo.y() <= b.hi.y() && b.lo.y() <= a.hi.y();
}
// Closed rectangle a lies inside the open rectangle b.
bool inside_open(const Rect& a, const Rect& b) {
  return a.lo.x() > b.lo.x() && a.hi.x() < b.hi.x() && a.lo.y() > b.lo.y() && a.hi.y() < b.hi.y();
}
std::vector<Vec2> ring(const Rect& r) {
  return {r.lo, Vec2(r.hi.x(), r.lo.y()), r.hi, Vec2(r.lo.x(), r.hi.y())};
}

Building polygon(std::vector<Vec2> outer, double h, std::vector<std::vector<Vec2>> holes = {}) {
  Building b;
  b.outer_xy_m = std::move(outer);
  b.holes_xy_m = std::move(holes);
  b.height_m = h;
  return b;
}

// Compares every cell of the map with the oracle "the closed cell touches the
// footprint"; returns the number of cells inside the footprint's bounding box
// that are free (must be > 0 for the shapes below) and checks the heights.
int check_cells(const OccupancyMap& occ, double top, const Rect& bbox,
                const std::function<bool(const Rect&)>& touches) {
  const double r = occ.params().resolution_m;
  int free_in_box = 0, blocked = 0;
  for (int i = 0; i < occ.nx(); ++i)
    for (int j = 0; j < occ.ny(); ++j) {
      const Rect cell{occ.min_xy_m() + Vec2(i * r, j * r), occ.min_xy_m() + Vec2((i + 1) * r, (j + 1) * r)};
      const double h = occ.heights_m()[std::size_t(i) * occ.ny() + j];
      const bool want = touches(cell);
      EXPECT_EQ(h, want ? top : 0.0) << "cell " << i << ", " << j;
      if (!want && inside_open(cell, bbox)) ++free_in_box;
      blocked += want;
    }
  EXPECT_GT(blocked, 0);
  return free_in_box;
}

OccupancyMap build(const Building& b, double resolution_m = 1.0) {
  City c;
  EXPECT_TRUE(City::create({b}, &c));
  OccupancyParams p;
  p.resolution_m = resolution_m;
  p.inflation_m = 0.0;
  p.map_margin_m = 6.0;
  OccupancyMap occ;
  EXPECT_TRUE(occ.build(c, p));
  return occ;
}

}  // namespace

TEST(CityPolygon, LShapedFootprintRasterisesExactly) {
  // Union of two rectangles: the L's notch (upper right) is inside the box but free.
  const Rect a{Vec2(0.37, 0.21), Vec2(20.37, 6.21)}, b{Vec2(0.37, 0.21), Vec2(6.37, 18.21)};
  const Building l = polygon({Vec2(0.37, 0.21), Vec2(20.37, 0.21), Vec2(20.37, 6.21), Vec2(6.37, 6.21),
                              Vec2(6.37, 18.21), Vec2(0.37, 18.21)},
                             25.0);
  const OccupancyMap occ = build(l);
  const Rect bbox{a.lo, Vec2(a.hi.x(), b.hi.y())};
  const int free_cells =
      check_cells(occ, 25.0, bbox, [&](const Rect& c) { return touch(c, a) || touch(c, b); });
  EXPECT_GT(free_cells, 100);  // the notch is 14 x 12 m
  City c;
  ASSERT_TRUE(City::create({l}, &c));
  EXPECT_TRUE(c.contains(Vec3(3.0, 15.0, 10.0)));
  EXPECT_FALSE(c.contains(Vec3(15.0, 15.0, 10.0)));     // in the notch
  EXPECT_TRUE(c.contains(Vec3(15.0, 7.0, 10.0), 1.0));  // 0.79 m above the short arm
  EXPECT_DOUBLE_EQ(c.height_at(15.0, 3.0), 25.0);
  EXPECT_DOUBLE_EQ(c.height_at(15.0, 15.0), 0.0);
  // In the notch: 3 m from the long arm, 4 m from the short one.
  EXPECT_NEAR(c.distance_to_nearest_building(Vec3(9.37, 10.21, 10.0)), 3.0, 1e-12);
  EXPECT_NEAR(c.distance_to_nearest_building(Vec3(3.0, 3.0, 29.0)), 4.0, 1e-12);
  EXPECT_DOUBLE_EQ(c.bounds().max_xy_m.y(), 18.21);
}

TEST(CityPolygon, RotatedFootprintRasterisesExactly) {
  // A square turned 45 degrees: the diamond |x - cx| + |y - cy| <= 10. Its box
  // is twice its area, and the box's corners are free.
  const Vec2 cc(0.43, -0.29);
  const double a = 10.13;  // no cell corner exactly on an edge
  const Building d = polygon({cc + Vec2(a, 0), cc + Vec2(0, a), cc + Vec2(-a, 0), cc + Vec2(0, -a)}, 40.0);
  const OccupancyMap occ = build(d);
  const Rect bbox{cc - Vec2(a, a), cc + Vec2(a, a)};
  const int free_cells = check_cells(occ, 40.0, bbox, [&](const Rect& c) {
    const double mx = std::max({0.0, c.lo.x() - cc.x(), cc.x() - c.hi.x()});
    const double my = std::max({0.0, c.lo.y() - cc.y(), cc.y() - c.hi.y()});
    return mx + my <= a;
  });
  EXPECT_GT(free_cells, 100);  // 4 corner triangles of 50 m^2 each
  City c;
  ASSERT_TRUE(City::create({d}, &c));
  EXPECT_FALSE(c.contains(Vec3(cc.x() + 7.0, cc.y() + 7.0, 1.0)));
  EXPECT_TRUE(c.contains(Vec3(cc.x() + 4.0, cc.y() + 4.0, 1.0)));
  EXPECT_NEAR(c.distance_to_nearest_building(Vec3(cc.x() + 7.0, cc.y() + 7.0, 1.0)),
              (14.0 - a) / std::sqrt(2.0), 1e-12);
}

TEST(CityPolygon, HoledFootprintRasterisesExactlyAndTheCourtyardIsFree) {
  const Rect outer{Vec2(-15.31, -12.17), Vec2(15.31, 12.17)}, hole{Vec2(-8.31, -5.17), Vec2(8.31, 5.17)};
  const Building h = polygon(ring(outer), 18.0, {ring(hole)});
  const OccupancyMap occ = build(h);
  const int free_cells =
      check_cells(occ, 18.0, outer, [&](const Rect& c) { return touch(c, outer) && !inside_open(c, hole); });
  EXPECT_GT(free_cells, 100);  // courtyard 16.6 x 10.3 m
  City c;
  ASSERT_TRUE(City::create({h}, &c));
  EXPECT_FALSE(c.contains(Vec3(0.0, 0.0, 5.0)));
  EXPECT_TRUE(c.contains(Vec3(0.0, 0.0, 5.0), 5.2));  // 5.17 m to the courtyard wall
  EXPECT_TRUE(c.contains(Vec3(-12.0, 0.0, 5.0)));
  EXPECT_DOUBLE_EQ(c.height_at(0.0, 0.0), 0.0);
  EXPECT_NEAR(c.distance_to_nearest_building(Vec3(0.0, 0.0, 5.0)), 5.17, 1e-12);
}

TEST(CityPolygon, InflatedPolygonBlocksEveryCellWithinTheInflation) {
  // With inflation, a cell is blocked iff its square comes within inflation_m
  // of the footprint: checked against the distance of a dense sample of the
  // cell (a lower bound on "within", an upper bound on the distance).
  const Building l = polygon({Vec2(0.37, 0.21), Vec2(20.37, 0.21), Vec2(20.37, 6.21), Vec2(6.37, 6.21),
                              Vec2(6.37, 18.21), Vec2(0.37, 18.21)},
                             25.0);
  City c;
  ASSERT_TRUE(City::create({l}, &c));
  OccupancyParams p;
  p.resolution_m = 2.0;
  p.inflation_m = 3.0;
  OccupancyMap occ;
  ASSERT_TRUE(occ.build(c, p));
  const double r = p.resolution_m;
  int n_blocked = 0, n_free = 0;
  for (int i = 0; i < occ.nx(); ++i)
    for (int j = 0; j < occ.ny(); ++j) {
      // Distance from the cell: minimum over a 41 x 41 sample (exact to r / 40 * sqrt 2).
      double dmin = 1e9;
      for (int u = 0; u <= 40; ++u)
        for (int v = 0; v <= 40; ++v) {
          const Vec2 q = occ.min_xy_m() + Vec2((i + u / 40.0) * r, (j + v / 40.0) * r);
          dmin = std::min(dmin, l.footprint_distance_m(q.x(), q.y()));
        }
      const bool blocked = occ.heights_m()[std::size_t(i) * occ.ny() + j] > 0.0;
      if (dmin <= p.inflation_m) {
        EXPECT_TRUE(blocked) << i << ", " << j;
      }
      if (dmin > p.inflation_m + r / 40.0 * std::sqrt(2.0)) {
        EXPECT_FALSE(blocked) << i << ", " << j;
      }
      (blocked ? n_blocked : n_free) += 1;
    }
  EXPECT_GT(n_blocked, 0);
  EXPECT_GT(n_free, 0);
}

TEST(CityPolygon, MinHeightLeavesTheSpaceBelowOpenInTheCityButNotInTheMap) {
  Building bridge = polygon(ring({Vec2(-20, -2), Vec2(20, 2)}), 12.0);
  bridge.min_height_m = 8.0;
  City c;
  ASSERT_TRUE(City::create({bridge}, &c));
  EXPECT_FALSE(c.contains(Vec3(0, 0, 5.0)));
  EXPECT_TRUE(c.contains(Vec3(0, 0, 9.0)));
  EXPECT_NEAR(c.distance_to_nearest_building(Vec3(0, 0, 5.0)), 3.0, 1e-12);
  OccupancyMap occ;
  ASSERT_TRUE(occ.build(c, OccupancyParams{}));
  EXPECT_TRUE(occ.occupied(Vec3(0, 0, 5.0)));  // 2.5-D map: blocked from the ground up
}

TEST(CityPolygon, BadRingsAreNamed) {
  City c;
  Status s = City::create({Building{}, polygon({Vec2(0, 0), Vec2(1, 0)}, 10.0)}, &c);
  EXPECT_NE(std::strstr(s.message(), "buildings[1].outer_xy_m"), nullptr) << s.message();
  s = City::create({polygon({Vec2(0, 0), Vec2(1, 0), Vec2(2, 0)}, 10.0)}, &c);
  EXPECT_NE(std::strstr(s.message(), "encloses no area"), nullptr) << s.message();
  s = City::create({polygon({Vec2(0, 0), Vec2(1, 0), Vec2(0, std::nan(""))}, 10.0)}, &c);
  EXPECT_NE(std::strstr(s.message(), "outer_xy_m[2]"), nullptr) << s.message();
  Building b = polygon(ring({Vec2(0, 0), Vec2(4, 4)}), 10.0, {{Vec2(1, 1), Vec2(2, 1)}});
  s = City::create({b}, &c);
  EXPECT_NE(std::strstr(s.message(), "buildings[0].holes_xy_m[0]"), nullptr) << s.message();
  b = polygon(ring({Vec2(0, 0), Vec2(4, 4)}), 10.0);
  b.min_height_m = 10.0;
  s = City::create({b}, &c);
  EXPECT_NE(std::strstr(s.message(), "min_height_m"), nullptr) << s.message();
}

TEST(CityPolygon, UrbanWindOfAPolygonBoxEqualsThatOfTheBox) {
  // A box given as a 4-vertex polygon has the same wind-aligned extents: the
  // urban field must be identical to the box building's at any wind direction.
  UrbanWindParams p;
  p.wind_direction_rad = 0.7;
  City box, poly;
  ASSERT_TRUE(City::create({Building{Vec2(3.0, -2.0), Vec2(8.0, 5.0), 35.0}}, &box));
  ASSERT_TRUE(City::create({polygon(ring({Vec2(-5.0, -7.0), Vec2(11.0, 3.0)}), 35.0)}, &poly));
  UrbanWind a, b;
  ASSERT_TRUE(a.configure(box, p));
  ASSERT_TRUE(b.configure(poly, p));
  for (double x = -40; x <= 60; x += 7.3)
    for (double y = -40; y <= 40; y += 6.1) {
      const Vec3 q(x, y, 12.0);
      EXPECT_NEAR((a.sample(3.0, q).velocity_mps - b.sample(3.0, q).velocity_mps).norm(), 0.0, 1e-9)
          << x << " " << y;
    }
}

}  // namespace urbanflight
