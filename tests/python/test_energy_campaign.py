"""Predicted against drawn energy (issue 15) over a small seeded dispersed campaign: mass
and inertia +-20 %, drag +-50 %, added wind, faults. The mission's predicted energy
(each plan's required power with the estimate it was made with) is within 10 % of the
energy the simulated vehicle draws, computed from its logged rotor thrusts and the true
free stream with the same per-rotor model."""

from __future__ import annotations

import functools
import json
import math
from types import SimpleNamespace

import numpy as np
import pytest
from mission_fixtures import short_scenario as _short_scenario

import urbanflight as uf
from urbanflight import mission, power, vehicles
from urbanflight import montecarlo as mc
from urbanflight.mission import Fault
from urbanflight.mission.planner import MissionPlanner
from urbanflight.mission.run import _plan_power, build_supervisor, mission_result, rotor_thrust_shares

WINDOW = (2.0, 10.0)


# The shared short mission with this file's duration limit.
short_scenario = functools.partial(_short_scenario, duration_limit_s=30.0)


@pytest.fixture(scope="module")
def records(tmp_path_factory):
    out = tmp_path_factory.mktemp("energy")
    d = mc.Dispersion(fault_window_s=WINDOW)
    mc.run_campaign(
        short_scenario(), runs=12, workers=1, out_dir=str(out), seed=3, dispersion=d, figure=False
    )

    return [json.loads(f.read_text(encoding="utf-8")) for f in sorted((out / "runs").iterdir())]


def test_predicted_energy_within_10_percent_of_drawn_on_every_run(records):
    assert len(records) == 12
    flown = [r for r in records if r["status"] != "crashed"]
    assert len(flown) == 12, [r.get("error") for r in records]
    # The campaign really is dispersed (a light and a heavy vehicle at least).
    masses = [r["spec"]["mass_scale"] for r in flown]
    assert min(masses) < 0.95
    assert max(masses) > 1.05
    for r in flown:
        s = r["summary"]
        assert s["energy_drawn_wh"] > 0.0
        err = s["energy_wh"] / s["energy_drawn_wh"] - 1.0
        assert err == pytest.approx(s["energy_error_fraction"], abs=1e-12)
        assert abs(err) <= mc.ENERGY_TOLERANCE, (r["index"], r["spec"], s["energy_wh"], s["energy_drawn_wh"])
        # The drawn energy is at least the profile floor: never near zero for a flight.
        assert s["energy_drawn_wh"] > 0.5 * 1500.0 * s["mission_time_s"] / 3600.0 * 0.5


def test_battery_voltage_fields_are_reported_per_run(records):
    for r in records:
        s = r["summary"]
        assert 6 * 3.3 < s["battery_voltage_at_goal_v"] < 6 * 4.2
        assert s["battery_min_voltage_v"] <= s["battery_voltage_at_goal_v"] + 1e-9
        assert s["battery_cutoff_margin_s"] > 0.0
        assert math.isfinite(s["battery_time_to_cutoff_s"])
    summary = mc.summarize(records)
    assert summary["energy_within_tolerance"] == len(records)
    assert summary["metrics"]["energy_error_fraction"]["n"] == len(records)


class _Hover:
    """A 'trajectory' at rest: zero velocity and acceleration for 10 s."""

    duration = 10.0

    def sample(self, t):
        n = np.size(t)
        return SimpleNamespace(velocity=np.zeros((n, 3)), acceleration=np.zeros((n, 3)))


@pytest.mark.parametrize("failed", [[0], [3], [2, 6]])
def test_rotor_shares_after_a_failure_are_torque_free(failed):
    # Independent of the allocator: the shares carry the whole thrust with zero roll, pitch
    # and yaw torque from the vehicle's rotor geometry (positions, spin), nothing from a
    # failed rotor.
    v = vehicles.s1000()
    d = rotor_thrust_shares(v, failed)
    pos = np.asarray(v.rotor_positions_m)
    spin = np.asarray(v.rotor_spin, dtype=float)
    assert d.sum() == pytest.approx(1.0, abs=1e-12)
    assert np.all(d >= 0.0)
    assert np.all(d[failed] == 0.0)
    assert abs(d @ pos[:, 0]) < 1e-9
    assert abs(d @ pos[:, 1]) < 1e-9
    assert abs(d @ spin) < 1e-9
    assert np.ptp(d[d > 0]) > 0.01  # unequal: the mean rotor would not do
    assert np.allclose(rotor_thrust_shares(v, []), 1.0 / v.rotor_count)


