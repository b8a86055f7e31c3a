"""urbanflight.dynamics.body_drag_accel: the C++ quadratic body-axis drag against an
independent evaluation (scipy's rotation, the drag written out per body axis)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import urbanflight as uf
from urbanflight.dynamics import body_drag_accel


def _reference(c, w, v, q_wxyz):
    r = Rotation.from_quat(np.roll(q_wxyz, -1, axis=-1)).as_matrix()  # scipy: x, y, z, w
    va_body = np.einsum("...ji,...j->...i", r, v - w)
    return np.einsum("...ij,...j->...i", r, -c * va_body * np.abs(va_body))


def test_matches_the_per_axis_formula_on_random_attitudes():
    rng = np.random.default_rng(3)
    c = np.array([0.25, 0.25, 0.45]) / 9.5
    w = np.array([4.0, -2.0, 0.5])
    v = rng.uniform(-15.0, 15.0, size=(500, 3))
    q = rng.normal(size=(500, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    got = body_drag_accel(c, w, v, q)
    assert got.shape == (500, 3)
    np.testing.assert_allclose(got, _reference(c, w, v, q), rtol=1e-12, atol=1e-12)
    one = body_drag_accel(c, w, v[7], q[7])
    assert one.shape == (3,)
    np.testing.assert_allclose(one, got[7], rtol=0, atol=0)


def test_level_attitude_opposes_the_air_velocity_with_the_square_of_its_speed():
    c = np.array([0.02, 0.03, 0.05])
    s = body_drag_accel(c, [0.0, 0.0, 0.0], [10.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0])
    np.testing.assert_allclose(s, [-0.02 * 100.0, 0.0, 0.0], rtol=1e-15)
    # Yawed by 90 deg the world x air velocity is along body -y: the y coefficient applies.
    q = [np.cos(np.pi / 4), 0.0, 0.0, np.sin(np.pi / 4)]
    s = body_drag_accel(c, [0.0, 0.0, 0.0], [10.0, 0.0, 0.0], q)
    np.testing.assert_allclose(s, [-0.03 * 100.0, 0.0, 0.0], rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize(
    ("args", "field"),
    [
        (([-0.1, 0, 0], [0, 0, 0], [1, 0, 0], [1, 0, 0, 0]), "coeff_over_mass_per_m"),
        (([0.1, 0, 0], [np.nan, 0, 0], [1, 0, 0], [1, 0, 0, 0]), "wind_mps"),
        (([0.1, 0, 0], [0, 0, 0], [[1, 0, np.inf]], [[1, 0, 0, 0]]), "velocity_mps"),
        (([0.1, 0, 0], [0, 0, 0], [1, 0, 0], [1, 0, 0]), "quaternion"),
        (([0.1, 0, 0], [0, 0, 0], [[1, 0, 0], [2, 0, 0]], [[1, 0, 0, 0]]), "quaternion"),
        (([0.1, 0, 0], [0, 0, 0], [1, 0, 0], [0, 0, 0, 0]), "quaternion"),
    ],
)
def test_bad_input_names_the_field(args, field):
    with pytest.raises(uf.InvalidInputError, match=field):
        body_drag_accel(*args)
