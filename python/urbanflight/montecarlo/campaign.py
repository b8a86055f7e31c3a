"""Campaign execution with persistence (docs/montecarlo.md): ``run_one`` flies one run
and never raises; ``run_campaign`` flies a campaign in-process, on a local process pool
or on a Dask scheduler, writing each finished run to ``out_dir/runs/`` as it completes
(an interrupted campaign resumes; records are verified before reuse; with ``record=True`` /
``--record`` also each flown run's ``run_NNNNN.mcap``); ``summarize`` and ``histograms``
report it.
"""

from __future__ import annotations

import copy
import ctypes
import dataclasses
import hashlib
import io
import json
import math
import multiprocessing
import os
import re
import signal
import sys
import threading
import time
import traceback
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

import numpy as np

from .._atomic import OutputError, atomic_write, check_out_dir, read_manifest, write_manifest
from .._core import InvalidInputError
from .dispersion import (
    CRITERIA,
    MAX_RUNS,
    OUTCOMES,
    Criteria,
    Dispersion,
    RunSpec,
    _check_int,
    _resolve_window,
    _scenario,
    _spec,
    _specs,
    run_outcome,
)

__all__ = [
    "ENERGY_TOLERANCE",
    "MAIN_METRICS",
    "MAX_RECORD_BYTES",
    "MAX_WORKERS",
    "SCHEDULER_TIMEOUT_S",
    "histograms",
    "run_campaign",
    "run_one",
    "summarize",
]

# The metrics whose distributions the summary and the figure report.
MAIN_METRICS = (
    "mission_time_s",
    "rms_position_error_m",
    "max_position_error_m",
    "max_tilt_deg",
    "min_clearance_m",
    "energy_wh",
    "battery_margin_wh",
    "max_wind_mps",
    "energy_drawn_wh",
    "energy_error_fraction",
    "battery_cutoff_margin_s",
)
# Predicted against drawn energy: |energy_wh / energy_drawn_wh - 1| within this (issue 15).
ENERGY_TOLERANCE = 0.10

# Campaign bounds (docs/limits.md): local worker processes, the seconds a Dask scheduler
# has to answer, the size of one run record on disk (runs per campaign: MAX_RUNS).
MAX_WORKERS = 256
SCHEDULER_TIMEOUT_S = 10.0
MAX_RECORD_BYTES = 1024 * 1024


def run_one(spec: RunSpec, record: bool = False) -> dict:
    """Fly one run; never raises. The record: index, spec, status (passed | failed |
    crashed), criteria (name -> bool), outcome (run_outcome of the summary: goal, hold,
    landed, landed_after_downwind, downwind, landing, impact, neither, crashed), summary (the
    mission's), error, wall_s. With record,
    a flown run's record also holds ``mcap``: the bytes of its flight.mcap
    (mission.mcap_log.write_mcap), which run_campaign writes beside the JSON and drops from it
    (bytes travel back from a pool or Dask worker, so no worker needs the campaign's disk)."""
    from ..mission import Fault, run_mission
    from ..mission.run import build_vehicle

    t0 = time.perf_counter()
    rec = {"index": spec.index, "campaign_seed": spec.campaign_seed, "spec": spec.to_dict()}
    try:
        s = copy.deepcopy(_scenario(spec.scenario))  # the edits below stay local to this run
        s.controller.baseline_gain_scale = spec.baseline_gain_scale
        s.wind.constant_mps = [a + b for a, b in zip(s.wind.constant_mps, spec.wind_mps)]
        truth = build_vehicle(s)
        truth.mass_kg = truth.mass_kg * spec.mass_scale
        truth.inertia_kgm2 = _scaled_inertia(np.asarray(truth.inertia_kgm2), spec.inertia_scale)
        truth.drag_coeff_n_per_mps2 = np.asarray(truth.drag_coeff_n_per_mps2) * spec.drag_scale
        truth.rot_drag_coeff_nm_per_radps2 = (
            np.asarray(truth.rot_drag_coeff_nm_per_radps2) * spec.rot_drag_scale
        )
        faults = [Fault(**f) for f in spec.faults]
        result = run_mission(s, seed=spec.mission_seed, faults=faults, truth_vehicle=truth)
        summary = result.summary
        crit = spec.criteria.evaluate(summary)
        rec.update(
            status="passed" if all(crit.values()) else "failed",
            criteria=crit,
            outcome=run_outcome(summary),
            summary=json.loads(json.dumps(summary, default=_json_default)),
            error=None,
        )
    except Exception as exc:  # noqa: BLE001 - a crashed run is a result, not a campaign failure
        rec.update(
            status="crashed",
            criteria=dict.fromkeys(CRITERIA, False),
            outcome="crashed",
            summary=None,
            error=f"{type(exc).__name__}: {exc}",
            traceback=traceback.format_exc(limit=6),
        )
        result = None
    if record and result is not None:
        try:  # a log that cannot be written is said in the record, the flight's verdict stands
            from ..mission.mcap_log import write_mcap

            buf = io.BytesIO()
            write_mcap(result, buf)
            rec["mcap"] = buf.getvalue()
        except Exception as exc:  # noqa: BLE001
            rec["mcap_error"] = f"{type(exc).__name__}: {exc}"
    rec["wall_s"] = time.perf_counter() - t0
    return rec


