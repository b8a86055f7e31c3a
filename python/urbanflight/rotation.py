"""Attitude conversions: ENU world, FLU body, ZYX Euler [roll, pitch, yaw] (docs/frames.md).

``rotation_from_euler``, ``quaternion_from_euler``, ``tilt_from_euler`` and ``euler_rates`` take
one (3,) triple or an (N, 3) array of them; each row goes through the C++ function."""

from __future__ import annotations

from ._core.rotation import (
    euler_from_quaternion,
    euler_from_rotation,
    euler_rate_matrix,
    euler_rate_matrix_inverse,
    euler_rates,
    quaternion_from_euler,
    rotation_from_euler,
    tilt_from_euler,
)

__all__ = [
    "euler_from_quaternion",
    "euler_from_rotation",
    "euler_rate_matrix",
    "euler_rate_matrix_inverse",
    "euler_rates",
    "quaternion_from_euler",
    "rotation_from_euler",
    "tilt_from_euler",
]
