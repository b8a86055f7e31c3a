"""Physical power and the battery circuit (issue 15): the level-flight power bucket, the
profile power the rotors pay when eq. (28) goes negative, the drawn power of known
rotor thrusts, the equivalent circuit against a closed-form constant-current discharge."""

from __future__ import annotations

import csv
import importlib.util
import math
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from scipy.optimize import brentq

import urbanflight as uf
from urbanflight import InvalidInputError, power

sys.path.insert(0, str(Path(__file__).parent))
from power_fixtures import ConstantVelocity, G


class Decelerate:
    """Straight line along x from v0 to rest in duration T with the quintic speed profile
    v = v0 (1 - 10 u^3 + 15 u^4 - 6 u^5), u = t / T (zero acceleration at both ends)."""

    def __init__(self, v0=15.0, duration=11.5):
        self.v0, self.duration = v0, duration

    def sample(self, t):

        u = np.atleast_1d(np.asarray(t, dtype=float)) / self.duration
        v = self.v0 * (1 - 10 * u**3 + 15 * u**4 - 6 * u**5)
        a = self.v0 * (-30 * u**2 + 60 * u**3 - 30 * u**4) / self.duration
        z = np.zeros_like(u)
        return SimpleNamespace(velocity=np.column_stack([v, z, z]), acceleration=np.column_stack([a, z, z]))


def level(speeds, model=None):
    return np.array(
        [uf.required_power(ConstantVelocity((s, 0, 0)), t=[0.0], model=model).power_w[0] for s in speeds]
    )


def test_level_flight_power_is_a_bucket():
    speeds = np.arange(0.0, 16.01, 0.5)  # to the S1000's 16 m/s (REFERENCE_DATA)
    p = level(speeds)
    k = int(np.argmin(p))
    assert 0 < k < len(speeds) - 1, (speeds[k], p)
    assert p[k] < 0.95 * p[0]
    assert level([15.0])[0] > level([10.0])[0]
    # The old default (no parasite, no profile growth) was cheaper at 15 than at 10 m/s.
    paper = power.PowerModel.s1000()
    paper.drag_source = "estimate"
    paper.induced_power_factor = 1 / paper.figure_of_merit
    assert level([15.0], paper)[0] < level([10.0], paper)[0]


def test_cruise_at_10mps_counts_the_airframe_drag():
    # Issue 15: 903 W without the airframe's drag. With it, T . v_a = -D . v_a is the
    # parasite power, per body axis c_i |v_i|^3 with the free stream split along the disc
    # normal (V sin alpha) and in its plane (V cos alpha).
    c = np.asarray(uf.vehicles.s1000().drag_coeff_n_per_mps2)
    prof = uf.required_power(ConstantVelocity((10.0, 0, 0)), t=[0.0])
    sa = prof.sin_alpha[0]
    parasite = prof.thrust_n[0] * sa * prof.airspeed_mps[0]
    # rel 1e-3: the disc-normal fixed point stops after two refinement passes.
    assert parasite == pytest.approx(
        c[0] * (10 * math.sqrt(1 - sa**2)) ** 3 + c[2] * (10 * abs(sa)) ** 3, rel=1e-3
    )
    assert prof.power_w[0] > 1200.0


@pytest.mark.parametrize("duration", [11.5, 2.0])
def test_decelerating_from_15mps_draws_at_least_the_profile_power(duration):
    # 11.5 s: the plan length (the airframe's drag does much of the braking);
    # 2 s: the thrust tilts back hard and eq. (28) goes negative (windmilling discs).
    traj = Decelerate(duration=duration)
    m = power.PowerModel.s1000()
    prof = uf.required_power(traj, model=m)
    assert np.min(prof.thrust_n) > 85.0
    assert np.all(prof.profile_power_w > 0.0)
    assert np.all(prof.power_w >= prof.profile_power_w / m.motor_efficiency * (1 - 1e-12))
    assert np.min(prof.power_w) > 400.0
    if duration < 5:
        assert np.any(prof.ideal_power_w < 0.0), "the free stream drives the discs"
        # Regeneration only when asked for.
        regen = power.PowerModel.s1000()
        regen.regeneration_efficiency = 0.6
        p_regen = uf.required_power(traj, model=regen).power_w
        assert np.all(p_regen <= prof.power_w + 1e-9)
        assert np.any(p_regen < prof.power_w - 1.0)


