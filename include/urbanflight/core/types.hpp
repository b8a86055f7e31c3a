// Fixed-size Eigen types shared by every module, and physical constants.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>

namespace urbanflight {

using Vec3 = Eigen::Vector3d;
using Vec4 = Eigen::Vector4d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;

constexpr double kGravity = 9.80665;           // m/s^2, standard gravity
constexpr double kAirDensitySeaLevel = 1.225;  // kg/m^3, ISA sea level
constexpr double kPi = 3.14159265358979323846;

inline double deg_to_rad(double deg) noexcept { return deg * kPi / 180.0; }
inline double rad_to_deg(double rad) noexcept { return rad * 180.0 / kPi; }

// True when every coefficient is finite. Use this, not Eigen's allFinite(): that computes
// x - x, and inf - inf raises FE_INVALID, so a validation that rejects an infinite input
// would itself trap under floating-point traps (tests/cpp/test_main.cpp). No arithmetic here.
template <typename Derived>
inline bool all_finite(const Eigen::DenseBase<Derived>& m) noexcept {
  bool ok = true;
  for (Eigen::Index j = 0; j < m.cols(); ++j)
    for (Eigen::Index i = 0; i < m.rows(); ++i) ok &= std::isfinite(m.coeff(i, j));
  return ok;
}
inline bool is_finite(double x) noexcept { return std::isfinite(x); }

// Gravity acceleration in the ENU world frame, g = [0 0 -g] (paper Section III.A).
inline Vec3 gravity_enu() noexcept { return Vec3(0.0, 0.0, -kGravity); }

}  // namespace urbanflight
