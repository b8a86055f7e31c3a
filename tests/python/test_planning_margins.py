"""PlannerLimits.from_vehicle's tracking margins (docs/planner.md, "Defaults that track"):
plan(wp) with the defaults, flown in closed loop in the default city's urban wind, tracks
within 0.3 m RMS with the tilt at most 45 deg, on the default mission's waypoints and on
seeded random routes, while the vehicle's own limits do not; the limits themselves against
the vehicle's fields; bad margins named."""

from __future__ import annotations

import math

import numpy as np
import pytest

import urbanflight as uf
from urbanflight.mission import default_scenario

RMS_MAX_M = 0.3
TILT_MAX_DEG = 45.0
RAW = {"tilt_reserve_rad": 0.0, "thrust_fraction": 1.0, "rate_fraction": 1.0, "max_speed_mps": 15.0}


def _default_mission_waypoints() -> np.ndarray:
    """The default mission's A* waypoints (as mission.run_mission finds them)."""
    s = default_scenario()
    occ = uf.OccupancyMap(
        uf.wind.default_city(),
        resolution_m=s.occupancy.resolution_m,
        inflation_m=s.occupancy.inflation_m + s.occupancy.tracking_margin_m,
        ground_clearance_m=s.occupancy.ground_clearance_m,
        ceiling_m=s.occupancy.ceiling_m,
        map_margin_m=s.occupancy.map_margin_m,
    )
    route = uf.find_route(
        occ,
        np.asarray(s.route.start_m, float),
        np.asarray(s.route.goal_m, float),
        resolution_m=s.route.search_resolution_m,
        vertical_resolution_m=s.route.vertical_resolution_m,
        clearance_weight=s.route.clearance_weight,
        clearance_radius_m=s.route.clearance_radius_m,
    )
    return np.asarray(route.waypoints, dtype=float)


def _random_route(seed: int, n: int = 6) -> np.ndarray:
    """n waypoints over the default city: legs of 30-120 m in random directions, 15-45 m up."""
    rng = np.random.default_rng(seed)
    p = [np.array([rng.uniform(-150, 150), rng.uniform(-150, 150), rng.uniform(20, 40)])]
    for _ in range(n - 1):
        d, a = rng.uniform(30, 120), rng.uniform(0, 2 * math.pi)
        q = p[-1] + [d * math.cos(a), d * math.sin(a), rng.uniform(-8, 8)]
        q[2] = float(np.clip(q[2], 15, 45))
        p.append(q)
    return np.array(p)


ROUTES = {"default_mission": _default_mission_waypoints} | {
    f"seed{k}": (lambda k=k: _random_route(k)) for k in (0, 2, 3, 4, 7, 19)
}


def _fly(wp, limits=None):
    traj = uf.plan(wp) if limits is None else uf.plan(wp, limits=limits)
    return uf.track(traj, wind=uf.wind.Urban())


@pytest.mark.parametrize("name", sorted(ROUTES))
def test_default_plan_tracks_in_urban_wind(name):
    res = _fly(ROUTES[name]())
    assert res.rms_position_error_m <= RMS_MAX_M, name
    assert math.degrees(res.max_tilt_rad) <= TILT_MAX_DEG, name
    assert np.all(np.isfinite(res.position))


def test_vehicle_limits_do_not_track():
    """The criterion can fail: planned at the S1000's own limits, the random routes above
    track worse than 0.3 m RMS (the controller has no authority left)."""
    v = uf.vehicles.s1000()
    raw = uf.PlannerLimits.from_vehicle(v, **RAW)
    worst = max(_fly(ROUTES[k](), raw).rms_position_error_m for k in ("seed2", "seed3", "seed4"))
    assert worst > RMS_MAX_M


def test_defaults_are_the_vehicle_less_the_documented_margins():
    v = uf.vehicles.s1000()
    lim = uf.PlannerLimits.from_vehicle(v)
    total = v.rotor_count * v.rotor_thrust_max_n / v.mass_kg
    assert lim.max_tilt_rad == pytest.approx(v.max_tilt_rad - math.radians(10.0), abs=1e-12)
    assert lim.max_thrust_mps2 == pytest.approx(0.7 * total, rel=1e-12)
    assert lim.max_body_rate_radps == pytest.approx(0.8 * v.max_body_rate_radps, rel=1e-12)
    assert lim.max_roll_accel_radps2 == pytest.approx(0.8 * v.max_angular_accel_radps2, rel=1e-12)
    assert lim.max_yaw_rate_radps == pytest.approx(0.8 * v.max_yaw_rate_radps, rel=1e-12)
    assert lim.max_yaw_accel_radps2 == pytest.approx(0.8 * v.max_yaw_accel_radps2, rel=1e-12)
    assert lim.max_speed_mps == 9.0
    raw = uf.PlannerLimits.from_vehicle(v, **RAW)
    assert raw.max_tilt_rad == v.max_tilt_rad
    assert raw.max_thrust_mps2 == pytest.approx(total, rel=1e-15)
    assert raw.max_body_rate_radps == v.max_body_rate_radps
    assert raw.max_speed_mps == 15.0
    # plan(wp) without limits plans with the defaults: the planned tilt keeps the reserve.
    traj = uf.plan(_random_route(3))
    s = traj.sample(np.linspace(0.0, traj.duration, 4000))
    _w, x, y = s.quaternion[:, 0], s.quaternion[:, 1], s.quaternion[:, 2]
    tilt = np.arccos(np.clip(1 - 2 * (x * x + y * y), -1.0, 1.0))  # body z axis from the quaternion
    assert tilt.max() <= lim.max_tilt_rad * (1 + 1e-9)
    assert np.linalg.norm(s.velocity, axis=1).max() <= 9.0 * (1 + 1e-9)


@pytest.mark.parametrize(
    ("kw", "field"),
    [
        ({"thrust_fraction": 0.0}, "margins.thrust_fraction"),
        ({"thrust_fraction": 1.5}, "margins.thrust_fraction"),
        ({"rate_fraction": float("nan")}, "margins.rate_fraction"),
        ({"tilt_reserve_rad": -0.1}, "margins.tilt_reserve_rad"),
        ({"max_speed_mps": 0.0}, "margins.max_speed_mps"),
        ({"max_speed_mps": "fast"}, "margins.max_speed_mps"),
        ({"tilt_reserve_rad": 0.8}, "limits.max_tilt_rad"),  # no tilt left
        ({"thrust_fraction": 0.4}, "limits.max_thrust_mps2"),  # cannot hover
    ],
)
def test_bad_margins_name_the_field(kw, field):
    with pytest.raises(uf.InvalidInputError, match=field.replace(".", r"\.")):
        uf.PlannerLimits.from_vehicle(uf.vehicles.s1000(), **kw)
