// Sum wind: superposition of fields and forwarding of advance/reset.
#include <gtest/gtest.h>

#include <string>
#include <vector>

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
  EXPECT_LT((total.angular_velocity_radps - (a.angular_velocity_radps + b.angular_velocity_radps)).norm(),
            1e-12);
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

namespace urbanflight {

// Issue 13: 100 000 nested sums overflowed the stack; a tree of sums is bounded in depth
// and in the plain fields it reaches (each visited once per sample).
TEST(SumWind, NestingDepthAndLeafCountAreBounded) {
  ConstantWind c(Vec3(1.0, 0.0, 0.0));
  std::vector<SumWind> chain(SumWind::kMaxDepth + 1);
  ASSERT_TRUE(chain[0].add(&c).is_ok());
  for (int d = 1; d < SumWind::kMaxDepth; ++d) ASSERT_TRUE(chain[d].add(&chain[d - 1]).is_ok()) << d;
  EXPECT_EQ(chain[SumWind::kMaxDepth - 1].depth(), SumWind::kMaxDepth);
  EXPECT_EQ(chain[SumWind::kMaxDepth - 1].sample(0.0, Vec3::Zero()).velocity_mps, Vec3(1.0, 0.0, 0.0));
  const Status deep = chain[SumWind::kMaxDepth].add(&chain[SumWind::kMaxDepth - 1]);
  EXPECT_EQ(deep.code(), StatusCode::kInvalidInput);
  EXPECT_NE(std::string(deep.message()).find("at most"), std::string::npos) << deep.message();

  SumWind eight, wide;
  for (std::size_t i = 0; i < SumWind::kCapacity; ++i) ASSERT_TRUE(eight.add(&c).is_ok());
  for (std::size_t i = 0; i < SumWind::kCapacity; ++i) ASSERT_TRUE(wide.add(&eight).is_ok());
  EXPECT_EQ(wide.leaf_count(), SumWind::kMaxLeaves);
  EXPECT_EQ(wide.sample(0.0, Vec3::Zero()).velocity_mps.x(), 64.0);
  SumWind over;
  ASSERT_TRUE(over.add(&wide).is_ok());
  EXPECT_EQ(over.add(&c).code(), StatusCode::kInvalidInput);
}

}  // namespace urbanflight