def _scaled_inertia(j: np.ndarray, scale) -> np.ndarray:
    """Principal moments scaled one by one (in the principal frame, sorted by axis
    order of the eigenvectors), the largest capped at the sum of the other two: a flat
    vehicle (Izz ~ Ixx + Iyy) sits at the rigid-body triangle limit."""
    w, v = np.linalg.eigh(0.5 * (j + j.T))
    order = np.argmax(np.abs(v), axis=0)  # the body axis each principal axis is closest to
    w = w * np.asarray(scale, dtype=float)[order]
    k = int(np.argmax(w))
    others = w.sum() - w[k]
    w[k] = min(w[k], others * (1.0 - 1e-9))
    return (v * w) @ v.T


def _json_default(v):
    if isinstance(v, (np.integer,)):
        return int(v)
    if isinstance(v, (np.floating,)):
        return float(v)
    if isinstance(v, np.ndarray):
        return v.tolist()
    return str(v)


def _campaign_key(seed: int, scenario, dispersion: Dispersion, criteria: Criteria) -> str:
    from ..mission import scenario_to_toml

    text = json.dumps(
        {
            "seed": seed,
            "scenario": scenario_to_toml(scenario),
            "dispersion": dataclasses.asdict(dispersion),
            "criteria": dataclasses.asdict(criteria),
        },
        sort_keys=True,
        default=str,
    )
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _run_path(out_dir: str, index: int, ext: str = "json") -> str:
    return os.path.join(out_dir, "runs", f"run_{index:05d}.{ext}")


def _write_json(path: str, data) -> None:

    with atomic_write(path) as fh:  # a file in runs/ is always a complete run
        json.dump(data, fh, indent=1, default=_json_default, allow_nan=True)


_RUN_NAME = re.compile(r"^run_(\d{5,})\.json$")
_MCAP_NAME = re.compile(r"^run_(\d{5,})\.mcap$")


def _verify(rec, index: int, seed: int, key: str, spec: RunSpec, criteria: Criteria) -> str | None:
    """None for a record that is run `index` of this campaign and says what its own
    numbers say, else why not."""
    if not isinstance(rec, dict):
        return f"not a JSON object ({type(rec).__name__})"
    for k in ("index", "campaign_seed", "campaign_key", "spec", "status", "criteria", "outcome", "summary"):
        if k not in rec:
            return f"no {k!r}"
    if rec["index"] != index or isinstance(rec["index"], bool):
        return f"index {rec['index']!r:.40} in the file of run {index}"
    if rec["campaign_seed"] != seed or rec["campaign_key"] != key:
        return "from another campaign (seed or spec hash differ)"
    if rec["spec"] != json.loads(json.dumps(spec.to_dict())):
        return f"its spec is not run {index}'s (dispersions or faults differ)"
    status, crit, summary = rec["status"], rec["criteria"], rec["summary"]
    if status == "crashed":
        if (
            summary is not None
            or crit != dict.fromkeys(CRITERIA, False)
            or not isinstance(rec.get("error"), str)
        ):
            return "a crashed record with a summary, criteria or no error"
        if rec["outcome"] != "crashed":
            return f"a crashed record with the outcome {rec['outcome']!r:.30}"
        return None
    if not isinstance(summary, dict):
        return "no summary"
    try:
        again = criteria.evaluate(summary)
        outcome = run_outcome(summary)
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        return f"its summary cannot be evaluated ({type(exc).__name__}: {exc})"
    if crit != again:
        return "its criteria are not those its summary gives"
    if rec["outcome"] != outcome:
        return f"its outcome {rec['outcome']!r:.30} is not what its summary gives ({outcome})"
    if status != ("passed" if all(again.values()) else "failed"):
        return f"status {status!r:.20} is not what its criteria give"
    return None


