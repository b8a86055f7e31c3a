// Vehicle parameters: presets are valid, validate() names the wrong field.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "urbanflight/vehicle/presets.hpp"

namespace urbanflight {
namespace {

void expect_invalid(const VehicleParams& p, const std::string& field) {
  const Status s = p.validate();
  EXPECT_EQ(s.code(), StatusCode::kInvalidInput) << field;
  EXPECT_NE(std::string(s.message()).find(field), std::string::npos)
      << "message '" << s.message() << "' does not name " << field;
}

}  // namespace

TEST(VehiclePresets, AllValidate) {
  for (const VehicleParams& p : {s1000(), hexacopter(), quadrotor()}) {
    const Status s = p.validate();
    EXPECT_TRUE(s.is_ok()) << s.message();
  }
}

TEST(VehiclePresets, S1000GeometryMatchesSpecSheet) {
  const VehicleParams p = s1000();
  ASSERT_EQ(p.rotor_count, 8);
  double max_diag = 0.0;
  int ccw = 0;
  for (int i = 0; i < 8; ++i) {
    EXPECT_NEAR(p.rotors[i].position_m.head<2>().norm(), 0.5225, 1e-12);
    EXPECT_NEAR(2 * p.rotors[i].radius_m, 0.381, 1e-12);
    ccw += p.rotors[i].spin > 0;
    for (int j = 0; j < 8; ++j)
      max_diag = std::max(max_diag, (p.rotors[i].position_m - p.rotors[j].position_m).norm());
  }
  EXPECT_EQ(ccw, 4);
  EXPECT_NEAR(max_diag, 1.045, 1e-9);  // 1045 mm diagonal wheelbase
  EXPECT_DOUBLE_EQ(p.thrust_coeff_n_per_radps2, 5.41e-5);
}

TEST(VehiclePresets, QuadrotorMatchesRotorPyCrazyflie) {
  const VehicleParams p = quadrotor();
  EXPECT_DOUBLE_EQ(p.mass_kg, 0.03);
  EXPECT_DOUBLE_EQ(p.inertia_kgm2(0, 0), 1.43e-5);
  EXPECT_DOUBLE_EQ(p.inertia_kgm2(2, 2), 2.89e-5);
  EXPECT_NEAR(p.rotors[0].position_m.norm(), 0.043, 1e-9);
  EXPECT_DOUBLE_EQ(p.thrust_coeff_n_per_radps2, 2.3e-8);
  EXPECT_DOUBLE_EQ(p.torque_coeff_nm_per_radps2, 7.8e-10);
}

TEST(VehiclePresets, HoverThrustIsEqualShareForSymmetricLayouts) {
  for (const VehicleParams& p : {s1000(), hexacopter(), quadrotor()}) {
    RotorVector f;
    ASSERT_TRUE(hover_rotor_thrust(p, &f).is_ok());
    for (int i = 0; i < p.rotor_count; ++i)
      EXPECT_NEAR(f(i), p.weight_n() / p.rotor_count, 1e-12 * p.weight_n());
    const Vec4 w = allocation_matrix(p) * f;
    EXPECT_NEAR(w(0), p.weight_n(), 1e-12 * p.weight_n());
    EXPECT_LT(w.tail<3>().norm(), 1e-12 * p.weight_n());
  }
}

TEST(VehicleValidate, RejectsNonPositiveOrNonFiniteMass) {
  VehicleParams p = s1000();
  p.mass_kg = 0.0;
  expect_invalid(p, "mass_kg");
  p.mass_kg = -3.0;
  expect_invalid(p, "mass_kg");
  p.mass_kg = std::numeric_limits<double>::quiet_NaN();
  expect_invalid(p, "mass_kg");
  p.mass_kg = std::numeric_limits<double>::infinity();
  expect_invalid(p, "mass_kg");
}

TEST(VehicleValidate, RejectsInertiaNotPositiveDefinite) {
  VehicleParams p = s1000();
  p.inertia_kgm2(1, 1) = -0.1;
  expect_invalid(p, "inertia_kgm2");
  p = s1000();
  p.inertia_kgm2(0, 1) = 0.05;  // not symmetric
  expect_invalid(p, "inertia_kgm2");
  p = s1000();
  p.inertia_kgm2 = Vec3(0.1, 0.1, 0.5).asDiagonal();  // violates I1 + I2 >= I3
  expect_invalid(p, "inertia_kgm2");
  p = s1000();
  p.inertia_kgm2(2, 2) = std::numeric_limits<double>::quiet_NaN();
  expect_invalid(p, "inertia_kgm2");
}

TEST(VehicleValidate, RejectsFewerThanThreeRotors) {
  VehicleParams p = quadrotor();
  p.rotor_count = 2;
  expect_invalid(p, "rotor_count");
  p.rotor_count = 13;
  expect_invalid(p, "rotor_count");
}

TEST(VehicleValidate, RejectsCoincidentRotors) {
  VehicleParams p = s1000();
  p.rotors[3].position_m = p.rotors[1].position_m;
  expect_invalid(p, "rotors[3].position_m");
}

TEST(VehicleValidate, RejectsLayoutWithoutYawTorque) {
  VehicleParams p = s1000();
  for (int i = 0; i < p.rotor_count; ++i) p.rotors[i].spin = 1;
  expect_invalid(p, "yaw");
}

TEST(VehicleValidate, RejectsCollinearLayoutWithoutRollTorque) {
  VehicleParams p = hexacopter();
  for (int i = 0; i < p.rotor_count; ++i) p.rotors[i].position_m = Vec3(0.1 * (i - 2.5), 0.0, 0.0);
  expect_invalid(p, "rank");
}

// Three rotors span at most three of the four axes (thrust, roll, pitch, yaw): the rank check
// rejects them and reports the fourth singular value, which is zero up to rounding (the
// quadrotor's largest is of order 1).
TEST(VehicleValidate, RejectsThreeRotorsWithRankBelowFour) {
  VehicleParams p = quadrotor();
  p.rotor_count = 3;
  int spin_sum = 0;
  for (int i = 0; i < 3; ++i) spin_sum += p.rotors[i].spin;
  ASSERT_NE(std::abs(spin_sum), 3) << "mixed spins expected, so the yaw message does not apply";
  const Status s = p.validate();
  ASSERT_EQ(s.code(), StatusCode::kInvalidInput);
  const std::string msg = s.message();
  EXPECT_NE(msg.find("rank < 4"), std::string::npos) << msg;
  const std::size_t at = msg.find("singular value ");
  ASSERT_NE(at, std::string::npos) << msg;
  const double sv3 = std::stod(msg.substr(at + 15));
  EXPECT_TRUE(std::isfinite(sv3)) << msg;
  EXPECT_LE(std::abs(sv3), 1e-12) << msg;
}

TEST(VehicleValidate, RejectsBadRotorFields) {
  VehicleParams p = s1000();
  p.rotors[2].spin = 0;
  expect_invalid(p, "rotors[2].spin");
  p = s1000();
  p.rotors[5].radius_m = -0.1;
  expect_invalid(p, "rotors[5].radius_m");
  p = s1000();
  p.rotor_thrust_max_n = 1.0;  // cannot lift the vehicle
  expect_invalid(p, "rotor_thrust_max_n");
  p = s1000();
  p.motor_time_constant_s = 0.0;
  expect_invalid(p, "motor_time_constant_s");
  p = s1000();
  p.drag_coeff_n_per_mps2(1) = -1.0;
  expect_invalid(p, "drag_coeff_n_per_mps2[1]");
}

TEST(VehicleValidate, RejectsTiltLimitOutsideOpenQuarterTurn) {
  VehicleParams p = s1000();
  p.max_tilt_rad = 0.0;
  expect_invalid(p, "max_tilt_rad");
  p.max_tilt_rad = kPi / 2;
  expect_invalid(p, "max_tilt_rad");
  p = s1000();
  p.max_body_rate_radps = -1.0;
  expect_invalid(p, "max_body_rate_radps");
}

}  // namespace urbanflight

