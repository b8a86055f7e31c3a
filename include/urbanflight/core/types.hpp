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

constexpr double kGravity = 9.80665;          // m/s^2, standard gravity
constexpr double kAirDensitySeaLevel = 1.225;  // kg/m^3, ISA sea level
constexpr double kPi = 3.14159265358979323846;

inline double deg_to_rad(double deg) noexcept { return deg * kPi / 180.0; }
inline double rad_to_deg(double rad) noexcept { return rad * 180.0 / kPi; }

inline bool all_finite(const Vec3& v) noexcept { return v.allFinite(); }
inline bool is_finite(double x) noexcept { return std::isfinite(x); }

// Gravity acceleration in the ENU world frame, g = [0 0 -g] (paper Section III.A).
inline Vec3 gravity_enu() noexcept { return Vec3(0.0, 0.0, -kGravity); }

}  // namespace urbanflight
