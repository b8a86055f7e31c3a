"""The urban mission: the default mission flown once (module fixtures, adaptive and
baseline on the same seed) meets its outcomes; figures are real Figures holding the
run's data; scenarios validate every field; the CLI flies and plans."""

from __future__ import annotations

import json
import math
import shutil
from pathlib import Path

import matplotlib.figure
import matplotlib.pyplot as plt
import numpy as np
import pytest
import tomllib
from mission_fixtures import short_scenario
from scipy.spatial.transform import Rotation

import urbanflight as uf
from urbanflight import Error, mission, vehicles
from urbanflight.cli import main
from urbanflight.mission import figures
from urbanflight.mission.adapt import (
    drag_coeff_per_m,
    drag_disturbance,
    margin_wind,
    plan_with_speed_fallback,
)
from urbanflight.mission.flown import flown_power
from urbanflight.mission.planner import start_state
from urbanflight.mission.run import disturbance_at_rest
from urbanflight.planning import DisturbanceEstimate, plan

# RMS position error bound of the default mission (docs/mission.md, "RMS bound"): the
# measured adaptive value is ~0.3 m; the bound keeps the vehicle an order of magnitude
# inside the 3 m inflation margin (3-sigma of a 0.5 m RMS error is 1.5 m < 3 m).
RMS_BOUND_M = 0.5


@pytest.fixture(scope="module")
def adaptive():
    return mission.run_mission()


@pytest.fixture(scope="module")
def baseline():
    return mission.run_mission(controller="baseline")


def test_default_mission_meets_its_outcomes(adaptive):
    s = adaptive.summary
    assert s["reached_goal"], s
    assert s["min_clearance_m"] >= adaptive.scenario.occupancy.inflation_m, s
    assert s["max_tilt_deg"] <= 45.0, s
    assert s["rms_position_error_m"] < RMS_BOUND_M, s
    assert s["replans"] >= 3, s
    assert s["failed_replans"] <= s["replans"], s
    # The urban field's strength along the flown path (docs/wind.md calibration: ~6 m/s, ~1.7 rad/s).
    assert 4.0 < s["max_wind_mps"] < 12.0, s
    assert 0.8 < s["max_vorticity_radps"] < 4.0, s
    assert 0.0 < s["energy_wh"] < s["battery_available_wh"]
    assert s["battery_margin_wh"] > 0.0
    for key in ("mission_time_s", "max_position_error_m", "max_replan_time_us"):
        assert np.isfinite(s[key])
        assert s[key] > 0.0


def test_adaptive_beats_baseline_on_the_same_seed(adaptive, baseline):
    assert adaptive.summary["seed"] == baseline.summary["seed"]
    assert adaptive.summary["rms_position_error_m"] < baseline.summary["rms_position_error_m"]


def test_replans_continue_the_reference_near_the_vehicle_and_use_the_estimate(adaptive):
    # On track (within mission.replan_from_reference_within_m of the reference), a replan
    # starts from the previous plan's state at that time, so the commanded trajectory is
    # continuous in position and velocity across replans; it starts near the vehicle.
    log = adaptive.log
    within = adaptive.scenario.mission.replan_from_reference_within_m
    for prev, rec in zip(adaptive.plans[:-1], adaptive.plans[1:]):
        k = int(np.searchsorted(log["time"], rec.t0_s - 1e-9))
        new0 = rec.trajectory.sample(0.0)
        old = prev.trajectory.sample(rec.t0_s - prev.t0_s)
        assert np.linalg.norm(new0.position[0] - log["position"][k]) < within + 0.05
        assert np.linalg.norm(new0.position[0] - old.position[0]) < 1e-6
        assert np.linalg.norm(new0.velocity[0] - old.velocity[0]) < 1e-6
        assert rec.disturbance.time_s == pytest.approx(rec.t0_s)
        assert np.linalg.norm(rec.disturbance.drag_accel_mps2) > 0.0
    times = [r.t0_s for r in adaptive.plans]
    assert np.all(np.diff(times) > 0)