namespace urbanflight {

// Fuzz finding (tests/fuzz/corpus/vehicle_allocator/repro-subnormal-thrust-coeff): a
// subnormal thrust coefficient passed validate() while k_q / k_t overflowed to
// infinity, so allocation_matrix() had an infinite yaw row (and the allocator NaN thrusts).
TEST(VehicleValidate, RejectsTorqueToThrustRatioThatOverflows) {
  VehicleParams p = s1000();
  p.thrust_coeff_n_per_radps2 = std::numeric_limits<double>::denorm_min();
  expect_invalid(p, "torque_coeff_nm_per_radps2 / thrust_coeff_n_per_radps2");
  p = s1000();
  p.torque_coeff_nm_per_radps2 = 1e300;
  p.thrust_coeff_n_per_radps2 = 1e-10;
  expect_invalid(p, "torque_coeff_nm_per_radps2 / thrust_coeff_n_per_radps2");
  // A large but finite ratio passes this check (the rank check then rejects the layout,
  // whose yaw row dwarfs the others) and its matrix is finite.
  p = s1000();
  p.thrust_coeff_n_per_radps2 = 1e-300;
  EXPECT_EQ(std::string(p.validate().message()).find("torque_coeff_nm_per_radps2 /"), std::string::npos)
      << p.validate().message();
  EXPECT_TRUE(allocation_matrix(p).allFinite());
}

}  // namespace urbanflight
