"""Files and CLI (issue 13; docs/limits.md, "Files and CLI"): atomic outputs (a full
disk leaves no summary beside a half-written result and gives one line and exit 1),
output folders that are not ours refused unless --overwrite, stale files of our own
previous run removed, every bad CLI input a one-line message with exit code 2 (1 for a
runtime failure, 130 for an interrupt), inputs bounded (a symlink to /dev/zero, a FIFO,
an oversized file, an .npz whose headers declare too much), output sizes capped, and
the fuzz harnesses' oracles alive under `python -O` and able to see a silent misread."""

from __future__ import annotations

import ast
import errno
import functools
import io
import json
import os
import socket
import subprocess
import sys
import time
import zipfile
from pathlib import Path

import numpy as np
import pytest
from mission_fixtures import short_scenario as _short_scenario

import urbanflight as uf
from urbanflight import _atomic, _limits, cli, control, demo, mission, montecarlo
from urbanflight.cli import main
from urbanflight.mission.columns import file_key

HERE = Path(__file__).resolve().parent


# The shared short mission with this file's duration limit.
short_scenario = functools.partial(_short_scenario, duration_limit_s=6.0)


@pytest.fixture(scope="module")
def result():
    return mission.run_mission(short_scenario())


@pytest.fixture(scope="module")
def scenario_file(tmp_path_factory):
    p = tmp_path_factory.mktemp("scn") / "short.toml"
    p.write_text(mission.scenario_to_toml(short_scenario()))
    return p


def _one_error_line(capsys, command):
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert err[0].startswith(f"urbanflight {command}: error: "), err
    assert "Traceback" not in err[0], err
    return err[0]


def _mount_tmpfs(path, options):
    if os.geteuid() != 0:
        return False
    path.mkdir(parents=True, exist_ok=True)
    r = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(path)], check=False, capture_output=True
    )
    return r.returncode == 0


def _umount(path):
    subprocess.run(["umount", "-l", str(path)], check=False, capture_output=True)


# ---- atomic outputs ------------------------------------------------------------------


def test_atomic_write_keeps_the_old_file_when_the_writer_fails(tmp_path):
    p = tmp_path / "a.json"
    p.write_text("old")
    # The writer itself fails half-way: the raise is the point of the block.
    with pytest.raises(RuntimeError), _atomic.atomic_write(p) as fh:  # noqa: PT012
        fh.write("half")
        msg = "writer failed"
        raise RuntimeError(msg)
    assert p.read_text() == "old"
    assert os.listdir(tmp_path) == ["a.json"]  # no temporary left
    with _atomic.atomic_write(p) as fh:
        fh.write("new")
    assert p.read_text() == "new"
    assert os.listdir(tmp_path) == ["a.json"]


def _assert_failed_cleanly(out):
    names = os.listdir(out)
    assert "summary.json" not in names, names  # no summary beside a partial result
    assert not [n for n in names if n.startswith(".")], names  # no staging folder, no temporaries
    m = _atomic.read_manifest(out)
    if m is not None:  # it fit on the disk: it says failed
        assert m["status"] == "failed", m


def test_full_disk_during_fly_leaves_no_summary_and_one_line(
    result, scenario_file, tmp_path, capsys, monkeypatch
):
    mnt = tmp_path / "small"
    mounted = _mount_tmpfs(mnt, "size=200k")
    try:
        out = mnt / "out"
        if not mounted:
            # No tmpfs here: the disk fills up under np.savez_compressed (ENOSPC from the writer).
            real = np.savez_compressed

            def full(fh, *a, **kw):
                real(fh, *a, **kw)
                raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

            monkeypatch.setattr(np, "savez_compressed", full)
        with pytest.raises(_atomic.OutputError) as ei:
            mission.write_outputs(result, str(out), figures=False)
        assert ei.value.errno == errno.ENOSPC, ei.value
        assert str(out) in str(ei.value)
        assert "No space left on device" in str(ei.value)
        _assert_failed_cleanly(out)
        # The CLI: one line naming the file and the cause, exit code 1.
        rc = main(["fly", str(scenario_file), "--out", str(out), "--quiet", "--no-figures"])
        assert rc == 1
        line = _one_error_line(capsys, "fly")
        assert "No space left on device" in line, line
        assert str(out) in line, line
        assert any(
            n in line
            for n in (
                "log.npz",
                "log.csv",
                "summary.json",
                "plans.json",
                "scenario.toml",
                "route.csv",
                "manifest.json",
            )
        ), line
        _assert_failed_cleanly(out)
    finally:
        if mounted:
            _umount(mnt)