def test_drawn_power_of_level_hover_thrusts_is_the_calibrated_hover():
    v = uf.vehicles.s1000()
    n = 5
    t = np.linspace(0, 4, n)
    thrust = np.full((n, 8), v.mass_kg * G / 8)
    up = np.tile([0.0, 0.0, 1.0], (n, 1))
    d = power.drawn_power(t, thrust, up, np.zeros((n, 3)), v)
    np.testing.assert_allclose(d.power_w, 1500.0, rtol=1e-9)
    assert d.energy_wh == pytest.approx(1500.0 * 4 / 3600, rel=1e-12)
    with pytest.raises(InvalidInputError, match="rotor_thrust_n"):
        power.drawn_power(t, thrust[:, :7], up, np.zeros((n, 3)), v)
    with pytest.raises(InvalidInputError, match="disc_normal"):
        power.drawn_power(t, thrust, 2 * up, np.zeros((n, 3)), v)


def linear_cell(**kw):
    base = {
        "cells": 1,
        "capacity_mah": 5000.0,
        "ocv_soc": [0.0, 1.0],
        "ocv_v": [3.0, 4.2],
        "internal_resistance_ohm": 0.01,
        "rc_resistance_ohm": 0.005,
        "rc_capacitance_f": 2000.0,
        "cutoff_voltage_v": 3.3,
    }
    base.update(kw)
    return power.Battery(**base)


def test_constant_current_discharge_matches_the_closed_form():
    b = linear_cell()
    current, q, tau = 10.0, 5.0, 10.0
    t = np.linspace(0.0, 1500.0, 301)  # to SoC 1/6, inside the table
    d = power.discharge(t, np.full_like(t, current), b, kind="current")
    closed = (
        3.0 + 1.2 * (1 - current * t / (3600 * q)) - 0.01 * current - 0.005 * current * (1 - np.exp(-t / tau))
    )
    np.testing.assert_allclose(d.voltage_v, closed, atol=1e-9)
    np.testing.assert_allclose(d.soc, 1 - current * t / (3600 * q), atol=1e-12)
    # The cut-off: where the closed form crosses 3.3 V (scipy's root finder as the oracle).

    t_cut = brentq(
        lambda x: 3.0 + 1.2 * (1 - current * x / (3600 * q)) - 0.1 - 0.05 * (1 - math.exp(-x / tau)) - 3.3,
        0.0,
        1500.0,
    )
    assert d.cutoff_reached
    assert d.cutoff_time_s == pytest.approx(t_cut, abs=1e-3)


def test_battery_check_of_a_profile_predicts_voltage_and_cutoff():
    prof = uf.required_power(ConstantVelocity((8.0, 0, 0), duration=120.0))
    b = power.Battery()
    v = power.battery_check(prof, b)
    assert v.has_voltage
    assert not v.cutoff_before_goal
    assert v.ok
    assert v.energy_needed_wh == pytest.approx(prof.energy_wh, rel=1e-9)
    d = power.discharge(prof.time, prof.power_w, b)
    assert v.voltage_at_goal_v == pytest.approx(d.final_voltage_v, rel=1e-12)
    assert 6 * 3.3 < v.voltage_at_goal_v < 6 * 4.2
    # Held at the final power, the pack reaches the cut-off later than the goal.
    assert v.cutoff_margin_s > 0
    assert v.time_to_cutoff_s == pytest.approx(120.0 + v.cutoff_margin_s)
    # A nearly empty pack cuts off before the goal: not ok.
    low = power.Battery(state_of_charge=0.02)
    v_low = power.battery_check(prof, low)
    assert v_low.cutoff_before_goal
    assert not v_low.ok
    assert v_low.cutoff_margin_s < 0


def test_battery_circuit_bad_input_names_the_field():
    with pytest.raises(InvalidInputError, match="ocv_soc"):
        power.Battery(ocv_soc=[0.0, 0.5, 0.4], ocv_v=[3.0, 3.5, 4.0])
    with pytest.raises(InvalidInputError, match="internal_resistance_ohm"):
        power.Battery(internal_resistance_ohm=-1.0)
    with pytest.raises(InvalidInputError, match="power_w"):
        power.discharge([0.0, 1.0], [10.0, math.nan])
    with pytest.raises(InvalidInputError, match="kind"):
        power.discharge([0.0, 1.0], [10.0, 10.0], kind="voltage")
    with pytest.raises(InvalidInputError, match="drag_source"):
        power.PowerModel(drag_source="wind")


def test_bucket_numbers_in_docs_are_the_models():
    # docs/power_bucket.csv is written by scripts/power_bucket.py: it must match the model.

    root = Path(__file__).resolve().parents[2]
    spec = importlib.util.spec_from_file_location("power_bucket", root / "scripts" / "power_bucket.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    with (root / "docs" / "power_bucket.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    fresh = mod.bucket([float(r["speed_mps"]) for r in rows])
    for r, f in zip(rows, fresh):
        assert float(r["electrical_power_w"]) == pytest.approx(f[1], abs=0.06)
        assert float(r["parasite_shaft_power_w"]) == pytest.approx(f[3], abs=0.06)
    p = np.array([f[1] for f in fresh])
    assert 0 < int(np.argmin(p)) < len(p) - 1
