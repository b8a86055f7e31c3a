"""Python API of estimation and control: track() on analytic references (hover,
circle, figure-eight), adaptive vs baseline in wind, the step() classes, bad input."""

from __future__ import annotations

import numpy as np
import pytest

import urbanflight as uf


class Samples:
    def __init__(self, **kw):
        self.__dict__.update(kw)


class Hover:
    def __init__(self, z=20.0, duration=4.0):
        self.z, self.duration = z, duration

    def sample(self, t):
        t = np.atleast_1d(t)
        p = np.zeros((len(t), 3))
        p[:, 2] = self.z
        z = np.zeros_like(p)
        return Samples(position=p, velocity=z, acceleration=z, jerk=z, euler=z.copy())


class FigureEight:
    """x = A sin(w t), y = (B/2) sin(2 w t) at altitude z, closed-form derivatives."""

    def __init__(self, a=12.0, b=8.0, w=0.35, z=20.0, duration=15.0):
        self.a, self.b, self.w, self.z, self.duration = a, b, w, z, duration

    def sample(self, t):
        t = np.atleast_1d(t)
        a, hb, w, w2 = self.a, 0.5 * self.b, self.w, 2 * self.w
        p = np.stack([a * np.sin(w * t), hb * np.sin(w2 * t), np.full_like(t, self.z)], axis=1)
        v = np.stack([a * w * np.cos(w * t), hb * w2 * np.cos(w2 * t), 0 * t], axis=1)
        acc = np.stack([-a * w**2 * np.sin(w * t), -hb * w2**2 * np.sin(w2 * t), 0 * t], axis=1)
        j = np.stack([-a * w**3 * np.cos(w * t), -hb * w2**3 * np.cos(w2 * t), 0 * t], axis=1)
        yaw = np.unwrap(np.arctan2(v[:, 1], v[:, 0]))
        euler = np.stack([0 * t, 0 * t, yaw], axis=1)
        return Samples(position=p, velocity=v, acceleration=acc, jerk=j, euler=euler)


def test_track_hover_in_still_air_holds_position():
    r = uf.track(Hover(duration=3.0))
    assert isinstance(r, uf.TrackingResult)
    assert r.position.shape == (3001, 3)
    assert r.rotor_thrust_n.shape == (3001, 8)
    assert r.max_position_error_m < 0.05
    assert np.all(np.isfinite(r.wind_hat))


def test_adaptive_halves_rms_error_of_baseline_in_wind():
    wind = uf.wind.Constant([6.0, 0.0, 0.0], [0.0, 0.0, 1.7])
    base = uf.track(FigureEight(), wind=wind, controller="baseline")
    adapt = uf.track(FigureEight(), wind=wind, controller="adaptive")
    assert adapt.rms_position_error_m <= 0.5 * base.rms_position_error_m
    assert adapt.max_tilt_rad < np.deg2rad(45.0)
    # The drag estimate follows the truth once converged.
    k = slice(3000, None)
    err = np.linalg.norm(adapt.drag_force_hat_n[k] - adapt.drag_force_true_n[k], axis=1)
    assert np.sqrt(np.mean(err**2)) < 0.15 * np.sqrt(np.mean(np.sum(adapt.drag_force_true_n[k] ** 2, axis=1)))


def test_track_with_a_failed_rotor_holds_hover():
    r = uf.track(Hover(duration=4.0), failed_rotor=2)
    assert r.max_position_error_m < 0.3
    assert np.all(r.rotor_thrust_n[-1, 2] < 1e-6)


def test_track_rejects_bad_input():
    with pytest.raises(uf.InvalidInputError):
        uf.track(Hover(), controller="pid")
    with pytest.raises(uf.InvalidInputError):
        uf.track(Hover(), baseline_gain_scale=-1.0)
    bad = Hover()
    bad.sample = lambda t: Samples(
        position=np.full((len(np.atleast_1d(t)), 3), np.nan),
        velocity=np.zeros((len(np.atleast_1d(t)), 3)),
        acceleration=np.zeros((len(np.atleast_1d(t)), 3)),
    )
    with pytest.raises(uf.InvalidInputError):
        uf.track(bad)
    with pytest.raises(uf.InvalidInputError):
        uf.track(Hover(), wind="strong")


def test_estimator_step_converges_and_rejects_nan():
    v = uf.vehicles.s1000()
    est = uf.control.DragEstimator(v)
    s0 = np.array([1.0, -0.5, 0.2])
    for k in range(3000):
        out = est.step(s0 * k * 1e-3, [1, 0, 0, 0], [0, 0, 0], v.mass_kg * 9.80665, [0, 0, 0])
    assert np.allclose(out["drag_accel"], s0, atol=1e-3)
    with pytest.raises(uf.InvalidInputError):
        est.step([np.nan, 0, 0], [1, 0, 0, 0], [0, 0, 0], 90.0, [0, 0, 0])


def test_baseline_and_augmentation_steps():
    v = uf.vehicles.s1000()
    bl = uf.control.BaselineController(v)
    u, tau = bl.step(1.0, 0.0, [0.1, 0, 0], [0, 0, 0])
    assert u < 0
    assert tau[0] < 0
    aug = uf.control.AdaptiveAugmentation(v)
    z3 = [0.0, 0.0, 0.0]
    out = aug.step(0.0, 0.0, 0.0, 9.80665, 0.0, z3, z3, z3, z3, z3, z3)
    assert abs(out["thrust_accel"]) < 1e-9
    assert out["altitude_gains"].shape == (3,)