def test_a_failed_rewrite_removes_the_previous_summary(result, tmp_path, monkeypatch):
    out = tmp_path / "out"
    mission.write_outputs(result, str(out), figures=False)
    assert (out / "summary.json").exists()

    def full(fh, *a, **kw):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(np, "savez_compressed", full)
    with pytest.raises(_atomic.OutputError, match=r"log\.npz: No space left on device") as ei:
        mission.write_outputs(result, str(out), figures=False)
    assert ei.value.path == str(out / "log.npz")  # the final name, not the staged one
    _assert_failed_cleanly(out)
    assert _atomic.read_manifest(out)["status"] == "failed"
    monkeypatch.undo()
    mission.write_outputs(result, str(out), figures=False)  # ours, failed: rewritten without --overwrite
    assert _atomic.read_manifest(out)["status"] == "complete"
    assert (out / "summary.json").exists()


def test_outputs_are_complete_and_listed_in_the_manifest(result, tmp_path):
    out = tmp_path / "out"
    paths = mission.write_outputs(result, str(out), figures=False)
    m = _atomic.read_manifest(out)
    assert m["status"] == "complete"
    assert m["command"] == "fly"
    assert sorted(m["files"]) == sorted(Path(p).name for p in paths.values())
    assert sorted(os.listdir(out)) == sorted(m["files"] + ["manifest.json"])
    # What was written is what the run holds.
    with np.load(out / "log.npz") as z:
        np.testing.assert_array_equal(z[file_key("time")], result.log["time"])
    assert (
        json.loads((out / "summary.json").read_text())["mission_time_s"] == result.summary["mission_time_s"]
    )


def test_output_folder_not_ours_is_refused_unless_overwrite(result, tmp_path, capsys):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "thesis.tex").write_text("precious")
    with pytest.raises(uf.InvalidInputError, match="--overwrite"):
        mission.write_outputs(result, str(out), figures=False)
    assert os.listdir(out) == ["thesis.tex"]
    rc = main(["fly", "--out", str(out), "--quiet", "--no-figures"])  # refused before flying
    assert rc == 2
    assert "--overwrite" in _one_error_line(capsys, "fly")
    mission.write_outputs(result, str(out), figures=False, overwrite=True)
    assert (out / "thesis.tex").read_text() == "precious"
    assert (out / "summary.json").exists()


def test_stale_files_of_our_previous_run_are_removed(result, tmp_path):
    out = tmp_path / "out"
    mission.write_outputs(result, str(out), figures=False)
    # A previous run of ours wrote a figure this run does not write.
    m = json.loads((out / "manifest.json").read_text())
    m["files"].append("fig_old.png")
    (out / "manifest.json").write_text(json.dumps(m))
    (out / "fig_old.png").write_bytes(b"\x89PNG")
    (out / "notes.txt").write_text("the user's")  # not in the manifest: kept
    mission.write_outputs(result, str(out), figures=False)
    names = set(os.listdir(out))
    assert "fig_old.png" not in names
    assert "notes.txt" in names
    assert "summary.json" in names


def test_another_commands_folder_is_refused(result, tmp_path):
    out = tmp_path / "d"
    demo.run_demo(out_dir=str(out), duration_s=0.2)
    with pytest.raises(uf.InvalidInputError, match="demo"):
        mission.write_outputs(result, str(out), figures=False)


