"""The mission's ladder when the drag-aware plan is refused (mission/planner.py
MissionPlanner.plan, docs/mission.md "When a plan is refused"), on the state of Monte Carlo
run 19 (campaign seed 1) at its 7 s replan: flying at 3.8 m/s into a gust whose drag
estimate alone needs 0.6099 rad of tilt, above the planner's check bound 0.98 x 0.6109. No
speed helps (the start is where it is); the mission must keep the drag model (spend the
tilt check margin), not fall back to a plan holding the drag at rest, which the vehicle
cannot fly. The planned attitude is checked against the drag computed independently with
urbanflight.dynamics.body_drag_accel at the planned velocity and attitude."""

from __future__ import annotations

import copy
import json
import math

import numpy as np
import pytest

from urbanflight import mission, montecarlo
from urbanflight._core import Error
from urbanflight.dynamics import body_drag_accel
from urbanflight.mission import planner as mission_planner
from urbanflight.mission.adapt import drag_coeff_per_m, drag_disturbance
from urbanflight.mission.planner import disturbance_at_rest, start_state
from urbanflight.mission.run import build_supervisor
from urbanflight.planning import DisturbanceEstimate, plan

G = 9.80665

# Run 19's replan at t = 7 s: the remaining waypoints, the reference state (start), the
# estimator's drag, wind and air angular velocity, and the measured velocity.
T_S = 7.000000000000672
WAYPOINTS = [
    [-190.0, -125.0, 25.0],
    [-205.9570126977623, -65.7146428537211, 29.0],
    [-149.9570126977623, 10.285357146278898, 29.0],
    [-101.95701269776231, 42.2853571462789, 29.0],
    [34.04298730223769, 46.2853571462789, 29.0],
    [82.04298730223769, 82.2853571462789, 37.0],
    [142.0429873022377, 122.2853571462789, 37.0],
    [190.0, 120.0, 35.0],
]
POSITION = [-193.9430713346906, -110.35024087790771, 25.988423437237355]
VELOCITY = [-0.9785312671203601, 3.6355536433311664, 0.24529184394459566]
YAW = 1.8299077575577831
DRAG = [2.2182278602682484, -7.5976145488749625, -1.513635256076705]
WIND = [5.899512005860477, -13.512051854381227, -0.023709773601929496]
AIR_RATE = [0.2037108434041915, 0.10914693779800225, -0.08666479932728269]
V_MEASURED = [-0.9870620453001818, 3.6399389780812514, 0.24466440475266976]


@pytest.fixture(scope="module")
def run19():
    spec = montecarlo.replay(1, 19)
    setup = build_supervisor(copy.deepcopy(spec.scenario))
    sup = setup.supervisor
    dist = DisturbanceEstimate(
        time_s=T_S,
        drag_accel_mps2=np.array(DRAG),
        wind_mps=np.array(WIND),
        air_angular_velocity_radps=np.array(AIR_RATE),
    )
    est = DisturbanceEstimate(time_s=T_S, drag_accel_mps2=np.array(DRAG), wind_mps=np.array(WIND))
    start = start_state(POSITION, VELOCITY, YAW, np.zeros(3))
    return sup.planner, sup.limits, start, dist, est, spec


def _thrust_axis(q):
    """Body z in ENU of (N, 4) quaternions w, x, y, z."""
    w, x, y, z = q.T
    return np.stack([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)], axis=1)


def _reference_attitude(drag, yaw):
    """The attitude hovering under `drag` with heading yaw (thrust axis along -g - s, body x
    the heading projected perpendicular to it) as a quaternion w, x, y, z."""
    b3 = np.array([0.0, 0.0, G]) - np.asarray(drag)
    b3 /= np.linalg.norm(b3)
    b2 = np.cross(b3, [math.cos(yaw), math.sin(yaw), 0.0])
    b2 /= np.linalg.norm(b2)
    b1 = np.cross(b2, b3)
    r = np.column_stack([b1, b2, b3])
    w = math.sqrt(max(0.0, 1.0 + np.trace(r))) / 2.0
    return np.array(
        [w, (r[2, 1] - r[1, 2]) / (4 * w), (r[0, 2] - r[2, 0]) / (4 * w), (r[1, 0] - r[0, 1]) / (4 * w)]
    )


def _needed_tilt(traj, vehicle, k, horizon_s=None):
    """Along the plan (every 20 ms): the angle of the thrust vector f = a - g - s the planned
    motion needs with the drag s computed here (body_drag_accel with k x the nominal
    coefficients and the wind that explains the measured drag with them, plus the estimate's
    residual at the measured state), and the angle between f and the planned thrust axis."""
    c = k * np.asarray(vehicle.drag_coeff_n_per_mps2, dtype=float) / vehicle.mass_kg
    v0 = np.array(V_MEASURED)
    w_k = v0 - (v0 - np.array(WIND)) / math.sqrt(k)  # c k |v0 - w_k|^2 = c |v0 - w|^2
    residual = np.array(DRAG) - body_drag_accel(c, w_k, v0, _reference_attitude(DRAG, YAW))
    t_end = traj.duration if horizon_s is None else min(traj.duration, horizon_s)
    smp = traj.sample(np.arange(0.0, t_end, 0.02))
    s = body_drag_accel(c, w_k, smp.velocity, smp.quaternion) + residual
    f = smp.acceleration + np.array([0.0, 0.0, G]) - s
    f_hat = f / np.linalg.norm(f, axis=1)[:, None]
    need = np.arccos(np.clip(f_hat[:, 2], -1.0, 1.0))
    axis = _thrust_axis(smp.quaternion)
    planned = np.arccos(np.clip(axis[:, 2], -1.0, 1.0))
    mismatch = np.arccos(np.clip(np.sum(f_hat * axis, axis=1), -1.0, 1.0))
    return need, planned, mismatch


