"""Predicted against drawn energy (issue 15) over a small seeded dispersed campaign: mass
and inertia +-20 %, drag +-50 %, added wind, faults. The mission's predicted energy
(each plan's required power with the estimate it was made with) is within 10 % of the
energy the simulated vehicle draws, computed from its logged rotor thrusts and the true
free stream with the same per-rotor model."""

from __future__ import annotations

import functools
import json
import math

import pytest
from mission_fixtures import short_scenario as _short_scenario

from urbanflight import montecarlo as mc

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