# ---- CLI errors -------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["demo", "--duration", "nan"], "duration_s = nan"),
        (["demo", "--duration", "-1"], "duration_s = -1"),
        (["demo", "--duration", "1e9"], "duration_s = 1000000000"),
        (["montecarlo", "--seed", "-1"], "seed = -1"),
        (["montecarlo", "--runs", "1000000000"], "runs = 1000000000"),
        (["montecarlo", "--workers", "0"], "workers = 0"),
    ],
)
def test_cli_bad_values_are_one_line_and_exit_2(argv, needle, tmp_path, capsys):
    rc = main([*argv, "--out", str(tmp_path / "o")])
    assert rc == 2
    assert needle in _one_error_line(capsys, argv[0])
    assert not (tmp_path / "o").exists()


def test_cli_out_is_a_file_or_the_scenario_a_directory(tmp_path, capsys, scenario_file, monkeypatch):
    f = tmp_path / "file"
    f.write_text("x")

    # Refused before any flying or planning: each command's work would fail the test if reached.
    def _reached(*_args, **_kwargs):
        msg = "the command reached its work before refusing --out"
        raise AssertionError(msg)

    monkeypatch.setattr(mission, "run_mission", _reached)
    monkeypatch.setattr(uf.demo, "simulate", _reached)
    monkeypatch.setattr(uf.planning, "plan", _reached)
    monkeypatch.setattr(montecarlo.campaign, "_iter_local", _reached)
    monkeypatch.setattr(montecarlo.campaign, "_iter_dask", _reached)
    for cmd in (["fly", str(scenario_file)], ["demo"], ["plan", str(scenario_file)], ["montecarlo"]):
        assert (
            main(
                [*cmd, "--out", str(f), "--quiet"]
                if cmd[0] in ("fly", "montecarlo")
                else [*cmd, "--out", str(f)]
            )
            == 2
        )
        assert "is not a directory" in _one_error_line(capsys, cmd[0])
    assert main(["fly", str(tmp_path), "--out", str(tmp_path / "o")]) == 2
    assert "is a directory" in _one_error_line(capsys, "fly")


def test_cli_read_only_file_system(tmp_path, capsys):
    mnt = tmp_path / "ro"
    if not _mount_tmpfs(mnt, "size=64k,ro"):
        pytest.skip("cannot mount a read-only tmpfs here")
    try:
        assert main(["demo", "--duration", "0.2", "--out", str(mnt / "o")]) == 2
        assert "not writable" in _one_error_line(capsys, "demo")
    finally:
        _umount(mnt)


def test_cli_unreachable_scheduler_fails_fast(tmp_path, capsys, monkeypatch):

    monkeypatch.setattr(montecarlo.campaign, "SCHEDULER_TIMEOUT_S", 2.0)
    pytest.importorskip("distributed")
    # A port that accepts connections and never answers (the worst case: no refusal).
    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen(8)
    try:
        t0 = time.perf_counter()
        rc = main(
            [
                "montecarlo",
                "--scheduler",
                f"tcp://127.0.0.1:{srv.getsockname()[1]}",
                "--runs",
                "2",
                "--out",
                str(tmp_path / "o"),
                "--quiet",
            ]
        )
        elapsed = time.perf_counter() - t0
    finally:
        srv.close()
    assert rc == 1
    assert "no Dask scheduler answered within 2 s" in _one_error_line(capsys, "montecarlo")
    assert elapsed < 15.0, elapsed
    assert main(["montecarlo", "--scheduler", "not an address", "--out", str(tmp_path / "o"), "--quiet"]) == 2
    assert "scheduler = 'not an address'" in _one_error_line(capsys, "montecarlo")


