"""Dispersion sampling of a Monte Carlo campaign (docs/montecarlo.md): what varies from
run to run (``Dispersion``), the pass/fail criteria (``Criteria``), and each run's
dispersions and faults drawn from child i of ``numpy.random.SeedSequence(S)``
(``sample_run``, ``replay``).
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
from dataclasses import dataclass, field

import numpy as np

from .._core import InvalidInputError

__all__ = [
    "CRITERIA",
    "MAX_RUNS",
    "OUTCOMES",
    "SAFE_OUTCOMES",
    "Criteria",
    "Dispersion",
    "RunSpec",
    "replay",
    "run_outcome",
    "sample_run",
]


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
    baseline_gain_scale: tuple = (0.5, 2.0)  # log-uniform
    wind_speed_mps: tuple = (0.0, 10.0)
    p_rotor_failure: float = 0.25
    p_sensor_fault: float = 0.25
    p_estimator_dropout: float = 0.25
    max_velocity_noise_std_mps: float = 0.1
    max_gyro_noise_std_radps: float = 0.01
    max_velocity_bias_mps: float = 0.2
    max_gyro_bias_radps: float = 0.01
    dropout_duration_s: tuple = (1.0, 5.0)
    fault_window_s: tuple | None = None  # None: resolved from a nominal run

    @classmethod
    def none(cls) -> Dispersion:
        """No dispersion and no faults (only the seed varies)."""
        return cls(
            mass_scale=(1.0, 1.0),
            inertia_scale=(1.0, 1.0),
            drag_scale=(1.0, 1.0),
            baseline_gain_scale=(1.0, 1.0),
            wind_speed_mps=(0.0, 0.0),
            p_rotor_failure=0.0,
            p_sensor_fault=0.0,
            p_estimator_dropout=0.0,
        )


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

    min_clearance_m: float | None = None
    max_tilt_deg: float = 45.0
    max_rms_position_error_m: float = 0.5

    def evaluate(self, summary: dict) -> dict:
        clearance = summary["inflation_m"] if self.min_clearance_m is None else self.min_clearance_m
        finite = all(
            math.isfinite(v)
            for v in summary.values()
            if isinstance(v, (int, float)) and not isinstance(v, bool)
        )
        return {
            "goal_reached": bool(summary["reached_goal"]),
            "no_collision": bool(summary["min_clearance_m"] >= clearance),
            "tilt": bool(summary["max_tilt_deg"] <= self.max_tilt_deg),
            "tracking": bool(summary["rms_position_error_m"] <= self.max_rms_position_error_m),
            "no_ground_impact": not bool(summary.get("ground_impact", False)),
            "finite": bool(finite),
        }


CRITERIA = ("goal_reached", "no_collision", "tilt", "tracking", "no_ground_impact", "finite")

# How a flown run ended (run_outcome), besides the pass/fail criteria: "crashed" is a run
# that raised (no summary).
OUTCOMES = (
    "goal",
    "hold",
    "landed",
    "landed_after_downwind",
    "downwind",
    "landing",
    "impact",
    "neither",
    "crashed",
)
# The designed ends of a flight that leaves the route after a rotor failure, with the goal.
SAFE_OUTCOMES = ("goal", "hold", "landed", "landed_after_downwind")


def run_outcome(summary: dict | None) -> str:
    """How a run ended, from its mission summary (docs/montecarlo.md "Outcomes"):
    "impact" (a ground impact, whatever else happened), "goal" (reached_goal), "hold" (a
    safe hold), "landed" (a landing where the route was left), "landed_after_downwind" (a
    flight downwind, then a landing), "downwind" (still flying downwind at the end, e.g. the
    duration limit), "landing" (a landing begun, no touchdown at the end), "neither"
    (anything else: e.g. the settle timeout or the duration limit on the route); "crashed"
    for None (a run that raised)."""
    if summary is None:
        return "crashed"
    response = summary.get("failure_response", "")
    if summary.get("ground_impact", False):
        return "impact"
    if summary["reached_goal"]:
        return "goal"
    if summary.get("safe_hold", False):
        return "hold"
    if response == "downwind":
        return "landed_after_downwind" if summary.get("landed", False) else "downwind"
    if response == "land":
        return "landed" if summary.get("landed", False) else "landing"
    return "neither"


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
    faults: list = field(default_factory=list)  # dicts of mission.Fault fields
    scenario: object = None  # mission.Scenario (None: the default)
    criteria: Criteria = field(default_factory=Criteria)

    def to_dict(self) -> dict:
        d = {
            f.name: getattr(self, f.name)
            for f in dataclasses.fields(self)
            if f.name not in ("scenario", "criteria")
        }
        return json.loads(json.dumps(d, default=float))


def _scenario(scenario):
    from ..mission import default_scenario, load_scenario

    if scenario is None:
        return default_scenario()
    if isinstance(scenario, (str, os.PathLike)):
        return load_scenario(scenario)
    return scenario


def _resolve_window(scenario, dispersion: Dispersion) -> tuple:
    if dispersion.fault_window_s is not None:
        return tuple(float(x) for x in dispersion.fault_window_s)
    from ..mission import run_mission

    nominal = run_mission(scenario).summary["mission_time_s"]
    t0 = scenario.mission.initial_hover_s
    return (t0, max(t0, 0.8 * nominal))


def sample_run(
    child: np.random.SeedSequence,
    scenario=None,
    dispersion: Dispersion | None = None,
    index: int | None = None,
    campaign_seed: int | None = None,
    criteria: Criteria | None = None,
) -> RunSpec:
    """The dispersions and faults of one run from its child seed sequence.

    dispersion.fault_window_s must be set (run_campaign and replay resolve it)."""
    from ..mission.run import build_vehicle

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
    draws = {
        k: (float(rng.uniform()), float(rng.uniform(t_lo, t_hi))) for k in ("rotor", "sensor", "dropout")
    }
    rotor = int(rng.integers(0, build_vehicle(s).rotor_count))
    vn, gn = u((0.0, d.max_velocity_noise_std_mps)), u((0.0, d.max_gyro_noise_std_radps))
    vb, gb = _ball(rng, d.max_velocity_bias_mps), _ball(rng, d.max_gyro_bias_radps)
    dropout_s = u(d.dropout_duration_s)
    if draws["rotor"][0] < d.p_rotor_failure:
        faults.append({"kind": "rotor_failure", "time_s": draws["rotor"][1], "rotor": rotor})
    if draws["sensor"][0] < d.p_sensor_fault:
        faults.append(
            {
                "kind": "sensor",
                "time_s": draws["sensor"][1],
                "velocity_noise_std_mps": vn,
                "gyro_noise_std_radps": gn,
                "velocity_bias_mps": vb,
                "gyro_bias_radps": gb,
            }
        )
    if draws["dropout"][0] < d.p_estimator_dropout:
        faults.append({"kind": "estimator_dropout", "time_s": draws["dropout"][1], "duration_s": dropout_s})
    return RunSpec(
        index=-1 if index is None else int(index),
        campaign_seed=-1 if campaign_seed is None else int(campaign_seed),
        mission_seed=mission_seed,
        mass_scale=mass,
        inertia_scale=inertia,
        drag_scale=drag,
        rot_drag_scale=rot_drag,
        baseline_gain_scale=gain,
        wind_mps=wind_mps,
        faults=faults,
        scenario=s,
        criteria=criteria or Criteria(),
    )


def _ball(rng, radius: float) -> list:
    v = rng.normal(size=3)
    n = np.linalg.norm(v)
    r = radius * rng.uniform() ** (1.0 / 3.0)
    return [float(x) for x in (v / n * r if n > 0 else np.zeros(3))]


# Runs per campaign (docs/limits.md): replay's index bound and run_campaign's.
MAX_RUNS = 100_000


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

    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or not lo <= int(value) <= hi:
        msg = f"{name} = {value!r:.80}: must be an integer in [{lo}, {hi}]"
        raise InvalidInputError(msg)
    return int(value)


def replay(
    seed: int,
    index: int,
    scenario=None,
    dispersion: Dispersion | None = None,
    criteria: Criteria | None = None,
) -> RunSpec:
    """The RunSpec of run ``index`` of the campaign with ``seed`` (without the others)."""
    seed = _check_int("seed", seed, 0, 2**63 - 1)
    index = _check_int("index", index, 0, MAX_RUNS - 1)
    s = _scenario(scenario)
    d = dispersion or Dispersion()
    if d.fault_window_s is None:
        d = dataclasses.replace(d, fault_window_s=_resolve_window(s, d))
    return _spec(seed, index, s, d, criteria)
