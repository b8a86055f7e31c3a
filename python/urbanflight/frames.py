"""PX4 / aerospace conventions: ENU world + FLU body (urbanflight, ROS REP 103) <-> NED world +
FRD body (PX4, MAVLink). docs/frames.md, section "PX4 conventions (NED/FRD)".

Every function takes one vector/quaternion or an (N, 3) / (N, 4) array of them and returns the
same shape (new arrays, inputs untouched). Quaternions are [w x y z] (Hamilton), world_q_body,
as everywhere in urbanflight; outputs have w >= 0. Each conversion is its own inverse up to the
quaternion sign, so the ``*_to_enu`` / ``*_to_flu`` names are the same maps.

    position / velocity / acceleration (world):  ENU [e n u]  <->  NED [n e -u]
    body vectors (rates, forces, torques):        FLU [x y z]  <->  FRD [x -y -z]
    attitude world_q_body:   q_ned_frd = q(ENU->NED) (x) q_enu_flu (x) q(FRD->FLU)

Pure functions of numpy arrays: safe to call from any thread.
"""

from __future__ import annotations

import math

import numpy as np

from ._core import InvalidInputError

__all__ = [
    "R_FRD_FLU",
    "R_NED_ENU",
    "enu_to_ned",
    "euler_enu_flu_to_ned_frd",
    "euler_ned_frd_to_enu_flu",
    "flu_to_frd",
    "frd_to_flu",
    "ned_to_enu",
    "quaternion_enu_flu_to_ned_frd",
    "quaternion_ned_frd_to_enu_flu",
]

# v_ned = R_NED_ENU v_enu (a rotation by pi about (1, 1, 0)/sqrt(2)); v_frd = R_FRD_FLU v_flu
# (a rotation by pi about x). Both are symmetric and their own inverse.
R_NED_ENU = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
R_FRD_FLU = np.diag([1.0, -1.0, -1.0])

_S = math.sqrt(0.5)
_Q_NED_ENU = np.array([0.0, _S, _S, 0.0])  # the quaternion of R_NED_ENU
_Q_FLU_FRD = np.array([0.0, 1.0, 0.0, 0.0])  # the quaternion of R_FRD_FLU (its own inverse)


def _vec3(v, name):
    a = np.array(v, dtype=float)
    if a.shape[-1:] != (3,) or a.ndim > 2:
        msg = f"{name}: expected shape (3,) or (N, 3), got {a.shape}"
        raise InvalidInputError(msg)
    return a


def _quat(q, name):
    a = np.array(q, dtype=float)
    if a.shape[-1:] != (4,) or a.ndim > 2:
        msg = f"{name}: expected shape (4,) or (N, 4) [w x y z], got {a.shape}"
        raise InvalidInputError(msg)
    return a


def enu_to_ned(v):
    """A world vector (position, velocity, acceleration, wind) from ENU to NED: [y, x, -z]."""
    a = _vec3(v, "enu_to_ned")
    return np.stack([a[..., 1], a[..., 0], -a[..., 2]], axis=-1)


def ned_to_enu(v):
    """A world vector from NED to ENU: [y, x, -z] (the same map)."""
    a = _vec3(v, "ned_to_enu")
    return np.stack([a[..., 1], a[..., 0], -a[..., 2]], axis=-1)


def flu_to_frd(v):
    """A body vector (body rates, force, torque) from FLU to FRD: [x, -y, -z]."""
    a = _vec3(v, "flu_to_frd")
    return np.stack([a[..., 0], -a[..., 1], -a[..., 2]], axis=-1)


def frd_to_flu(v):
    """A body vector from FRD to FLU: [x, -y, -z] (the same map)."""
    a = _vec3(v, "frd_to_flu")
    return np.stack([a[..., 0], -a[..., 1], -a[..., 2]], axis=-1)


def _qmul(a, b):
    aw, ax, ay, az = np.moveaxis(a, -1, 0)
    bw, bx, by, bz = np.moveaxis(b, -1, 0)
    return np.stack(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ],
        axis=-1,
    )


def _canonical(q):
    n = np.linalg.norm(q, axis=-1, keepdims=True)
    q = q / np.where(n > 0.0, n, 1.0)
    return np.where(q[..., :1] < 0.0, -q, q)


def quaternion_enu_flu_to_ned_frd(q):
    """world_q_body from ENU/FLU to NED/FRD (PX4's vehicle_attitude.q): q(ENU->NED) (x) q (x) q(FRD->FLU)."""
    a = _quat(q, "quaternion_enu_flu_to_ned_frd")
    return _canonical(
        _qmul(_qmul(np.broadcast_to(_Q_NED_ENU, a.shape), a), np.broadcast_to(_Q_FLU_FRD, a.shape))
    )


def quaternion_ned_frd_to_enu_flu(q):
    """world_q_body from NED/FRD to ENU/FLU (the same map; both frame changes are involutions)."""
    a = _quat(q, "quaternion_ned_frd_to_enu_flu")
    return _canonical(
        _qmul(_qmul(np.broadcast_to(_Q_NED_ENU, a.shape), a), np.broadcast_to(_Q_FLU_FRD, a.shape))
    )


def _wrap(a):
    return (np.asarray(a) + math.pi) % (2.0 * math.pi) - math.pi


def euler_enu_flu_to_ned_frd(e):
    """ZYX Euler [roll, pitch, yaw] of ENU/FLU (docs/frames.md) to PX4's NED/FRD ZYX Euler:
    roll unchanged, pitch negated (FLU's positive pitch noses down, FRD's noses up),
    yaw = pi/2 - yaw (from north, clockwise), wrapped to [-pi, pi)."""
    a = _vec3(e, "euler_enu_flu_to_ned_frd")
    return np.stack([a[..., 0], -a[..., 1], _wrap(0.5 * math.pi - a[..., 2])], axis=-1)


def euler_ned_frd_to_enu_flu(e):
    """PX4's NED/FRD ZYX Euler to the ENU/FLU one (the same map)."""
    a = _vec3(e, "euler_ned_frd_to_enu_flu")
    return np.stack([a[..., 0], -a[..., 1], _wrap(0.5 * math.pi - a[..., 2])], axis=-1)