def test_cli_interrupt_is_130_and_infeasible_is_1(tmp_path, capsys, monkeypatch):

    def interrupted(**kw):
        raise KeyboardInterrupt

    monkeypatch.setattr(demo, "simulate", interrupted)
    assert main(["demo", "--out", str(tmp_path / "d")]) == 130
    err = capsys.readouterr().err
    assert err.strip() == "urbanflight demo: interrupted"
    assert "Traceback" not in err

    def infeasible(**kw):
        msg = "no trajectory within the limits"
        raise uf.InfeasibleError(msg)

    monkeypatch.setattr(demo, "simulate", infeasible)
    assert main(["demo", "--out", str(tmp_path / "d")]) == 1
    assert "InfeasibleError: no trajectory within the limits" in _one_error_line(capsys, "demo")

    def bug(**kw):
        msg = "oops"
        raise KeyError(msg)

    monkeypatch.setattr(demo, "simulate", bug)
    assert main(["demo", "--out", str(tmp_path / "d")]) == 1
    assert "internal error, KeyError" in _one_error_line(capsys, "demo")


# ---- bounded inputs and outputs --------------------------------------------------------


def test_csv_symlink_to_dev_zero_fifo_and_oversized_files_are_refused_at_once(tmp_path):
    z = tmp_path / "zero.csv"
    z.symlink_to("/dev/zero")
    t0 = time.perf_counter()
    with pytest.raises(uf.InvalidInputError, match="not a regular file"):
        uf.io.read_waypoints(z)
    fifo = tmp_path / "route.plan"
    os.mkfifo(fifo)  # opening it would block for ever: refused from its stat
    with pytest.raises(uf.InvalidInputError, match="not a regular file"):
        uf.io.read_waypoints(fifo)
    with pytest.raises(uf.InvalidInputError, match="is a directory"):
        uf.io.read_plan(tmp_path)
    with pytest.raises(uf.InvalidInputError, match="is a directory"):
        mission.load_scenario(tmp_path)
    big = tmp_path / "big.csv"
    with big.open("wb") as fh:  # sparse: no disk used
        fh.truncate(_limits.MAX_INPUT_BYTES["waypoints"] + 1)
    with pytest.raises(uf.InvalidInputError, match="more than the limit"):
        uf.io.read_waypoints(big)
    big_toml = tmp_path / "big.toml"
    with big_toml.open("wb") as fh:
        fh.truncate(_limits.MAX_INPUT_BYTES["scenario"] + 1)
    with pytest.raises(uf.InvalidInputError, match="more than the limit"):
        mission.load_scenario(big_toml)
    assert time.perf_counter() - t0 < 2.0


def _npz_with_header(path, name, shape, dtype="<f8"):
    """An .npz whose member declares `shape` but holds only a header (no data)."""

    buf = io.BytesIO()
    np.lib.format.write_array_header_1_0(buf, {"descr": dtype, "fortran_order": False, "shape": shape})
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as zf:
        for k in ("x", "y", "z", "u", "v", "w"):
            zf.writestr(f"{k}.npy", buf.getvalue() if k == name else _small_npy())


def _small_npy():

    b = io.BytesIO()
    np.save(b, np.zeros(2))
    return b.getvalue()


def test_npz_headers_are_checked_before_loading(tmp_path):
    p = tmp_path / "huge.npz"
    _npz_with_header(p, "u", (1 << 30,))  # 8 GiB declared
    t0 = time.perf_counter()
    with pytest.raises(uf.InvalidInputError, match="more than the limit"):
        uf.wind.Grid.from_npz(p)
    assert time.perf_counter() - t0 < 1.0
    obj = tmp_path / "obj.npz"
    np.savez(
        obj,
        x=np.zeros(2),
        y=np.zeros(2),
        z=np.zeros(2),
        u=np.array(["a", "b"]),
        v=np.zeros((2, 2, 2)),
        w=np.array([{}, {}], dtype=object),
    )
    with pytest.raises(uf.InvalidInputError, match="not numeric"):
        uf.wind.Grid.from_npz(obj)
    z = tmp_path / "zero.npz"
    z.symlink_to("/dev/zero")
    with pytest.raises(uf.InvalidInputError, match="not a regular file"):
        uf.wind.Grid.from_npz(z)
    # A real grid still loads.
    g = tmp_path / "g.npz"
    ax = np.linspace(0.0, 10.0, 3)
    np.savez(g, x=ax, y=ax, z=ax, u=np.ones((3, 3, 3)), v=np.zeros((3, 3, 3)), w=np.zeros((3, 3, 3)))
    grid = uf.wind.Grid.from_npz(g)
    np.testing.assert_allclose(grid.velocity(0.0, [5.0, 5.0, 5.0]), [1.0, 0.0, 0.0], atol=1e-12)