def test_figures_hold_the_run(adaptive):

    figs = figures.all_figures(adaptive)
    assert set(figs) == set(figures.FIGURES)
    for name, fig in figs.items():
        assert isinstance(fig, matplotlib.figure.Figure), name
    log = adaptive.log
    ax3d = figs["fig04_trajectory_3d"].axes[0]
    assert ax3d.name == "3d"
    labels = [t.get_text() for t in ax3d.get_legend().get_texts()]
    assert "original waypoints (A*)" in labels
    assert "inserted P-/P+" in labels
    assert "left out (cut corners)" in labels
    for name, true_key, hat_key in (
        ("fig05_drag_force", "drag_force_true_n", "drag_force_hat_n"),
        ("fig06_drag_torque", "drag_torque_true_nm", "drag_torque_hat_nm"),
        ("fig07_wind_velocity", "wind_true", "wind_hat"),
        ("fig08_air_angular_velocity", "air_angular_velocity_true", "air_angular_velocity_hat"),
    ):
        axes = figs[name].axes
        assert len(axes) == 3, name
        for k, ax in enumerate(axes):
            lines = ax.get_lines()
            np.testing.assert_array_equal(lines[0].get_ydata(), log[true_key][:, k])
            np.testing.assert_array_equal(lines[1].get_ydata(), log[hat_key][:, k])
    pos = figs["fig09_position"].axes
    assert len(pos) == 4
    np.testing.assert_array_equal(pos[0].get_lines()[1].get_ydata(), log["position"][:, 0])
    eul = figs["fig10_euler"].axes
    assert len(eul) == 3
    limits = [ln.get_ydata()[0] for ln in eul[0].get_lines()[2:]]
    assert sorted(limits) == [-45.0, 45.0]
    np.testing.assert_array_equal(figs["fig11_thrust"].axes[0].get_lines()[0].get_ydata(), log["thrust_n"])
    # Fig. 11: the rotor band spans min..max over the rotors at every sample.
    band = figs["fig11_thrust"].axes[1].collections[0].get_paths()[0].vertices
    rt = log["rotor_thrust_n"]
    assert band[:, 1].max() == pytest.approx(rt.max())
    assert band[:, 1].min() == pytest.approx(rt.min())
    # Fig. 12: the power flown first, then each plan's prediction over the interval it was flown
    # (together: the whole predicted series), and the energies.

    pw = figs["fig12_power_energy"].axes
    fl = flown_power(adaptive)
    np.testing.assert_array_equal(pw[0].get_lines()[0].get_ydata(), fl["power_w"])
    predicted = np.concatenate([ln.get_ydata() for ln in pw[0].get_lines()[1:]])
    np.testing.assert_array_equal(predicted, adaptive.power["power_w"])
    assert pw[1].get_lines()[0].get_ydata()[-1] == pytest.approx(fl["energy_wh"][-1])
    assert pw[1].get_lines()[1].get_ydata()[-1] == pytest.approx(adaptive.summary["energy_wh"])

    for fig in figs.values():
        plt.close(fig)


def test_write_outputs(adaptive, tmp_path):
    paths = mission.write_outputs(adaptive, tmp_path, figures=False)
    summary = json.loads((tmp_path / "summary.json").read_text())
    for key in (
        "reached_goal",
        "mission_time_s",
        "rms_position_error_m",
        "max_position_error_m",
        "max_tilt_deg",
        "min_clearance_m",
        "energy_wh",
        "battery_margin_wh",
        "replans",
        "max_replan_time_us",
        "max_wind_mps",
        "max_vorticity_radps",
    ):
        assert key in summary
    npz = np.load(paths["npz"])
    np.testing.assert_array_equal(npz["position_m"], adaptive.log["position"])
    np.testing.assert_array_equal(npz["t_s"], adaptive.log["time"])
    header = (tmp_path / "log.csv").read_text().splitlines()[0].split(",")
    assert header[0] == "t_s"
    assert "position_x_m" in header
    assert "wind_hat_z_mps" in header
    assert "roll_rad" in header
    assert "power_w" in header
    again = mission.load_scenario(tmp_path / "scenario.toml")
    assert mission.scenario_to_toml(again) == mission.scenario_to_toml(adaptive.scenario)


