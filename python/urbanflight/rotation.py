"""Attitude conversions: ENU world, FLU body, ZYX Euler [roll, pitch, yaw] (docs/frames.md)."""
from ._core.rotation import (
    euler_from_quaternion,
    euler_from_rotation,
    euler_rate_matrix,
    euler_rate_matrix_inverse,
    quaternion_from_euler,
    rotation_from_euler,
)

__all__ = [
    "rotation_from_euler",
    "euler_from_rotation",
    "quaternion_from_euler",
    "euler_from_quaternion",
    "euler_rate_matrix",
    "euler_rate_matrix_inverse",
]
