"""Issue 13 (API): shared objects across threads, re-entrant plan(), NaN inputs at the
boundary, one exception type naming the argument (with .field and .code), bounded
nesting and bounded file headers. Each case is a property checked against an oracle
independent of the code under test: a sequential run, the documented limit, the type
and field named in the message."""

from __future__ import annotations

import io
import threading
import zipfile

import numpy as np
import pytest

import urbanflight as uf
import urbanflight.montecarlo
from urbanflight import environment, wind

W = [[0, 0, 10], [50, 0, 10], [50, 40, 10]]
NAN = float("nan")


# ---------------------------------------------------------------------------------------
# Bad inputs: every public entry point raises InvalidInputError naming the argument.
# ---------------------------------------------------------------------------------------


def _vehicle(**edits):
    v = uf.vehicles.s1000()
    for k, x in edits.items():
        setattr(v, k, x)
    return v


def _vehicle_rotor_nan():
    v = uf.vehicles.s1000()
    p = v.rotor_positions_m
    p[0, 0] = NAN
    v.set_rotors(p, v.rotor_spin, v.rotor_radius_m)
    return v


def _traj():
    return uf.plan([[0, 0, 10], [10, 0, 10]])


def _nested_sum(depth):
    f = wind.Constant([1.0, 0.0, 0.0])
    for _ in range(depth):
        f = wind.Sum(f)
    return f


def _npz(tmp_path, **arrays):
    p = tmp_path / "g.npz"
    np.savez(p, **arrays)
    return p


def _grid_arrays(**over):
    a = {
        "x": np.arange(3.0),
        "y": np.arange(2.0),
        "z": np.arange(2.0),
        "u": np.zeros((3, 2, 2)),
        "v": np.zeros((3, 2, 2)),
        "w": np.zeros((3, 2, 2)),
    }
    a.update(over)
    return a


