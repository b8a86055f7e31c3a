"""Issue 16: algorithms live in C++ once (bound, not re-derived in Python), one validation
layer (C++ validates, the bindings convert, every path gives the same error), and a package
with one module per concern."""

from __future__ import annotations

import copy
import math
from typing import ClassVar

import numpy as np
import pytest
import scipy.constants

import urbanflight as uf
from urbanflight import allocation, dynamics, environment, estimation, montecarlo, power
from urbanflight.mission import run as mission_run
from urbanflight.montecarlo import campaign, dispersion, rotor_failure

# ---- algorithms and constants bound from C++ --------------------------------------------


def _balanced_thrust_numpy(vehicle, failed):
    """Independent oracle: the collective column of the Moore-Penrose pseudo-inverse of the
    allocation matrix with the failed columns zeroed (numpy's SVD-based pinv), and the
    largest thrust along it that keeps every lifting rotor at or below its maximum."""
    b = np.array(vehicle.allocation_matrix(), dtype=float)
    b[:, list(failed)] = 0.0
    sv = np.linalg.svd(b, compute_uv=False)
    yaw_ok = bool(sv[3] > 1e-9 * sv[0])
    u = np.linalg.pinv(b if yaw_ok else b[:3], rcond=1e-9)[:, 0]
    lifting = [j for j in range(b.shape[1]) if j not in failed and u[j] > 1e-12]
    return min(vehicle.rotor_thrust_max_n / u[j] for j in lifting), yaw_ok


@pytest.mark.parametrize("preset", ["s1000", "hexacopter", "quadrotor"])
def test_max_balanced_thrust_matches_the_pseudo_inverse_for_every_single_failure(preset):
    v = getattr(uf.vehicles, preset)()
    for failed in [()] + [(i,) for i in range(v.rotor_count)]:
        a = allocation.ControlAllocator(v)
        for r in failed:
            a.set_rotor_failed(r)
        t_np, yaw_np = _balanced_thrust_numpy(v, failed)
        assert a.yaw_controllable == yaw_np
        assert a.max_balanced_thrust_n == pytest.approx(t_np, rel=1e-9)
        # The mission's derating uses exactly this (no Python re-derivation).
        assert mission_run.balanced_thrust_n(v, failed) == (a.max_balanced_thrust_n, a.yaw_controllable)


def test_two_s1000_rotors_out_give_less_than_one():
    v = uf.vehicles.s1000()
    one, _ = mission_run.balanced_thrust_n(v, [0])
    two, _ = mission_run.balanced_thrust_n(v, [0, 4])
    assert 0.0 < two < one < v.rotor_count * v.rotor_thrust_max_n


def test_gravity_is_standard_gravity():
    assert scipy.constants.g == dynamics.GRAVITY
    assert scipy.constants.g == uf._core.GRAVITY


def test_max_rotors_bounds_the_rotor_index():
    a = uf.ControlAllocator(uf.vehicles.s1000())
    with pytest.raises(
        uf.InvalidInputError,
        match=rf"rotor = {allocation.MAX_ROTORS}: must be an integer in \[0, "
        rf"{allocation.MAX_ROTORS - 1}\]",
    ):
        a.set_rotor_failed(allocation.MAX_ROTORS)


def test_planner_limits_copy_is_independent_and_complete():
    base = uf.PlannerLimits.from_vehicle(uf.vehicles.s1000())
    base.max_speed_mps = 7.5
    base.max_jerk_mps3 = 40.0
    names = [n for n in dir(base) if not n.startswith("_") and isinstance(getattr(base, n), float)]
    assert len(names) >= 10
    for c in (base.copy(), copy.copy(base), copy.deepcopy(base)):
        assert c is not base
        assert {n: getattr(c, n) for n in names} == {n: getattr(base, n) for n in names}
        c.max_thrust_mps2 = 11.0
        c.max_yaw_rate_radps = 0.1
        assert base.max_thrust_mps2 != 11.0
        assert base.max_yaw_rate_radps != 0.1


@pytest.mark.parametrize("yaw", [0.0, 0.7, 2.5, -1.9])
def test_default_start_faces_the_first_leg(yaw):
    p0 = np.array([3.0, -4.0, 12.0])
    p1 = p0 + 30.0 * np.array([math.cos(yaw), math.sin(yaw), 0.1])
    s = uf.StartState.facing(p0, p1)
    assert s.yaw_rad == pytest.approx(yaw, abs=1e-12)  # closed form: the leg's heading
    np.testing.assert_array_equal(s.position_m, p0)
    # plan() without a start uses the same start: it begins at p0 facing the leg.
    traj = uf.plan([p0, p1])
    first = traj.sample(0.0)
    np.testing.assert_allclose(first.position[0], p0, atol=1e-9)
    assert math.remainder(first.euler[0, 2] - yaw, 2 * math.pi) == pytest.approx(0.0, abs=1e-9)


