"""Monte Carlo campaign integrity (issue 13; docs/montecarlo.md, docs/limits.md): a
resume verifies every record it finds (its index, the campaign's seed and spec hash,
the run's spec, a status recomputed from its criteria) and flies again, and reports,
whatever fails; a folder of another campaign or not a campaign is refused unless
overwrite; specs are generated lazily under a documented cap; after kill -9 of the
campaign process its pool workers and the resource tracker exit."""

from __future__ import annotations

import contextlib
import functools
import itertools
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from mission_fixtures import short_scenario as _short_scenario

from urbanflight import InvalidInputError, mission
from urbanflight import montecarlo as mc
from urbanflight.cli import main

WINDOW = (2.0, 10.0)


# The shared short mission with this file's duration limit.
short_scenario = functools.partial(_short_scenario, duration_limit_s=30.0)


def dispersion():
    return mc.Dispersion(fault_window_s=WINDOW)


def deterministic(rec):
    out = {k: rec[k] for k in ("index", "campaign_seed", "spec", "status", "criteria", "error")}
    out["summary"] = (
        None
        if rec["summary"] is None
        else {k: v for k, v in rec["summary"].items() if not k.endswith("_time_us")}
    )
    return out


@pytest.fixture(scope="module")
def campaign(tmp_path_factory):
    out = tmp_path_factory.mktemp("mc")
    mc.run_campaign(
        short_scenario(), runs=6, workers=1, out_dir=str(out), seed=11, dispersion=dispersion(), figure=False
    )
    return out


def _counting(monkeypatch):
    flown = []
    real = mc.run_one

    def counting(spec):
        flown.append(spec.index)
        return real(spec)

    monkeypatch.setattr(mc.campaign, "run_one", counting)
    return flown


def test_resume_verifies_every_record_and_reflies_the_bad_ones(campaign, tmp_path, monkeypatch):
    work = tmp_path / "c"
    shutil.copytree(campaign, work)
    runs = work / "runs"
    originals = {i: json.loads((runs / f"run_{i:05d}.json").read_text()) for i in range(6)}
    # 0: run 5's record saved as run 0 (run 0 never flown).
    (runs / "run_00000.json").write_text(json.dumps(originals[5]))
    # 1: its status and criteria edited to "passed", its summary left as flown (a worse rms).
    r = dict(originals[1])
    r["summary"] = dict(r["summary"], rms_position_error_m=9.0)
    r["criteria"] = dict.fromkeys(mc.CRITERIA, True)
    r["status"] = "passed"
    (runs / "run_00001.json").write_text(json.dumps(r))
    # 2: not an object; 3: a key missing; 4: a directory in place of the record.
    (runs / "run_00002.json").write_text("[1, 2, 3]")
    r = dict(originals[3])
    del r["criteria"]
    (runs / "run_00003.json").write_text(json.dumps(r))
    (runs / "run_00004.json").unlink()
    (runs / "run_00004.json").mkdir()
    flown = _counting(monkeypatch)
    s = mc.run_campaign(
        short_scenario(), runs=6, workers=1, out_dir=str(work), seed=11, dispersion=dispersion(), figure=False
    )
    assert sorted(flown) == [0, 1, 2, 3, 4]  # run 5 was fine: not flown again
    assert s["skipped_finished"] == 1
    assert s["complete"]
    assert s["finished"] == 6
    reasons = {x["index"]: x["reason"] for x in s["reflown_invalid"]}
    assert sorted(reasons) == [0, 1, 2, 3, 4]
    assert "index 5" in reasons[0]
    assert "criteria" in reasons[1]
    assert "not a JSON object" in reasons[2]
    assert "'criteria'" in reasons[3]
    assert "not a regular file" in reasons[4]
    # What failed verification is kept aside, the records are the flown ones again.
    for i in range(5):
        assert (runs / f"run_{i:05d}.json.invalid").exists()
        assert deterministic(json.loads((runs / f"run_{i:05d}.json").read_text())) == deterministic(
            originals[i]
        )
    on_disk = json.loads((work / "montecarlo.json").read_text())
    assert on_disk["reflown_invalid"] == s["reflown_invalid"]
    assert on_disk["passed"] == sum(o["status"] == "passed" for o in originals.values())


def test_cli_says_which_records_were_flown_again(tmp_path, capsys):

    scn = tmp_path / "short.toml"
    scn.write_text(mission.scenario_to_toml(short_scenario()))
    argv = [
        "montecarlo",
        str(scn),
        "--runs",
        "2",
        "--workers",
        "1",
        "--out",
        str(tmp_path / "o"),
        "--seed",
        "11",
        "--no-figures",
        "--quiet",
    ]
    assert main(argv) == 0
    p = tmp_path / "o" / "runs" / "run_00001.json"
    rec = json.loads(p.read_text())
    rec["status"] = "passed" if rec["status"] == "failed" else "failed"  # status edited by hand
    p.write_text(json.dumps(rec))
    capsys.readouterr()
    assert main(argv) == 0
    err = capsys.readouterr().err
    assert "1 record(s) failed verification and were flown again" in err, err
    assert "run 1" in err, err
    assert main([*argv[:-1], "--seed", "12", "--quiet"]) == 2  # another campaign: refused
    assert "another campaign" in capsys.readouterr().err