# (id, callable(tmp_path), field the error must name)
BAD_INPUTS = [
    # planner
    ("limits_str", lambda _: uf.plan(W, limits={"max_speed_mps": "fast"}), "limits.max_speed_mps"),
    ("limits_huge_int", lambda _: uf.plan(W, limits={"max_speed_mps": 10**400}), "limits.max_speed_mps"),
    ("limits_none", lambda _: uf.plan(W, limits={"max_tilt_rad": None}), "limits.max_tilt_rad"),
    ("limits_list", lambda _: uf.plan(W, limits={"max_jerk_mps3": [1, 2]}), "limits.max_jerk_mps3"),
    ("limits_unknown", lambda _: uf.plan(W, limits={"speed": 3.0}), "limits"),
    ("limits_negative", lambda _: uf.plan(W, limits={"max_speed_mps": -1.0}), "max_speed_mps"),
    ("limits_type", lambda _: uf.plan(W, limits=5), "limits"),
    ("options_str_bool", lambda _: uf.plan(W, options={"use_scurve": "yes"}), "options.use_scurve"),
    ("options_int_bool", lambda _: uf.plan(W, options={"use_scurve": 1}), "options.use_scurve"),
    ("options_str", lambda _: uf.plan(W, options={"limit_margin": "x"}), "options.limit_margin"),
    ("disturbance_shape", lambda _: uf.plan(W, disturbance={"wind_mps": [1.0, 2.0]}), "disturbance.wind_mps"),
    (
        "disturbance_str",
        lambda _: uf.plan(W, disturbance={"drag_accel_mps2": "abc"}),
        "disturbance.drag_accel_mps2",
    ),
    ("disturbance_time_str", lambda _: uf.plan(W, disturbance={"time_s": "now"}), "disturbance.time_s"),
    ("start_shape", lambda _: uf.plan(W, start={"velocity": [1.0]}), "start.velocity_mps"),
    ("start_yaw_str", lambda _: uf.plan(W, start={"yaw": "north"}), "start.yaw_rad"),
    ("waypoints_none", lambda _: uf.plan(None), "waypoints"),
    ("waypoints_str", lambda _: uf.plan("abc"), "waypoints"),
    ("waypoints_one", lambda _: uf.plan([[0, 0, 0]]), "waypoints.count"),
    ("waypoints_nan", lambda _: uf.plan([[0, 0, 0], [NAN, 0, 0]]), "waypoints"),
    ("obstacles_int", lambda _: uf.plan(W, obstacles=5), "obstacles"),
    ("obstacles_not_bool", lambda _: uf.plan(W, obstacles=lambda a, b, c: "yes"), "obstacles"),
    ("obstacles_raises", lambda _: uf.plan(W, obstacles=lambda a, b, c: 1 / 0), "obstacles"),
    ("vehicle_int", lambda _: uf.plan(W, vehicle=5), "vehicle"),
    ("vehicle_mass0", lambda _: uf.plan(W, vehicle=_vehicle(mass_kg=0.0)), "vehicle.mass_kg"),
    (
        "vehicle_neg_inertia",
        lambda _: uf.plan(W, vehicle=_vehicle(inertia_kgm2=-np.eye(3))),
        "vehicle.inertia_kgm2",
    ),
    ("vehicle_nan_rotor", lambda _: uf.plan(W, vehicle=_vehicle_rotor_nan()), "vehicle.rotors[0].position_m"),
    ("vehicle_mass_str", lambda _: _vehicle(mass_kg="heavy"), "vehicle.mass_kg"),
    ("vehicle_inertia_shape", lambda _: _vehicle(inertia_kgm2=[1, 2, 3]), "vehicle.inertia_kgm2"),
    ("vehicle_drag_shape", lambda _: _vehicle(drag_coeff_n_per_mps2=[1, 2]), "vehicle.drag_coeff_n_per_mps2"),
    ("vehicle_spin2", lambda _: uf.vehicles.s1000().set_rotors(np.eye(3), [1, -1, 2], 0.1), "rotor_spin[2]"),
    ("vehicle_rotors_str", lambda _: uf.vehicles.s1000().set_rotors("abc", [1], 0.1), "rotor_positions_m"),
    (
        "limits_from_bad_vehicle",
        lambda _: uf.PlannerLimits.from_vehicle(_vehicle(mass_kg=-1.0)),
        "vehicle.mass_kg",
    ),
    ("sample_str", lambda _: _traj().sample("abc"), "t"),
    ("sample_nan", lambda _: _traj().sample([0.0, NAN]), "t"),
    # tracking
    ("track_none", lambda _: uf.track(None), "trajectory"),
    ("track_dt_tiny", lambda _: uf.track(_traj(), dt_s=1e-9), "dt_s"),
    ("track_dt_str", lambda _: uf.track(_traj(), dt_s="fast"), "dt_s"),
    ("track_dt_nan", lambda _: uf.track(_traj(), dt_s=NAN), "dt_s"),
    ("track_controller", lambda _: uf.track(_traj(), controller="pid"), "controller"),
    ("track_seed_neg", lambda _: uf.track(_traj(), seed=-1), "seed"),
    ("track_seed_huge", lambda _: uf.track(_traj(), seed=2**40), "seed"),
    ("track_gain_str", lambda _: uf.track(_traj(), baseline_gain_scale="x"), "baseline_gain_scale"),
    ("track_vehicle", lambda _: uf.track(_traj(), vehicle="s1000"), "vehicle"),
    ("track_wind", lambda _: uf.track(_traj(), wind=3), "wind"),
    ("track_rotor", lambda _: uf.track(_traj(), failed_rotor=99), "failed_rotor"),
    # wind fields and city
    ("dryden_seed_neg", lambda _: wind.Dryden(seed=-1), "seed"),
    ("dryden_seed_float", lambda _: wind.Dryden(seed=1.5), "seed"),
    ("dryden_alt_str", lambda _: wind.Dryden(altitude_m="high"), "altitude_m"),
    ("dryden_dt_none", lambda _: wind.Dryden(dt_s=None), "dt_s"),
    ("dryden_advance_nan", lambda _: wind.Dryden().advance(NAN, [0, 0, 0], [0, 0, 0]), "t"),
    ("urban_city_int", lambda _: wind.Urban(city=5), "city"),
    ("urban_param_str", lambda _: wind.Urban(reference_speed_mps="x"), "reference_speed_mps"),
    ("urban_param_unknown", lambda _: wind.Urban(speed=3.0), "speed"),
    ("sum_not_field", lambda _: wind.Sum(wind.Constant(), 5), "fields[1]"),
    ("sum_too_deep", lambda _: _nested_sum(wind.SUM_MAX_DEPTH + 1), "fields[0]"),
    ("sum_100000_deep", lambda _: _nested_sum(100_000), "fields[0]"),
    ("wind_velocity_nan", lambda _: wind.Constant().velocity(0.0, [NAN, 0, 0]), "position"),
    ("wind_velocity_t_str", lambda _: wind.Constant().velocity("now", [0, 0, 0]), "t"),
    ("constant_shape", lambda _: wind.Constant([1, 2]), "velocity"),
    ("grid_shape", lambda _: wind.Grid(**_grid_arrays(u=np.zeros((2, 2, 2)))), "u"),
    (
        "city_distance_nan",
        lambda _: environment.default_city().distance_to_nearest_building([NAN, 0, 0]),
        "position_m",
    ),
    ("city_height_nan", lambda _: environment.default_city().height_at(NAN, 0.0), "x_m"),
    ("city_height_str", lambda _: environment.default_city().height_at(0.0, "y"), "y_m"),
    ("city_contains_nan", lambda _: environment.default_city().contains([0, NAN, 0]), "points"),
    ("city_shape", lambda _: environment.City(np.zeros((2, 4))), "buildings"),
    ("npz_is_npy", lambda tmp: wind.Grid.from_npz(_save_npy(tmp)), "Grid.from_npz"),
    ("npz_is_dir", wind.Grid.from_npz, "Grid.from_npz"),
    ("npz_path_int", lambda _: wind.Grid.from_npz(5), "path"),
    ("npz_object_array", lambda tmp: wind.Grid.from_npz(_npz_object(tmp)), "Grid.from_npz"),
    (
        "npz_string_array",
        lambda tmp: wind.Grid.from_npz(_npz(tmp, **_grid_arrays(y=np.array(["a", "b"])))),
        "Grid.from_npz",
    ),
    ("npz_missing", lambda tmp: wind.Grid.from_npz(_npz(tmp, x=np.arange(3.0))), "y"),
    ("npz_huge_header", lambda tmp: wind.Grid.from_npz(_npz_huge_header(tmp)), "Grid.from_npz"),
    # rotation
    (
        "euler_from_rotation_nan",
        lambda _: uf.rotation.euler_from_rotation(np.full((3, 3), NAN)),
        "world_R_body",
    ),
    (
        "euler_from_rotation_not_rotation",
        lambda _: uf.rotation.euler_from_rotation(2 * np.eye(3)),
        "world_R_body",
    ),
    ("euler_from_rotation_shape", lambda _: uf.rotation.euler_from_rotation([1, 2, 3]), "world_R_body"),
    ("rotation_from_euler_nan", lambda _: uf.rotation.rotation_from_euler([NAN, 0, 0]), "euler"),
    # simulator and environment
    ("multirotor_vehicle", lambda _: uf.Multirotor("s1000"), "vehicle"),
    ("multirotor_dt_str", lambda _: uf.Multirotor(uf.vehicles.s1000(), dt_s="x"), "dt_s"),
    ("multirotor_wind", lambda _: uf.Multirotor(uf.vehicles.s1000(), wind="calm"), "wind"),
    ("multirotor_steps_str", lambda _: uf.Multirotor(uf.vehicles.s1000()).step(np.zeros(8), "many"), "steps"),
    ("multirotor_steps_huge", lambda _: uf.Multirotor(uf.vehicles.s1000()).step(np.zeros(8), 2**70), "steps"),
    (
        "multirotor_reset_thrust",
        lambda _: uf.Multirotor(uf.vehicles.s1000()).reset([0, 0, 0], rotor_thrust_n="x"),
        "rotor_thrust_n",
    ),
    # power and Monte Carlo
    ("battery_cells_huge", lambda _: uf.power.Battery(cells=2**40), "cells"),
    ("battery_cells_str", lambda _: uf.power.Battery(cells="six"), "cells"),
    ("replay_negative_index", lambda _: uf.montecarlo.replay(0, -5), "index"),
    ("replay_seed_str", lambda _: uf.montecarlo.replay("a", 0), "seed"),
    ("battery_ocv_str", lambda _: uf.power.Battery(ocv_soc="abc", ocv_v=[3.0, 4.2]), "ocv_soc"),
    ("battery_ocv_nested", lambda _: uf.power.Battery(ocv_soc=[0.0, 1.0], ocv_v=[[3.0], "x"]), "ocv_v"),
    # per-step calls of the estimator and controllers (scalars checked like vectors)
    ("estimator_thrust_str", lambda _: _estimator_step(thrust_n="hover"), "thrust_n"),
    (
        "estimator_rotor_speed_none",
        lambda _: _estimator_step(rotor_speed_sum_radps=None),
        "rotor_speed_sum_radps",
    ),
    ("baseline_alt_str", lambda _: _baseline_step(altitude_error_m="low"), "altitude_error_m"),
    ("baseline_saturated_str", lambda _: _baseline_step(saturated="no"), "saturated"),
    (
        "augmentation_feedforward_list",
        lambda _: _augmentation_step(baseline_feedforward_mps2=[1.0]),
        "baseline_feedforward_mps2",
    ),
    ("augmentation_saturated_int", lambda _: _augmentation_step(saturated=2), "saturated"),
]