def _set_aside(path: str) -> str:
    """Rename a record that failed verification out of the way (kept for inspection)."""
    for k in range(1000):
        dst = f"{path}.invalid" + (f".{k}" if k else "")
        if not os.path.lexists(dst):
            os.replace(path, dst)
            return dst
    msg = f"{path}: too many set-aside copies"
    raise OSError(msg)


def _load_finished(out_dir: str, seed: int, runs: int, scenario, dispersion, criteria, key: str):
    """(records {index: slim record}, invalid [{index, reason, moved_to}]) of the runs of this
    campaign already in out_dir/runs/, each verified (_verify); what fails verification is
    set aside as run_NNNNN.json.invalid and flown again."""
    done, invalid = {}, []
    runs_dir = os.path.join(out_dir, "runs")
    try:
        entries = list(os.scandir(runs_dir))
    except FileNotFoundError:
        return done, invalid
    for e in sorted(entries, key=lambda e: e.name):
        m = _RUN_NAME.match(e.name)
        if not m:
            continue
        index = int(m.group(1))
        if index >= runs:
            continue  # a longer campaign's run: kept, not counted
        reason = None
        rec = None
        if e.is_symlink() or not e.is_file(follow_symlinks=False):
            reason = "not a regular file"
        else:
            try:
                if e.stat().st_size > MAX_RECORD_BYTES:
                    reason = f"larger than {MAX_RECORD_BYTES} bytes"
                else:
                    with open(e.path, encoding="utf-8") as fh:
                        rec = json.load(fh)
            except (OSError, ValueError, RecursionError) as exc:
                reason = f"unreadable ({type(exc).__name__})"
        if reason is None:
            reason = _verify(
                rec, index, seed, key, _spec(seed, index, scenario, dispersion, criteria), criteria
            )
        if reason is None:
            done[index] = _slim(rec)
        else:
            invalid.append(
                {"index": index, "reason": reason, "moved_to": os.path.basename(_set_aside(e.path))}
            )
    return done, invalid


def _slim(rec: dict) -> dict:
    """What summarize and histograms read of a record (a campaign of MAX_RUNS keeps these only)."""
    out = {
        k: rec.get(k) for k in ("index", "campaign_seed", "status", "criteria", "outcome", "error", "wall_s")
    }
    out["spec"] = {
        "mission_seed": rec["spec"]["mission_seed"],
        "faults": [{"kind": f.get("kind")} for f in rec["spec"].get("faults", [])],
    }
    sm = rec.get("summary")
    out["summary"] = None if sm is None else {k: sm[k] for k in (*MAIN_METRICS, "inflation_m") if k in sm}
    return out


def _percentiles(values) -> dict:
    a = np.asarray([v for v in values if v is not None and math.isfinite(v)], dtype=float)
    if a.size == 0:
        return {"n": 0}
    p5, p50, p95 = np.percentile(a, [5, 50, 95])
    return {
        "n": int(a.size),
        "min": float(a.min()),
        "p5": float(p5),
        "p50": float(p50),
        "p95": float(p95),
        "max": float(a.max()),
        "mean": float(a.mean()),
    }


def _outcome_of(rec: dict) -> str:
    """A record's outcome (run_one writes it; a record without one gets it from its summary)."""
    if "outcome" in rec and rec["outcome"] is not None:
        return rec["outcome"]
    return "crashed" if rec["status"] == "crashed" else run_outcome(rec["summary"])