def test_mission_log_size_is_bounded_by_the_scenario_limits():
    s = mission.default_scenario()
    s.mission.duration_limit_s = 3600.0
    s.mission.log_rate_hz = 1000.0
    with pytest.raises(uf.InvalidInputError, match=r"mission\.log_rate_hz"):
        s.validate()
    s.mission.log_rate_hz = mission.scenario.MAX_LOG_SAMPLES / 3600.0
    s.validate()  # at the limit: accepted


def test_plan_whose_csv_would_exceed_the_output_limit_is_refused_before_writing(
    tmp_path, capsys, monkeypatch
):

    csv = tmp_path / "w.csv"
    csv.write_text("x,y,z\n0,0,10\n2000,0,10\n")
    out = tmp_path / "o"
    # A plan of ~150 s would write ~0.65 MiB; with the limit lowered to 0.1 MiB it is refused.
    monkeypatch.setattr(_atomic, "MAX_OUTPUT_BYTES", 100 * 1024)
    assert cli.main(["plan", str(csv), "--out", str(out)]) == 2
    line = _one_error_line(capsys, "plan")
    assert "output limit" in line, line
    assert "trajectory.csv" in line, line
    assert not out.exists() or not os.listdir(out)
    monkeypatch.undo()
    assert cli.main(["plan", str(csv), "--out", str(out)]) == 0
    rows = np.loadtxt(out / "trajectory.csv", delimiter=",", skiprows=1)
    # The estimate the cap uses bounds the real file.
    assert (out / "trajectory.csv").stat().st_size <= len(rows) * cli.PLAN_CSV_ROW_BYTES
    assert _atomic.read_manifest(out)["status"] == "complete"


# ---- fuzz harness oracles ------------------------------------------------------------

FUZZ = str(HERE.parent / "fuzz" / "python")  # a str: it is written into the child's code


def test_fuzz_oracles_run_under_python_O():
    code = (
        f"import sys, os; sys.path.insert(0, {FUZZ!r})\n"
        "import fuzz_waypoints as h, _fuzzgen as fg\n"
        "assert False  # stripped by -O\n"
        "h.load()\n"
        "real = h.urbanflight.io.read_waypoints\n"
        "def misread(path, origin=None):\n"
        "    w, o = real(path, origin)\n"
        "    return w[:, [1, 0, 2]], o  # east and north swapped: a silent misread\n"
        "h.urbanflight.io.read_waypoints = misread\n"
        "h.urbanflight.io.read_csv_waypoints = lambda p: misread(p)[0]\n"
        f"corpus = os.path.join({FUZZ!r}, '..', 'corpus', 'waypoints')\n"
        "seeds = sorted(f for f in os.listdir(corpus) if f.startswith('seed-') and 'structured' not in f)\n"
        "caught = []\n"
        "for f in seeds:\n"
        "    try:\n"
        "        h.one_input(open(os.path.join(corpus, f), 'rb').read())\n"
        "    except fg.OracleError as e:\n"
        "        caught.append(f)\n"
        "print(' '.join(caught))\n"
    )
    r = subprocess.run(
        [sys.executable, "-O", "-c", code], check=False, capture_output=True, text=True, timeout=60
    )
    assert r.returncode == 0, r.stderr[-2000:]
    # seed-plan-origin puts the origin ~5000 km from its waypoints, outside the oracles' range.
    assert {"seed-csv", "seed-plan"} <= set(r.stdout.split()), r.stdout