def test_same_seed_same_results():
    a = mission.run_mission(short_scenario())
    b = mission.run_mission(short_scenario())
    np.testing.assert_array_equal(a.log["position"], b.log["position"])
    c = mission.run_mission(short_scenario(), seed=7)
    assert not np.array_equal(a.log["position"], c.log["position"])


@pytest.mark.parametrize(
    ("text", "field"),
    [
        ("[planner]\nmax_tilt_deg = 80\n", "planner.max_tilt_deg"),
        ("[mission]\nreplan_period_s = 'often'\n", "mission.replan_period_s"),
        ("[route]\nstart_m = [1.0, 2.0]\n", "route.start_m"),
        ("[controller]\ntype = 'pid'\n", "controller.type"),
        ("[wind]\ngustz = true\n", "wind.gustz"),
        ("[city]\nsource = 'missing.geojson'\n", "city.source"),
        ("seed = -1\n", "seed"),
        ("[vehicle]\npreset = 'x8'\n", "vehicle.preset"),
        ("[weather]\n", "weather"),
    ],
)
def test_bad_scenario_names_the_field(tmp_path, text, field):
    p = tmp_path / "bad.toml"
    p.write_text(text)
    with pytest.raises(uf.InvalidInputError, match=field.replace(".", r"\.")):
        mission.load_scenario(p)


def test_example_scenario_is_the_default():
    s = mission.load_scenario(Path(__file__).parents[2] / "examples" / "mission.toml")
    d = mission.default_scenario()
    assert mission.scenario_to_toml(s) == mission.scenario_to_toml(d)


def test_cli_fly_short_scenario(tmp_path):

    p = tmp_path / "short.toml"
    p.write_text(mission.scenario_to_toml(short_scenario(duration_limit_s=6.0)))
    rc = main(
        [
            "fly",
            str(p),
            "--out",
            str(tmp_path / "out"),
            "--seed",
            "3",
            "--controller",
            "baseline",
            "--quiet",
            "--no-figures",
        ]
    )
    assert rc in (0, 3)
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["seed"] == 3
    assert summary["controller"] == "baseline"
    assert (tmp_path / "out" / "scenario.toml").exists()
    assert (tmp_path / "out" / "log.npz").exists()


def test_cli_plan_csv_writes_trajectory_plot_and_plan(tmp_path):

    csv = tmp_path / "w.csv"
    csv.write_text("x,y,z\n0,0,20\n60,0,20\n60,50,25\n")
    out = tmp_path / "plan"
    assert main(["plan", str(csv), "--out", str(out)]) == 0
    for name in ("trajectory.csv", "trajectory.json", "planned.plan", "trajectory.png"):
        assert (out / name).exists(), name
    w, _origin = uf.io.read_plan(out / "planned.plan")
    assert np.linalg.norm(w[0] - [0, 0, 20]) < 1e-3
    assert np.linalg.norm(w[-1] - [60, 50, 25]) < 1e-3
    assert len(w) > 3  # the inserted turn points are exported too


