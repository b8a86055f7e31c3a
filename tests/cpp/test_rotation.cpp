// Attitude conversions: round trips, the Euler-rate matrix H(E) of eq. (34) and its inverse.
#include <gtest/gtest.h>

#include <random>

#include "urbanflight/core/rotation.hpp"

namespace urbanflight {
namespace {

Vec3 random_euler(std::mt19937_64& rng, double max_pitch = 1.5) {
  std::uniform_real_distribution<double> roll(-kPi, kPi), pitch(-max_pitch, max_pitch), yaw(-kPi, kPi);
  return Vec3(roll(rng), pitch(rng), yaw(rng));
}

double angle_diff(double a, double b) { return std::abs(wrap_angle(a - b)); }

}  // namespace

TEST(Rotation, EulerMatrixRoundTrip) {
  std::mt19937_64 rng(1);
  for (int i = 0; i < 10000; ++i) {
    const Vec3 e = random_euler(rng);
    const Vec3 back = euler_from_rotation(rotation_from_euler(e));
    for (int k = 0; k < 3; ++k) EXPECT_LT(angle_diff(back(k), e(k)), 1e-9) << i;
  }
}

TEST(Rotation, EulerQuaternionRoundTrip) {
  std::mt19937_64 rng(2);
  for (int i = 0; i < 10000; ++i) {
    const Vec3 e = random_euler(rng);
    const Quat q = quaternion_from_euler(e);
    EXPECT_NEAR(q.norm(), 1.0, 1e-14);
    const Vec3 back = euler_from_quaternion(q);
    for (int k = 0; k < 3; ++k) EXPECT_LT(angle_diff(back(k), e(k)), 1e-9) << i;
  }
}

TEST(Rotation, QuaternionAndMatrixAgree) {
  std::mt19937_64 rng(3);
  for (int i = 0; i < 1000; ++i) {
    const Vec3 e = random_euler(rng);
    const Mat3 r = rotation_from_euler(e);
    EXPECT_LT((rotation_from_quaternion(quaternion_from_euler(e)) - r).norm(), 1e-12);
    EXPECT_LT((rotation_from_quaternion(quaternion_from_rotation(r)) - r).norm(), 1e-12);
    EXPECT_LT((r * r.transpose() - Mat3::Identity()).norm(), 1e-12);
    EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
  }
}

TEST(Rotation, EulerIsZyxWithEnuFlu) {
  // Yaw +90 deg turns body forward (x) to world north (+y); pitch +90 deg turns
  // body forward down (-z) in ENU/FLU with R = Rz Ry Rx.
  EXPECT_LT((rotation_from_euler(Vec3(0, 0, kPi / 2)) * Vec3::UnitX() - Vec3::UnitY()).norm(), 1e-15);
  EXPECT_LT((rotation_from_euler(Vec3(0, kPi / 2, 0)) * Vec3::UnitX() + Vec3::UnitZ()).norm(), 1e-15);
  EXPECT_LT((rotation_from_euler(Vec3(kPi / 2, 0, 0)) * Vec3::UnitY() - Vec3::UnitZ()).norm(), 1e-15);
}

TEST(Rotation, EulerRateMatrixTimesInverseIsIdentity) {
  std::mt19937_64 rng(4);
  for (int i = 0; i < 10000; ++i) {
    const Vec3 e = random_euler(rng, 1.4);  // |pitch| <= 80 deg, away from the singularity
    const Mat3 prod = euler_rate_matrix(e) * euler_rate_matrix_inverse(e);
    EXPECT_LT((prod - Mat3::Identity()).norm(), 1e-12) << i;
  }
}

TEST(Rotation, EulerRateMatrixMatchesNumericalDerivative) {
  // dE/dt = H(E) omega, checked against a central difference of E along R(t) = R0 exp(hat(omega) t).
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> w(-2.0, 2.0);
  for (int i = 0; i < 500; ++i) {
    const Vec3 e = random_euler(rng, 1.2);
    const Vec3 omega(w(rng), w(rng), w(rng));
    const Mat3 r0 = rotation_from_euler(e);
    const double h = 1e-6;
    const Mat3 rp = r0 * Eigen::AngleAxisd(omega.norm() * h, omega.normalized()).toRotationMatrix();
    const Mat3 rm = r0 * Eigen::AngleAxisd(-omega.norm() * h, omega.normalized()).toRotationMatrix();
    const Vec3 ep = euler_from_rotation(rp), em = euler_from_rotation(rm);
    Vec3 de;
    for (int k = 0; k < 3; ++k) de(k) = wrap_angle(ep(k) - em(k)) / (2 * h);
    EXPECT_LT((de - euler_rate_matrix(e) * omega).norm(), 1e-6 * (1 + omega.norm())) << i;
  }
}

TEST(Rotation, TiltAngle) {
  EXPECT_NEAR(tilt_angle(rotation_from_euler(Vec3(0.3, 0, 1.0))), 0.3, 1e-12);
  EXPECT_NEAR(tilt_angle(rotation_from_euler(Vec3(0, -0.4, -2.0))), 0.4, 1e-12);
}

TEST(Rotation, WrapAngleRange) {
  EXPECT_NEAR(wrap_angle(3 * kPi), kPi, 1e-12);
  EXPECT_NEAR(wrap_angle(-3 * kPi), kPi, 1e-12);
  EXPECT_NEAR(wrap_angle(0.5), 0.5, 1e-15);
  EXPECT_NEAR(wrap_angle(-kPi + 1e-3), -kPi + 1e-3, 1e-12);
}

}  // namespace urbanflight
