"""Monte Carlo campaigns: run i replays alone, a campaign writes one file per run and a
consistent summary, an interrupted campaign resumes without flying finished runs
again, the Dask backend gives the local pool's results, dispersions stay in range,
faults reach the closed loop."""

from __future__ import annotations

import functools
import json
import math
import os
import shutil

import numpy as np
import pytest
from mission_fixtures import short_scenario as _short_scenario

from urbanflight import InvalidInputError, mission
from urbanflight import montecarlo as mc
from urbanflight.cli import main
from urbanflight.mission import Fault

# A short mission (two legs, ~15 s): the campaign machinery, not the mission, is under test.
WINDOW = (2.0, 10.0)


# The shared short mission with this file's duration limit.
short_scenario = functools.partial(_short_scenario, duration_limit_s=30.0)


def dispersion(**kw):
    # Every fault drawn often, so that a few runs exercise them.
    base = {
        "fault_window_s": WINDOW,
        "p_rotor_failure": 0.5,
        "p_sensor_fault": 0.5,
        "p_estimator_dropout": 0.5,
    }
    base.update(kw)
    return mc.Dispersion(**base)


def strip(rec):
    """The deterministic part of a run record (no wall times)."""
    out = {k: rec[k] for k in ("index", "campaign_seed", "spec", "status", "criteria", "summary", "error")}
    if out["summary"] is not None:
        out["summary"] = {k: v for k, v in out["summary"].items() if not k.endswith("_time_us")}
    return out


@pytest.fixture(scope="module")
def campaign(tmp_path_factory):
    out = tmp_path_factory.mktemp("mc")
    summary = mc.run_campaign(
        short_scenario(), runs=4, workers=2, out_dir=str(out), seed=7, dispersion=dispersion()
    )
    return out, summary


def test_campaign_writes_runs_and_a_consistent_summary(campaign):
    out, summary = campaign
    files = sorted(os.listdir(out / "runs"))
    assert files == [f"run_{i:05d}.json" for i in range(4)]
    on_disk = json.loads((out / "montecarlo.json").read_text())
    for key in ("runs", "passed", "failed", "crashed", "criterion_failures", "metrics", "failing_seeds"):
        assert key in on_disk, key
    assert on_disk["runs"] == 4
    assert on_disk["complete"]
    assert on_disk["passed"] + on_disk["failed"] + on_disk["crashed"] == 4
    assert on_disk["crashed"] == 0, on_disk["failing_runs"]
    assert len(on_disk["failing_seeds"]) == on_disk["failed"] + on_disk["crashed"]
    for m in mc.MAIN_METRICS:
        p = on_disk["metrics"][m]
        assert p["n"] == 4, (m, p)
        assert p["min"] <= p["p5"] <= p["p50"] <= p["p95"] <= p["max"], (m, p)
    recs = [json.loads((out / "runs" / f).read_text()) for f in files]
    for r in recs:
        assert r["status"] == ("passed" if all(r["criteria"].values()) else "failed")
        assert set(r["criteria"]) == set(mc.CRITERIA)
        for k, n in on_disk["criterion_failures"].items():
            assert n == sum(not x["criteria"][k] for x in recs)
    assert (out / "montecarlo.png").stat().st_size > 0
    assert summary["passed"] == on_disk["passed"]


def test_run_replays_alone(campaign):
    out, _ = campaign
    spec = mc.replay(7, 2, short_scenario(), dispersion())
    alone = mc.run_one(spec)
    in_campaign = json.loads((out / "runs" / "run_00002.json").read_text())
    assert strip(json.loads(json.dumps(alone))) == strip(in_campaign)
    # Children of one seed sequence: different runs draw differently.
    other = mc.replay(7, 3, short_scenario(), dispersion())
    assert other.mission_seed != spec.mission_seed
    assert other.mass_scale != spec.mass_scale


def test_interrupted_campaign_resumes_without_flying_finished_runs(campaign, tmp_path, monkeypatch):
    out, _ = campaign
    # An interrupted campaign: 2 of its 6 runs finished (copied from the 4-run campaign with the same seed:
    # run i does not depend on the number of runs) and the others never written.

    key = json.loads((out / "runs" / "run_00000.json").read_text())["campaign_key"]
    (tmp_path / "runs").mkdir()
    shutil.copy(out / "campaign.json", tmp_path)  # the campaign's marker (a resume needs the same campaign)
    for i in (0, 3):
        shutil.copy(out / "runs" / f"run_{i:05d}.json", tmp_path / "runs")
    flown = []
    real = mc.run_one

    def counting(spec):
        flown.append(spec.index)
        return real(spec)

    monkeypatch.setattr(mc.campaign, "run_one", counting)
    s = mc.run_campaign(
        short_scenario(),
        runs=6,
        workers=1,
        out_dir=str(tmp_path),
        seed=7,
        dispersion=dispersion(),
        figure=False,
    )
    assert sorted(flown) == [1, 2, 4, 5]
    assert s["skipped_finished"] == 2
    assert s["runs"] == 6
    assert s["complete"]
    assert json.loads((tmp_path / "runs" / "run_00003.json").read_text())["campaign_key"] == key
    # Same seed, same results as the uninterrupted campaign for the runs they share.
    for i in (1, 2):
        assert strip(json.loads((tmp_path / "runs" / f"run_{i:05d}.json").read_text())) == strip(
            json.loads((out / "runs" / f"run_{i:05d}.json").read_text())
        )

    # An interrupt mid-campaign keeps the finished runs and a partial summary.
    def interrupting(spec):
        if spec.index == 1:
            raise KeyboardInterrupt
        return real(spec)

    part = tmp_path / "part"
    monkeypatch.setattr(mc.campaign, "run_one", interrupting)
    with pytest.raises(KeyboardInterrupt):
        mc.run_campaign(
            short_scenario(), runs=3, workers=1, out_dir=str(part), seed=7, dispersion=dispersion()
        )
    assert os.listdir(part / "runs") == ["run_00000.json"]
    partial = json.loads((part / "montecarlo.json").read_text())
    assert partial["finished"] == 1
    assert not partial["complete"]


