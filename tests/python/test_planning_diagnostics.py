"""PlannerDiagnostics from Python (Trajectory.diagnostics), the binding limit of each
segment, refusal messages naming the limit, and the cached default limits of plan()."""

from __future__ import annotations

import math

import numpy as np
import pytest

import urbanflight as uf
from urbanflight.dynamics import GRAVITY

ROUTE = [[0, 0, 10], [50, 0, 10], [50, 40, 10], [10, 40, 14]]


def test_diagnostics_count_attempts_and_time():
    d = uf.plan(ROUTE).diagnostics
    assert d["attempts"] >= 1
    assert d["attempts"] == 1 + d["turn_retries"] + d["leg_retries"] + d["clearance_retries"]
    assert 0.0 < d["compute_time_s"] < 1.0
    assert d["bindings"] is None  # off by default


def test_bindings_name_a_limit_per_segment_and_the_cruise_binds_speed():
    traj = uf.plan(
        [[0, 0, 20], [200, 0, 20]], limits={"max_speed_mps": 5.0}, options={"explain_bindings": True}
    )
    assert traj.diagnostics["bindings"] == ["max_speed_mps"]
    seg = traj.segments[0]
    assert seg["binding"] == "max_speed_mps"
    # The sampled speed reaches the cap: use = max |v| / 5.
    s = traj.sample(np.linspace(0, traj.duration, 2001))
    vmax = np.linalg.norm(s.velocity, axis=1).max()
    assert seg["binding_use"] == pytest.approx(vmax / 5.0, abs=1e-6)
    traj = uf.plan(ROUTE, options={"explain_bindings": True})
    names = traj.diagnostics["bindings"]
    assert len(names) == len(traj.segments)
    assert all(n.startswith(("max_", "min_")) for n in names)
    assert all(0.0 < s["binding_use"] <= 1.0 + 1e-9 for s in traj.segments)


def test_infeasible_message_names_the_limit_and_the_value():
    limits = uf.PlannerLimits.from_vehicle(uf.vehicles.s1000())
    limits.max_tilt_rad = 0.4
    tilt = math.atan2(6.0, GRAVITY)  # of the hover thrust q = -g - s_v with s_v = (6, 0, 0)
    with pytest.raises(
        uf.InfeasibleError, match=rf"^max_tilt_rad: hover .* needs {tilt:.4g} rad > {0.4 * 0.98:.4g} "
    ):
        uf.plan(ROUTE, limits=limits, disturbance={"drag_accel_mps2": [6.0, 0.0, 0.0]})


def test_default_limits_are_the_s1000_and_not_shared_with_the_caller():
    a = uf.plan(ROUTE)
    b = uf.plan(ROUTE, vehicle=uf.vehicles.s1000())
    assert a.duration == b.duration
    # A caller changing limits it passes does not change the defaults.
    lim = uf.PlannerLimits.from_vehicle(uf.vehicles.s1000())
    lim.max_speed_mps = 3.0
    slow = uf.plan(ROUTE, limits=lim)
    assert slow.duration > a.duration
    assert uf.plan(ROUTE).duration == a.duration


def test_routes_longer_than_the_old_cap_of_100_plan_from_python():
    # A 300-waypoint zig-zag street route (90 deg corners, 40 m blocks): every waypoint
    # is passed or cut by a turn, the end is at rest at the last one.
    w = [[0.0, 0.0, 20.0]]
    for i in range(299):
        x, y, z = w[-1]
        w.append([x + 40.0, y, z] if i % 2 == 0 else [x, y + 40.0, z])
    traj = uf.plan(w)
    seen = {p["source_index"] for p in traj.waypoints + traj.skipped if p["source_index"] >= 0}
    assert seen == set(range(300))
    s = traj.sample(traj.duration)
    np.testing.assert_allclose(s.position[0], w[-1], atol=1e-6)
    assert np.linalg.norm(s.velocity[0]) < 1e-6