def summarize(records: list, runs: int | None = None) -> dict:
    """The campaign summary (what montecarlo.json holds) from run records."""
    records = sorted(records, key=lambda r: r["index"])
    flown = [r for r in records if r["status"] != "crashed"]
    out = {
        "runs": len(records) if runs is None else int(runs),
        "finished": len(records),
        "complete": runs is None or len(records) == runs,
        "passed": sum(r["status"] == "passed" for r in records),
        "failed": sum(r["status"] == "failed" for r in records),
        "crashed": sum(r["status"] == "crashed" for r in records),
        "criterion_failures": {k: sum(not r["criteria"][k] for r in flown) for k in CRITERIA},
        # How each run ended (run_outcome), every outcome listed (0 when none).
        "outcomes": {k: sum(_outcome_of(r) == k for r in records) for k in OUTCOMES},
        "metrics": {m: _percentiles(r["summary"].get(m) for r in flown) for m in MAIN_METRICS},
        # Runs whose predicted energy is within ENERGY_TOLERANCE of what the vehicle drew.
        "energy_within_tolerance": sum(
            abs(r["summary"].get("energy_error_fraction", math.inf)) <= ENERGY_TOLERANCE for r in flown
        ),
        "failing_runs": [
            {
                "index": r["index"],
                "status": r["status"],
                "failed_criteria": [k for k, ok in r["criteria"].items() if not ok],
                "outcome": _outcome_of(r),
                "mission_seed": r["spec"]["mission_seed"],
                "error": r.get("error"),
            }
            for r in records
            if r["status"] != "passed"
        ],
        "with_faults": {
            k: sum(any(f["kind"] == k for f in r["spec"]["faults"]) for r in records)
            for k in ("rotor_failure", "sensor", "estimator_dropout")
        },
        "wall_s_total": float(sum(r.get("wall_s", 0.0) for r in records)),
    }
    if records:
        out["campaign_seed"] = records[0]["campaign_seed"]
        out["failing_seeds"] = [r["index"] for r in records if r["status"] != "passed"]
    return out