def _estimator_step(**kw):
    v = uf.vehicles.s1000()
    args = {
        "velocity": [0, 0, 0],
        "quaternion": [1, 0, 0, 0],
        "body_rate": [0, 0, 0],
        "thrust_n": v.mass_kg * 9.80665,
        "torque_nm": [0, 0, 0],
        "rotor_speed_sum_radps": 0.0,
    }
    args.update(kw)
    return uf.control.DragEstimator(v).step(**args)


def _baseline_step(**kw):
    args = {
        "altitude_error_m": 0.0,
        "vertical_speed_error_mps": 0.0,
        "euler_error_rad": [0, 0, 0],
        "euler_rate_error_radps": [0, 0, 0],
        "saturated": False,
    }
    args.update(kw)
    return uf.control.BaselineController(uf.vehicles.s1000()).step(**args)


def _augmentation_step(**kw):
    z = [0.0, 0.0, 0.0]
    args = {
        "altitude_error_m": 0.0,
        "vertical_speed_error_mps": 0.0,
        "vertical_accel_com_mps2": 0.0,
        "baseline_feedforward_mps2": 0.0,
        "drag_accel_z_mps2": 0.0,
        "euler_rad": z,
        "euler_error_rad": z,
        "euler_com_rate_radps": z,
        "euler_com_accel_radps2": z,
        "body_rate_radps": z,
        "drag_angular_accel_radps2": z,
        "rotor_speed_sum_radps": 0.0,
        "saturated": False,
    }
    args.update(kw)
    return uf.control.AdaptiveAugmentation(uf.vehicles.s1000()).step(**args)


