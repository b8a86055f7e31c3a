"""Monte Carlo outcomes (docs/montecarlo.md "Outcomes"): how a run ended, beside its pass/fail
criteria. A landing, a flight downwind and a landing after it are outcomes of their own (not
"neither"), per run, in the campaign summary and figure, and in the rotor-failure matrix. Real
small campaigns (two runs each, seconds) over a scenario whose city is a GeoJSON file: an 11 kg
S1000 losing a rotor in a 16 m/s crosswind it cannot hold against."""

from __future__ import annotations

import json

import numpy as np
import pytest

from urbanflight import mission
from urbanflight import montecarlo as mc
from urbanflight.io.geodetic import enu_to_lla

ORIGIN = [47.37, 8.54, 0.0]
# Two small buildings far from the test area, so that the occupancy map covers it.
FAR = [(-200.0, -200.0, 2.0, 2.0, 5.0), (200.0, 200.0, 2.0, 2.0, 5.0)]
# A low block just north (downwind) of where the rotor fails, in the drift of a landing there:
# centre (30, 32), 80 m x 30 m, 8 m high.
BLOCK = (30.0, 32.0, 40.0, 15.0, 8.0)


def geojson_city(path, boxes):
    """A GeoJSON file of boxes (cx, cy, half x, half y, height; ENU m) around ORIGIN."""
    feats = []
    for cx, cy, hx, hy, h in boxes:
        ring = np.array(
            [
                [cx - hx, cy - hy, 0.0],
                [cx + hx, cy - hy, 0.0],
                [cx + hx, cy + hy, 0.0],
                [cx - hx, cy + hy, 0.0],
                [cx - hx, cy - hy, 0.0],
            ]
        )
        lla = np.atleast_2d(enu_to_lla(ring, ORIGIN))
        feats.append(
            {
                "type": "Feature",
                "properties": {"building": "yes", "height": str(h)},
                "geometry": {"type": "Polygon", "coordinates": [[[lon, lat] for lat, lon, _ in lla]]},
            }
        )
    path.write_text(json.dumps({"type": "FeatureCollection", "features": feats}))
    return str(path)


def crosswind_scenario(city_path, duration_s=60.0):
    """The supervisor tests' 15 m/s case (tests/python/test_supervisor.py) as a scenario: a 60 m
    leg east at 20 m, a northerly 16 m/s wind, no gusts; min_thrust_to_weight_after_failure = 3
    makes any rotor failure leave the route, and the derated vehicle cannot hold that wind."""
    s = mission.default_scenario()
    s.city.source = city_path
    s.city.origin_lla = list(ORIGIN)
    s.vehicle.takeoff_mass_kg = 11.0
    s.wind.urban = False
    s.wind.gusts = False
    # (At 15 m/s the drag-aware plan reaches the failure slower and the derated vehicle only just
    # fails to hold: its landing drift would clear the block.)
    s.wind.constant_mps = [0.0, 16.0, 0.0]
    s.route.waypoints_m = [[0.0, 0.0, 20.0], [60.0, 0.0, 20.0]]
    s.mission.duration_limit_s = duration_s
    s.mission.hold_duration_s = 2.0
    s.mission.min_thrust_to_weight_after_failure = 3.0
    return s.validate()


def rotor_failures(window=(4.9, 5.1)):
    """Only a rotor failure, in every run, in the window; nothing else dispersed."""
    d = mc.Dispersion.none()
    d.p_rotor_failure = 1.0
    d.fault_window_s = window
    return d


def _summary(**kw):
    base = {
        "ground_impact": False,
        "reached_goal": False,
        "safe_hold": False,
        "failure_response": "",
        "landed": False,
    }
    base.update(kw)
    return base


@pytest.mark.parametrize(
    ("fields", "outcome"),
    [
        ({}, "neither"),
        ({"reached_goal": True}, "goal"),
        ({"safe_hold": True, "failure_response": "hold"}, "hold"),
        ({"failure_response": "land", "landed": True}, "landed"),
        ({"failure_response": "land"}, "landing"),
        ({"failure_response": "downwind", "landed": True}, "landed_after_downwind"),
        ({"failure_response": "downwind"}, "downwind"),
        ({"failure_response": "land", "ground_impact": True}, "impact"),
        ({"reached_goal": True, "ground_impact": True}, "impact"),
    ],
)
def test_run_outcome_names_how_a_run_ended(fields, outcome):
    assert mc.run_outcome(_summary(**fields)) == outcome
    assert outcome in mc.OUTCOMES
    assert mc.run_outcome(None) == "crashed"


