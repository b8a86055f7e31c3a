"""
Attitude conversions (ENU world, FLU body, ZYX Euler)
"""
from __future__ import annotations
import numpy
import numpy.typing
import typing
__all__: list[str] = ['euler_from_quaternion', 'euler_from_rotation', 'euler_rate_matrix', 'euler_rate_matrix_inverse', 'quaternion_from_euler', 'rotation_from_euler']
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
def quaternion_from_euler(euler: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 1]"]:
    """
    unit quaternion [w x y z]
    """
def rotation_from_euler(euler: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
    """
    world_R_body = Rz(yaw) Ry(pitch) Rx(roll)
    """
