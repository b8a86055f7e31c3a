#include "urbanflight/core/rotation.hpp"

#include <algorithm>
#include <cmath>

namespace urbanflight {

Mat3 hat(const Vec3& a) noexcept {
  Mat3 m;
  m << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return m;
}

Mat3 rotation_from_euler(const Vec3& e) noexcept {
  const double cr = std::cos(e.x()), sr = std::sin(e.x());
  const double cp = std::cos(e.y()), sp = std::sin(e.y());
  const double cy = std::cos(e.z()), sy = std::sin(e.z());
  Mat3 r;
  r << cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr, sy * cp, sy * sp * sr + cy * cr,
      sy * sp * cr - cy * sr, -sp, cp * sr, cp * cr;
  return r;
}

Vec3 euler_from_rotation(const Mat3& r) noexcept {
  const double sp = std::clamp(-r(2, 0), -1.0, 1.0);
  const double pitch = std::asin(sp);
  // Near the singularity the roll/yaw split is undefined: put it all in yaw.
  if (std::abs(sp) > 1.0 - 1e-12) {
    const double yaw = std::atan2(-r(0, 1), r(1, 1));
    return Vec3(0.0, pitch, yaw);
  }
  return Vec3(std::atan2(r(2, 1), r(2, 2)), pitch, std::atan2(r(1, 0), r(0, 0)));
}

Quat quaternion_from_euler(const Vec3& e) noexcept {
  const double cr = std::cos(0.5 * e.x()), sr = std::sin(0.5 * e.x());
  const double cp = std::cos(0.5 * e.y()), sp = std::sin(0.5 * e.y());
  const double cy = std::cos(0.5 * e.z()), sy = std::sin(0.5 * e.z());
  Quat q(cy * cp * cr + sy * sp * sr, cy * cp * sr - sy * sp * cr, cy * sp * cr + sy * cp * sr,
         sy * cp * cr - cy * sp * sr);
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  return q;
}

Vec3 euler_from_quaternion(const Quat& q) noexcept {
  return euler_from_rotation(rotation_from_quaternion(q));
}

Mat3 rotation_from_quaternion(const Quat& q) noexcept { return q.normalized().toRotationMatrix(); }

Quat quaternion_from_rotation(const Mat3& r) noexcept {
  Quat q(r);  // Eigen uses Shepperd's branch selection
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  return q;
}

Mat3 euler_rate_matrix(const Vec3& e) noexcept {
  const double cr = std::cos(e.x()), sr = std::sin(e.x());
  const double cp = std::cos(e.y()), tp = std::tan(e.y());
  Mat3 h;
  h << 1.0, sr * tp, cr * tp, 0.0, cr, -sr, 0.0, sr / cp, cr / cp;
  return h;
}

Mat3 euler_rate_matrix_inverse(const Vec3& e) noexcept {
  const double cr = std::cos(e.x()), sr = std::sin(e.x());
  const double cp = std::cos(e.y()), sp = std::sin(e.y());
  Mat3 h;
  h << 1.0, 0.0, -sp, 0.0, cr, sr * cp, 0.0, -sr, cr * cp;
  return h;
}

double tilt_angle(const Mat3& r) noexcept { return std::acos(std::clamp(r(2, 2), -1.0, 1.0)); }

double wrap_angle(double a) noexcept {
  double w = std::remainder(a, 2.0 * kPi);
  if (w <= -kPi) w += 2.0 * kPi;
  return w;
}

Mat3 orthonormalize(const Mat3& m) noexcept { return quaternion_from_rotation(m).toRotationMatrix(); }

}  // namespace urbanflight