def test_step_helpers_accept_good_input():
    # The rows above fail for the named argument only: the same calls with valid values run.
    assert isinstance(_estimator_step(), dict)
    assert len(_baseline_step()) == 2
    assert isinstance(_augmentation_step(), dict)


def _save_npy(tmp_path):
    p = tmp_path / "x.npy"
    np.save(p, np.zeros(3))
    return p


def _npz_object(tmp_path):
    # np.savez pickles an object array; from_npz must refuse it from the header.
    a = _grid_arrays(x=np.array([1.0, "a", None], dtype=object))
    p = tmp_path / "obj.npz"
    np.savez(p, **a)
    return p


def _npz_huge_header(tmp_path):
    """An .npz whose x claims 10**9 points in its .npy header (no data follows)."""

    p = tmp_path / "huge.npz"
    with zipfile.ZipFile(p, "w") as zf:
        for k, a in _grid_arrays().items():
            buf = io.BytesIO()
            if k == "x":
                np.lib.format.write_array_header_1_0(
                    buf, {"descr": "<f8", "fortran_order": False, "shape": (10**9,)}
                )
            else:
                np.save(buf, a)
            zf.writestr(f"{k}.npy", buf.getvalue())
    return p


@pytest.mark.parametrize(("case", "call", "field"), BAD_INPUTS, ids=[c[0] for c in BAD_INPUTS])
def test_bad_input_raises_invalid_input_naming_the_argument(case, call, field, tmp_path):
    with pytest.raises(uf.Error) as info:
        call(tmp_path)
    e = info.value
    assert isinstance(e, (uf.InvalidInputError, uf.InfeasibleError)), f"{case}: {type(e).__name__}: {e}"
    assert e.field == field or e.field.startswith(field) or field in str(e), f"{case}: field {e.field!r}: {e}"
    assert e.code == ("invalid input" if isinstance(e, uf.InvalidInputError) else "infeasible")
    msg = str(e)
    assert "\n" not in msg
    assert "incompatible function arguments" not in msg
    assert "Unable to cast" not in msg


