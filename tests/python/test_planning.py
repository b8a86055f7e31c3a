"""Python entry points of the planner: plan(), Trajectory, samples, errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

import urbanflight as uf

ROUTE = [[0, 0, 10], [50, 0, 10], [50, 40, 10], [10, 40, 14]]


def test_plan_defaults_to_s1000_and_samples_arrays():
    traj = uf.plan(ROUTE)
    assert isinstance(traj, uf.Trajectory)
    assert traj.duration > 0
    kinds = [s["kind"] for s in traj.segments]
    assert "turn" in kinds
    assert "straight" in kinds
    for s in traj.segments:
        assert s["t1"] >= s["t0"]
    t = np.linspace(0, traj.duration, 777)
    s = traj.sample(t)
    for name in ("position", "velocity", "acceleration", "jerk", "euler", "body_rate"):
        assert s[name].shape == (777, 3)
        assert np.all(np.isfinite(s[name]))
    assert s.quaternion.shape == (777, 4)
    assert s.thrust.shape == (777,)
    np.testing.assert_allclose(np.linalg.norm(s.quaternion, axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(s.position[0], ROUTE[0], atol=1e-12)
    np.testing.assert_allclose(s.position[-1], ROUTE[-1], atol=1e-9)


def test_sample_float_gives_one_row():
    traj = uf.plan(ROUTE)
    s = traj.sample(1.0)
    assert s.position.shape == (1, 3)


def test_limits_hold_and_turn_has_zero_sideslip():
    v = uf.vehicles.s1000()
    lim = uf.PlannerLimits.from_vehicle(v)
    traj = uf.plan(ROUTE, vehicle=v)
    s = traj.sample(np.linspace(0, traj.duration, 5000))
    assert s.thrust.max() <= lim.max_thrust_mps2 * (1 + 1e-6)
    assert np.linalg.norm(s.body_rate, axis=1).max() <= lim.max_body_rate_radps * (1 + 1e-6)
    tilt = np.arccos(np.clip(np.cos(s.euler[:, 0]) * np.cos(s.euler[:, 1]), -1, 1))
    assert tilt.max() <= lim.max_tilt_rad * (1 + 1e-6)
    # body y axis from the quaternion: velocity has no component along it
    w, x, y, z = s.quaternion.T
    e2 = np.stack([2 * (x * y - w * z), 1 - 2 * (x * x + z * z), 2 * (y * z + w * x)], axis=1)
    speed = np.linalg.norm(s.velocity, axis=1)
    moving = speed > 0.1
    slip = np.abs(np.sum(e2 * s.velocity, axis=1))[moving] / speed[moving]
    assert slip.max() < 1e-6


def test_waypoints_passed_with_times():
    traj = uf.plan(ROUTE)
    kinds = [w["kind"] for w in traj.waypoints]
    assert kinds[0] == "start"
    assert "turn_entry" in kinds
    assert "turn_exit" in kinds
    for w in traj.waypoints:
        p = traj.sample(w["time"]).position[0]
        np.testing.assert_allclose(p, w["position"], atol=1e-6)
    assert [c["source_index"] for c in traj.skipped] == [1, 2]


def test_limits_dict_start_dict_and_disturbance():
    d = uf.DisturbanceEstimate()
    d.drag_accel_mps2 = [0.5, -0.2, 0.0]
    d.air_angular_velocity_radps = [0.0, 0.0, 0.8]
    start = {"position": [1.0, 2.0, 10.5], "velocity": [3.0, 0.5, 0.0], "acceleration": [0.2, 0.0, 0.1]}
    traj = uf.plan(ROUTE, limits={"max_speed_mps": 8.0}, start=start, disturbance=d)
    s = traj.sample(0.0)
    np.testing.assert_allclose(s.position[0], start["position"], atol=1e-12)
    np.testing.assert_allclose(s.velocity[0], start["velocity"], atol=1e-12)
    np.testing.assert_allclose(s.acceleration[0], start["acceleration"], atol=1e-12)
    assert traj.segments[0]["kind"] == "lateral_correction"
    v = traj.sample(np.linspace(0, traj.duration, 2000)).velocity
    assert np.linalg.norm(v, axis=1).max() <= 8.0 + 1e-9


def test_obstacle_callable_shrinks_corner():
    calls = []

    def triangle_free(a, b, c):
        calls.append(1)
        # obstacle occupies the corner region x > 45, y < 5
        pts = np.array([a, b, c])
        return not (pts[:, 0].max() > 45 and pts[:, 1].min() < 5 and pts[:, 1].max() > 1)

    traj = uf.plan([[0, 0, 10], [50, 0, 10], [50, 40, 10]], obstacles=triangle_free)
    assert calls
    turn = next(s for s in traj.segments if s["kind"] == "turn")
    assert turn["start"][0] >= 45 - 1e-9


def test_obstacle_object_point_inside_raises():
    class Obs:
        def point_free(self, p):
            return np.linalg.norm(np.asarray(p) - [50, 0, 10]) > 1.0

        def triangle_free(self, a, b, c):
            return True

    with pytest.raises(uf.InvalidInputError, match=r"waypoints\[1\].*obstacle"):
        uf.plan([[0, 0, 10], [50, 0, 10], [50, 40, 10]], obstacles=Obs())


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"waypoints": [[0, 0, 0]]}, "waypoints"),
        ({"waypoints": [[0, 0, 0], [1, float("nan"), 0]]}, r"waypoints\[1\]"),
        ({"waypoints": [[0, 0, 0], [1, 0, 0], [1, 0, 0]]}, "repeats"),
        ({"waypoints": [[0, 0, 0], [5, 0, 0]], "limits": {"max_thrust_mps2": 9.0}}, "max_thrust_mps2"),
        ({"waypoints": [[0, 0, 0], [5, 0, 0]], "limits": {"max_tilt_rad": math.radians(90)}}, "max_tilt_rad"),
        ({"waypoints": [[0, 0, 0], [5, 0, 0]], "limits": {"max_tilt_rad": 0.0}}, "max_tilt_rad"),
        ({"waypoints": [[0, 0, 0], [5, 0, 0]], "limits": {"max_body_rate_radps": 0.0}}, "max_body_rate"),
        ({"waypoints": [[0, 0, 0], [5, 0, 0]], "limits": {"max_yaw_rate_radps": -1.0}}, "max_yaw_rate"),
        ({"waypoints": "not an array"}, "waypoints"),
        ({"waypoints": [[0, 0, 0], [5, 0, 0]], "limits": {"bogus": 1}}, "bogus"),
    ],
)
def test_bad_input_raises_invalid_input_naming_problem(kwargs, match):
    with pytest.raises(uf.InvalidInputError, match=match):
        uf.plan(**kwargs)


def test_infeasible_raises_infeasible_error():
    d = uf.DisturbanceEstimate()
    d.drag_accel_mps2 = [0.0, 0.0, -15.0]  # pushes down harder than the thrust can hold
    with pytest.raises(uf.InfeasibleError, match="hover"):
        uf.plan([[0, 0, 0], [5, 0, 0]], disturbance=d)


def test_continuity_at_junctions():
    traj = uf.plan([*ROUTE, [10, 40, 30], [-20, 10, 30]])
    eps = 1e-7
    for seg in traj.segments[:-1]:
        t = seg["t1"]
        a = traj.sample([t - eps, t + eps])
        assert np.linalg.norm(a.position[1] - a.position[0]) < 1e-5
        assert np.linalg.norm(a.velocity[1] - a.velocity[0]) < 1e-4
        assert np.linalg.norm(a.acceleration[1] - a.acceleration[0]) < 1e-3
        dq = abs(np.dot(a.quaternion[0], a.quaternion[1]))
        assert dq > 1 - 1e-8


def test_disturbance_drag_model_fields_validate_and_round_trip():
    """The drag model's fields (docs/planner.md, "Drag at the planned air velocity"): set by
    the constructor, a dict or with_drag_model, checked by name; the model's value is
    -c o u |u| in body axes, here with R = I against the formula written out."""
    c = np.array([0.026, 0.026, 0.047])
    d = uf.DisturbanceEstimate(wind_mps=[3.0, -4.0, 0.0], drag_coeff_per_m=c)
    assert d.has_drag_model
    v = np.array([5.0, 1.0, 0.5])
    u = v - np.array([3.0, -4.0, 0.0])
    np.testing.assert_allclose(d.drag_model_accel(v, np.eye(3), 0.0), -c * u * np.abs(u), rtol=1e-14)
    with pytest.raises(uf.InvalidInputError, match=r"disturbance\.drag_coeff_per_m"):
        uf.DisturbanceEstimate(drag_coeff_per_m=[0.02, -0.01, 0.0])
    with pytest.raises(uf.InvalidInputError, match=r"disturbance\.drag_model_ref_mps2"):
        uf.DisturbanceEstimate(drag_coeff_per_m=c, drag_model_ref_mps2=[np.inf, 0.0, 0.0])
    est = uf.DisturbanceEstimate(drag_accel_mps2=[0.5, -1.0, 0.2], wind_mps=[3.0, -4.0, 0.0])
    m = uf.planning.with_drag_model(est, c, [4.0, 0.0, 0.0], [0.0, 0.0, 0.0], 0.0)
    np.testing.assert_allclose(m.drag_coeff_per_m, c)
    assert np.all(np.isfinite(m.drag_model_ref_mps2))
    traj = uf.plan(
        [[0.0, 0.0, 10.0], [60.0, 0.0, 10.0]],
        disturbance={"wind_mps": [3.0, -4.0, 0.0], "drag_coeff_per_m": c},
    )
    assert traj.duration > 0.0
    q = np.asarray(traj.sample(np.linspace(0.0, traj.duration, 200)).quaternion)
    cos_tilt = 1.0 - 2.0 * (q[:, 1] ** 2 + q[:, 2] ** 2)  # body z . up
    assert float(np.min(cos_tilt)) >= math.cos(math.radians(35.0)) - 1e-9
