// Sum wind: superposition of fields and forwarding of advance/reset.
#include <gtest/gtest.h>

#include "alloc_counter.hpp"
#include "urbanflight/wind/dryden.hpp"
#include "urbanflight/wind/sum.hpp"
#include "urbanflight/wind/urban.hpp"

namespace urbanflight {

TEST(SumWind, AddsVelocityRateAndAngularVelocity) {
  ConstantWind c(Vec3(1.0, 2.0, 3.0), Vec3(0.1, 0.0, 0.0));
  UrbanWind u;
  DrydenWind d;
  SumWind s;
  ASSERT_TRUE(s.add(&c));
  ASSERT_TRUE(s.add(&u));
  ASSERT_TRUE(s.add(&d));
  const Vec3 p(0.0, -40.0, 25.0);
  s.advance(2.0, p, Vec3::Zero());
  const WindSample total = s.sample(2.0, p);
  const WindSample a = c.sample(2.0, p), b = u.sample(2.0, p), g = d.sample(2.0, p);
  EXPECT_LT((total.velocity_mps - (a.velocity_mps + b.velocity_mps + g.velocity_mps)).norm(), 1e-12);
  EXPECT_LT((total.velocity_rate_mps2 - (b.velocity_rate_mps2 + g.velocity_rate_mps2)).norm(), 1e-12);
  EXPECT_LT((total.angular_velocity_radps - (a.angular_velocity_radps + b.angular_velocity_radps)).norm(), 1e-12);
  EXPECT_EQ(d.latest_index(), 2001);  // advance forwarded
  s.reset();
  EXPECT_EQ(d.latest_index(), 0);  // reset forwarded
}

TEST(SumWind, RejectsNullSelfAndOverflow) {
  SumWind s;
  ConstantWind c;
  EXPECT_FALSE(s.add(nullptr));
  EXPECT_FALSE(s.add(&s));
  for (std::size_t i = 0; i < SumWind::kCapacity; ++i) ASSERT_TRUE(s.add(&c));
  EXPECT_FALSE(s.add(&c));
  testing::AllocationScope scope;
  (void)s.sample(0.0, Vec3::Zero());
  s.advance(1.0, Vec3::Zero(), Vec3::Zero());
  EXPECT_EQ(scope.allocations(), 0u);
}

}  // namespace urbanflight