def test_dask_local_cluster_matches_the_local_pool(campaign, tmp_path):
    distributed = pytest.importorskip("distributed")
    out, _ = campaign
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None
        ) as lc,
        distributed.Client(lc) as client,
    ):
        s = mc.run_campaign(
            short_scenario(),
            runs=4,
            out_dir=str(tmp_path),
            seed=7,
            dispersion=dispersion(),
            scheduler=client,
            figure=False,
        )
    assert s["runs"] == 4
    assert s["finished"] == 4
    for i in range(4):
        assert strip(json.loads((tmp_path / "runs" / f"run_{i:05d}.json").read_text())) == strip(
            json.loads((out / "runs" / f"run_{i:05d}.json").read_text())
        )


def test_dispersion_ranges_are_respected():
    d = mc.Dispersion(fault_window_s=WINDOW)
    s = short_scenario()
    kinds = set()
    for child in np.random.SeedSequence(3).spawn(200):
        sp = mc.sample_run(child, s, d)
        assert 0.8 <= sp.mass_scale <= 1.2
        assert all(0.8 <= x <= 1.2 for x in sp.inertia_scale)
        assert 0.5 <= sp.drag_scale <= 1.5
        assert 0.5 <= sp.rot_drag_scale <= 1.5
        assert 0.5 <= sp.baseline_gain_scale <= 2.0
        assert math.hypot(*sp.wind_mps) <= 10.0 + 1e-12
        assert sp.wind_mps[2] == 0.0
        for f in sp.faults:
            kinds.add(f["kind"])
            assert WINDOW[0] <= f["time_s"] <= WINDOW[1]
            if f["kind"] == "rotor_failure":
                assert 0 <= f["rotor"] < 8
            if f["kind"] == "estimator_dropout":
                assert 1.0 <= f["duration_s"] <= 5.0
            if f["kind"] == "sensor":
                assert np.linalg.norm(f["velocity_bias_mps"]) <= 0.2
                assert np.linalg.norm(f["gyro_bias_radps"]) <= 0.01
    assert kinds == {"rotor_failure", "sensor", "estimator_dropout"}
    # The inertia dispersion keeps a rigid body (the flat S1000 sits at the triangle limit).
    j = mc.campaign._scaled_inertia(np.diag([1.0, 1.0, 2.0]), [0.8, 0.8, 1.2])
    w = np.linalg.eigvalsh(j)
    assert w[2] <= w[0] + w[1]


def test_faults_reach_the_closed_loop():
    s = short_scenario()
    clean = mission.run_mission(s)
    faulty = mission.run_mission(
        s,
        faults=[
            Fault(time_s=4.0, kind="estimator_dropout", duration_s=3.0),
            Fault(time_s=5.0, kind="sensor", velocity_bias_mps=[0.3, 0.0, 0.0]),
            Fault(time_s=6.0, kind="rotor_failure", rotor=2),
        ],
    )
    assert clean.summary["fault_events"] == 0
    assert faulty.summary["fault_events"] == 4
    assert faulty.summary["rms_position_error_m"] != clean.summary["rms_position_error_m"]
    with pytest.raises(InvalidInputError, match="meteor"):
        mission.run_mission(s, faults=[Fault(time_s=1.0, kind="meteor")])


def test_crashed_run_is_recorded_not_raised():
    spec = mc.replay(7, 0, short_scenario(), dispersion())
    spec.faults = [{"kind": "rotor_failure", "time_s": 3.0, "rotor": 99}]
    rec = mc.run_one(spec)
    assert rec["status"] == "crashed"
    assert "rotor" in rec["error"]
    assert rec["summary"] is None


