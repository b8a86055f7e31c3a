"""Monte Carlo campaigns over a mission scenario (docs/montecarlo.md).

Each run i of a campaign with seed S draws its dispersions and faults from child i
of ``numpy.random.SeedSequence(S)`` (``SeedSequence(S).spawn(n)[i]``, which is
``SeedSequence(S, spawn_key=(i,))``), so any run can be replayed alone with
``replay(S, i)``. The simulated vehicle is dispersed (mass, inertia, drag) while the
planner, estimator and controller keep the nominal parameters.

    from urbanflight import montecarlo
    summary = montecarlo.run_campaign(runs=100, workers=2, out_dir="out/mc", seed=1)
    spec = montecarlo.replay(1, 17)              # run 17 alone
    record = montecarlo.run_one(spec)

Finished runs are written one JSON file each to ``out_dir/runs/`` as they complete (with
``record=True`` / ``--record`` also each flown run's ``run_NNNNN.mcap``, docs/montecarlo.md):
an interrupted campaign keeps them and a rerun with the same seed and scenario
skips them. Backends: in-process (workers=1), a local process pool (spawn), or a
Dask distributed scheduler (``scheduler=ADDRESS`` or a ``distributed.Client``).
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import os
import re
import time
import traceback
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

__all__ = ["Dispersion", "Criteria", "RunSpec", "sample_run", "replay", "run_one", "run_campaign",
           "summarize", "histograms", "MAIN_METRICS", "rotor_failure_case", "rotor_failure_matrix",
           "rotor_failure_table", "HEADINGS"]

# The metrics whose distributions the summary and the figure report.
MAIN_METRICS = ("mission_time_s", "rms_position_error_m", "max_position_error_m", "max_tilt_deg",
                "min_clearance_m", "energy_wh", "battery_margin_wh", "max_wind_mps",
                "energy_drawn_wh", "energy_error_fraction", "battery_cutoff_margin_s")
# Predicted against drawn energy: |energy_wh / energy_drawn_wh - 1| within this (issue 15).
ENERGY_TOLERANCE = 0.10


@dataclass
class Dispersion:
    """What varies from run to run (uniform unless said otherwise).

    Vehicle (the simulated one; the controller and planner keep the nominal values):
      mass_scale, inertia_scale (each principal axis drawn independently; the largest
      moment capped at the sum of the other two, the rigid-body limit) in [0.8, 1.2];
      drag_scale (translational and rotational drag coefficients, drawn independently)
      in [0.5, 1.5].
    Controller: baseline_gain_scale (the autopilot's true gains / nominal; both the
      baseline and the adaptive controller sit on it) log-uniform in [0.5, 2].
    Wind: a uniform horizontal wind of speed in [0, 10] m/s in a uniform random
      direction, added to the scenario's ``wind.constant_mps`` (the urban field and
      the Dryden gusts of the scenario stay; the gust mean follows the added wind).
    Seed: the mission seed (Dryden gusts, measurement noise) from the run's child seed.
    Faults, each present with its probability, starting at a uniform time in
      fault_window_s (loop time; default: from the end of the initial hover to 80 % of
      the nominal mission time):
      rotor failure (a uniform rotor, permanent);
      sensor fault (velocity noise std up to 0.1 m/s, gyro noise std up to 0.01 rad/s
      per 1 kHz step, bias uniform in a ball of 0.2 m/s and 0.01 rad/s), for the rest
      of the flight;
      estimator dropout (the disturbance estimate is held) for 1 to 5 s.
    """

    mass_scale: tuple = (0.8, 1.2)
    inertia_scale: tuple = (0.8, 1.2)
    drag_scale: tuple = (0.5, 1.5)
    baseline_gain_scale: tuple = (0.5, 2.0)   # log-uniform
    wind_speed_mps: tuple = (0.0, 10.0)
    p_rotor_failure: float = 0.25
    p_sensor_fault: float = 0.25
    p_estimator_dropout: float = 0.25
    max_velocity_noise_std_mps: float = 0.1
    max_gyro_noise_std_radps: float = 0.01
    max_velocity_bias_mps: float = 0.2
    max_gyro_bias_radps: float = 0.01
    dropout_duration_s: tuple = (1.0, 5.0)
    fault_window_s: Optional[tuple] = None    # None: resolved from a nominal run

    @classmethod
    def none(cls) -> "Dispersion":
        """No dispersion and no faults (only the seed varies)."""
        return cls(mass_scale=(1.0, 1.0), inertia_scale=(1.0, 1.0), drag_scale=(1.0, 1.0),
                   baseline_gain_scale=(1.0, 1.0), wind_speed_mps=(0.0, 0.0), p_rotor_failure=0.0,
                   p_sensor_fault=0.0, p_estimator_dropout=0.0)


@dataclass
class Criteria:
    """Pass/fail per run: every criterion must hold (a crashed run fails them all).

    goal_reached: within mission.goal_radius_m of the goal at the end;
    no_collision: min_clearance_m (distance to the nearest building along the flown
      path) >= min_clearance_m, default (None) the scenario's occupancy.inflation_m
      (the vehicle radius + margin the planner keeps);
    tilt: max_tilt_deg <= max_tilt_deg (the vehicle's 45 deg limit);
    tracking: rms_position_error_m <= max_rms_position_error_m;
    no_ground_impact: the vehicle never touched the ground outside a landing
      (summary ground_impact, docs/mission.md "Ground contact");
    finite: every number of the mission summary is finite.
    """

    min_clearance_m: Optional[float] = None
    max_tilt_deg: float = 45.0
    max_rms_position_error_m: float = 0.5

    def evaluate(self, summary: dict) -> dict:
        clearance = summary["inflation_m"] if self.min_clearance_m is None else self.min_clearance_m
        finite = all(math.isfinite(v) for v in summary.values()
                     if isinstance(v, (int, float)) and not isinstance(v, bool))
        return {
            "goal_reached": bool(summary["reached_goal"]),
            "no_collision": bool(summary["min_clearance_m"] >= clearance),
            "tilt": bool(summary["max_tilt_deg"] <= self.max_tilt_deg),
            "tracking": bool(summary["rms_position_error_m"] <= self.max_rms_position_error_m),
            "no_ground_impact": not bool(summary.get("ground_impact", False)),
            "finite": bool(finite),
        }


CRITERIA = ("goal_reached", "no_collision", "tilt", "tracking", "no_ground_impact", "finite")


@dataclass
class RunSpec:
    """Everything one run needs (picklable; ``to_dict`` for the JSON record)."""

    index: int
    campaign_seed: int
    mission_seed: int
    mass_scale: float
    inertia_scale: list
    drag_scale: float
    rot_drag_scale: float
    baseline_gain_scale: float
    wind_mps: list
    faults: list = field(default_factory=list)   # dicts of mission.Fault fields
    scenario: object = None                      # mission.Scenario (None: the default)
    criteria: Criteria = field(default_factory=Criteria)

    def to_dict(self) -> dict:
        d = {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.name not in ("scenario", "criteria")}
        return json.loads(json.dumps(d, default=float))


def _scenario(scenario):
    from .mission import default_scenario, load_scenario

    if scenario is None:
        return default_scenario()
    if isinstance(scenario, (str, os.PathLike)):
        return load_scenario(scenario)
    return scenario


def _resolve_window(scenario, dispersion: Dispersion) -> tuple:
    if dispersion.fault_window_s is not None:
        return tuple(float(x) for x in dispersion.fault_window_s)
    from .mission import run_mission

    nominal = run_mission(scenario).summary["mission_time_s"]
    t0 = scenario.mission.initial_hover_s
    return (t0, max(t0, 0.8 * nominal))


def sample_run(child: np.random.SeedSequence, scenario=None, dispersion: Optional[Dispersion] = None,
               index: Optional[int] = None, campaign_seed: Optional[int] = None,
               criteria: Optional[Criteria] = None) -> RunSpec:
    """The dispersions and faults of one run from its child seed sequence.

    dispersion.fault_window_s must be set (run_campaign and replay resolve it)."""
    from .mission.run import build_vehicle

    s = _scenario(scenario)
    d = dispersion or Dispersion()
    if d.fault_window_s is None:
        d = dataclasses.replace(d, fault_window_s=_resolve_window(s, d))
    rng = np.random.default_rng(child)
    mission_seed = int(child.generate_state(1, np.uint64)[0] & np.uint64(2**63 - 1))

    def u(lo_hi):
        lo, hi = lo_hi
        return float(rng.uniform(lo, hi))

    mass = u(d.mass_scale)
    inertia = [u(d.inertia_scale) for _ in range(3)]
    drag = u(d.drag_scale)
    rot_drag = u(d.drag_scale)
    lo, hi = d.baseline_gain_scale
    gain = float(math.exp(rng.uniform(math.log(lo), math.log(hi))))
    speed = u(d.wind_speed_mps)
    heading = float(rng.uniform(0.0, 2.0 * math.pi))
    wind_mps = [speed * math.cos(heading), speed * math.sin(heading), 0.0]

    faults = []
    t_lo, t_hi = d.fault_window_s
    # Always draw every fault's numbers so that one probability change keeps the others.
    draws = {k: (float(rng.uniform()), float(rng.uniform(t_lo, t_hi))) for k in ("rotor", "sensor", "dropout")}
    rotor = int(rng.integers(0, build_vehicle(s).rotor_count))
    vn, gn = u((0.0, d.max_velocity_noise_std_mps)), u((0.0, d.max_gyro_noise_std_radps))
    vb, gb = _ball(rng, d.max_velocity_bias_mps), _ball(rng, d.max_gyro_bias_radps)
    dropout_s = u(d.dropout_duration_s)
    if draws["rotor"][0] < d.p_rotor_failure:
        faults.append({"kind": "rotor_failure", "time_s": draws["rotor"][1], "rotor": rotor})
    if draws["sensor"][0] < d.p_sensor_fault:
        faults.append({"kind": "sensor", "time_s": draws["sensor"][1], "velocity_noise_std_mps": vn,
                       "gyro_noise_std_radps": gn, "velocity_bias_mps": vb, "gyro_bias_radps": gb})
    if draws["dropout"][0] < d.p_estimator_dropout:
        faults.append({"kind": "estimator_dropout", "time_s": draws["dropout"][1], "duration_s": dropout_s})
    return RunSpec(index=-1 if index is None else int(index),
                   campaign_seed=-1 if campaign_seed is None else int(campaign_seed),
                   mission_seed=mission_seed, mass_scale=mass, inertia_scale=inertia, drag_scale=drag,
                   rot_drag_scale=rot_drag, baseline_gain_scale=gain, wind_mps=wind_mps, faults=faults,
                   scenario=s, criteria=criteria or Criteria())


def _ball(rng, radius: float) -> list:
    v = rng.normal(size=3)
    n = np.linalg.norm(v)
    r = radius * rng.uniform() ** (1.0 / 3.0)
    return [float(x) for x in (v / n * r if n > 0 else np.zeros(3))]


# Campaign bounds (docs/limits.md): runs per campaign, local worker processes, the seconds a
# Dask scheduler has to answer, the size of one run record on disk.
MAX_RUNS = 100_000
MAX_WORKERS = 256
SCHEDULER_TIMEOUT_S = 10.0
MAX_RECORD_BYTES = 1024 * 1024


def _spec(seed: int, index: int, scenario, dispersion: Dispersion, criteria) -> RunSpec:
    # Child `index` of SeedSequence(seed), i.e. SeedSequence(seed).spawn(n)[index], built alone.
    child = np.random.SeedSequence(seed, spawn_key=(int(index),))
    return sample_run(child, scenario, dispersion, index=index, campaign_seed=seed, criteria=criteria)


def _specs(seed: int, runs: int, scenario, dispersion: Dispersion, criteria, skip=()):
    """The specs of runs 0..runs-1 not in `skip`, generated one at a time (a campaign of
    MAX_RUNS never holds them all)."""
    for i in range(runs):
        if i not in skip:
            yield _spec(seed, i, scenario, dispersion, criteria)


def _check_int(name: str, value, lo: int, hi: int) -> int:
    from ._core import InvalidInputError

    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or not lo <= int(value) <= hi:
        raise InvalidInputError(f"{name} = {value!r:.80}: must be an integer in [{lo}, {hi}]")
    return int(value)


def replay(seed: int, index: int, scenario=None, dispersion: Optional[Dispersion] = None,
           criteria: Optional[Criteria] = None) -> RunSpec:
    """The RunSpec of run ``index`` of the campaign with ``seed`` (without the others)."""
    seed = _check_int("seed", seed, 0, 2**63 - 1)
    index = _check_int("index", index, 0, MAX_RUNS - 1)
    s = _scenario(scenario)
    d = dispersion or Dispersion()
    if d.fault_window_s is None:
        d = dataclasses.replace(d, fault_window_s=_resolve_window(s, d))
    return _spec(seed, index, s, d, criteria)


def run_one(spec: RunSpec, record: bool = False) -> dict:
    """Fly one run; never raises. The record: index, spec, status (passed | failed |
    crashed), criteria (name -> bool), summary (the mission's), error, wall_s. With record,
    a flown run's record also holds ``mcap``: the bytes of its flight.mcap
    (mission.mcap_log.write_mcap), which run_campaign writes beside the JSON and drops from it
    (bytes travel back from a pool or Dask worker, so no worker needs the campaign's disk)."""
    from .mission import Fault, run_mission
    from .mission.run import build_vehicle

    t0 = time.perf_counter()
    rec = {"index": spec.index, "campaign_seed": spec.campaign_seed, "spec": spec.to_dict()}
    try:
        import copy

        s = copy.deepcopy(_scenario(spec.scenario))  # the edits below stay local to this run
        s.controller.baseline_gain_scale = spec.baseline_gain_scale
        s.wind.constant_mps = [a + b for a, b in zip(s.wind.constant_mps, spec.wind_mps)]
        truth = build_vehicle(s)
        truth.mass_kg = truth.mass_kg * spec.mass_scale
        truth.inertia_kgm2 = _scaled_inertia(np.asarray(truth.inertia_kgm2), spec.inertia_scale)
        truth.drag_coeff_n_per_mps2 = np.asarray(truth.drag_coeff_n_per_mps2) * spec.drag_scale
        truth.rot_drag_coeff_nm_per_radps2 = np.asarray(truth.rot_drag_coeff_nm_per_radps2) * spec.rot_drag_scale
        faults = [Fault(**f) for f in spec.faults]
        result = run_mission(s, seed=spec.mission_seed, faults=faults, truth_vehicle=truth)
        summary = result.summary
        crit = spec.criteria.evaluate(summary)
        rec.update(status="passed" if all(crit.values()) else "failed", criteria=crit,
                   summary=json.loads(json.dumps(summary, default=_json_default)), error=None)
    except Exception as exc:  # noqa: BLE001 - a crashed run is a result, not a campaign failure
        rec.update(status="crashed", criteria={k: False for k in CRITERIA}, summary=None,
                   error=f"{type(exc).__name__}: {exc}", traceback=traceback.format_exc(limit=6))
        result = None
    if record and result is not None:
        try:  # a log that cannot be written is said in the record, the flight's verdict stands
            import io

            from .mission.mcap_log import write_mcap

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
    from .mission import scenario_to_toml

    text = json.dumps({"seed": seed, "scenario": scenario_to_toml(scenario),
                       "dispersion": dataclasses.asdict(dispersion), "criteria": dataclasses.asdict(criteria)},
                      sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _run_path(out_dir: str, index: int, ext: str = "json") -> str:
    return os.path.join(out_dir, "runs", f"run_{index:05d}.{ext}")


def _write_json(path: str, data) -> None:
    from ._atomic import atomic_write

    with atomic_write(path) as fh:  # a file in runs/ is always a complete run
        json.dump(data, fh, indent=1, default=_json_default, allow_nan=True)


_RUN_NAME = re.compile(r"^run_(\d{5,})\.json$")
_MCAP_NAME = re.compile(r"^run_(\d{5,})\.mcap$")


def _verify(rec, index: int, seed: int, key: str, spec: RunSpec, criteria: Criteria) -> Optional[str]:
    """None for a record that is run `index` of this campaign and says what its own
    numbers say, else why not."""
    if not isinstance(rec, dict):
        return f"not a JSON object ({type(rec).__name__})"
    for k in ("index", "campaign_seed", "campaign_key", "spec", "status", "criteria", "summary"):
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
        if summary is not None or crit != {k: False for k in CRITERIA} or not isinstance(rec.get("error"), str):
            return "a crashed record with a summary, criteria or no error"
        return None
    if not isinstance(summary, dict):
        return "no summary"
    try:
        again = criteria.evaluate(summary)
    except (KeyError, TypeError, ValueError) as exc:
        return f"its summary cannot be evaluated ({type(exc).__name__}: {exc})"
    if crit != again:
        return "its criteria are not those its summary gives"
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
    raise OSError(f"{path}: too many set-aside copies")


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
            reason = _verify(rec, index, seed, key, _spec(seed, index, scenario, dispersion, criteria), criteria)
        if reason is None:
            done[index] = _slim(rec)
        else:
            invalid.append({"index": index, "reason": reason, "moved_to": os.path.basename(_set_aside(e.path))})
    return done, invalid


def _slim(rec: dict) -> dict:
    """What summarize and histograms read of a record (a campaign of MAX_RUNS keeps these only)."""
    out = {k: rec.get(k) for k in ("index", "campaign_seed", "status", "criteria", "error", "wall_s")}
    out["spec"] = {"mission_seed": rec["spec"]["mission_seed"],
                   "faults": [{"kind": f.get("kind")} for f in rec["spec"].get("faults", [])]}
    sm = rec.get("summary")
    out["summary"] = None if sm is None else {k: sm[k] for k in (*MAIN_METRICS, "inflation_m") if k in sm}
    return out


def _percentiles(values) -> dict:
    a = np.asarray([v for v in values if v is not None and math.isfinite(v)], dtype=float)
    if a.size == 0:
        return {"n": 0}
    p5, p50, p95 = np.percentile(a, [5, 50, 95])
    return {"n": int(a.size), "min": float(a.min()), "p5": float(p5), "p50": float(p50), "p95": float(p95),
            "max": float(a.max()), "mean": float(a.mean())}


def summarize(records: list, runs: Optional[int] = None) -> dict:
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
        "metrics": {m: _percentiles(r["summary"].get(m) for r in flown) for m in MAIN_METRICS},
        # Runs whose predicted energy is within ENERGY_TOLERANCE of what the vehicle drew.
        "energy_within_tolerance": sum(abs(r["summary"].get("energy_error_fraction", math.inf)) <= ENERGY_TOLERANCE
                                       for r in flown),
        "failing_runs": [{"index": r["index"], "status": r["status"],
                          "failed_criteria": [k for k, ok in r["criteria"].items() if not ok],
                          "mission_seed": r["spec"]["mission_seed"], "error": r.get("error")}
                         for r in records if r["status"] != "passed"],
        "with_faults": {k: sum(any(f["kind"] == k for f in r["spec"]["faults"]) for r in records)
                        for k in ("rotor_failure", "sensor", "estimator_dropout")},
        "wall_s_total": float(sum(r.get("wall_s", 0.0) for r in records)),
    }
    if records:
        out["campaign_seed"] = records[0]["campaign_seed"]
        out["failing_seeds"] = [r["index"] for r in records if r["status"] != "passed"]
    return out


def histograms(records: list, criteria: Optional[Criteria] = None):
    """Histograms of the main metrics over the flown runs (passed / failed stacked),
    with the criteria's limits; returns the matplotlib Figure (Agg)."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure

    c = criteria or Criteria()
    flown = [r for r in records if r["status"] != "crashed"]
    cols = 4
    rows = -(-len(MAIN_METRICS) // cols)
    fig = Figure(figsize=(12, 3.25 * rows), layout="constrained")
    axes = fig.subplots(rows, cols).ravel()
    for ax in axes[len(MAIN_METRICS):]:
        ax.set_visible(False)
    limits = {"rms_position_error_m": c.max_rms_position_error_m, "max_tilt_deg": c.max_tilt_deg,
              "energy_error_fraction": (-ENERGY_TOLERANCE, ENERGY_TOLERANCE)}
    if flown:
        limits["min_clearance_m"] = (flown[0]["summary"]["inflation_m"] if c.min_clearance_m is None
                                     else c.min_clearance_m)
    for ax, m in zip(axes, MAIN_METRICS):
        groups = [[r["summary"][m] for r in flown if r["status"] == st and math.isfinite(r["summary"].get(m, math.nan))]
                  for st in ("passed", "failed")]
        if any(groups):
            ax.hist(groups, bins=20, stacked=True, color=["tab:green", "tab:red"], label=["passed", "failed"])
        for lim in np.atleast_1d(limits.get(m, [])):
            ax.axvline(lim, color="k", ls="--", lw=1)
        ax.set_xlabel(m)
    axes[0].set_ylabel("runs")
    if flown:
        axes[0].legend(fontsize=8)
    n_crash = len(records) - len(flown)
    fig.suptitle(f"Monte Carlo: {len(records)} runs, {sum(r['status'] == 'passed' for r in records)} passed, "
                 f"{sum(r['status'] == 'failed' for r in records)} failed, {n_crash} crashed")
    return fig


def _worker_init(parent_pid: int) -> None:
    """A pool worker dies with the campaign: the kernel sends it SIGKILL when its parent
    exits (Linux PR_SET_PDEATHSIG), and a worker whose parent is already gone exits at once.
    With every worker gone, the multiprocessing resource tracker (whose pipe they held)
    sees end-of-file and exits too."""
    import signal
    import sys

    if sys.platform.startswith("linux"):
        import ctypes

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
    import multiprocessing
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

    ex = ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"),
                             initializer=_worker_init, initargs=(os.getpid(),))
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
    from ._core import InvalidInputError

    try:
        from distributed import Client
    except ImportError:
        raise InvalidInputError(f"scheduler = {scheduler!r:.80}: needs the 'montecarlo' extra "
                                "(pip install 'urbanflight[montecarlo]', i.e. dask[distributed])") from None
    if isinstance(scheduler, Client):
        return scheduler, False
    if not isinstance(scheduler, str) or not scheduler:
        raise InvalidInputError(f"scheduler = {scheduler!r:.80}: must be an address such as tcp://host:8786")
    try:
        return _bounded(lambda: Client(scheduler, timeout=SCHEDULER_TIMEOUT_S), SCHEDULER_TIMEOUT_S + 1.0), True
    except ValueError as exc:  # a malformed address
        raise InvalidInputError(f"scheduler = {scheduler!r:.80}: {' '.join(str(exc).split())[:200]}") from None
    except Exception as exc:  # noqa: BLE001 - refused, timed out, or not a Dask scheduler answering
        raise ConnectionError(f"scheduler = {scheduler!r:.80}: no Dask scheduler answered within "
                              f"{SCHEDULER_TIMEOUT_S:g} s ({type(exc).__name__}: "
                              f"{' '.join(str(exc).split())[:200]})") from None


def _bounded(make, timeout_s: float):
    """make() in a daemon thread, given up after timeout_s (distributed.Client's own timeout
    does not cover a peer that accepts the connection and never answers the handshake)."""
    import threading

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
        raise TimeoutError(f"no handshake within {timeout_s:g} s")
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


def _campaign_dir(out_dir: str, key: str, seed: int, overwrite: bool) -> None:
    """Refuse an out_dir that is not this campaign's: a file, a non-empty folder that is
    not a campaign, or another campaign (other seed, scenario, dispersion or criteria),
    unless overwrite (then the other campaign's files are removed). InvalidInputError."""
    from ._atomic import check_out_dir, read_manifest

    from ._core import InvalidInputError

    if os.path.lexists(out_dir) and not os.path.isdir(out_dir):
        raise InvalidInputError(f"out_dir = {out_dir!r}: exists and is not a directory")
    if not os.path.isdir(out_dir) or not os.listdir(out_dir):
        check_out_dir(out_dir, "montecarlo", overwrite)  # writability of the parent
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
    ours = isinstance(prev, dict) and "campaign_key" in prev and \
        (manifest is None or manifest.get("command") == "montecarlo")
    if not ours:
        if not overwrite:
            raise InvalidInputError(
                f"out_dir = {out_dir!r}: not empty and not a Monte Carlo campaign (no campaign.json); "
                "pass --overwrite (overwrite=True) to write into it anyway")
    elif prev["campaign_key"] != key:
        if not overwrite:
            raise InvalidInputError(
                f"out_dir = {out_dir!r}: holds another campaign (seed {prev.get('seed')!r:.40}, spec hash "
                f"{prev.get('campaign_key')!r:.40}; this one: seed {seed}, spec hash {key}); resume only the same "
                "campaign, or pass --overwrite (overwrite=True) to replace it")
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
            if (_RUN_NAME.match(e.name) or _MCAP_NAME.match(e.name) or e.name.endswith(".invalid")) \
                    and e.is_file(follow_symlinks=False):
                os.unlink(e.path)
    check_out_dir(out_dir, "montecarlo", True)


def run_campaign(scenario=None, runs: int = 100, workers: Optional[int] = None, out_dir: str = "out/montecarlo",
                 seed: int = 0, scheduler=None, progress: bool = False, dispersion: Optional[Dispersion] = None,
                 criteria: Optional[Criteria] = None, figure: bool = True, overwrite: bool = False,
                 record: bool = False) -> dict:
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
        from ._core import InvalidInputError

        raise InvalidInputError(f"record = {record!r:.40}: must be True or False")
    record = bool(record)
    if workers is not None:
        workers = _check_int("workers", workers, 1, MAX_WORKERS)
    out_dir = os.fspath(out_dir)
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
    from ._atomic import OutputError, atomic_write, write_manifest

    try:
        os.makedirs(os.path.join(out_dir, "runs"), exist_ok=True)
        if os.path.isfile(os.path.join(out_dir, "montecarlo.json")):
            os.unlink(os.path.join(out_dir, "montecarlo.json"))  # no stale summary beside a running campaign
    except OSError as exc:
        raise OutputError(os.path.join(out_dir, "runs"), exc) from None
    done, invalid = _load_finished(out_dir, seed, runs, s, d, c, key)
    records = dict(done)
    write_manifest(out_dir, "montecarlo", "running", ["campaign.json", "scenario.toml", "runs/"],
                   summary="montecarlo.json")
    _write_json(os.path.join(out_dir, "campaign.json"),
                {"seed": seed, "runs": runs, "campaign_key": key, "dispersion": dataclasses.asdict(d),
                 "criteria": dataclasses.asdict(c), "scenario_name": s.name})
    from .mission import scenario_to_toml

    with atomic_write(os.path.join(out_dir, "scenario.toml")) as fh:
        fh.write(scenario_to_toml(s))
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=runs, initial=len(done), unit="run", disable=None, desc="montecarlo")
    workers = (os.cpu_count() or 1) if workers is None else workers
    todo = _specs(seed, runs, s, d, c, skip=done)
    it = _iter_dask(todo, client, own, record=record) if client is not None else _iter_local(todo, workers, record)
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
        write_manifest(out_dir, "montecarlo", "complete" if complete else "interrupted", files,
                       summary="montecarlo.json")
        _write_json(os.path.join(out_dir, "montecarlo.json"), summary)  # the summary last
    return summary


# ---- rotor-failure matrix -------------------------------------------------------------

HEADINGS = {"N": (0.0, 1.0), "E": (1.0, 0.0), "S": (0.0, -1.0), "W": (-1.0, 0.0)}
# A crossroads of the default city with >= 18 m clearance 60 m out in all four directions.
MATRIX_CENTER_M = (30.0, 30.0, 30.0)


def _heading_scenario(scenario, heading: str, center_m, leg_m: float, duration_limit_s: float):
    import copy

    from ._core import InvalidInputError

    if heading not in HEADINGS:
        raise InvalidInputError(f"heading = {heading!r}: must be one of {', '.join(HEADINGS)}")
    if not (math.isfinite(leg_m) and leg_m > 0.0):
        raise InvalidInputError(f"leg_m = {leg_m!r}: must be finite and > 0")
    s = copy.deepcopy(_scenario(scenario))
    c = np.asarray(center_m, dtype=float)
    if c.shape != (3,) or not np.all(np.isfinite(c)):
        raise InvalidInputError(f"center_m = {center_m!r}: must be 3 finite numbers (ENU, m)")
    hx, hy = HEADINGS[heading]
    s.route.waypoints_m = [c.tolist(), (c + leg_m * np.array([hx, hy, 0.0])).tolist()]
    s.mission.duration_limit_s = float(duration_limit_s)
    return s.validate()


def rotor_failure_case(scenario, heading: str, rotor: int, failure_time_s: float, *,
                       center_m=MATRIX_CENTER_M, leg_m: float = 60.0, duration_limit_s: float = 40.0,
                       max_altitude_loss_m: float = 5.0) -> dict:
    """Fly a straight leg of leg_m from center_m towards `heading` (N/E/S/W) and fail
    `rotor` at loop time failure_time_s (permanent). The record: outcome ("goal" |
    "hold" | "impact" | "neither"), altitude loss after the failure (reference z - z), max tilt,
    min clearance, and ok = no crash (clearance >= inflation, finite), altitude loss
    < max_altitude_loss_m and goal reached or safe hold reported. A bad heading, leg or
    scenario raises InvalidInputError; a run that raises is recorded as "crashed"."""
    from .mission import Fault, run_mission

    t0 = time.perf_counter()
    rec = {"heading": heading, "rotor": int(rotor), "failure_time_s": float(failure_time_s)}
    s = _heading_scenario(scenario, heading, center_m, leg_m, duration_limit_s)  # bad input raises
    try:
        res = run_mission(s, faults=[Fault(time_s=failure_time_s, kind="rotor_failure", rotor=int(rotor))])
        sm = res.summary
        outcome = ("impact" if sm["ground_impact"] else "goal" if sm["reached_goal"]
                   else "hold" if sm["safe_hold"] else "neither")
        finite = all(math.isfinite(v) for v in sm.values() if isinstance(v, (int, float)) and not isinstance(v, bool))
        rec.update(outcome=outcome, reached_goal=bool(sm["reached_goal"]), safe_hold=bool(sm["safe_hold"]),
                   hold_reason=sm["hold_reason"], detected_s=sm["rotor_failure_time_s"],
                   altitude_loss_m=float(sm["altitude_loss_after_failure_m"]),
                   max_tilt_deg=float(sm["max_tilt_deg"]), min_clearance_m=float(sm["min_clearance_m"]),
                   inflation_m=float(sm["inflation_m"]), rms_position_error_m=float(sm["rms_position_error_m"]),
                   mission_time_s=float(sm["mission_time_s"]), ground_impact=bool(sm["ground_impact"]),
                   impact_speed_mps=float(sm["impact_speed_mps"]), error=None)
        rec["ok"] = bool(finite and outcome in ("goal", "hold") and rec["altitude_loss_m"] < max_altitude_loss_m
                         and rec["min_clearance_m"] >= rec["inflation_m"])
    except Exception as exc:  # noqa: BLE001 - a crashed case is a result
        rec.update(outcome="crashed", ok=False, error=f"{type(exc).__name__}: {exc}")
    rec["wall_s"] = time.perf_counter() - t0
    return rec


def _case(args):
    return rotor_failure_case(*args[0], **args[1])


def rotor_failure_matrix(scenario=None, *, rotors=None, headings=("N", "E", "S", "W"),
                         center_m=MATRIX_CENTER_M, leg_m: float = 60.0, failure_fraction: float = 0.5,
                         duration_limit_s: float = 40.0, max_altitude_loss_m: float = 5.0,
                         workers: int = 1) -> dict:
    """Every rotor x every heading: a straight leg of leg_m from center_m (a crossroads of
    the default city) towards N, E, S, W, with the rotor failing mid-flight, at
    failure_fraction of the leg's nominal flight time (after the initial hover; the
    vehicle is at cruise speed). The scenario's wind (default: urban + Dryden gusts)
    and seed are kept. Returns {"cases": [...], "summary": {...}}; docs/montecarlo.md."""
    from ._core import InvalidInputError
    from .mission import run_mission
    from .mission.run import build_vehicle

    s = _scenario(scenario)
    if not 0.0 < failure_fraction < 1.0:
        raise InvalidInputError(f"failure_fraction = {failure_fraction!r}: must be in (0, 1)")
    n_rotors = build_vehicle(s).rotor_count
    rotors = list(range(n_rotors)) if rotors is None else [int(r) for r in rotors]
    for r in rotors:
        if not 0 <= r < n_rotors:
            raise InvalidInputError(f"rotor = {r}: must be in [0, {n_rotors})")
    jobs = []
    nominal = {}
    for h in headings:
        nom = run_mission(_heading_scenario(s, h, center_m, leg_m, duration_limit_s)).summary
        t_h = s.mission.initial_hover_s
        nominal[h] = {"mission_time_s": nom["mission_time_s"], "reached_goal": nom["reached_goal"]}
        t_fail = t_h + failure_fraction * max(nom["mission_time_s"] - t_h, 0.0)
        for r in rotors:
            jobs.append(((s, h, r, t_fail), dict(center_m=center_m, leg_m=leg_m, duration_limit_s=duration_limit_s,
                                                 max_altitude_loss_m=max_altitude_loss_m)))
    if workers <= 1:
        cases = [_case(j) for j in jobs]
    else:
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor

        with ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"),
                                 initializer=_worker_init, initargs=(os.getpid(),)) as ex:
            cases = list(ex.map(_case, jobs))
    flown = [c for c in cases if c["outcome"] != "crashed"]
    summary = {
        "cases": len(cases), "ok": sum(c["ok"] for c in cases),
        "goal": sum(c["outcome"] == "goal" for c in cases), "hold": sum(c["outcome"] == "hold" for c in cases),
        "neither": sum(c["outcome"] == "neither" for c in cases),
        "impact": sum(c["outcome"] == "impact" for c in cases),
        "crashed": sum(c["outcome"] == "crashed" for c in cases),
        "worst_altitude_loss_m": max((c["altitude_loss_m"] for c in flown), default=math.nan),
        "max_tilt_deg": max((c["max_tilt_deg"] for c in flown), default=math.nan),
        "min_clearance_m": min((c["min_clearance_m"] for c in flown), default=math.nan),
        "nominal": nominal, "leg_m": leg_m, "center_m": list(center_m), "failure_fraction": failure_fraction,
        "max_altitude_loss_m": max_altitude_loss_m,
    }
    return {"cases": cases, "summary": summary}


def rotor_failure_table(result: dict) -> str:
    """The matrix as a Markdown table (one row per case)."""
    rows = ["| rotor | heading | fails at [s] | outcome | altitude loss [m] | max tilt [deg] | min clearance [m] | ok |",
            "|---|---|---|---|---|---|---|---|"]
    for c in sorted(result["cases"], key=lambda c: (c["rotor"], "NESW".find(c["heading"]))):
        if c["outcome"] == "crashed":
            rows.append(f"| {c['rotor']} | {c['heading']} | {c['failure_time_s']:.1f} | crashed: {c['error']} | | | | no |")
            continue
        rows.append(f"| {c['rotor']} | {c['heading']} | {c['failure_time_s']:.1f} | {c['outcome']} | "
                    f"{c['altitude_loss_m']:.2f} | {c['max_tilt_deg']:.1f} | {c['min_clearance_m']:.1f} | "
                    f"{'yes' if c['ok'] else 'no'} |")
    return "\n".join(rows)