def test_fuzz_harnesses_use_no_assert():
    for name in ("fuzz_waypoints.py", "fuzz_geojson.py", "fuzz_scenario.py", "_fuzzgen.py"):
        src = (Path(FUZZ) / name).read_text(encoding="utf-8")
        tree = ast.parse(src)
        asserts = [n.lineno for n in ast.walk(tree) if isinstance(n, ast.Assert)]
        assert not asserts, (name, asserts)


def test_limits_doc_states_the_limits_the_code_enforces():

    doc = (HERE.parents[1] / "docs" / "limits.md").read_text(encoding="utf-8")
    mib = 1024 * 1024
    stated = {
        "at most 16 MiB": _limits.MAX_INPUT_BYTES["waypoints"] == 16 * mib,
        "at most 1 MiB |": _limits.MAX_INPUT_BYTES["scenario"] == mib,
        "at most 256 MiB": _limits.MAX_INPUT_BYTES["geojson"] == 256 * mib,
        "at most 1 GiB": _limits.MAX_INPUT_BYTES["npz"] == 1024 * mib,
        "at most 64 Mi elements": 64 * mib == _limits.MAX_NPZ_ELEMENTS,
        "| 512 MiB": 512 * mib == _atomic.MAX_OUTPUT_BYTES,
        "one row per 0.05 s, at most 224 bytes": cli.PLAN_CSV_DT_S == 0.05 and cli.PLAN_CSV_ROW_BYTES == 224,
        "<= 1 000 000 samples": mission.scenario.MAX_LOG_SAMPLES == 1_000_000,
        "up to 600 000 rows": control.MAX_TRACK_LOG_SAMPLES == 600_000,
        "<= 3 600 000": control.MAX_TRACK_STEPS == 3_600_000,
        "chunks of 65 536": control._SAMPLE_CHUNK == 65_536,
        "up to 600 000 rows, one per step": control.MAX_TRACK_REFERENCE_SAMPLES == 600_000,
        "(0, 3600] s": demo.MAX_DEMO_DURATION_S == 3600.0,
        "[1, 100 000]": montecarlo.MAX_RUNS == 100_000,
        "[1, 256]": montecarlo.MAX_WORKERS == 256,
        "within 10 s": montecarlo.SCHEDULER_TIMEOUT_S == 10.0,
        "at most 1 MiB (`montecarlo.MAX_RECORD_BYTES`)": mib == montecarlo.MAX_RECORD_BYTES,
        "| 130 |": cli.EXIT_INTERRUPTED == 130,
    }
    for text, holds in stated.items():
        assert text in doc, text
        assert holds, text


class _Samples:
    def __init__(self, **kw):
        self.__dict__.update(kw)


class _FigureEight:
    """x = A sin(w t), y = (B/2) sin(2 w t) at 20 m, closed-form derivatives."""

    def __init__(self, duration):
        self.duration = duration

    def sample(self, t):
        t = np.atleast_1d(t)
        a, hb, w = 12.0, 4.0, 0.35
        w2 = 2 * w
        p = np.stack([a * np.sin(w * t), hb * np.sin(w2 * t), np.full_like(t, 20.0)], axis=1)
        v = np.stack([a * w * np.cos(w * t), hb * w2 * np.cos(w2 * t), 0 * t], axis=1)
        acc = np.stack([-a * w**2 * np.sin(w * t), -hb * w2**2 * np.sin(w2 * t), 0 * t], axis=1)
        j = np.stack([-a * w**3 * np.cos(w * t), -hb * w2**3 * np.cos(w2 * t), 0 * t], axis=1)
        yaw = np.unwrap(np.arctan2(v[:, 1], v[:, 0]))
        return _Samples(
            position=p, velocity=v, acceleration=acc, jerk=j, euler=np.stack([0 * t, 0 * t, yaw], axis=1)
        )