def test_default_start_of_a_vertical_leg_faces_east():
    assert uf.StartState.facing([0, 0, 10], [0, 0, 30]).yaw_rad == 0.0


# ---- one validation layer ------------------------------------------------------------------


class _Estimate:
    """An estimate-like object (duck typing) with a bad wind."""

    wind_mps: ClassVar[list[float]] = [1.0, math.inf, 0.0]


@pytest.mark.parametrize(
    "call",
    [
        lambda d: uf.plan([[0, 0, 10], [20, 0, 10]], disturbance=d),
        lambda d: uf.required_power(uf.plan([[0, 0, 10], [20, 0, 10]]), disturbance=d),
        estimation.as_disturbance,
    ],
    ids=["plan", "required_power", "as_disturbance"],
)
@pytest.mark.parametrize(
    ("bad", "field", "words"),
    [
        ({"wind_mps": [1.0, 2.0]}, "disturbance.wind_mps", "3-vector"),
        ({"wind_mps": [1.0, math.nan, 0.0]}, "disturbance.wind_mps", "finite"),
        ({"drag_accel_mps2": "abc"}, "disturbance.drag_accel_mps2", "3-vector"),
        ({"time_s": "now"}, "disturbance.time_s", "number"),
        ({"time_s": math.inf}, "disturbance.time_s", "finite"),
        ({"wind": [1.0, 0.0, 0.0]}, "disturbance", "unknown field 'wind'"),
        (_Estimate(), "disturbance.wind_mps", "finite"),
        ("x", "disturbance", "must be a DisturbanceEstimate"),
    ],
    ids=["short", "nan", "str", "time_str", "time_inf", "unknown", "object", "not_a_disturbance"],
)
def test_a_bad_disturbance_gives_one_error_on_every_path(call, bad, field, words):
    with pytest.raises(uf.InvalidInputError) as e:
        call(bad)
    assert e.value.field == field
    assert words in str(e.value)
    assert e.value.code == "invalid input"


def test_a_disturbance_converts_the_same_way_on_every_path():
    d = {
        "time_s": 2.0,
        "drag_accel_mps2": [0.1, 0.0, -0.2],
        "wind_mps": [3.0, 1.0, 0.0],
        "air_angular_velocity_radps": [0.0, 0.0, 0.5],
    }

    class Obj:
        pass

    o = Obj()
    for k, v in d.items():
        setattr(o, k, v)
    for e in (estimation.as_disturbance(d), estimation.as_disturbance(o), power.as_disturbance(d)):
        assert e.time_s == 2.0
        np.testing.assert_array_equal(e.wind_mps, d["wind_mps"])
        np.testing.assert_array_equal(e.air_angular_velocity_radps, d["air_angular_velocity_radps"])
        np.testing.assert_array_equal(e.drag_accel_rate_mps3, np.zeros(3))
    est = uf.DisturbanceEstimate(**d)
    assert estimation.as_disturbance(est) is est


_TRAJ = uf.plan([[0, 0, 10], [4, 0, 10]])


@pytest.mark.parametrize(
    ("bad", "message"),
    [
        ("pid", "controller = 'pid': must be 'adaptive' or 'baseline'"),
        (5, "controller = 5: must be 'adaptive' or 'baseline'"),
    ],
)
def test_the_controller_name_is_checked_once_with_one_message(bad, message):
    v = uf.vehicles.s1000()
    for call in (
        lambda: uf.track(_TRAJ, controller=bad),
        lambda: uf._core.mission.ClosedLoop(v, controller=bad),
    ):
        with pytest.raises(uf.InvalidInputError) as e:
            call()
        assert str(e.value) == message
        assert e.value.field == "controller"


@pytest.mark.parametrize("bad", [0.0, -1.0, math.nan, math.inf])
def test_the_gain_scale_is_checked_once_with_one_message(bad):
    v = uf.vehicles.s1000()
    msgs = []
    for call in (
        lambda: uf.track(_TRAJ, baseline_gain_scale=bad),
        lambda: uf._core.mission.ClosedLoop(v, baseline_gain_scale=bad),
    ):
        with pytest.raises(uf.InvalidInputError) as e:
            call()
        assert e.value.field == "baseline_gain_scale"
        assert "must be finite and > 0" in str(e.value)
        msgs.append(str(e.value))
    assert msgs[0] == msgs[1]
    with pytest.raises(uf.InvalidInputError) as e:
        uf.control.BaselineController(v, gain_scale=bad)
    assert e.value.field == "gain_scale"
    assert "must be finite and > 0" in str(e.value)


