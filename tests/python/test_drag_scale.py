"""The drag-coefficient scale k fitted jointly with the wind (mission/drag_scale.py,
docs/power.md section 6), against the closed form: a synthetic drag force
F = R (-k c o u |u|), u = R^T (v - w), from known k and w, at velocities and attitudes that
vary (k and w recovered) or do not (hover, one constant velocity: reported unobservable,
k held at the prior)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from mission_fixtures import short_scenario

import urbanflight as uf
from urbanflight import mission, rotation
from urbanflight import montecarlo as mc
from urbanflight.mission.drag_scale import DragScaleEstimator, fit_drag_scale
from urbanflight.mission.run import build_vehicle

C = np.array([0.25, 0.25, 0.45])  # the S1000's body drag coefficients, N/(m/s)^2
RATE_HZ = 100.0


def _attitudes(t, tilt_rad, yaw_rad):
    """world_R_body from ZYX Euler angles: a pitch of tilt_rad and a yaw per sample."""
    e = np.stack([np.zeros_like(t), tilt_rad, yaw_rad], axis=1)
    return np.asarray(rotation.rotation_from_euler(e)).reshape(-1, 3, 3), e


def _force(v, R, wind, k):
    """The closed-form drag force (ENU) of the per-axis quadratic model with k c."""
    u = np.einsum("nji,nj->ni", R, v - wind)
    return np.einsum("nij,nj->ni", R, -k * C * u * np.abs(u))


def _manoeuvre(duration_s=20.0):
    """Accelerate along x to 8 m/s, turn to y and slow down: the velocity and attitude vary."""
    t = np.arange(0.0, duration_s, 1.0 / RATE_HZ)
    speed = 8.0 * np.clip(t / 6.0, 0.0, 1.0) - 4.0 * np.clip((t - 12.0) / 6.0, 0.0, 1.0)
    heading = 0.5 * math.pi * np.clip((t - 8.0) / 4.0, 0.0, 1.0)
    v = np.stack([speed * np.cos(heading), speed * np.sin(heading), 0.3 * np.sin(0.4 * t)], axis=1)
    R, e = _attitudes(t, 0.2 * np.sin(0.5 * t), heading)
    return t, v, R, e


@pytest.mark.parametrize(
    ("k", "wind"), [(1.445, [6.0, -2.0, 0.0]), (0.6, [-3.0, 4.0, 0.0]), (1.0, [2.0, 2.0, 0.0])]
)
def test_recovers_k_and_the_wind_from_forces_at_varying_velocity(k, wind):
    t, v, R, _ = _manoeuvre()
    w = np.asarray(wind, dtype=float)
    F = _force(v, R, w, k)
    fit = fit_drag_scale(t, v, R, F, C, vertical_wind_mps=0.0, prior_std=1e6)
    assert fit.observable, fit.reason
    assert fit.raw_scale == pytest.approx(k, rel=1e-9)
    assert fit.scale == pytest.approx(k, rel=1e-6)
    assert np.allclose(fit.wind_mps[:2], w[:2], atol=1e-8)
    assert fit.scale_std < 1e-3  # no noise: the fit is exact and says so


def test_a_vertical_wind_seen_through_the_tilt_is_fitted_when_not_given():
    # The pitch varies, so the vertical wind shows in the body x force: fitted with k.
    t, v, R, _ = _manoeuvre()
    w = np.array([4.0, -1.0, 1.5])
    F = _force(v, R, w, 1.2)
    fit = fit_drag_scale(t, v, R, F, C, prior_std=1e6)
    assert fit.raw_scale == pytest.approx(1.2, rel=1e-9)
    assert np.allclose(fit.wind_mps, w, atol=1e-7)
    # Given a wrong vertical wind instead, k is off: the option matters.
    off = fit_drag_scale(t, v, R, F, C, vertical_wind_mps=0.0, prior_std=1e6)
    assert abs(off.raw_scale - 1.2) > 1e-3


def test_a_wind_that_changes_between_blocks_is_followed_with_one_k():
    # A different wind in each 4 s block (a slowly varying wind, piecewise constant), the
    # velocity varying within every block: k exact, the last block's wind recovered.
    t, v, R, _ = _manoeuvre(24.0)
    winds = np.array(
        [
            [5.0, 1.0, 0.0],
            [4.0, 2.0, 0.0],
            [6.0, -1.0, 0.0],
            [3.0, 0.0, 0.0],
            [2.0, 3.0, 0.0],
            [4.5, 1.5, 0.0],
        ]
    )
    w = winds[np.minimum((t / 4.0).astype(int), len(winds) - 1)]
    v = v + np.stack([np.sin(2.0 * t), np.cos(1.7 * t), np.zeros_like(t)], axis=1)  # excitation in each block
    F = _force(v, R, w, 1.3)
    fit = fit_drag_scale(t, v, R, F, C, vertical_wind_mps=0.0, block_s=4.0, prior_std=1e6)
    assert fit.observable, fit.reason
    assert fit.raw_scale == pytest.approx(1.3, rel=1e-9)
    assert np.allclose(fit.wind_mps[:2], winds[-1, :2], atol=1e-8)


def test_with_noise_k_is_within_its_stated_uncertainty_and_the_prior_pulls_toward_one():
    rng = np.random.default_rng(4)
    t, v, R, _ = _manoeuvre()
    F = _force(v, R, np.array([5.0, -1.0, 0.0]), 1.4) + rng.normal(0.0, 0.3, (t.size, 3))
    fit = fit_drag_scale(t, v, R, F, C, vertical_wind_mps=0.0)
    assert fit.observable
    assert abs(fit.raw_scale - 1.4) < 0.05
    # The posterior lies between the prior (1) and the data's value.
    assert 1.0 < fit.scale <= fit.raw_scale + 1e-12
    assert abs(fit.scale - 1.4) <= 3.0 * fit.scale_std + 0.02


@pytest.mark.parametrize("velocity", [[0.0, 0.0, 0.0], [7.0, -3.0, 0.0]])
def test_hover_or_one_constant_velocity_is_unobservable_and_keeps_the_prior(velocity):
    # In hover (or at one constant velocity and attitude) F = k c |v - w| (v - w) is one
    # force for a whole family of (k, w): nothing to learn, the prior is kept and said so.
    t = np.arange(0.0, 20.0, 1.0 / RATE_HZ)
    v = np.tile(np.asarray(velocity, dtype=float), (t.size, 1))
    R, _ = _attitudes(t, np.full_like(t, 0.1), np.full_like(t, 0.3))
    # (a little noise: an exactly repeated force is taken for a held estimate and left out)
    F = _force(v, R, np.array([6.0, 2.0, 0.0]), 1.45) + np.random.default_rng(1).normal(
        0.0, 1e-3, (t.size, 3)
    )
    fit = fit_drag_scale(t, v, R, F, C, vertical_wind_mps=0.0, prior_scale=1.0)
    assert not fit.observable
    assert fit.scale == 1.0
    assert fit.reason
    assert "did not vary" in fit.reason


def test_a_held_estimate_is_not_a_measurement():
    # An estimator dropout holds the force: those samples (wrong for the velocity they are
    # logged with) are left out and k stays exact.
    t, v, R, _ = _manoeuvre()
    F = _force(v, R, np.array([4.0, 1.0, 0.0]), 0.7)
    F[600:900] = F[600]  # held for 3 s while the vehicle accelerates
    fit = fit_drag_scale(t, v, R, F, C, vertical_wind_mps=0.0, prior_std=1e6)
    assert fit.raw_scale == pytest.approx(0.7, rel=1e-9)
    assert fit.samples == t.size - 299


def test_bad_input_names_the_field():
    t, v, R, _ = _manoeuvre(2.0)
    F = _force(v, R, np.zeros(3), 1.0)
    with pytest.raises(uf.InvalidInputError, match="velocity_mps"):
        fit_drag_scale(t, v[:-1], R, F, C)
    with pytest.raises(uf.InvalidInputError, match="drag_coeff_n_per_mps2"):
        fit_drag_scale(t, v, R, F, [0.0, 0.25, 0.45])
    with pytest.raises(uf.InvalidInputError, match="block_s"):
        fit_drag_scale(t, v, R, F, C, block_s=float("nan"))
    with pytest.raises(uf.InvalidInputError, match="window_s"):
        DragScaleEstimator(C, window_s=0.0)


def _log(t, v, e, F, wind_hat):
    return {"time": t, "velocity": v, "euler": e, "drag_force_hat_n": F, "wind_hat": wind_hat}


def test_the_estimator_holds_the_last_observable_value_through_a_hover():
    # Hover for 5 s, manoeuvre for 20 s, then hover for 70 s (longer than the window): the
    # hover windows are unobservable, the first keeps 1, the last the manoeuvre's k.
    t1, v1, _, e1 = _manoeuvre()
    t0 = np.arange(0.0, 5.0, 0.01)
    t2 = np.arange(0.0, 70.0, 0.01)
    t = np.concatenate([t0, t1 + 5.0, t2 + 25.0])
    v = np.vstack([np.zeros((t0.size, 3)), v1, np.zeros((t2.size, 3))])
    e = np.vstack([np.zeros((t0.size, 3)), e1, np.zeros((t2.size, 3))])
    R = np.asarray(rotation.rotation_from_euler(e)).reshape(-1, 3, 3)
    wind = np.array([5.0, 0.0, 0.0])
    F = _force(v, R, wind, 1.4) + 1e-6 * np.sin(t)[:, None]  # a hover force that is not held
    log = _log(t, v, e, F, np.zeros((t.size, 3)))
    est = DragScaleEstimator(C, settle_s=0.0)
    first = est.update_from_log(log, 4.9)  # the hover only
    assert not first.observable
    assert est.scale == 1.0
    assert est.update_from_log(log, 25.0).observable
    k20 = est.scale
    assert k20 == pytest.approx(1.4, rel=0.02)
    late = est.update_from_log(log, t[-1])
    assert not late.observable
    assert est.scale == k20


def test_the_estimated_force_of_a_mass_error_is_divided_back_to_the_true_force():
    # The estimator reports m_model s_hat = (1 + eps) F_true: with eps given, k is the
    # force's (c_true / c), not k (1 + eps).
    t, v, _, e = _manoeuvre()
    R = np.asarray(rotation.rotation_from_euler(e)).reshape(-1, 3, 3)
    eps = 1.0 / 0.8 - 1.0  # a vehicle 0.8x the model's mass
    F = (1.0 + eps) * _force(v, R, np.array([3.0, 1.0, 0.0]), 1.5)
    log = _log(t, v, e, F, np.zeros((t.size, 3)))
    kw = {"settle_s": 0.0, "vertical_wind": "zero", "prior_std": 1e6}
    assert DragScaleEstimator(C, **kw).update_from_log(log, t[-1], eps).raw_scale == pytest.approx(
        1.5, rel=1e-9
    )
    undivided = DragScaleEstimator(C, **kw).update_from_log(log, t[-1]).raw_scale
    assert undivided == pytest.approx(1.5 * (1.0 + eps), rel=1e-9)
    with pytest.raises(uf.InvalidInputError, match="weight_error_ratio"):
        DragScaleEstimator(C).update_from_log(log, t[-1], -1.0)


def test_a_mission_with_a_high_drag_learns_it_and_plans_with_it():
    # The short mission with the true drag 1.4x the model's: the first plan (after the
    # initial hover) has k = 1 (unobservable), a later one a k near 1.4; the planner's
    # coefficient is max(margin, k) times nominal.
    s = short_scenario(duration_limit_s=25.0)
    truth = build_vehicle(s)
    truth.drag_coeff_n_per_mps2 = np.asarray(truth.drag_coeff_n_per_mps2) * 1.4
    r = mission.run_mission(s, seed=2, truth_vehicle=truth)
    assert r.plans[0].drag_scale == 1.0
    later = [p.drag_scale for p in r.plans[1:]]
    assert later
    assert all(abs(math.log(k / 1.4)) < 0.25 for k in later), later
    assert r.summary["drag_scale_observable"]
    assert abs(math.log(r.summary["drag_scale"] / 1.4)) < 0.25
    assert 0.0 < r.summary["drag_scale_std"] < 0.5
    # Off: k stays 1 everywhere.
    s.planner.estimate_drag_scale = False
    r0 = mission.run_mission(s, seed=2, truth_vehicle=truth)
    assert all(p.drag_scale == 1.0 for p in r0.plans)
    assert not r0.summary["drag_scale_observable"]
    # Never observed: no uncertainty number, and the summary stays all-finite for the
    # campaign's criterion.
    assert r0.summary["drag_scale_std"] is None
    assert mc.Criteria().evaluate(r0.summary)["finite"]