def test_a_landing_is_an_outcome_of_its_own_per_run_and_in_the_summary(tmp_path):
    city = geojson_city(tmp_path / "far.geojson", FAR)
    out = tmp_path / "mc"
    summary = mc.run_campaign(
        crosswind_scenario(city), runs=2, workers=1, out_dir=str(out), seed=3, dispersion=rotor_failures()
    )
    recs = [json.loads((out / "runs" / f"run_{i:05d}.json").read_text()) for i in range(2)]
    for r in recs:
        sm = r["summary"]
        # The mission's own account: it left the route, could not hold, landed softly.
        why = sm["hold_reason"]
        assert sm["failure_response"] == "land", why
        assert sm["landed"], why
        assert not sm["ground_impact"], why
        assert r["outcome"] == "landed"
        assert r["status"] == "failed"
        assert not r["criteria"]["goal_reached"]
    on_disk = json.loads((out / "montecarlo.json").read_text())
    assert on_disk["outcomes"] == summary["outcomes"]
    assert set(on_disk["outcomes"]) == set(mc.OUTCOMES)
    assert sum(on_disk["outcomes"].values()) == 2
    assert on_disk["outcomes"]["landed"] == 2
    assert on_disk["outcomes"]["neither"] == 0
    assert [f["outcome"] for f in on_disk["failing_runs"]] == ["landed", "landed"]
    # The figure has the outcome panel and says how the runs ended.
    fig = mc.histograms(recs)
    panel = [ax for ax in fig.axes if ax.get_visible() and ax.get_xlabel() == "runs by outcome"]
    assert len(panel) == 1
    assert [t.get_text() for t in panel[0].get_yticklabels()] == ["landed"]
    assert [p.get_width() for p in panel[0].patches] == [2]
    assert "2 landed" in fig._suptitle.get_text()
    # A resumed campaign checks each record's outcome against its summary.
    bad = dict(recs[1], outcome="goal")
    (out / "runs" / "run_00001.json").write_text(json.dumps(bad))
    again = mc.run_campaign(
        crosswind_scenario(city),
        runs=2,
        workers=1,
        out_dir=str(out),
        seed=3,
        dispersion=rotor_failures(),
        figure=False,
    )
    assert [(x["index"], "outcome" in x["reason"]) for x in again["reflown_invalid"]] == [(1, True)]
    assert again["outcomes"]["landed"] == 2


def test_rotor_failure_case_counts_a_landing_as_a_safe_outcome(tmp_path):
    s = crosswind_scenario(geojson_city(tmp_path / "far.geojson", FAR))
    c = mc.rotor_failure_case(s, "E", 2, 5.0, center_m=(0.0, 0.0, 20.0))
    assert c["outcome"] == "landed", c
    assert c["failure_response"] == "land", c
    assert c["end_reason"] == "landed", c
    assert c["ok"]
    assert not c["reached_goal"]
    assert "landed" in mc.SAFE_OUTCOMES


def test_a_landing_after_a_flight_downwind_and_a_flight_cut_short_are_outcomes_of_their_own(tmp_path):
    # The block in the landing drift: every run flies downwind, then lands (90 s), or is still
    # flying downwind at an 8 s duration limit.
    city = geojson_city(tmp_path / "block.geojson", [*FAR, BLOCK])
    for duration_s, outcome in ((90.0, "landed_after_downwind"), (8.0, "downwind")):
        out = tmp_path / f"mc{int(duration_s)}"
        summary = mc.run_campaign(
            crosswind_scenario(city, duration_s),
            runs=2,
            workers=1,
            out_dir=str(out),
            seed=3,
            dispersion=rotor_failures(),
            figure=False,
        )
        recs = [json.loads((out / "runs" / f"run_{i:05d}.json").read_text()) for i in range(2)]
        for r in recs:
            sm = r["summary"]
            why = sm["hold_reason"]
            assert sm["failure_response"] == "downwind", why
            assert sm["landed"] == (outcome != "downwind"), why
            assert not sm["ground_impact"]
            assert r["outcome"] == outcome
        assert summary["outcomes"][outcome] == 2
        assert summary["outcomes"]["neither"] == 0
