"""Minimum-time coordinated-turn trajectories (paper Section IV; docs/planner.md).

Usage:
    traj = urbanflight.plan([[0, 0, 10], [50, 0, 10], [50, 40, 10]])
    s = traj.sample(np.linspace(0, traj.duration, 500))
    s.position, s.euler, s.thrust ...
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from . import _core
from ._core.planning import PlannerLimits, PlannerOptions, StartState, with_drag_model
from .estimation import DisturbanceEstimate, as_disturbance
from .vehicles import s1000

__all__ = [
    "DisturbanceEstimate",
    "PlannerLimits",
    "PlannerOptions",
    "Samples",
    "StartState",
    "Trajectory",
    "plan",
    "with_drag_model",
]

_InvalidInputError = _core.InvalidInputError


def _from_mapping(cls, value, name):
    """A class instance from an instance, a dict of its fields, or None."""
    if value is None or isinstance(value, cls):
        return value
    if isinstance(value, dict):
        obj = cls()
        for k, v in value.items():
            if not isinstance(k, str) or not hasattr(obj, k):
                msg = f"{name}: unknown field {k!r}"
                raise _InvalidInputError(msg)
            try:
                setattr(obj, k, v)
            except _InvalidInputError:
                raise
            except (TypeError, ValueError, OverflowError, AttributeError) as exc:
                msg = f"{name}.{k} = {v!r:.60}: {exc}"
                raise _InvalidInputError(msg) from None
        return obj
    msg = f"{name}: must be a {cls.__name__} or a dict of its fields"
    raise _InvalidInputError(msg)


@dataclass(frozen=True)
class Samples:
    """Trajectory samples: arrays with one row per time."""

    time: np.ndarray
    position: np.ndarray  # (N, 3) m, ENU
    velocity: np.ndarray  # (N, 3) m/s
    acceleration: np.ndarray  # (N, 3) m/s^2
    jerk: np.ndarray  # (N, 3) m/s^3
    euler: np.ndarray  # (N, 3) roll, pitch, yaw [rad], ZYX
    body_rate: np.ndarray  # (N, 3) rad/s, FLU
    air_body_rate: np.ndarray  # (N, 3) rad/s, relative to the air's rotation (eq. 11)
    quaternion: np.ndarray  # (N, 4) w, x, y, z (world_q_body)
    thrust: np.ndarray  # (N,) mass-normalised thrust, m/s^2
    segment: np.ndarray  # (N,) segment index

    def __getitem__(self, key: str) -> np.ndarray:
        return getattr(self, key)


class Trajectory:
    """A planned trajectory (wraps the C++ storage)."""

    __slots__ = ("_core",)

    def __init__(self, core: Any):
        self._core = core

    @property
    def duration(self) -> float:
        return self._core.duration

    @property
    def segments(self) -> list:
        """Segments: dicts with kind ('straight', 'turn', 'hover_yaw', 'lateral_correction'),
        t0, t1 [s] and start, end [m]."""
        return self._core.segments

    @property
    def waypoints(self) -> list:
        """Points passed, in time order: dicts with position, time, source_index and kind
        ('start', 'original', 'turn_entry' P-, 'turn_exit' P+, 'join')."""
        return self._core.waypoints

    @property
    def skipped(self) -> list:
        """Corner points the turns cut (and an original start the vehicle was not at)."""
        return self._core.skipped

    @property
    def diagnostics(self) -> dict:
        """What plan() did (C++ PlannerDiagnostics): attempts (route builds), turn_retries,
        leg_retries, clearance_retries, compute_time_s (C++ wall time) and bindings (the
        PlannerLimits field used most on each segment, with options explain_bindings=True;
        else None)."""
        return self._core.diagnostics

    def sample(self, t) -> Samples:
        """Samples at a float or an array of times [s] (clamped to [0, duration])."""
        try:
            times = np.atleast_1d(np.asarray(t, dtype=float))
        except (TypeError, ValueError, OverflowError):
            msg = f"t = {t!r:.60}: must be a float or an array of floats"
            raise _InvalidInputError(msg) from None
        return Samples(**self._core.sample(times))

    def __repr__(self) -> str:
        return f"Trajectory(duration={self.duration:.3f} s, segments={len(self.segments)})"


def _start_state(start) -> StartState | None:
    if start is None or isinstance(start, StartState):
        return start
    if isinstance(start, dict):
        s = StartState()
        names = {
            "position": "position_m",
            "velocity": "velocity_mps",
            "acceleration": "acceleration_mps2",
            "yaw": "yaw_rad",
        }
        for k, v in start.items():
            field = names.get(k, k)
            if not hasattr(s, field):
                msg = f"start: unknown field {k!r}"
                raise _InvalidInputError(msg)
            try:
                setattr(s, field, np.asarray(v, dtype=float) if field != "yaw_rad" else float(v))
            except (TypeError, ValueError, RuntimeError) as e:
                msg = f"start.{field}: {e}"
                raise _InvalidInputError(msg) from None
        return s
    msg = "start: must be a StartState or a dict with position/velocity/acceleration/yaw"
    raise _InvalidInputError(msg)


def _obstacle_callables(obstacles):
    """(triangle_free, point_free, segment_free, box_free) of an obstacle argument."""
    if obstacles is None:
        return None, None, None, None
    if callable(obstacles) and not hasattr(obstacles, "triangle_free"):
        return obstacles, None, None, None
    tri = getattr(obstacles, "triangle_free", None)
    pt = getattr(obstacles, "point_free", None)
    seg = getattr(obstacles, "segment_free", None)
    box = getattr(obstacles, "box_free", None)
    if tri is None and pt is None and seg is None and box is None:
        msg = (
            "obstacles: must be a callable triangle_free(a, b, c) -> bool or an object with "
            "triangle_free(a, b, c), point_free(p), segment_free(a, b) and box_free(lo, hi)"
        )
        raise _InvalidInputError(msg)
    return tri, pt, seg, box


def plan(
    waypoints,
    vehicle=None,
    limits=None,
    start=None,
    disturbance=None,
    obstacles: Callable | None = None,
    options=None,
) -> Trajectory:
    """Plan a minimum-time trajectory with coordinated turns through `waypoints` (N x 3, ENU).

    vehicle: VehicleParams (default: the S1000, ``urbanflight.vehicles.s1000()``), used for
    the limits unless `limits` (a PlannerLimits or a dict of its fields) is given: then
    ``PlannerLimits.from_vehicle(vehicle)``, the vehicle's limits less a reserve of control
    authority for the tracking controller (docs/planner.md, "Defaults that track").
    start: StartState or dict (position, velocity, acceleration, yaw); default: at rest at
    the first waypoint facing the first leg (``StartState.facing``). disturbance: None, a
    DisturbanceEstimate, a dict of its fields or an object with them (``as_disturbance``).
    obstacles: an OccupancyMap (queried in C++: the points, the corner triangles and the whole
    trajectory, by swept tests, must be free of the inflated buildings; a blocked leg raises
    InfeasibleError "clearance: ..." naming it, docs/planner.md), a callable triangle_free(a, b, c) -> bool, or an object with
    triangle_free(a, b, c) and/or point_free(p), and optionally segment_free(a, b) (exact: the
    closed segment meets no obstacle) with box_free(lo, hi) (conservative: the axis-aligned box
    holds none). With segment_free and box_free the whole trajectory is proven clear by the same
    swept tests as for an OccupancyMap; without them only the corner triangles and the points
    are checked. Raises InvalidInputError or InfeasibleError.

    Thread safety: safe to call from several threads at once (each thread plans in its own
    planner). Calling plan() from inside an obstacle callback of a plan() on the same thread
    raises InvalidInputError (re-entrant planning is refused); a KeyboardInterrupt raised in
    a callback propagates as KeyboardInterrupt.
    """
    # Every default is a module-level object built once (read only: passed by const
    # reference to C++, never handed out), so the common call builds nothing in Python.
    if limits is None:
        if vehicle is not None:
            limits = PlannerLimits.from_vehicle(vehicle)
        else:
            limits = _DEFAULT_LIMITS[0] if _DEFAULT_LIMITS else _default_limits()
    elif not isinstance(limits, PlannerLimits):
        limits = _from_mapping(PlannerLimits, limits, "limits")
    if options is None:
        options = _DEFAULT_OPTIONS
    elif not isinstance(options, PlannerOptions):
        options = _from_mapping(PlannerOptions, options, "options")
    disturbance = _NO_DISTURBANCE if disturbance is None else as_disturbance(disturbance)
    if start is not None:
        start = _start_state(start)
    if obstacles is None:
        return Trajectory(_core_plan(waypoints, limits, options, start, disturbance))
    if isinstance(obstacles, _core.OccupancyMap):
        # Queried in C++ directly (no Python call per corner triangle).
        return Trajectory(_core_plan(waypoints, limits, options, start, disturbance, None, None, obstacles))
    tri, pt, seg, box = _obstacle_callables(obstacles)
    return Trajectory(_core_plan(waypoints, limits, options, start, disturbance, tri, pt, None, seg, box))


_core_plan = _core.planning.plan
_DEFAULT_OPTIONS = PlannerOptions()
_NO_DISTURBANCE = DisturbanceEstimate()  # still air (as_disturbance(None)), built once


_DEFAULT_LIMITS: list = []  # [PlannerLimits.from_vehicle(s1000())] once built


def _default_limits() -> PlannerLimits:
    """PlannerLimits.from_vehicle(s1000()), built on the first plan() without vehicle and limits
    and kept in _DEFAULT_LIMITS (building both on every call would be most of its Python
    overhead; a list read costs less than an lru_cache call). Only read (passed by const
    reference to C++), never handed out. Building it twice from two threads is harmless."""
    if not _DEFAULT_LIMITS:
        _DEFAULT_LIMITS.append(PlannerLimits.from_vehicle(s1000()))
    return _DEFAULT_LIMITS[0]