def _hover_power_w(thrust_n, vehicle, model) -> float:
    """Still-air hover closed form per rotor, summed: T_j v_h(T_j) / (FM eta) with
    v_h = sqrt(T_j / (2 rho A)) (induced kappa T v_h plus profile (1/FM - kappa) T v_h,
    docs/power.md section 4)."""
    rho_a = model.air_density_kgm3 * math.pi * np.asarray(vehicle.rotor_radius_m) ** 2
    p_shaft = float(np.sum(thrust_n * np.sqrt(thrust_n / (2.0 * rho_a))))
    return p_shaft / (model.figure_of_merit * model.motor_efficiency)


def test_plan_power_after_a_failure_is_the_sum_of_the_rotors_hover_powers():
    # Each rotor at its share of the weight: above the mean rotor over the working rotors
    # (the power is convex in the thrust).
    v = vehicles.s1000()
    model = power.PowerModel.s1000()
    t = np.linspace(0.0, 10.0, 11)
    weight = v.mass_kg * 9.80665
    for failed in ([], [1]):
        rec = SimpleNamespace(trajectory=_Hover(), disturbance=None, failed_rotors=failed)
        p = _plan_power(rec, v, t, model)
        expected = _hover_power_w(weight * rotor_thrust_shares(v, failed), v, model)
        assert np.allclose(p, expected, rtol=1e-9), (failed, p[0], expected)
    working = np.ones(v.rotor_count)
    working[1] = 0.0
    assert p[0] > 1.02 * _hover_power_w(weight * working / working.sum(), v, model)


class _NoBrakePlanner(MissionPlanner):
    """The real mission planner with no braking line that plans (as when every line is blocked)."""

    def brake(self, *args, **kwargs):
        return None


def test_a_hold_in_place_is_predicted_at_rest_with_the_failed_rotor():
    # A safe hold with no braking line holds where the vehicle is, with no plan (the supervisor
    # calls loop.hold): the prediction is then the vehicle at rest in the wind estimate of the
    # hold's start with the failed rotor's thrust shares, not the abandoned route plan. Nominal
    # vehicle in a steady 5 m/s wind: the predicted power over the hold is constant and within
    # 10 % of what the rotors draw there (the drawn power from the logged thrusts, an
    # independent computation), and so is the energy.
    s = mission.default_scenario()
    s.wind.urban = False
    s.wind.gusts = False
    s.wind.constant_mps = [0.0, 5.0, 0.0]
    s.route.waypoints_m = [[0.0, 0.0, 20.0], [60.0, 0.0, 20.0]]
    s.mission.duration_limit_s = 30.0
    s.mission.hold_duration_s = 6.0
    s.mission.min_thrust_to_weight_after_failure = 3.0  # the failure forces a hold
    s.validate()
    corners = [[-200.0, -200.0, 2.0, 2.0, 5.0], [200.0, 200.0, 2.0, 2.0, 5.0]]
    setup = build_supervisor(
        s,
        city=uf.wind.City(buildings=np.array(corners, dtype=float)),
        faults=[Fault(time_s=5.0, kind="rotor_failure", rotor=2)],
    )
    p = setup.supervisor.planner
    setup.supervisor.planner = _NoBrakePlanner(s, p.vehicle, p.occupancy, p.base_limits)
    setup.supervisor.run()
    sup = setup.supervisor
    assert sup.hold_brake == "in place"
    assert all(rec.t0_s < sup.hold[0] for rec in sup.plans)
    r = mission_result(setup)
    t = r.power["time"]
    k = t >= sup.hold[0] + 2.0  # after the hold's transient
    pred, drawn = r.power["power_w"][k], r.power["drawn_power_w"][k]
    assert np.ptp(pred) < 1e-9 * pred.max()
    assert abs(pred.mean() / drawn.mean() - 1.0) <= 0.10, (pred.mean(), drawn.mean())
    assert abs(r.summary["energy_error_fraction"]) <= mc.ENERGY_TOLERANCE