def test_cli_montecarlo(tmp_path):

    p = tmp_path / "short.toml"
    p.write_text(mission.scenario_to_toml(short_scenario()))
    rc = main(
        [
            "montecarlo",
            str(p),
            "--runs",
            "2",
            "--workers",
            "1",
            "--out",
            str(tmp_path / "out"),
            "--seed",
            "5",
            "--quiet",
            "--no-figures",
        ]
    )
    assert rc == 0
    s = json.loads((tmp_path / "out" / "montecarlo.json").read_text())
    assert s["runs"] == 2
    assert s["campaign_seed"] == 5


# ---- rotor-failure matrix (docs/montecarlo.md, "Rotor-failure matrix") ----------------


@pytest.fixture(scope="module")
def matrix():
    # The full matrix: 8 rotors x 4 headings, 60 m legs (~13 s missions, ~2 s in all).
    return mc.rotor_failure_matrix(workers=2)


def test_rotor_failure_matrix_every_case_keeps_flying(matrix):
    cases, summary = matrix["cases"], matrix["summary"]
    assert len(cases) == 32
    assert summary["cases"] == 32
    assert {(c["rotor"], c["heading"]) for c in cases} == {(r, h) for r in range(8) for h in "NESW"}
    for c in cases:
        assert c["outcome"] in ("goal", "hold"), c
        assert c["altitude_loss_m"] < 5.0, c
        assert c["min_clearance_m"] >= c["inflation_m"], c
        assert c["max_tilt_deg"] <= 45.0, c
        # The failure happened mid-flight and the mission detected it when it happened.
        assert c["detected_s"] == pytest.approx(c["failure_time_s"], abs=2e-3), c
        assert 2.0 < c["failure_time_s"] < c["mission_time_s"], c
        assert c["ok"], c
    assert summary["ok"] == 32
    assert summary["goal"] + summary["hold"] == 32
    assert summary["worst_altitude_loss_m"] == max(c["altitude_loss_m"] for c in cases)
    table = mc.rotor_failure_table(matrix)
    assert table.count("\n") == 33  # header, rule, one row per case


def test_rotor_failure_changes_the_flight():
    # The failure really reaches the vehicle: the remaining rotors carry more thrust, and a
    # failure of a different rotor flies differently.
    a = mc.rotor_failure_case(None, "E", 0, 6.0)
    b = mc.rotor_failure_case(None, "E", 4, 6.0)
    assert a["outcome"] == b["outcome"] == "goal"
    assert a["rms_position_error_m"] != b["rms_position_error_m"]


def test_safe_hold_when_the_remaining_thrust_is_too_small():
    # Demand more thrust-to-weight after the failure than seven S1000 rotors give (~1.4):
    # the mission must hold where it is instead of continuing, and say so.
    s = mission.default_scenario()
    s.mission.min_thrust_to_weight_after_failure = 3.0
    c = mc.rotor_failure_case(s, "N", 2, 6.0)
    assert c["outcome"] == "hold", c
    assert c["safe_hold"], c
    assert not c["reached_goal"], c
    assert "thrust" in c["hold_reason"], c
    assert "weight" in c["hold_reason"], c
    assert c["altitude_loss_m"] < 5.0, c
    assert c["ok"], c


def test_rotor_failure_matrix_rejects_bad_input():
    with pytest.raises(InvalidInputError, match="heading"):
        mc.rotor_failure_case(None, "NE", 0, 5.0)
    with pytest.raises(InvalidInputError, match="rotor"):
        mc.rotor_failure_matrix(rotors=[8])
    with pytest.raises(InvalidInputError, match="failure_fraction"):
        mc.rotor_failure_matrix(failure_fraction=1.5)


def test_cli_rotor_failures(tmp_path):

    assert main(["rotor-failures", "--out", str(tmp_path), "--workers", "1"]) == 0
    data = json.loads((tmp_path / "rotor_failures.json").read_text())
    assert data["summary"]["cases"] == 32
    assert data["summary"]["ok"] == 32
    assert (tmp_path / "rotor_failures.md").read_text().startswith("| rotor |")


@pytest.fixture(scope="module")
def default_window():
    return mc.dispersion._resolve_window(mission.default_scenario(), mc.Dispersion())


# Runs of the 1000-run campaign (seed 1) that failed before the robustness changes
# (docs/mission.md), each replayed alone: why it failed, what fixed it.
@pytest.mark.parametrize(
    ("index", "why"),
    [
        (431, "tracking: drag x1.48 in 8.9 m/s; the adapted plan fell back to the nominal one"),
        (444, "tracking: drag x1.28, sensor fault; failed replans at the held drag"),
        (930, "tilt 46.3 deg: the first plan began with a lateral correction and a 180 deg yaw swing"),
        (519, "tracking: rotor failure + 7.7 m/s wind + drag x1.46"),
        (816, "tracking: estimator dropout held the drag of a fast headwind leg"),
    ],
)
def test_formerly_failing_runs_now_pass(default_window, index, why):
    spec = mc.replay(1, index, dispersion=mc.Dispersion(fault_window_s=default_window))
    rec = mc.run_one(spec)
    assert rec["status"] == "passed", (why, rec["criteria"], rec.get("error"))