def test_the_table_covers_every_public_callable_family():
    """Systematic: each public module with a C++ boundary has rows in the table."""
    families = {c[0].split("_")[0] for c in BAD_INPUTS}
    for name in (
        "limits",
        "options",
        "disturbance",
        "start",
        "waypoints",
        "obstacles",
        "vehicle",
        "track",
        "dryden",
        "urban",
        "sum",
        "wind",
        "grid",
        "city",
        "npz",
        "euler",
        "multirotor",
        "battery",
        "replay",
    ):
        assert name in families, name


def test_field_and_code_on_both_exception_types():
    with pytest.raises(uf.InvalidInputError) as info:
        uf.plan(W, limits={"max_speed_mps": -1.0})
    assert info.value.field in {"limits.max_speed_mps", "max_speed_mps"}
    assert info.value.code == "invalid input"
    assert isinstance(info.value, ValueError)
    assert uf.InfeasibleError.code == "infeasible"
    e = uf.InfeasibleError("max_thrust_mps2 = 3: below hover")
    assert e.field == "max_thrust_mps2"
    assert e.code == "infeasible"
    assert uf.InvalidInputError("no field named here").field == ""


# ---------------------------------------------------------------------------------------
# NaN inputs that passed before
# ---------------------------------------------------------------------------------------


def test_nan_queries_are_rejected_and_finite_ones_still_answer():
    c = environment.default_city()
    assert np.isfinite(c.distance_to_nearest_building([0.0, 0.0, 10.0]))
    assert c.height_at(0.0, 0.0) >= 0.0
    for bad in ([NAN, 0, 0], [0, float("inf"), 0]):
        with pytest.raises(uf.InvalidInputError):
            c.distance_to_nearest_building(bad)
    # A valid rotation round-trips through the validated conversion.
    e = np.array([0.1, -0.2, 0.3])
    np.testing.assert_allclose(
        uf.rotation.euler_from_rotation(uf.rotation.rotation_from_euler(e)), e, atol=1e-12
    )


# ---------------------------------------------------------------------------------------
# Threads: shared objects serialise (some sequential order), separate ones stay parallel
# ---------------------------------------------------------------------------------------

N_THREADS = 8


def _run_threads(fn, n=N_THREADS):
    errors = []

    def wrap(i):
        try:
            fn(i)
        except BaseException as exc:  # noqa: BLE001 - reported below
            errors.append(exc)

    ts = [threading.Thread(target=wrap, args=(i,)) for i in range(n)]
    for t in ts:
        t.start()
    for t in ts:
        t.join()
    if errors:
        raise errors[0]