def test_closed_loop_arguments_are_checked_by_the_cpp_configure():
    v = uf.vehicles.s1000()
    with pytest.raises(uf.InvalidInputError) as e:
        uf._core.mission.ClosedLoop(v, dt_s=-0.001)
    assert e.value.field == "dt_s"
    loop = uf._core.mission.ClosedLoop(v)
    with pytest.raises(uf.InvalidInputError) as e:
        loop.reset([0, 0, 10], [0, 0, 0], math.nan)
    assert e.value.field == "yaw_rad"


@pytest.mark.parametrize(
    ("call", "field"),
    [
        (lambda: power.battery_check("x"), "energy_needed_wh"),
        (lambda: power.battery_check(-1.0), "energy_needed_wh"),
        (lambda: power.discharge([0.0, 1.0], [100.0, 100.0], max_step_s=None), "max_step_s"),
        (lambda: power.hover_endurance(takeoff_mass_kg="heavy"), "takeoff_mass_kg"),
        (lambda: power.required_power(_TRAJ, start_time_s=math.nan), "start_time_s"),
        (
            lambda: power.battery_check({"time": [0.0, 1.0], "power_w": [1.0, 1.0]}, hold_limit_s=-1.0),
            "hold_limit_s",
        ),
    ],
)
def test_power_scalars_are_converted_by_the_binding_and_checked_in_cpp(call, field):
    with pytest.raises(uf.InvalidInputError) as e:
        call()
    assert e.value.field == field


def test_power_sample_arrays_are_converted_by_the_binding():
    class Short:
        duration = 1.0

        def sample(self, t):
            class S:
                velocity = np.zeros((len(t) - 1, 3))
                acceleration = np.zeros((len(t), 3))

            return S()

    class Text(Short):
        def sample(self, t):
            class S:
                velocity = "fast"
                acceleration = np.zeros((len(t), 3))

            return S()

    with pytest.raises(uf.InvalidInputError) as e:
        power.required_power(Short(), t=[0.0, 0.5, 1.0])
    assert e.value.field == "trajectory.sample(t).velocity"
    assert "(3, 3)" in str(e.value)
    with pytest.raises(uf.InvalidInputError) as e:
        power.required_power(Text(), t=[0.0, 0.5, 1.0])
    assert e.value.field == "trajectory.sample(t).velocity"


def test_binding_defaults_are_the_cpp_struct_defaults():
    # A Battery built with no arguments and one with each default passed explicitly from the
    # C++ struct's values (read back from a default instance) are the same pack.
    b = power.Battery()
    fields = [
        "cells",
        "capacity_mah",
        "cell_voltage_v",
        "usable_fraction",
        "reserve_fraction",
        "state_of_charge",
        "internal_resistance_ohm",
        "rc_resistance_ohm",
        "rc_capacitance_f",
        "cutoff_voltage_v",
    ]
    again = power.Battery(**{f: getattr(b, f) for f in fields})
    assert again.available_energy_wh == b.available_energy_wh
    np.testing.assert_array_equal(again.ocv_v, b.ocv_v)
    m = power.PowerModel()
    assert m.drag_source == "airframe"
    assert m.air_density_kgm3 == pytest.approx(1.225)  # ISA sea level (independent constant)


# ---- one module per concern ---------------------------------------------------------------


def test_each_concern_has_its_module_and_the_top_level_names_stay():
    assert uf.City is environment.City
    assert uf.OccupancyMap is environment.OccupancyMap
    assert uf.find_route is environment.find_route
    assert uf.ControlAllocator is allocation.ControlAllocator
    assert uf.Multirotor is dynamics.Multirotor
    assert uf.DisturbanceEstimate is estimation.DisturbanceEstimate
    assert uf.control.DragEstimator is estimation.DragEstimator
    assert uf.wind.City is environment.City  # alias kept for code written before the move
    for mod in (allocation, dynamics, environment, estimation):
        for name in mod.__all__:
            assert hasattr(mod, name), (mod.__name__, name)


def test_montecarlo_is_a_package_of_three_concerns_with_the_old_names():

    assert montecarlo.Dispersion is dispersion.Dispersion
    assert montecarlo.replay is dispersion.replay
    assert montecarlo.run_campaign is campaign.run_campaign
    assert montecarlo.run_one is campaign.run_one
    assert montecarlo.rotor_failure_matrix is rotor_failure.rotor_failure_matrix
    for name in [
        *montecarlo.__all__,
        "CRITERIA",
        "MAX_RUNS",
        "MAX_WORKERS",
        "MAX_RECORD_BYTES",
        "SCHEDULER_TIMEOUT_S",
        "ENERGY_TOLERANCE",
        "MATRIX_CENTER_M",
    ]:
        assert hasattr(montecarlo, name), name