def test_run19_refused_start_keeps_the_drag_model_and_the_tilt_covers_the_drag(run19):
    mp, limits, start, dist, est, _ = run19
    k = mp.s.planner.drag_coeff_margin
    assert k > 1.0
    modelled = drag_disturbance(dist, mp.vehicle, start, np.array(V_MEASURED), k)
    # The case: the drag-aware plan is refused by the start itself, at every speed.
    for v in (limits.max_speed_mps, 0.49 * limits.max_speed_mps, 2.0):
        lim = limits.copy()
        lim.max_speed_mps = v
        with pytest.raises(Error, match="max_tilt_rad: hover under the drag estimate"):
            plan(np.array(WAYPOINTS), limits=lim, obstacles=mp.occupancy, start=start, disturbance=modelled)

    traj = mp.plan(np.array(WAYPOINTS), limits, start, dist, est, np.array(V_MEASURED))
    assert mp.last_fallback == "start_margin"
    need, planned, mismatch = _needed_tilt(traj, mp.vehicle, k)
    # The planned tilt never exceeds the configured limit (only the 2 % check margin is spent) ...
    assert planned.max() <= limits.max_tilt_rad + 1e-6
    # ... and it is the tilt the drag at the planned air velocity needs (the model was kept).
    # (The drag here and the planner's agree to rounding; 1e-3 rad allows for the fixed point's
    # tolerance and the residual's reference attitude built here.)
    assert mismatch.max() < 1e-3, math.degrees(mismatch.max())
    assert need.max() <= limits.max_tilt_rad + 1e-4, math.degrees(need.max())
    # At the start the drag computed here alone needs more than the check bound (why the plan at
    # the bound was refused), and the plan tilts that far.
    assert need[0] > (1.0 - 0.02) * limits.max_tilt_rad
    assert abs(planned[0] - need[0]) < 1e-3


def test_run19_the_drag_blind_plan_does_not_cover_the_drag(run19):
    """The old fallback (drag held at rest, no model) on the same state: it plans a tilt the
    drag at its own air velocity does not allow (above 0.99 rad within 20 s against a 0.61 rad
    limit), which is what run 19 flew (RMS 0.90 m)."""
    mp, limits, start, dist, est, _ = run19
    rest = disturbance_at_rest(dist, drag_coeff_per_m(mp.vehicle), est.wind_mps)
    blind = plan(np.array(WAYPOINTS), limits=limits, obstacles=mp.occupancy, start=start, disturbance=rest)
    need, _, mismatch = _needed_tilt(blind, mp.vehicle, mp.s.planner.drag_coeff_margin, horizon_s=20.0)
    assert need.max() > limits.max_tilt_rad + math.radians(2.0), math.degrees(need.max())
    assert mismatch.max() > math.radians(2.0)


def test_run19_flies_with_the_drag_model_and_tracks(run19):
    """Run 19 itself: no drag-blind plan, the start-margin plan recorded, tracking passes."""
    *_, spec = run19
    rec = montecarlo.run_one(spec)
    assert rec["status"] == "passed", rec["criteria"]
    assert rec["summary"]["drag_blind_plans"] == 0
    assert rec["summary"]["rms_position_error_m"] < 0.5


def test_a_drag_blind_plan_is_flagged_in_the_plan_record_the_summary_and_plans_json(monkeypatch, tmp_path):
    """When no drag-aware plan exists (here: the planner made to refuse every plan with a drag
    model), the mission flies the drag-blind plan and says so: the plan record's fallback,
    summary["drag_blind_plans"] and plans.json."""
    real = mission_planner.plan_with_speed_fallback

    def refuse_the_model(waypoints, limits, obstacles, start, disturbance, **kw):
        if np.any(np.asarray(disturbance.drag_coeff_per_m) > 0.0):
            msg = "max_tilt_rad: refused here"
            raise Error(msg)
        return real(waypoints, limits, obstacles, start, disturbance, **kw)

    monkeypatch.setattr(mission_planner, "plan_with_speed_fallback", refuse_the_model)
    s = mission.default_scenario()
    s.wind.urban = False
    s.wind.gusts = False
    s.wind.constant_mps = [3.0, 0.0, 0.0]
    s.route.waypoints_m = [[0.0, 0.0, 20.0], [40.0, 0.0, 20.0]]
    s.mission.duration_limit_s = 20.0
    s.validate()
    result = mission.run_mission(s, seed=0)
    route = [p for p in result.plans if p.kind == "route"]
    assert route
    assert all(p.fallback == "drag_blind" for p in route)
    assert result.summary["drag_blind_plans"] == len(route)
    mission.write_outputs(result, tmp_path / "out", figures=False, mcap=False, html=False)
    doc = json.loads((tmp_path / "out" / "plans.json").read_text())
    assert [p["fallback"] for p in doc["plans"] if p["kind"] == "route"] == ["drag_blind"] * len(route)
