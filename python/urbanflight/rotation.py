"""Attitude conversions: ENU world, FLU body, ZYX Euler [roll, pitch, yaw] (docs/frames.md)."""

from __future__ import annotations

from ._core.rotation import (
    euler_from_quaternion,
    euler_from_rotation,
    euler_rate_matrix,
    euler_rate_matrix_inverse,
    quaternion_from_euler,
    rotation_from_euler,
)

__all__ = [
    "euler_from_quaternion",
    "euler_from_rotation",
    "euler_rate_matrix",
    "euler_rate_matrix_inverse",
    "quaternion_from_euler",
    "rotation_from_euler",
]