def test_another_campaign_or_a_foreign_folder_is_refused(campaign, tmp_path, monkeypatch):
    work = tmp_path / "c"
    shutil.copytree(campaign, work)
    flown = _counting(monkeypatch)
    with pytest.raises(InvalidInputError, match="another campaign"):
        mc.run_campaign(
            short_scenario(),
            runs=2,
            workers=1,
            out_dir=str(work),
            seed=12,
            dispersion=dispersion(),
            figure=False,
        )
    with pytest.raises(InvalidInputError, match="another campaign"):
        mc.run_campaign(
            short_scenario(),
            runs=2,
            workers=1,
            out_dir=str(work),
            seed=11,
            dispersion=mc.Dispersion(fault_window_s=WINDOW, p_rotor_failure=0.9),
            figure=False,
        )
    assert flown == []
    assert len(os.listdir(work / "runs")) == 6
    # --overwrite replaces it: the other campaign's records go, the user's other files stay.
    (work / "notes.txt").write_text("mine")
    s = mc.run_campaign(
        short_scenario(),
        runs=2,
        workers=1,
        out_dir=str(work),
        seed=12,
        dispersion=dispersion(),
        figure=False,
        overwrite=True,
    )
    assert s["campaign_seed"] == 12
    assert s["skipped_finished"] == 0
    assert sorted(flown) == [0, 1]
    assert sorted(os.listdir(work / "runs")) == ["run_00000.json", "run_00001.json"]
    assert (work / "notes.txt").read_text() == "mine"
    foreign = tmp_path / "f"
    foreign.mkdir()
    (foreign / "data.csv").write_text("1,2,3\n")
    with pytest.raises(InvalidInputError, match="not a Monte Carlo campaign"):
        mc.run_campaign(
            short_scenario(), runs=2, workers=1, out_dir=str(foreign), seed=12, dispersion=dispersion()
        )


def test_specs_are_generated_lazily_and_runs_are_capped():
    s = short_scenario()
    d = dispersion()
    t0 = time.perf_counter()
    gen = mc.dispersion._specs(3, mc.MAX_RUNS, s, d, mc.Criteria())
    first = list(itertools.islice(gen, 3))
    assert time.perf_counter() - t0 < 5.0
    assert [sp.index for sp in first] == [0, 1, 2]
    # The lazily built child i is SeedSequence(seed).spawn(n)[i], as replay documents.

    spawned = np.random.SeedSequence(3).spawn(3)[2]
    assert mc.sample_run(spawned, s, d, index=2, campaign_seed=3).to_dict() == first[2].to_dict()
    for bad in (0, mc.MAX_RUNS + 1, 10**9, True, 2.5):
        with pytest.raises(InvalidInputError, match="runs"):
            mc.run_campaign(s, runs=bad, dispersion=d, out_dir="/nonexistent/never")
    with pytest.raises(InvalidInputError, match="index = -5"):
        mc.replay(0, -5, s, d)


def _children(pid):
    out = []
    for p in Path("/proc").iterdir():
        if not p.name.isdigit():
            continue
        try:
            fields = (p / "stat").read_text().rsplit(")", 1)[1].split()
            if int(fields[1]) == pid:
                out.append(int(p.name))
        except (OSError, IndexError, ValueError):
            pass
    return out


def _alive(pid):
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
        return state not in ("Z", "X")
    except OSError:
        return False


def test_kill_9_of_the_campaign_takes_its_workers_and_resource_tracker_along(tmp_path):
    scn = tmp_path / "short.toml"
    scn.write_text(mission.scenario_to_toml(short_scenario()))
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "urbanflight.cli",
            "montecarlo",
            str(scn),
            "--runs",
            "40",
            "--workers",
            "2",
            "--out",
            str(tmp_path / "o"),
            "--quiet",
            "--no-figures",
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    kids = []
    try:
        deadline = time.time() + 120
        while time.time() < deadline:
            kids = _children(proc.pid)
            # Two workers and the resource tracker, and a first record written (workers are flying).
            if (
                len(kids) >= 3
                and (tmp_path / "o" / "runs").is_dir()
                and any((tmp_path / "o" / "runs").iterdir())
            ):
                break
            time.sleep(0.2)
        assert len(kids) >= 3, f"the pool did not start: children {kids}"
        cmdlines = []
        for k in kids:
            with contextlib.suppress(OSError):
                cmdlines.append(Path(f"/proc/{k}/cmdline").read_bytes().replace(b"\0", b" ").decode())
        assert any("resource_tracker" in c for c in cmdlines), cmdlines
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=10)
        deadline = time.time() + 20
        while time.time() < deadline and any(_alive(k) for k in kids):
            time.sleep(0.2)
        left = [k for k in kids if _alive(k)]
        assert not left, f"orphans after kill -9: {left}"
    finally:
        if proc.poll() is None:
            proc.kill()
        for k in set(kids) | set(_children(proc.pid)):  # never leave an orphan behind, pass or fail
            if not _alive(k):
                continue
            with contextlib.suppress(OSError):
                os.kill(k, signal.SIGKILL)
