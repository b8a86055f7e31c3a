// City: the default city's layout and the geometric queries.
#include <gtest/gtest.h>

#include <cstring>

#include "urbanflight/environment/city.hpp"

namespace urbanflight {

TEST(City, DefaultCityIsDeterministicAndSpans400m) {
  const City a = City::default_city(), b = City::default_city();
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GT(a.size(), 40u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a.buildings()[i].centre_xy_m, b.buildings()[i].centre_xy_m);
    EXPECT_EQ(a.buildings()[i].height_m, b.buildings()[i].height_m);
  }
  EXPECT_NEAR(a.bounds().min_xy_m.x(), -190.0, 2.5);
  EXPECT_NEAR(a.bounds().max_xy_m.y(), 190.0, 2.5);
  EXPECT_LE(a.bounds().max_height_m, 60.0);
  double hmin = 1e9;
  for (const Building& bd : a.buildings()) hmin = std::min(hmin, bd.height_m);
  EXPECT_GE(hmin, 10.0);
}

TEST(City, StreetCentreLinesAndSquaresAreFree) {
  const City c = City::default_city();
  for (double s = -200.0; s <= 200.0; s += 1.0)
    for (double line : {-120.0, -40.0, 40.0, 120.0}) {
      EXPECT_FALSE(c.contains(Vec3(line, s, 5.0), 7.0)) << line << " " << s;  // streets >= 16 m wide
      EXPECT_FALSE(c.contains(Vec3(s, line, 5.0), 7.0)) << s << " " << line;
    }
  EXPECT_EQ(c.height_at(0.0, 0.0), 0.0);     // central square
  EXPECT_EQ(c.height_at(-80.0, 80.0), 0.0);  // north-west square
}

TEST(City, QueriesAgreeOnABuilding) {
  City c;
  ASSERT_TRUE(City::create({Building{Vec2(10.0, 0.0), Vec2(5.0, 4.0), 30.0}}, &c));
  EXPECT_TRUE(c.contains(Vec3(10.0, 0.0, 10.0)));
  EXPECT_FALSE(c.contains(Vec3(16.0, 0.0, 10.0)));
  EXPECT_TRUE(c.contains(Vec3(16.0, 0.0, 10.0), 1.5));
  EXPECT_FALSE(c.contains(Vec3(10.0, 0.0, 31.0)));
  EXPECT_DOUBLE_EQ(c.height_at(12.0, 3.0), 30.0);
  EXPECT_DOUBLE_EQ(c.height_at(16.0, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(c.distance_to_nearest_building(Vec3(18.0, 0.0, 10.0)), 3.0);
  EXPECT_DOUBLE_EQ(c.distance_to_nearest_building(Vec3(10.0, 0.0, 34.0)), 4.0);
  EXPECT_DOUBLE_EQ(c.distance_to_nearest_building(Vec3(18.0, 8.0, 30.0)), 5.0);
  EXPECT_DOUBLE_EQ(c.distance_to_nearest_building(Vec3(10.0, 0.0, 5.0)), 0.0);
}

TEST(City, InvalidBuildingIsNamedByIndexAndField) {
  City c;
  Status s = City::create({Building{}, Building{Vec2(0, 0), Vec2(1, 1), -3.0}}, &c);
  EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
  EXPECT_NE(std::strstr(s.message(), "buildings[1].height_m"), nullptr) << s.message();
}

}  // namespace urbanflight