def test_cli_plan_rejects_complex_items(tmp_path, capsys):

    plan = {
        "fileType": "Plan",
        "mission": {
            "plannedHomePosition": [47.0, 8.0, 400.0],
            "items": [{"type": "ComplexItem", "complexItemType": "survey"}],
        },
    }
    p = tmp_path / "survey.plan"
    p.write_text(json.dumps(plan))
    assert main(["plan", str(p), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "mission.items[0]" in err
    assert "complex item" in err


def test_geojson_city_mission(tmp_path):
    """A scenario over imported footprints: relative GeoJSON path, explicit origin, A* around them."""

    shutil.copy(Path(__file__).parent / "data" / "buildings.geojson", tmp_path / "b.geojson")
    (tmp_path / "city.toml").write_text(
        'name = "geojson"\n[city]\nsource = "b.geojson"\norigin_lla = [47.37, 8.54, 0.0]\n'
        "[route]\nstart_m = [-20.0, -20.0, 12.0]\ngoal_m = [100.0, 130.0, 15.0]\n"
        "[mission]\nduration_limit_s = 90.0\n"
    )
    s = mission.load_scenario(tmp_path / "city.toml")
    r = mission.run_mission(s)
    assert len(r.city) == 3
    assert r.summary["reached_goal"], r.summary
    assert r.summary["min_clearance_m"] >= s.occupancy.inflation_m


# ---- drag-aware planning (mission/adapt.py, docs/mission.md) ------------------------------


def _straight_north():
    return np.array([[0.0, 0.0, 30.0], [0.0, 150.0, 30.0]])


def _flown_tilt(traj, coeff_per_m, wind, residual=None, n=1500):
    """Tilt [rad] per sample that flying `traj` needs with the quadratic drag at its own air
    velocity, computed here independently of the planner: R from the sampled quaternion
    (scipy), v and a by numerical differentiation of the sampled position,
    s = residual + R (-c o u |u|), u = R^T (v - w), f = a - g - s."""

    residual = np.zeros(3) if residual is None else residual
    t = np.linspace(0.0, traj.duration, n)
    h = 1e-3
    p = [np.asarray(traj.sample(t + k * h).position) for k in (-1, 0, 1)]
    v = (p[2] - p[0]) / (2.0 * h)
    a = (p[2] - 2.0 * p[1] + p[0]) / (h * h)
    q = np.asarray(traj.sample(t).quaternion)  # w, x, y, z
    r = Rotation.from_quat(q[:, [1, 2, 3, 0]]).as_matrix()
    u = np.einsum("nji,nj->ni", r, v - np.asarray(wind, dtype=float))
    s = residual + np.einsum("nij,nj->ni", r, -np.asarray(coeff_per_m) * u * np.abs(u))
    f = a + np.array([0.0, 0.0, 9.80665]) - s
    keep = (t > 2 * h) & (t < traj.duration - 2 * h)  # the stencil inside the trajectory
    return np.arctan2(np.linalg.norm(f[keep, :2], axis=1), f[keep, 2])


def test_drag_aware_plan_into_a_headwind_keeps_the_tilt_the_held_drag_plan_exceeds():
    """Hover in a 10 m/s wind from the north, then 150 m north into it: the plan that holds
    the drag at rest flies 9 m/s into the wind, where the drag is several times larger and
    the tilt far above the limit; the drag-aware plan keeps the tilt within it (checked with
    the drag formula above, not the planner's)."""

    v = vehicles.s1000()
    lim = mission.planner_limits(mission.default_scenario(), v)
    c = drag_coeff_per_m(v)
    wind = np.array([0.0, -10.0, 0.0])
    modelled = DisturbanceEstimate(wind_mps=wind, drag_coeff_per_m=c)  # the pure model
    new = plan(_straight_north(), limits=lim, disturbance=modelled)
    s_rest = -c * (-wind) * np.abs(wind)  # the drag at rest, level
    held = plan(_straight_north(), limits=lim, disturbance=DisturbanceEstimate(drag_accel_mps2=s_rest))
    assert np.max(_flown_tilt(held, c, wind)) > lim.max_tilt_rad + np.radians(3.0)
    assert np.max(_flown_tilt(new, c, wind)) <= lim.max_tilt_rad + 1e-3
    assert new.duration > held.duration
    # In still air without a model both are the same plan.
    calm = plan(_straight_north(), limits=lim)
    assert np.max(_flown_tilt(calm, np.zeros(3), np.zeros(3))) <= lim.max_tilt_rad + 1e-3


def test_margin_wind_keeps_the_measured_drag_and_covers_a_larger_true_coefficient():
    """margin_wind: at the velocity the drag was measured at, the margin model predicts the
    same drag; at a faster headwind it predicts what a vehicle with k x the nominal
    coefficient meets (the wind estimate derived with the nominal c)."""

    c = drag_coeff_per_m(vehicles.s1000())

    def drag(coeff, wind, vel):
        va = np.asarray(vel, dtype=float) - wind  # level attitude: body = world axes
        return -coeff * va * np.abs(va)

    k, w_true, v0 = 1.5, np.array([0.0, -8.0, 0.0]), np.zeros(3)  # hover in an 8 m/s north wind
    s0 = -k * c * (v0 - w_true) * np.abs(v0 - w_true)  # what the estimator measures
    w_hat = v0 + np.sign(s0) * np.sqrt(np.abs(s0) / c)  # its wind, with the nominal c
    w_k = margin_wind(w_hat, v0, k)
    assert drag(k * c, w_k, v0) == pytest.approx(drag(c, w_hat, v0))  # the measured drag is kept
    assert w_k == pytest.approx(w_true)  # k = true ratio: the true wind
    v_cruise = [0.0, 10.0, 0.0]  # north into the wind
    true_drag = drag(k * c, w_true, v_cruise)
    assert abs(drag(c, w_hat, v_cruise)[1]) < 0.85 * abs(true_drag[1])  # nominal c under-predicts
    assert drag(k * c, w_k, v_cruise) == pytest.approx(true_drag)
    assert margin_wind(w_hat, v0, 1.0) == pytest.approx(w_hat)
    with pytest.raises(ValueError, match="margin k"):
        margin_wind(w_hat, v0, 0.0)


def test_drag_disturbance_plans_with_the_estimate_at_the_start_state():
    """drag_disturbance (the mission's): at the start state the planned drag is the
    estimate's (the model's reference is the start), the residual beyond the model (here a
    vertical mass error) is kept along the plan."""

    v = vehicles.s1000()
    lim = mission.planner_limits(mission.default_scenario(), v)
    c = drag_coeff_per_m(v)
    wind = np.array([0.0, -6.0, 0.0])
    s_est = -c * (-wind) * np.abs(wind) + np.array([0.0, 0.0, 0.4])  # model at rest + mass error
    est = DisturbanceEstimate(drag_accel_mps2=s_est, wind_mps=wind)
    start = start_state(_straight_north()[0], np.zeros(3), math.pi / 2)
    d = drag_disturbance(est, v, start, None, 1.0)
    assert np.asarray(d.drag_coeff_per_m) == pytest.approx(c)
    traj = plan(_straight_north(), limits=lim, start=start, disturbance=d)
    s0 = traj.sample([0.0])
    f0 = float(s0.thrust[0]) * _body_z(np.asarray(s0.quaternion)[0])
    assert f0 == pytest.approx(np.array([0.0, 0.0, 9.80665]) - s_est, abs=1e-6)  # a = 0 at rest
    tilt = _flown_tilt(traj, c, wind, residual=np.array([0.0, 0.0, 0.4]))
    assert np.max(tilt) <= lim.max_tilt_rad + 1e-3


def _body_z(q):
    w, x, y, z = q
    return np.array([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)])


def test_plan_with_speed_fallback_plans_slower_when_refused():
    """A refused plan is made again at 70 % of the cruise speed: a headwind model whose drag
    at the default cruise speed leaves no authority in a turn-free leg plans at a lower speed
    cap instead of failing; a refusal that slower flight cannot fix comes through."""

    v = vehicles.s1000()
    lim = mission.planner_limits(mission.default_scenario(), v)
    calm = plan_with_speed_fallback(_straight_north(), lim, None, None, None, min_speed_mps=2.0)
    assert calm.duration > 0.0
    too_much = DisturbanceEstimate(drag_accel_mps2=[9.80665 * math.tan(math.radians(44.0)), 0.0, 0.0])
    with pytest.raises(Error):
        plan_with_speed_fallback(_straight_north(), lim, None, None, too_much, min_speed_mps=2.0)


def test_disturbance_at_rest_keeps_the_vertical_drag_and_uses_the_wind_model():

    v = vehicles.s1000()
    c = drag_coeff_per_m(v)
    dist = DisturbanceEstimate(drag_accel_mps2=[-6.0, 1.0, -1.5], wind_mps=[5.0, 0.0, 0.0])
    rest = disturbance_at_rest(dist, c, [5.0, 0.0, 0.0])
    s = np.asarray(rest.drag_accel_mps2)
    assert s[0] == pytest.approx(c[0] * 25.0)  # the wind pushes east at rest
    assert s[1] == pytest.approx(0.0)
    assert s[2] == pytest.approx(-1.5)
    assert np.asarray(rest.drag_coeff_per_m) == pytest.approx(np.zeros(3))  # held, no model


def test_default_scenario_plans_with_the_drag_coeff_margin():
    assert mission.default_scenario().planner.drag_coeff_margin == 1.5


@pytest.mark.parametrize(
    ("section", "field", "value"),
    [
        ("planner", "min_speed_mps", 20.0),
        ("planner", "drag_coeff_margin", 0.0),
        ("occupancy", "tracking_margin_m", -1.0),
        ("mission", "min_thrust_to_weight_after_failure", 0.5),
        ("mission", "thrust_fraction_after_failure", 1.5),
    ],
)
def test_robustness_fields_are_validated(section, field, value):
    s = mission.default_scenario()
    setattr(getattr(s, section), field, value)
    with pytest.raises(uf.InvalidInputError, match=f"{section}.{field}"):
        s.validate()


# ---- fuzz findings (tests/fuzz/corpus/scenario/, docs/fuzzing.md) -------------------------


def test_scenario_file_not_utf8_or_nested_too_deeply_is_invalid_input(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_bytes(b'name = "\xd8"\n')  # used to leak UnicodeDecodeError
    with pytest.raises(uf.InvalidInputError, match="not valid TOML"):
        mission.load_scenario(p)
    p.write_text("x = " + "[" * 5000 + "]" * 5000 + "\n")
    with pytest.raises(uf.InvalidInputError, match="not valid TOML"):
        mission.load_scenario(p)


@pytest.mark.parametrize(
    ("data", "field"),
    [
        ({"seed": 2**63}, "seed"),  # float(2**63) == float(2**63 - 1)
        ({"seed": 10**400}, "seed"),  # used to leak OverflowError
        ({"battery": {"cells": 10**400}}, "battery.cells"),
        ({"planner": {"max_speed_mps": 10**400}}, "planner.max_speed_mps"),
        ({"vehicle": {"preset": ["s1000"]}}, "vehicle.preset"),
        ({"name": "\ud800"}, "name"),  # not writable as TOML (UTF-8)
        ({"city": {"source": "."}}, "city.source"),  # a directory is no GeoJSON file
    ],
)
def test_bad_scenario_dict_names_the_field(tmp_path, data, field):
    with pytest.raises(uf.InvalidInputError, match=field.replace(".", r"\.")):
        mission.scenario_from_dict(data, base_dir=str(tmp_path))


def test_scenario_round_trips_names_with_control_characters():

    s = mission.scenario_from_dict({"name": 'a "quoted" \\ name\nline\ttab\x01\x7f é', "seed": 2**63 - 1})
    back = mission.scenario_from_dict(tomllib.loads(mission.scenario_to_toml(s)))
    assert back == s
    assert back.name == s.name
    assert back.seed == 2**63 - 1