def _hover_sim(wind_field=None):
    m = uf.Multirotor(uf.vehicles.s1000(), wind=wind_field, dt_s=0.001)
    m.reset([0.0, 0.0, 10.0])
    return m


def test_shared_multirotor_across_8_threads_ends_where_the_sequential_run_ends():
    gust = wind.Dryden(seed=4)
    shared = _hover_sim(gust)
    cmd = shared.hover_thrust_n * 1.01  # climbs: the state depends on every step being whole
    per_thread = 10  # 8 threads x 10 calls x 1000 steps = 80 s

    def work(_):
        for _ in range(per_thread):
            shared.step(cmd, 1000)

    _run_threads(work)
    ref = _hover_sim(wind.Dryden(seed=4))
    for _ in range(N_THREADS * per_thread):
        ref.step(cmd, 1000)
    assert shared.state.time == pytest.approx(80.0, abs=1e-9)
    np.testing.assert_allclose(shared.state.position, ref.state.position, rtol=0, atol=1e-9)
    np.testing.assert_allclose(shared.state.velocity, ref.state.velocity, rtol=0, atol=1e-9)


def test_separate_multirotors_in_8_threads_each_give_the_sequential_result():
    sims = [_hover_sim(wind.Dryden(seed=i)) for i in range(N_THREADS)]
    cmds = [s.hover_thrust_n * 1.01 for s in sims]
    _run_threads(lambda i: sims[i].step(cmds[i], 5000))
    for i, s in enumerate(sims):
        ref = _hover_sim(wind.Dryden(seed=i))
        ref.step(cmds[i], 5000)
        np.testing.assert_allclose(s.state.position, ref.state.position, rtol=0, atol=1e-12)


def test_independent_objects_do_not_wait_for_each_other():
    """No global lock: a short step on one simulator finishes while a long step on another
    is still running in a second thread."""
    a, b = _hover_sim(), _hover_sim()
    started = threading.Event()

    def long_run():
        started.set()
        a.step(a.hover_thrust_n, 1_000_000)

    t = threading.Thread(target=long_run)
    t.start()
    started.wait()
    b.step(b.hover_thrust_n, 10)
    still_running = t.is_alive()
    t.join()
    assert still_running, "the short step waited for the long one"
    assert b.state.time == pytest.approx(0.010, abs=1e-12)


def test_shared_dryden_queries_from_8_threads_equal_sequential_queries():
    shared = wind.Dryden(seed=11)
    times = np.linspace(0.0, 4.0, 64)
    out = [None] * N_THREADS

    def work(i):
        out[i] = np.array([shared.velocity(float(t), [0.0, 0.0, 30.0]) for t in times])

    _run_threads(work)
    ref = wind.Dryden(seed=11)
    expected = np.array([ref.velocity(float(t), [0.0, 0.0, 30.0]) for t in times])
    for o in out:
        np.testing.assert_allclose(o, expected, rtol=0, atol=1e-12)


def test_track_with_a_shared_dryden_gives_one_rms_in_8_threads():
    tr = uf.plan([[0, 0, 10], [20, 0, 10]])
    shared = wind.Sum(wind.Dryden(seed=2), wind.Constant([2.0, 0.0, 0.0]))
    rms = [None] * N_THREADS
    _run_threads(lambda i: rms.__setitem__(i, uf.track(tr, wind=shared).rms_position_error_m))
    seq = uf.track(
        tr, wind=wind.Sum(wind.Dryden(seed=2), wind.Constant([2.0, 0.0, 0.0]))
    ).rms_position_error_m
    assert len(set(rms)) == 1, rms
    assert rms[0] == seq


def test_thread_safety_is_stated_in_each_stateful_class_docstring():
    for cls in (
        uf.Multirotor,
        wind.Dryden,
        wind.Sum,
        wind.WindField,
        environment.City,
        uf.ControlAllocator,
        uf.OccupancyMap,
        uf.control.DragEstimator,
        uf.control.BaselineController,
        uf.control.AdaptiveAugmentation,
        uf._core.mission.ClosedLoop,
        uf.VehicleParams,
    ):
        assert "Thread safety" in (cls.__doc__ or ""), cls.__name__
    assert "Thread safety" in uf.track.__doc__
    assert "Thread safety" in uf.plan.__doc__


