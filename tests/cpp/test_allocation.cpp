// Control allocation: exact wrench when unsaturated, roll/pitch before thrust
// before yaw when saturated, failed rotors, held output on bad input, no allocation.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "alloc_counter.hpp"
#include "urbanflight/allocation/control_allocator.hpp"
#include "urbanflight/vehicle/presets.hpp"

namespace urbanflight {
namespace {

void expect_in_range(const VehicleParams& p, const AllocationResult& r) {
  for (int i = 0; i < p.rotor_count; ++i) {
    EXPECT_GE(r.rotor_thrust_n(i), p.rotor_thrust_min_n - 1e-12);
    EXPECT_LE(r.rotor_thrust_n(i), p.rotor_thrust_max_n + 1e-12);
  }
}

}  // namespace

TEST(ControlAllocator, ReproducesWrenchWhenUnsaturated) {
  std::mt19937_64 rng(7);
  for (const VehicleParams& p : {s1000(), hexacopter(), quadrotor()}) {
    ControlAllocator alloc;
    ASSERT_TRUE(alloc.configure(p).is_ok());
    const double w = p.weight_n();
    std::uniform_real_distribution<double> t(0.8 * w, 1.2 * w), tq(-0.02 * w, 0.02 * w);
    int unsaturated = 0;
    for (int k = 0; k < 1000; ++k) {
      const double thrust = t(rng);
      const Vec3 torque(tq(rng) * 0.3, tq(rng) * 0.3, tq(rng) * 0.01);
      AllocationResult r;
      ASSERT_TRUE(alloc.allocate(thrust, torque, &r).is_ok());
      if (r.saturated) continue;
      ++unsaturated;
      EXPECT_LT(r.unallocated.norm(), 1e-9 * w);
      const Vec4 produced = allocation_matrix(p) * r.rotor_thrust_n;
      EXPECT_NEAR(produced(0), thrust, 1e-9 * w);
      EXPECT_LT((produced.tail<3>() - torque).norm(), 1e-9 * w);
    }
    // The draw is near hover: most cases must be unsaturated, or the test shows nothing.
    EXPECT_GE(unsaturated, 500) << "rotor_count " << p.rotor_count;
  }
}

// max_balanced_thrust_n() against the allocation itself: a zero-torque command just below
// it is produced exactly and unsaturated, one just above saturates; and against closed
// forms: with every rotor healthy on a symmetric layout all rotors share the thrust, so the
// bound is rotor_count * rotor_thrust_max_n.
TEST(ControlAllocator, MaxBalancedThrustBoundsTheUnsaturatedCollective) {
  for (const VehicleParams& p : {s1000(), hexacopter(), quadrotor()}) {
    ControlAllocator alloc;
    EXPECT_EQ(alloc.max_balanced_thrust_n(), 0.0);  // not configured
    ASSERT_TRUE(alloc.configure(p).is_ok());
    EXPECT_NEAR(alloc.max_balanced_thrust_n(), p.rotor_count * p.rotor_thrust_max_n,
                1e-9 * p.rotor_count * p.rotor_thrust_max_n);
    for (int failed = -1; failed < p.rotor_count; ++failed) {
      ASSERT_TRUE(alloc.configure(p).is_ok());
      if (failed >= 0) (void)alloc.set_rotor_failed(failed, true);
      const double t = alloc.max_balanced_thrust_n();
      ASSERT_GT(t, 0.0) << "failed rotor " << failed;
      AllocationResult r;
      ASSERT_TRUE(alloc.allocate(t * (1.0 - 1e-9), Vec3::Zero(), &r).is_ok());
      EXPECT_FALSE(r.saturated) << "failed rotor " << failed;
      EXPECT_NEAR(r.allocated(0), t * (1.0 - 1e-9), 1e-9 * t);
      EXPECT_LT(r.allocated.segment<2>(1).norm(), 1e-9 * t);
      // Yaw torque is zero only while yaw is controllable (otherwise it is given up).
      if (alloc.yaw_controllable()) {
        EXPECT_LT(std::abs(r.allocated(3)), 1e-9 * t);
      }
      ASSERT_TRUE(alloc.allocate(t * (1.0 + 1e-6), Vec3::Zero(), &r).is_ok());
      EXPECT_TRUE(r.saturated) << "failed rotor " << failed;
      if (failed >= 0) {
        EXPECT_LT(t, p.rotor_count * p.rotor_thrust_max_n);
        EXPECT_EQ(alloc.yaw_controllable(), p.rotor_count > 4);
      }
    }
  }
}

TEST(ControlAllocator, SaturationKeepsRollPitchBeforeYaw) {
  const VehicleParams p = s1000();
  ControlAllocator alloc;
  ASSERT_TRUE(alloc.configure(p).is_ok());
  // A moderate roll torque with a yaw demand far beyond what the reaction torques give.
  const Vec3 torque(10.0, -5.0, 50.0);
  AllocationResult r;
  ASSERT_TRUE(alloc.allocate(p.weight_n(), torque, &r).is_ok());
  EXPECT_TRUE(r.saturated);
  expect_in_range(p, r);
  EXPECT_NEAR(r.allocated(1), 10.0, 1e-9);
  EXPECT_NEAR(r.allocated(2), -5.0, 1e-9);
  EXPECT_NEAR(r.allocated(0), p.weight_n(), 1e-9);
  EXPECT_LT(r.allocated(3), 50.0);
  EXPECT_GT(r.allocated(3), 0.0);  // yaw gets what range is left, with the right sign
  EXPECT_NEAR(r.unallocated(3), 50.0 - r.allocated(3), 1e-12);
}

TEST(ControlAllocator, SaturationTradesThrustForRollPitch) {
  const VehicleParams p = s1000();
  ControlAllocator alloc;
  ASSERT_TRUE(alloc.configure(p).is_ok());
  // Near-maximum thrust plus a large roll torque: roll is kept, thrust gives way.
  const double thrust = 0.98 * p.total_thrust_max_n();
  AllocationResult r;
  ASSERT_TRUE(alloc.allocate(thrust, Vec3(20.0, 0.0, 0.0), &r).is_ok());
  EXPECT_TRUE(r.saturated);
  expect_in_range(p, r);
  EXPECT_NEAR(r.allocated(1), 20.0, 1e-9);
  EXPECT_LT(r.allocated(0), thrust);
  EXPECT_NEAR(r.roll_pitch_scale, 1.0, 1e-12);
}

TEST(ControlAllocator, ImpossibleRollIsScaledNotDistorted) {
  const VehicleParams p = s1000();
  ControlAllocator alloc;
  ASSERT_TRUE(alloc.configure(p).is_ok());
  AllocationResult r;
  ASSERT_TRUE(alloc.allocate(p.weight_n(), Vec3(500.0, 250.0, 0.0), &r).is_ok());
  EXPECT_TRUE(r.saturated);
  expect_in_range(p, r);
  EXPECT_LT(r.roll_pitch_scale, 1.0);
  EXPECT_GT(r.roll_pitch_scale, 0.0);
  // The direction of the roll/pitch torque is preserved.
  EXPECT_NEAR(r.allocated(1) / r.allocated(2), 2.0, 1e-9);
}

TEST(ControlAllocator, OctocopterWithAnyRotorFailedStillHovers) {
  const VehicleParams p = s1000();
  for (int failed = 0; failed < p.rotor_count; ++failed) {
    ControlAllocator alloc;
    ASSERT_TRUE(alloc.configure(p).is_ok());
    ASSERT_TRUE(alloc.set_rotor_failed(failed, true).is_ok());
    EXPECT_EQ(alloc.active_rotor_count(), 7);
    AllocationResult r;
    ASSERT_TRUE(alloc.allocate(p.weight_n(), Vec3(0.5, -0.3, 0.1), &r).is_ok());
    EXPECT_FALSE(r.saturated) << failed;
    EXPECT_EQ(r.rotor_thrust_n(failed), 0.0);
    EXPECT_LT(r.unallocated.norm(), 1e-9);
    expect_in_range(p, r);
  }
}

TEST(ControlAllocator, QuadrotorWithRotorFailedGivesUpYaw) {
  const VehicleParams p = quadrotor();
  ControlAllocator alloc;
  ASSERT_TRUE(alloc.configure(p).is_ok());
  EXPECT_EQ(alloc.set_rotor_failed(1, true).code(), StatusCode::kInfeasible);
  // Three rotors balance roll and pitch with the diagonal pair at T/2 each
  // (a Crazyflie cannot hover that way: 0.147 N > 0.144 N per rotor), so ask for 80 %.
  AllocationResult r;
  const double thrust = 0.8 * p.weight_n();
  ASSERT_TRUE(alloc.allocate(thrust, Vec3(0.0, 0.0, 1e-4), &r).is_ok());
  EXPECT_FALSE(r.yaw_controllable);
  EXPECT_EQ(r.rotor_thrust_n(1), 0.0);
  EXPECT_NEAR(r.allocated(0), thrust, 1e-9);
  EXPECT_LT(r.allocated.segment<2>(1).norm(), 1e-9);
  ASSERT_TRUE(alloc.set_rotor_failed(1, false).is_ok());
  ASSERT_TRUE(alloc.allocate(p.weight_n(), Vec3(0.0, 0.0, 1e-5), &r).is_ok());
  EXPECT_TRUE(r.yaw_controllable);
  EXPECT_LT(r.unallocated.norm(), 1e-9);
}

TEST(ControlAllocator, NonFiniteInputHoldsLastOutput) {
  const VehicleParams p = s1000();
  ControlAllocator alloc;
  ASSERT_TRUE(alloc.configure(p).is_ok());
  AllocationResult good, held;
  ASSERT_TRUE(alloc.allocate(p.weight_n(), Vec3(1.0, 0.0, 0.0), &good).is_ok());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(alloc.allocate(nan, Vec3::Zero(), &held).code(), StatusCode::kInvalidInput);
  EXPECT_EQ(held.rotor_thrust_n, good.rotor_thrust_n);
  EXPECT_EQ(alloc.allocate(p.weight_n(), Vec3(0, nan, 0), &held).code(), StatusCode::kInvalidInput);
  EXPECT_EQ(held.rotor_thrust_n, good.rotor_thrust_n);
  EXPECT_EQ(alloc.set_rotor_failed(9, true).code(), StatusCode::kInvalidInput);
}

TEST(ControlAllocator, AllocateAllocatesNothing) {
  const VehicleParams p = s1000();
  ControlAllocator alloc;
  ASSERT_TRUE(alloc.configure(p).is_ok());
  AllocationResult r;
  testing::AllocationScope scope;
  for (int k = 0; k < 1000; ++k)
    alloc.allocate(p.weight_n() * (0.5 + 0.002 * k), Vec3(k * 0.05, 1.0, 2.0), &r);
  alloc.set_rotor_failed(3, true);
  alloc.allocate(p.weight_n(), Vec3::Zero(), &r);
  EXPECT_EQ(scope.allocations(), 0u);
}

// Fuzz finding (tests/fuzz/corpus/vehicle_allocator/repro-two-rotors-left-nan): with two
// of four rotors failed, thrust, roll and pitch are not independent either; the 3 x 3
// Gram matrix was singular and allocate() returned NaN rotor thrusts.
TEST(ControlAllocator, TooFewRotorsLeftGiveFiniteLeastSquaresThrusts) {
  const VehicleParams p = quadrotor();
  for (int a = 0; a < 4; ++a) {
    for (int b = a + 1; b <= 4; ++b) {  // b == 4: fail every rotor after a as well
      ControlAllocator alloc;
      ASSERT_TRUE(alloc.configure(p).is_ok());
      EXPECT_EQ(alloc.set_rotor_failed(a, true).code(), StatusCode::kInfeasible);
      if (b < 4) {
        EXPECT_EQ(alloc.set_rotor_failed(b, true).code(), StatusCode::kInfeasible);
      } else {
        for (int k = a + 1; k < 4; ++k) alloc.set_rotor_failed(k, true);
      }
      for (const Vec4& w : {Vec4(0.8 * p.weight_n(), 0.0, 0.0, 0.0), Vec4(p.weight_n(), 1e-3, -1e-3, 1e-4),
                            Vec4(3.0 * p.weight_n(), -0.1, 0.1, 0.0)}) {
        AllocationResult r;
        ASSERT_TRUE(alloc.allocate(w(0), w.tail<3>(), &r).is_ok());
        ASSERT_TRUE(r.rotor_thrust_n.allFinite())
            << "rotors " << a << ", " << b << ": " << r.rotor_thrust_n.transpose();
        ASSERT_TRUE(r.allocated.allFinite() && r.unallocated.allFinite());
        expect_in_range(p, r);
        for (int i = 0; i < 4; ++i) {
          if (alloc.rotor_failed(i)) {
            EXPECT_EQ(r.rotor_thrust_n(i), 0.0);
          }
        }
        EXPECT_LT((r.allocated + r.unallocated - w).norm(), 1e-12);
        if (alloc.active_rotor_count() > 0) {
          EXPECT_GT(r.allocated(0), 0.0);  // some thrust
        }
      }
    }
  }
}

// Fuzz finding (tests/fuzz/corpus/vehicle_allocator/repro-huge-torque-nan): a finite but
// huge torque command (-1.7e307 N m) overflowed pinv * w and gave NaN rotor thrusts.
// Now it saturates like any command beyond the rotors' reach: same thrusts as a command
// in the same direction 1e3 times the producible torque.
TEST(ControlAllocator, HugeFiniteCommandSaturatesInsteadOfNaN) {
  const VehicleParams p = quadrotor();
  ControlAllocator alloc;
  ASSERT_TRUE(alloc.configure(p).is_ok());
  EXPECT_EQ(alloc.set_rotor_failed(3, true).code(), StatusCode::kInfeasible);
  for (int healthy = 0; healthy < 2; ++healthy) {
    if (healthy) {
      ASSERT_TRUE(alloc.set_rotor_failed(3, false).is_ok());
    }
    for (const Vec3& torque : {Vec3(-1.67965e307, -0.2875, -0.2875), Vec3(1e300, 1e300, -1e300),
                               Vec3(0.0, 0.0, std::numeric_limits<double>::max())}) {
      AllocationResult huge, big;
      ASSERT_TRUE(alloc.allocate(0.590333, torque, &huge).is_ok());
      ASSERT_TRUE(huge.rotor_thrust_n.allFinite()) << huge.rotor_thrust_n.transpose();
      ASSERT_TRUE(huge.allocated.allFinite() && huge.unallocated.allFinite());
      expect_in_range(p, huge);
      EXPECT_TRUE(huge.saturated);
      // The same direction, scaled down to 1e6 N m per axis: the same saturated thrusts.
      const Vec3 scaled = torque / torque.cwiseAbs().maxCoeff() * 1e6;
      ASSERT_TRUE(alloc.allocate(0.590333, scaled, &big).is_ok());
      EXPECT_LT((huge.rotor_thrust_n - big.rotor_thrust_n).cwiseAbs().maxCoeff(), 1e-9)
          << huge.rotor_thrust_n.transpose() << " vs " << big.rotor_thrust_n.transpose();
    }
  }
  AllocationResult r;
  ASSERT_TRUE(alloc.allocate(-std::numeric_limits<double>::max(), Vec3::Zero(), &r).is_ok());
  EXPECT_TRUE(r.rotor_thrust_n.allFinite());
  expect_in_range(p, r);
}

}  // namespace urbanflight