def histograms(records: list, criteria: Criteria | None = None):
    """Histograms of the main metrics over the flown runs (passed / failed stacked),
    with the criteria's limits; returns the matplotlib Figure (Agg)."""
    import matplotlib as mpl

    mpl.use("Agg", force=False)
    from matplotlib.figure import Figure

    c = criteria or Criteria()
    flown = [r for r in records if r["status"] != "crashed"]
    cols = 4
    rows = -(-len(MAIN_METRICS) // cols)
    fig = Figure(figsize=(12, 3.25 * rows), layout="constrained")
    axes = fig.subplots(rows, cols).ravel()
    for ax in axes[len(MAIN_METRICS) :]:
        ax.set_visible(False)
    limits = {
        "rms_position_error_m": c.max_rms_position_error_m,
        "max_tilt_deg": c.max_tilt_deg,
        "energy_error_fraction": (-ENERGY_TOLERANCE, ENERGY_TOLERANCE),
    }
    if flown:
        limits["min_clearance_m"] = (
            flown[0]["summary"]["inflation_m"] if c.min_clearance_m is None else c.min_clearance_m
        )
    for ax, m in zip(axes, MAIN_METRICS):
        groups = [
            [
                r["summary"][m]
                for r in flown
                if r["status"] == st and math.isfinite(r["summary"].get(m, math.nan))
            ]
            for st in ("passed", "failed")
        ]
        if any(groups):
            ax.hist(groups, bins=20, stacked=True, color=["tab:green", "tab:red"], label=["passed", "failed"])
        for lim in np.atleast_1d(limits.get(m, [])):
            ax.axvline(lim, color="k", ls="--", lw=1)
        ax.set_xlabel(m)
    axes[0].set_ylabel("runs")
    if flown:
        axes[0].legend(fontsize=8)
    # How the runs ended (run_outcome), in the panel after the metrics when the grid has one.
    counts = {k: sum(_outcome_of(r) == k for r in records) for k in OUTCOMES}
    if len(axes) > len(MAIN_METRICS):
        ax = axes[len(MAIN_METRICS)]
        ax.set_visible(True)
        names = [k for k in OUTCOMES if counts[k]] or ["goal"]
        ax.barh(names, [counts[k] for k in names], color="tab:blue")
        ax.invert_yaxis()
        ax.set_xlabel("runs by outcome")
        ax.tick_params(axis="y", labelsize=8)
    n_crash = len(records) - len(flown)
    ended = ", ".join(f"{counts[k]} {k.replace('_', ' ')}" for k in OUTCOMES if counts[k] and k != "crashed")
    fig.suptitle(
        f"Monte Carlo: {len(records)} runs, {sum(r['status'] == 'passed' for r in records)} passed, "
        f"{sum(r['status'] == 'failed' for r in records)} failed, {n_crash} crashed"
        + (f"\nended: {ended}" if ended else "")
    )
    return fig


def _worker_init(parent_pid: int) -> None:
    """A pool worker dies with the campaign: the kernel sends it SIGKILL when its parent
    exits (Linux PR_SET_PDEATHSIG), and a worker whose parent is already gone exits at once.
    With every worker gone, the multiprocessing resource tracker (whose pipe they held)
    sees end-of-file and exits too."""

    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(1, signal.SIGKILL, 0, 0, 0)  # PR_SET_PDEATHSIG = 1
        except (OSError, AttributeError):
            pass
    if os.getppid() != parent_pid:
        os._exit(1)


def _iter_local(specs, workers, record: bool = False):
    if workers <= 1:
        for spec in specs:
            yield run_one(spec, record=True) if record else run_one(spec)
        return

    ex = ProcessPoolExecutor(
        max_workers=workers,
        mp_context=multiprocessing.get_context("spawn"),
        initializer=_worker_init,
        initargs=(os.getpid(),),
    )
    try:
        # At most 2 x workers runs in flight: the specs are drawn as the pool frees up.
        pending = set()
        specs = iter(specs)
        exhausted = False
        while True:
            while not exhausted and len(pending) < 2 * workers:
                spec = next(specs, None)
                if spec is None:
                    exhausted = True
                else:
                    pending.add(ex.submit(run_one, spec, record=True) if record else ex.submit(run_one, spec))
            if not pending:
                return
            finished, pending = wait(pending, return_when=FIRST_COMPLETED)
            for fut in finished:
                yield fut.result()
    finally:
        ex.shutdown(wait=True, cancel_futures=True)


def _connect(scheduler):
    """A distributed.Client for an address (bounded by SCHEDULER_TIMEOUT_S) or the given Client."""

    try:
        from distributed import Client
    except ImportError:
        msg = (
            f"scheduler = {scheduler!r:.80}: needs the 'montecarlo' extra "
            "(pip install 'urbanflight[montecarlo]', i.e. dask[distributed])"
        )
        raise InvalidInputError(msg) from None
    if isinstance(scheduler, Client):
        return scheduler, False
    if not isinstance(scheduler, str) or not scheduler:
        msg = f"scheduler = {scheduler!r:.80}: must be an address such as tcp://host:8786"
        raise InvalidInputError(msg)
    try:
        return _bounded(
            lambda: Client(scheduler, timeout=SCHEDULER_TIMEOUT_S), SCHEDULER_TIMEOUT_S + 1.0
        ), True
    except ValueError as exc:  # a malformed address
        msg = f"scheduler = {scheduler!r:.80}: {' '.join(str(exc).split())[:200]}"
        raise InvalidInputError(msg) from None
    except Exception as exc:  # noqa: BLE001 - refused, timed out, or not a Dask scheduler answering
        msg = (
            f"scheduler = {scheduler!r:.80}: no Dask scheduler answered within "
            f"{SCHEDULER_TIMEOUT_S:g} s ({type(exc).__name__}: "
            f"{' '.join(str(exc).split())[:200]})"
        )
        raise ConnectionError(msg) from None


def _bounded(make, timeout_s: float):
    """make() in a daemon thread, given up after timeout_s (distributed.Client's own timeout
    does not cover a peer that accepts the connection and never answers the handshake)."""

    box = {}

    def target():
        try:
            box["value"] = make()
        except BaseException as exc:  # noqa: BLE001 - handed to the caller
            box["error"] = exc

    t = threading.Thread(target=target, name="urbanflight-dask-connect", daemon=True)
    t.start()
    t.join(timeout_s)
    if t.is_alive():
        msg = f"no handshake within {timeout_s:g} s"
        raise TimeoutError(msg)
    if "error" in box:
        raise box["error"]
    return box["value"]


def _iter_dask(specs, client, own: bool, in_flight: int = 256, record: bool = False):
    from distributed import as_completed

    extra = {"record": True} if record else {}
    try:
        specs = iter(specs)
        futures = []
        for spec in specs:
            futures.append(client.submit(run_one, spec, pure=False, **extra))
            if len(futures) >= in_flight:
                break
        ac = as_completed(futures)
        try:
            for fut in ac:
                yield fut.result()
                spec = next(specs, None)
                if spec is not None:
                    ac.add(client.submit(run_one, spec, pure=False, **extra))
        finally:
            client.cancel(list(ac.futures) if hasattr(ac, "futures") else futures)
    finally:
        if own:
            client.close()


def _campaign_dir_precheck(out_dir: str, overwrite: bool) -> None:
    """The part of _campaign_dir that needs no campaign key: a file, or an unwritable parent of
    a new or empty folder, is refused before any work (resolving the fault window flies the
    nominal mission). InvalidInputError."""

    if os.path.lexists(out_dir) and not os.path.isdir(out_dir):
        msg = f"out_dir = {out_dir!r}: exists and is not a directory"
        raise InvalidInputError(msg)
    if not os.path.isdir(out_dir) or not os.listdir(out_dir):
        check_out_dir(out_dir, "montecarlo", overwrite)


def _campaign_dir(out_dir: str, key: str, seed: int, overwrite: bool) -> None:
    """Refuse an out_dir that is not this campaign's: a file, a non-empty folder that is
    not a campaign, or another campaign (other seed, scenario, dispersion or criteria),
    unless overwrite (then the other campaign's files are removed). InvalidInputError."""

    _campaign_dir_precheck(out_dir, overwrite)
    if not os.path.isdir(out_dir) or not os.listdir(out_dir):
        return
    prev = None
    p = os.path.join(out_dir, "campaign.json")
    try:
        if os.path.isfile(p) and os.path.getsize(p) <= MAX_RECORD_BYTES:
            with open(p, encoding="utf-8") as fh:
                prev = json.load(fh)
    except (OSError, ValueError, RecursionError):
        prev = None
    manifest = read_manifest(out_dir)
    ours = (
        isinstance(prev, dict)
        and "campaign_key" in prev
        and (manifest is None or manifest.get("command") == "montecarlo")
    )
    if not ours:
        if not overwrite:
            msg = (
                f"out_dir = {out_dir!r}: not empty and not a Monte Carlo campaign (no campaign.json); "
                "pass --overwrite (overwrite=True) to write into it anyway"
            )
            raise InvalidInputError(msg)
    elif prev["campaign_key"] != key:
        if not overwrite:
            msg = (
                f"out_dir = {out_dir!r}: holds another campaign (seed {prev.get('seed')!r:.40}, spec hash "
                f"{prev.get('campaign_key')!r:.40}; this one: seed {seed}, spec hash {key}); resume only the same "
                "campaign, or pass --overwrite (overwrite=True) to replace it"
            )
            raise InvalidInputError(msg)
    else:
        check_out_dir(out_dir, "montecarlo", True)
        return
    # overwrite: the other campaign's records and summary go; other files stay.
    for name in ("montecarlo.json", "montecarlo.png", "campaign.json"):
        f = os.path.join(out_dir, name)
        if os.path.isfile(f):
            os.unlink(f)
    runs_dir = os.path.join(out_dir, "runs")
    if os.path.isdir(runs_dir):
        for e in os.scandir(runs_dir):
            if (
                _RUN_NAME.match(e.name) or _MCAP_NAME.match(e.name) or e.name.endswith(".invalid")
            ) and e.is_file(follow_symlinks=False):
                os.unlink(e.path)
    check_out_dir(out_dir, "montecarlo", True)


def run_campaign(
    scenario=None,
    runs: int = 100,
    workers: int | None = None,
    out_dir: str = "out/montecarlo",
    seed: int = 0,
    scheduler=None,
    progress: bool = False,
    dispersion: Dispersion | None = None,
    criteria: Criteria | None = None,
    figure: bool = True,
    overwrite: bool = False,
    record: bool = False,
) -> dict:
    """Fly ``runs`` dispersed runs of a scenario (default: the embedded default mission;
    a Scenario or a TOML path) and return the summary (also ``out_dir/montecarlo.json``).

    workers: local processes (default: os.cpu_count(); 1 runs in this process).
    scheduler: a Dask scheduler address (or a distributed.Client) instead of the local pool;
    an address that does not answer within SCHEDULER_TIMEOUT_S raises ConnectionError.
    Each finished run is written to ``out_dir/runs/run_NNNNN.json`` as it completes;
    runs already there from the same campaign (seed, scenario, dispersion, criteria)
    are verified (index, seed, spec hash, the run's spec, status recomputed from its
    summary) and not flown again; a record that fails verification is set aside
    (``run_NNNNN.json.invalid``), flown again and listed in ``summary["reflown_invalid"]``.
    out_dir holding anything else (not a campaign, or another campaign) is refused
    unless ``overwrite``. Specs are generated lazily; runs <= MAX_RUNS. On an interrupt
    (KeyboardInterrupt) the summary of the finished runs is written (``complete: false``)
    before re-raising. Pool workers die with this process (_worker_init).
    record: also write each run flown now as ``out_dir/runs/run_NNNNN.mcap`` (the flight.mcap
    of ``urbanflight fly``: poses, scene, plans, wind, power, ... at the mission's log rate),
    before its JSON record; a crashed run has none, and runs already finished are not flown
    again (they have a .mcap only if they were recorded then).
    """
    runs = _check_int("runs", runs, 1, MAX_RUNS)
    seed = _check_int("seed", seed, 0, 2**63 - 1)
    if not isinstance(record, (bool, np.bool_)):
        msg = f"record = {record!r:.40}: must be True or False"
        raise InvalidInputError(msg)
    record = bool(record)
    if workers is not None:
        workers = _check_int("workers", workers, 1, MAX_WORKERS)
    out_dir = os.fspath(out_dir)
    _campaign_dir_precheck(out_dir, overwrite)  # before the fault window's nominal flight
    s = _scenario(scenario)
    d = dispersion or Dispersion()
    c = criteria or Criteria()
    client, own = _connect(scheduler) if scheduler is not None else (None, False)  # fail fast
    try:
        if d.fault_window_s is None:
            d = dataclasses.replace(d, fault_window_s=_resolve_window(s, d))
        key = _campaign_key(seed, s, d, c)
        _campaign_dir(out_dir, key, seed, overwrite)
    except BaseException:
        if own:
            client.close()
        raise

    try:
        os.makedirs(os.path.join(out_dir, "runs"), exist_ok=True)
        if os.path.isfile(os.path.join(out_dir, "montecarlo.json")):
            os.unlink(os.path.join(out_dir, "montecarlo.json"))  # no stale summary beside a running campaign
    except OSError as exc:
        raise OutputError(os.path.join(out_dir, "runs"), exc) from None
    done, invalid = _load_finished(out_dir, seed, runs, s, d, c, key)
    records = dict(done)
    write_manifest(
        out_dir,
        "montecarlo",
        "running",
        ["campaign.json", "scenario.toml", "runs/"],
        summary="montecarlo.json",
    )
    _write_json(
        os.path.join(out_dir, "campaign.json"),
        {
            "seed": seed,
            "runs": runs,
            "campaign_key": key,
            "dispersion": dataclasses.asdict(d),
            "criteria": dataclasses.asdict(c),
            "scenario_name": s.name,
        },
    )
    from ..mission import scenario_to_toml

    with atomic_write(os.path.join(out_dir, "scenario.toml")) as fh:
        fh.write(scenario_to_toml(s))
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=runs, initial=len(done), unit="run", disable=None, desc="montecarlo")
    workers = (os.cpu_count() or 1) if workers is None else workers
    todo = _specs(seed, runs, s, d, c, skip=done)
    it = (
        _iter_dask(todo, client, own, record=record)
        if client is not None
        else _iter_local(todo, workers, record)
    )
    complete = False
    n_pass = sum(r["status"] == "passed" for r in records.values())
    try:
        for rec in it:
            rec["campaign_key"] = key
            data = rec.pop("mcap", None)
            if data is not None:  # before the JSON: a finished recorded run always has its log
                with atomic_write(_run_path(out_dir, rec["index"], "mcap"), "wb") as fh:
                    fh.write(data)
            _write_json(_run_path(out_dir, rec["index"]), rec)
            records[rec["index"]] = _slim(rec)
            n_pass += rec["status"] == "passed"
            if bar is not None:
                bar.update(1)
                bar.set_postfix(passed=n_pass, failed=len(records) - n_pass)
        complete = True
    finally:
        if bar is not None:
            bar.close()
        summary = summarize(list(records.values()), runs=runs)
        summary["skipped_finished"] = len(done)
        summary["reflown_invalid"] = invalid
        summary["out_dir"] = os.path.abspath(out_dir)
        files = ["campaign.json", "scenario.toml", "runs/", "montecarlo.json"]
        if complete and figure and records:
            fig = histograms(list(records.values()), c)
            with atomic_write(os.path.join(out_dir, "montecarlo.png"), "wb") as fh:
                fig.savefig(fh, dpi=100, format="png")
            files.append("montecarlo.png")
        write_manifest(
            out_dir, "montecarlo", "complete" if complete else "interrupted", files, summary="montecarlo.json"
        )
        _write_json(os.path.join(out_dir, "montecarlo.json"), summary)  # the summary last
    return summary
