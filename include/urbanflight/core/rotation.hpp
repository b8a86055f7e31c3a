// Attitude representations and conversions (frames: docs/frames.md).
//
// World frame ENU (x east, y north, z up); body frame FLU (x forward, y left,
// z up). `world_R_body` maps body-frame vectors to the world frame; it is the
// paper's R_{B/E}. Euler angles E = [roll phi, pitch theta, yaw psi] in the
// ZYX convention: world_R_body = Rz(psi) Ry(theta) Rx(phi).
// Quaternions are unit Hamilton quaternions q = [w x y z] with the same
// meaning as world_R_body.
#pragma once

#include "urbanflight/core/types.hpp"

namespace urbanflight {

// Skew-symmetric matrix with hat(a) b = a x b.
Mat3 hat(const Vec3& a) noexcept;

Mat3 rotation_from_euler(const Vec3& euler_rad) noexcept;
// Inverse of rotation_from_euler with pitch in [-pi/2, pi/2]; at the pitch
// singularity (|pitch| = pi/2) roll is set to 0 and the yaw absorbs the rest.
Vec3 euler_from_rotation(const Mat3& world_R_body) noexcept;

Quat quaternion_from_euler(const Vec3& euler_rad) noexcept;
Vec3 euler_from_quaternion(const Quat& world_q_body) noexcept;
Mat3 rotation_from_quaternion(const Quat& world_q_body) noexcept;
// Shepperd's method; the result has w >= 0.
Quat quaternion_from_rotation(const Mat3& world_R_body) noexcept;

// Euler-rate matrix H(E) of eq. (34): dE/dt = H(E) omega, omega the body rate.
// Singular at cos(theta) = 0.
Mat3 euler_rate_matrix(const Vec3& euler_rad) noexcept;
// Its inverse, printed under eq. (35): omega = H^-1(E) dE/dt. Defined everywhere.
Mat3 euler_rate_matrix_inverse(const Vec3& euler_rad) noexcept;

// Tilt of the body z axis from the world vertical, in [0, pi].
double tilt_angle(const Mat3& world_R_body) noexcept;

// Wrap an angle to (-pi, pi].
double wrap_angle(double angle_rad) noexcept;

// Re-orthonormalise a nearly orthonormal matrix (polar decomposition through
// a quaternion round trip).
Mat3 orthonormalize(const Mat3& m) noexcept;

}  // namespace urbanflight
