"""
Attitude conversions (ENU world, FLU body, ZYX Euler)
"""
from __future__ import annotations
import numpy
import numpy.typing
import typing
__all__: list[str] = ['euler_from_quaternion', 'euler_from_rotation', 'euler_rate_matrix', 'euler_rate_matrix_inverse', 'euler_rates', 'quaternion_from_euler', 'rotation_from_euler', 'tilt_from_euler']
def euler_from_quaternion(quaternion: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
    ...
def euler_from_rotation(world_R_body: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
    """
    ZYX Euler [roll pitch yaw] of a rotation matrix
    """
def euler_rate_matrix(euler: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
    """
    H(E) of eq. (34): dE/dt = H omega
    """
def euler_rate_matrix_inverse(euler: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
    """
    H^-1(E) of eq. (35)
    """
def euler_rates(euler: typing.Any, body_rate: typing.Any) -> typing.Any:
    """
    dE/dt = H(E) omega of eq. (34) [rad/s]: (3,) for (3,) inputs, (N, 3) for (N, 3)
    """
def quaternion_from_euler(euler: typing.Any) -> typing.Any:
    """
    unit quaternion [w x y z]: (4,) for (3,), (N, 4) for (N, 3)
    """
def rotation_from_euler(euler: typing.Any) -> typing.Any:
    """
    world_R_body = Rz(yaw) Ry(pitch) Rx(roll): (3, 3) for (3,), (N, 3, 3) for (N, 3)
    """
def tilt_from_euler(euler: typing.Any) -> typing.Any:
    """
    tilt of the body z axis from the vertical [rad]: a float for (3,), (N,) for (N, 3)
    """
