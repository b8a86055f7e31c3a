// StartState::facing, plan()'s default start (also the mission's first hover yaw).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "urbanflight/planning/limits.hpp"

namespace urbanflight {

// The heading of the first leg (closed form: atan2 of the horizontal direction); yaw 0 for
// a vertical first leg or a non-finite one.
TEST(StartState, FacingLooksAlongTheFirstHorizontalLeg) {
  const Vec3 p(1.0, 2.0, 10.0);
  for (double yaw : {0.0, 0.5, 2.0, -2.5, 3.0}) {
    const StartState s = StartState::facing(p, p + Vec3(3.0 * std::cos(yaw), 3.0 * std::sin(yaw), -4.0));
    EXPECT_NEAR(s.yaw_rad, yaw, 1e-12);
    EXPECT_EQ(s.position_m, p);
    EXPECT_EQ(s.velocity_mps, Vec3::Zero());
    EXPECT_EQ(s.acceleration_mps2, Vec3::Zero());
  }
  EXPECT_EQ(StartState::facing(p, p + Vec3(0.0, 0.0, 20.0)).yaw_rad, 0.0);
  EXPECT_EQ(StartState::facing(p, p + Vec3(1e-10, 0.0, 20.0)).yaw_rad, 0.0);
  EXPECT_EQ(StartState::facing(p, Vec3(std::numeric_limits<double>::infinity(), 0.0, 0.0)).yaw_rad, 0.0);
}

}  // namespace urbanflight
