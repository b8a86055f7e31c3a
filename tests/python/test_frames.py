"""urbanflight.frames: ENU/FLU <-> NED/FRD against hand-derived cases and scipy's rotations."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from urbanflight import frames, rotation
from urbanflight._core import InvalidInputError

S = math.sqrt(0.5)


def _q(rot):
    """scipy Rotation -> [w x y z]."""
    x, y, z, w = rot.as_quat()
    q = np.array([w, x, y, z])
    return q if q[0] >= 0 else -q


def test_positions_and_velocities_hand_cases():
    # 10 m east, 20 m north, 30 m up is 20 m north, 10 m east, 30 m above (down = -30).
    np.testing.assert_array_equal(frames.enu_to_ned([10.0, 20.0, 30.0]), [20.0, 10.0, -30.0])
    # Climbing at 2 m/s while flying north at 5 m/s: NED (5, 0, -2).
    np.testing.assert_array_equal(frames.enu_to_ned([0.0, 5.0, 2.0]), [5.0, 0.0, -2.0])
    np.testing.assert_array_equal(frames.ned_to_enu([5.0, 0.0, -2.0]), [0.0, 5.0, 2.0])
    a = np.random.default_rng(1).normal(size=(50, 3))
    np.testing.assert_array_equal(frames.ned_to_enu(frames.enu_to_ned(a)), a)
    assert frames.enu_to_ned(a).shape == (50, 3)


def test_body_rates_hand_cases():
    # FLU yaw rate +0.5 rad/s turns the nose left (counter-clockwise seen from above); in FRD
    # (z down) that is r = -0.5. Rolling right (FLU +x rate) is FRD +p; FLU +y rate (about the
    # left axis: nose down) is a negative rate about FRD's right axis (FRD nose up is +q).
    np.testing.assert_array_equal(frames.flu_to_frd([0.0, 0.0, 0.5]), [0.0, 0.0, -0.5])
    np.testing.assert_array_equal(frames.flu_to_frd([0.3, 0.2, 0.0]), [0.3, -0.2, 0.0])
    np.testing.assert_array_equal(frames.frd_to_flu([0.3, -0.2, -0.5]), [0.3, 0.2, 0.5])


def test_quaternion_hand_cases():
    # Level, nose east (identity in ENU/FLU): in NED/FRD yaw +90 deg about down.
    np.testing.assert_allclose(frames.quaternion_enu_flu_to_ned_frd([1.0, 0, 0, 0]), [S, 0, 0, S], atol=1e-15)
    # Level, nose north (ENU yaw +90 deg): the NED identity.
    np.testing.assert_allclose(frames.quaternion_enu_flu_to_ned_frd([S, 0, 0, S]), [1, 0, 0, 0], atol=1e-15)
    # Nose north, banked 30 deg right: ENU q = Rz(90) Rx(30); NED q = Rx(30) (right wing down is +roll).
    c, s = math.cos(math.radians(15)), math.sin(math.radians(15))
    q_enu = [S * c, S * s, S * s, S * c]  # [S,0,0,S] (x) [c,s,0,0]
    np.testing.assert_allclose(frames.quaternion_enu_flu_to_ned_frd(q_enu), [c, s, 0, 0], atol=1e-15)
    np.testing.assert_allclose(frames.quaternion_ned_frd_to_enu_flu([c, s, 0, 0]), q_enu, atol=1e-15)


def test_quaternion_matches_matrix_change_of_frames():
    """R_ned_frd = R_NED_ENU R_enu_flu R_FLU_FRD for random attitudes (scipy builds the matrices)."""
    rots = Rotation.random(200, random_state=3)
    q_enu = np.array([_q(r) for r in rots])
    q_ned = frames.quaternion_enu_flu_to_ned_frd(q_enu)
    assert np.all(q_ned[:, 0] >= 0)
    r_ned = Rotation.from_quat(np.column_stack([q_ned[:, 1:], q_ned[:, :1]])).as_matrix()
    expect = frames.R_NED_ENU @ rots.as_matrix() @ frames.R_FRD_FLU.T
    np.testing.assert_allclose(r_ned, expect, atol=1e-12)
    # And a body vector mapped to the world gives the same world vector in either convention.
    v_flu = np.random.default_rng(4).normal(size=(200, 3))
    w_enu = np.einsum("nij,nj->ni", rots.as_matrix(), v_flu)
    w_ned = np.einsum("nij,nj->ni", r_ned, frames.flu_to_frd(v_flu))
    np.testing.assert_allclose(w_ned, frames.enu_to_ned(w_enu), atol=1e-12)
    back = frames.quaternion_ned_frd_to_enu_flu(q_ned)
    np.testing.assert_allclose(back, q_enu, atol=1e-12)


def test_euler_hand_cases_and_consistency():
    # ENU yaw 0 (east) -> NED yaw 90 deg; ENU yaw 90 (north) -> 0; ENU yaw 180 (west) -> -90.
    for yaw_enu, yaw_ned in ((0.0, 90.0), (90.0, 0.0), (180.0, -90.0), (-90.0, -180.0)):
        e = frames.euler_enu_flu_to_ned_frd([0.0, 0.0, math.radians(yaw_enu)])
        assert math.degrees(e[2]) == pytest.approx(yaw_ned, abs=1e-12)
    # FLU +10 deg pitch noses down: FRD -10 deg; roll unchanged.
    np.testing.assert_allclose(
        frames.euler_enu_flu_to_ned_frd([0.2, math.radians(10), math.pi / 2]),
        [0.2, -math.radians(10), 0.0],
        atol=1e-15,
    )
    # Against the quaternion route: euler -> quaternion (urbanflight, ENU) -> NED -> scipy ZYX Euler.
    rng = np.random.default_rng(5)
    for _ in range(50):
        e = np.array([rng.uniform(-1.2, 1.2), rng.uniform(-1.2, 1.2), rng.uniform(-3, 3)])
        q_ned = frames.quaternion_enu_flu_to_ned_frd(np.asarray(rotation.quaternion_from_euler(e)))
        yaw, pitch, roll = Rotation.from_quat([*q_ned[1:], q_ned[0]]).as_euler("ZYX")
        got = frames.euler_enu_flu_to_ned_frd(e)
        np.testing.assert_allclose(got[:2], [roll, pitch], atol=1e-12)
        assert math.remainder(got[2] - yaw, 2 * math.pi) == pytest.approx(0.0, abs=1e-12)
        np.testing.assert_allclose(frames.euler_ned_frd_to_enu_flu(got)[:2], e[:2], atol=1e-12)


def test_bad_shapes_name_the_function():
    with pytest.raises(InvalidInputError, match="enu_to_ned"):
        frames.enu_to_ned([1.0, 2.0])
    with pytest.raises(InvalidInputError, match=r"\[w x y z\]"):
        frames.quaternion_enu_flu_to_ned_frd([1.0, 0.0, 0.0])
