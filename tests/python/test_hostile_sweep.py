"""Systematic sweep of the public API (issue 13, "errors that are not ours"): every
keyword argument of each entry point is given each hostile value in turn (None, a
string, an int beyond double range, NaN, a wrong-length list, an arbitrary object).
The call must either succeed or raise an urbanflight.Error that names an argument; never
pybind11's TypeError with a signature dump, RuntimeError "Unable to cast", AttributeError,
ValueError or MemoryError."""

from __future__ import annotations

import numpy as np
import pytest

import urbanflight as uf
from urbanflight import environment, wind

W = [[0, 0, 10], [30, 0, 10], [30, 20, 10]]
V = uf.vehicles.s1000()
TR = uf.plan([[0, 0, 10], [5, 0, 10]])
CITY = environment.default_city()
MAP = uf.OccupancyMap(CITY)


class _Opaque:
    pass


HOSTILE = {
    "none": None,
    "str": "x",
    "huge_int": 10**400,
    "nan": float("nan"),
    "short_list": [1.0, 2.0],
    "object": _Opaque(),
}

ENTRY_POINTS = {
    "plan": (
        lambda **k: uf.plan(**{"waypoints": W, **k}),
        ["waypoints", "vehicle", "limits", "start", "disturbance", "obstacles", "options"],
    ),
    "track": (
        lambda **k: uf.track(**{"trajectory": TR, **k}),
        [
            "trajectory",
            "vehicle",
            "wind",
            "controller",
            "baseline_gain_scale",
            "seed",
            "dt_s",
            "failed_rotor",
        ],
    ),
    "Trajectory.sample": (TR.sample, ["t"]),
    "Dryden": (
        wind.Dryden,
        [
            "altitude_m",
            "wind_speed_20ft_mps",
            "mean_wind_mps",
            "sigma_mps",
            "length_scale_m",
            "airspeed_floor_mps",
            "seed",
            "dt_s",
        ],
    ),
    "Urban": (wind.Urban, ["city", "reference_speed_mps", "wind_direction_rad"]),
    "Constant": (wind.Constant, ["velocity", "angular_velocity"]),
    "Constant.velocity": (
        lambda **k: wind.Constant().velocity(**{"t": 0.0, "position": [0, 0, 0], **k}),
        ["t", "position"],
    ),
    "City": (environment.City, ["buildings"]),
    "City.height_at": (lambda **k: CITY.height_at(**{"x_m": 0.0, "y_m": 0.0, **k}), ["x_m", "y_m"]),
    "City.contains": (lambda **k: CITY.contains(**{"points": [0, 0, 0], **k}), ["points", "margin_m"]),
    "Multirotor": (lambda **k: uf.Multirotor(**{"vehicle": V, **k}), ["vehicle", "wind", "dt_s"]),
    "Multirotor.reset": (
        lambda **k: uf.Multirotor(V).reset(**{"position": [0, 0, 0], **k}),
        ["position", "velocity", "euler", "body_rate", "rotor_thrust_n"],
    ),
    "Multirotor.step": (
        lambda **k: uf.Multirotor(V).step(**{"rotor_thrust_cmd_n": np.ones(8), **k}),
        ["rotor_thrust_cmd_n", "steps"],
    ),
    "OccupancyMap": (
        lambda **k: uf.OccupancyMap(**{"city": CITY, **k}),
        ["city", "resolution_m", "inflation_m", "ground_clearance_m", "ceiling_m", "map_margin_m"],
    ),
    "find_route": (
        lambda **k: uf.find_route(**{"map": MAP, "start": [0, -150, 20], "goal": [0, -140, 20], **k}),
        [
            "map",
            "start",
            "goal",
            "resolution_m",
            "vertical_resolution_m",
            "clearance_weight",
            "clearance_radius_m",
        ],
    ),
    "ControlAllocator": (uf.ControlAllocator, ["vehicle"]),
    "ControlAllocator.step": (
        lambda **k: uf.ControlAllocator(V).step(**{"thrust_n": 90.0, "torque_nm": [0, 0, 0], **k}),
        ["thrust_n", "torque_nm"],
    ),
    "ControlAllocator.set_rotor_failed": (
        lambda **k: uf.ControlAllocator(V).set_rotor_failed(**{"rotor": 0, **k}),
        ["rotor", "failed"],
    ),
    "DragEstimator": (
        lambda **k: uf.control.DragEstimator(**{"vehicle": V, **k}),
        ["vehicle", "dt_s", "natural_freq_radps", "damping"],
    ),
    "BaselineController": (
        lambda **k: uf.control.BaselineController(**{"vehicle": V, **k}),
        ["vehicle", "gain_scale", "dt_s"],
    ),
    "AdaptiveAugmentation": (
        lambda **k: uf.control.AdaptiveAugmentation(**{"vehicle": V, **k}),
        ["vehicle", "dt_s"],
    ),
    "mission.ClosedLoop": (
        lambda **k: uf._core.mission.ClosedLoop(**{"vehicle": V, **k}),
        [
            "vehicle",
            "wind",
            "controller",
            "baseline_gain_scale",
            "seed",
            "dt_s",
            "log_every",
            "capacity_s",
            "truth_vehicle",
        ],
    ),
    "Battery": (
        uf.power.Battery,
        ["cells", "capacity_mah", "cell_voltage_v", "usable_fraction", "reserve_fraction", "state_of_charge"],
    ),
    "PlannerLimits.from_vehicle": (uf.PlannerLimits.from_vehicle, ["vehicle"]),
    "rotation_from_euler": (uf.rotation.rotation_from_euler, ["euler"]),
    "euler_from_rotation": (uf.rotation.euler_from_rotation, ["world_R_body"]),
    "DisturbanceEstimate": (uf.DisturbanceEstimate, ["time_s", "drag_accel_mps2", "wind_mps"]),
}

CASES = [(ep, arg, hv) for ep, (_, args) in ENTRY_POINTS.items() for arg in args for hv in HOSTILE]


@pytest.mark.parametrize(("entry", "arg", "hostile"), CASES, ids=[f"{e}-{a}-{h}" for e, a, h in CASES])
def test_hostile_argument_gives_our_error_or_a_result(entry, arg, hostile):
    fn, _ = ENTRY_POINTS[entry]
    try:
        fn(**{arg: HOSTILE[hostile]})
    except uf.Error as e:
        # A result or our error are both fine (pytest.raises would demand the error).
        assert e.field, f"{entry}({arg}={hostile}): no field named in {e!r}"  # noqa: PT017
        assert "\n" not in str(e), f"{entry}({arg}={hostile}): multi-line message {e!r}"  # noqa: PT017
    # Anything else propagates and fails the test with its type and message.
