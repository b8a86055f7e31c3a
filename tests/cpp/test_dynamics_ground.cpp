// Ground contact of the 6-DOF model (docs/dynamics.md "Ground contact"): a drop
// arrives at the free-fall speed sqrt(2 g h) and time sqrt(2 h / g), never goes below
// the ground, loses energy and no more; friction stops a slide in v^2 / (2 mu g); thrust
// lifts off again; bad ground heights are refused; stepping allocates nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "alloc_counter.hpp"
#include "urbanflight/dynamics/multirotor.hpp"
#include "urbanflight/vehicle/presets.hpp"

namespace urbanflight {
namespace {

VehicleParams dragless() {
  VehicleParams p = s1000();
  p.drag_coeff_n_per_mps2.setZero();
  p.rot_drag_coeff_nm_per_radps2.setZero();
  return p;
}

}  // namespace

TEST(GroundContact, DropArrivesAtFreeFallSpeedAndTimeAndStaysAboveGround) {
  const VehicleParams p = dragless();
  Multirotor sim;
  const double dt = 0.001, h = 20.0, vx = 3.0;
  ASSERT_TRUE(sim.configure(p, dt).is_ok());
  RotorVector zero = RotorVector::Zero(p.rotor_count);
  ASSERT_TRUE(sim.reset(Vec3(0, 0, h), Vec3(vx, 0, 0), Vec3::Zero(), Vec3::Zero(), &zero).is_ok());
  EXPECT_FALSE(sim.state().on_ground);
  const std::vector<double> off(p.rotor_count, 0.0);
  double energy_prev = 0.5 * vx * vx + kGravity * h;  // per unit mass
  double t_stop = -1.0;
  for (int k = 0; k < 5000; ++k) {
    ASSERT_TRUE(sim.step(off.data(), p.rotor_count).is_ok());
    const MultirotorState& s = sim.state();
    ASSERT_GE(s.position_m.z(), 0.0) << "t = " << s.time_s;
    const double energy = 0.5 * s.velocity_mps.squaredNorm() + kGravity * s.position_m.z();
    // Free flight conserves energy (RK4, dragless); contact only removes it.
    EXPECT_LE(energy, energy_prev + 1e-9) << "t = " << s.time_s;
    energy_prev = energy;
    if (t_stop < 0.0 && s.on_ground && s.velocity_mps.norm() == 0.0) t_stop = s.time_s;
  }
  const MultirotorState& s = sim.state();
  EXPECT_EQ(s.touchdowns, 1);
  EXPECT_TRUE(s.on_ground);
  const double v_fall = std::sqrt(2.0 * kGravity * h), t_fall = std::sqrt(2.0 * h / kGravity);
  // The arrival speed is read at the end of the crossing step: within g dt of the exact.
  EXPECT_NEAR(s.impact_speed_mps, std::hypot(vx, v_fall), kGravity * dt + 1e-9);
  EXPECT_NEAR(s.first_touchdown_time_s, t_fall, 1e-6);
  // The slide: Coulomb friction mu g stops vx in vx / (mu g), over vx^2 / (2 mu g).
  const double mu_g = Multirotor::kGroundFriction * kGravity;
  EXPECT_NEAR(t_stop - t_fall, vx / mu_g, 2.0 * dt);
  EXPECT_NEAR(s.position_m.x(), vx * t_fall + vx * vx / (2.0 * mu_g), 0.01);
  EXPECT_EQ(s.velocity_mps.norm(), 0.0);
}

TEST(GroundContact, ThrustLiftsOffAndAStartOnTheGroundIsNoTouchdown) {
  const VehicleParams p = s1000();
  Multirotor sim;
  ASSERT_TRUE(sim.configure(p, 0.001).is_ok());
  ASSERT_TRUE(sim.reset(Vec3(5, 5, 0)).is_ok());
  EXPECT_TRUE(sim.state().on_ground);
  const std::vector<double> full(p.rotor_count, p.rotor_thrust_max_n);
  ASSERT_TRUE(sim.step(full.data(), p.rotor_count, 2000).is_ok());
  EXPECT_FALSE(sim.state().on_ground);
  EXPECT_GT(sim.state().position_m.z(), 1.0);
  EXPECT_EQ(sim.state().touchdowns, 0);
  EXPECT_EQ(sim.state().impact_speed_mps, 0.0);
}

TEST(GroundContact, GroundHeightIsValidatedAndCanBeRemoved) {
  const VehicleParams p = s1000();
  Multirotor sim;
  ASSERT_TRUE(sim.configure(p, 0.001).is_ok());
  EXPECT_EQ(sim.ground_height_m(), 0.0);
  EXPECT_FALSE(sim.set_ground_height_m(std::numeric_limits<double>::quiet_NaN()).is_ok());
  EXPECT_FALSE(sim.set_ground_height_m(std::numeric_limits<double>::infinity()).is_ok());
  const Status below = sim.reset(Vec3(0, 0, -1));
  ASSERT_FALSE(below.is_ok());
  EXPECT_NE(std::string(below.message()).find("position.z = -1"), std::string::npos) << below.message();
  // A raised ground (terrain at 10 m): the drop ends on it.
  ASSERT_TRUE(sim.set_ground_height_m(10.0).is_ok());
  RotorVector zero = RotorVector::Zero(p.rotor_count);
  ASSERT_TRUE(sim.reset(Vec3(0, 0, 15), Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), &zero).is_ok());
  const std::vector<double> off(p.rotor_count, 0.0);
  {
    testing::AllocationScope scope;
    ASSERT_TRUE(sim.step(off.data(), p.rotor_count, 3000).is_ok());
    EXPECT_EQ(scope.allocations(), 0u);
  }
  EXPECT_EQ(sim.state().position_m.z(), 10.0);
  EXPECT_EQ(sim.state().touchdowns, 1);
  // No ground: the fall goes on below z = 0.
  ASSERT_TRUE(sim.set_ground_height_m(-std::numeric_limits<double>::infinity()).is_ok());
  ASSERT_TRUE(sim.reset(Vec3(0, 0, 1), Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), &zero).is_ok());
  ASSERT_TRUE(sim.step(off.data(), p.rotor_count, 2000).is_ok());
  EXPECT_LT(sim.state().position_m.z(), -5.0);
  EXPECT_EQ(sim.state().touchdowns, 0);
}

}  // namespace urbanflight