def test_track_log_is_decimated_beyond_its_limit_and_the_flight_is_unchanged(monkeypatch):

    wind = uf.wind.Constant([3.0, -1.0, 0.0])
    ref = _FigureEight(duration=6.0)  # 6001 steps; chunked sampling spans several chunks below
    monkeypatch.setattr(control, "_SAMPLE_CHUNK", 1000)
    full = uf.track(ref, wind=wind, log_every=1)
    assert len(full.time) == 6001
    monkeypatch.setattr(control, "MAX_TRACK_LOG_SAMPLES", 1000)
    dec = uf.track(ref, wind=wind)  # 6001 steps > 1000 rows: every 7th step logged
    assert len(dec.time) <= 1000
    np.testing.assert_allclose(np.diff(dec.time), 0.007, atol=1e-9)
    # The same flight: the logged rows are the full log's rows at those steps, the metrics
    # (over every step) identical.
    k = np.rint(dec.time / 0.001).astype(int)
    np.testing.assert_array_equal(dec.position, full.position[k])
    for m in ("rms_position_error_m", "max_position_error_m", "max_tilt_rad", "saturated_fraction"):
        assert getattr(dec, m) == getattr(full, m), m
    every10 = uf.track(ref, wind=wind, log_every=10)
    np.testing.assert_array_equal(every10.position, full.position[::10][: len(every10.time)])
    # Beyond MAX_TRACK_REFERENCE_SAMPLES the reference is tabulated every k-th step and
    # interpolated linearly: the flight stays the full-table one to within the interpolation
    # error (a * (k dt)^2 / 8 ~ 2e-5 m here), far below the tracking error.
    monkeypatch.setattr(control, "MAX_TRACK_REFERENCE_SAMPLES", 1000)
    monkeypatch.setattr(control, "MAX_TRACK_LOG_SAMPLES", 10**6)
    coarse = uf.track(ref, wind=wind, log_every=1)
    assert len(coarse.time) >= len(full.time)
    np.testing.assert_allclose(coarse.reference_position[:6001], full.reference_position, atol=1e-4)
    assert abs(coarse.rms_position_error_m - full.rms_position_error_m) <= 0.02 * full.rms_position_error_m
    monkeypatch.setattr(control, "MAX_TRACK_LOG_SAMPLES", 1000)
    for bad in (0, -1, 2.5, True, 10**9):
        with pytest.raises(uf.InvalidInputError, match="log_every"):
            uf.track(ref, log_every=bad)
    with pytest.raises(uf.InvalidInputError, match="log_every = 2: 3001 logged samples"):
        uf.track(ref, log_every=2)  # within [1, n] but over the row limit


def test_track_steps_are_capped_before_anything_is_allocated():

    t0 = time.perf_counter()
    with pytest.raises(uf.InvalidInputError, match="more than the limit of 3600000"):
        uf.track(_FigureEight(duration=2501.0), dt_s=1e-4)  # 25 M steps
    with pytest.raises(uf.InvalidInputError, match="steps"):
        uf.track(_FigureEight(duration=10.0), dt_s=1e-9)  # the 56 GiB request of issue 13
    assert time.perf_counter() - t0 < 1.0
    assert control.MAX_TRACK_STEPS == 3_600_000


def test_a_folder_of_an_older_urbanflight_run_is_replaced_without_overwrite(result, tmp_path):
    out = tmp_path / "old"
    out.mkdir()
    for name in ("summary.json", "log.npz", "fig04_trajectory_3d.png"):  # no manifest: written before it
        (out / name).write_text("old")
    mission.write_outputs(result, str(out), figures=False, mcap=False, html=False)
    assert (
        json.loads((out / "summary.json").read_text())["mission_time_s"] == result.summary["mission_time_s"]
    )
    assert not (out / "fig04_trajectory_3d.png").exists()  # a stale figure of that run: removed
    (out / "manifest.json").unlink()
    (out / "mine.txt").write_text("x")  # anything else: not ours any more
    with pytest.raises(uf.InvalidInputError, match="--overwrite"):
        mission.write_outputs(result, str(out), figures=False, mcap=False, html=False)