# ---------------------------------------------------------------------------------------
# Re-entrant plan() and KeyboardInterrupt in a callback
# ---------------------------------------------------------------------------------------


def test_plan_inside_an_obstacle_callback_is_refused_and_the_outer_state_survives():
    before = uf.plan(W)
    inner_errors = []

    def callback(a, b, c):
        try:
            uf.plan([[0, 0, 5], [5, 0, 5]])
        except uf.InvalidInputError as exc:
            inner_errors.append(str(exc))
            raise
        return True

    with pytest.raises(uf.InvalidInputError, match="re-entrant"):
        uf.plan(W, obstacles=callback)
    assert inner_errors
    assert "re-entrant" in inner_errors[0]
    after = uf.plan(W)  # the per-thread planner is usable again and unchanged
    assert after.duration == before.duration
    np.testing.assert_array_equal(
        after.sample([0.0, 1.0, after.duration]).position, before.sample([0.0, 1.0, before.duration]).position
    )


def test_plan_in_a_callback_on_another_thread_works():
    """Re-entrancy is per thread: a callback may hand planning to another thread."""
    inner = []

    def callback(a, b, c):
        if not inner:
            t = threading.Thread(target=lambda: inner.append(uf.plan([[0, 0, 5], [5, 0, 5]]).duration))
            t.start()
            t.join()
        return True

    outer = uf.plan(W, obstacles=callback)
    assert inner
    assert inner[0] > 0
    assert outer.duration == uf.plan(W).duration


def test_keyboard_interrupt_in_an_obstacle_callback_propagates_as_itself():
    calls = []

    def callback(a, b, c):
        calls.append(1)
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        uf.plan(W, obstacles=callback)
    assert len(calls) == 1  # not called again after the interrupt


def test_keyboard_interrupt_in_a_trajectory_sample_propagates():
    class Interrupting:
        duration = 1.0

        def sample(self, t):
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        uf.track(Interrupting())


# ---------------------------------------------------------------------------------------
# Bounded nesting and headers
# ---------------------------------------------------------------------------------------


def test_sum_nesting_up_to_the_documented_depth_works_and_adds_up():
    f = _nested_sum(wind.SUM_MAX_DEPTH)
    np.testing.assert_allclose(f.velocity(0.0, [0, 0, 0]), [1.0, 0.0, 0.0])
    with pytest.raises(uf.InvalidInputError, match="at most"):
        wind.Sum(f)


def test_sum_tree_is_bounded_in_leaves():
    c = wind.Constant([1.0, 0.0, 0.0])
    eight = wind.Sum(*[c] * 8)
    sixty_four = wind.Sum(*[eight] * 8)
    np.testing.assert_allclose(sixty_four.velocity(0.0, [0, 0, 0]), [64.0, 0.0, 0.0])
    with pytest.raises(uf.InvalidInputError, match="at most 64"):
        wind.Sum(sixty_four, c)


def test_grid_from_npz_reads_a_valid_file(tmp_path):
    a = _grid_arrays(u=np.full((3, 2, 2), 2.5))
    g = wind.Grid.from_npz(_npz(tmp_path, **a))
    assert g.shape == (3, 2, 2)
    np.testing.assert_allclose(g.velocity(0.0, [1.0, 0.5, 0.5]), [2.5, 0.0, 0.0])


def test_grid_from_npz_refuses_a_huge_header_without_loading(tmp_path, monkeypatch):
    p = _npz_huge_header(tmp_path)
    loaded = []
    real_load = np.load
    monkeypatch.setattr(np, "load", lambda *a, **k: loaded.append(a) or real_load(*a, **k))
    with pytest.raises(uf.InvalidInputError, match="limit"):
        wind.Grid.from_npz(p)
    assert loaded == []
