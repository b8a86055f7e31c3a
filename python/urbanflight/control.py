"""Tracking control in closed loop: ``track(trajectory, ...)`` flies any
trajectory-like object (``.duration`` and ``.sample(t_array)`` returning
``position``, ``velocity``, ``acceleration``, ``jerk`` as (N, 3) arrays, and
optionally ``euler``) through the 1 kHz C++ loop: multirotor, drag estimator,
position loop, baseline PID (+ adaptive augmentation) and control allocation.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field

import numpy as np

from . import _core, vehicles
from ._core import MAX_ROTORS, InvalidInputError, VehicleParams
from ._core import control as _control
from ._core.control import AdaptiveAugmentation, BaselineController

# The estimator has its own module (urbanflight.estimation); kept here too, where it was.
from .estimation import DragEstimator

__all__ = ["AdaptiveAugmentation", "BaselineController", "DragEstimator", "TrackingResult", "track"]


@dataclass
class TrackingResult:
    """Time series (numpy arrays, one row per 1 kHz sample) and metrics of a run."""

    time: np.ndarray
    position: np.ndarray
    reference_position: np.ndarray
    velocity: np.ndarray
    euler: np.ndarray
    euler_command: np.ndarray
    thrust_n: np.ndarray
    rotor_thrust_n: np.ndarray
    drag_force_true_n: np.ndarray
    drag_force_hat_n: np.ndarray
    drag_torque_true_nm: np.ndarray
    drag_torque_hat_nm: np.ndarray
    wind_true: np.ndarray
    wind_hat: np.ndarray
    air_angular_velocity_true: np.ndarray
    air_angular_velocity_hat: np.ndarray
    altitude_gains: np.ndarray
    attitude_kp: np.ndarray
    attitude_ki: np.ndarray
    attitude_kd: np.ndarray
    # Confidence of the gain estimates (docs/control.md, "Gain identification"): one
    # standard deviation per gain, same units and shape as the estimate, and (N, 4) flags
    # [altitude, roll, pitch, yaw] set once the recorded data meets the rank condition.
    altitude_gains_std: np.ndarray
    attitude_kp_std: np.ndarray
    attitude_ki_std: np.ndarray
    attitude_kd_std: np.ndarray
    gains_identified: np.ndarray
    saturated: np.ndarray  # allocation saturated at that step
    wind_observable: np.ndarray  # (N, 3): wind observable on each body axis
    # (N, 3): air angular velocity observable on each body axis (the air-relative rate is
    # not small there); elsewhere air_angular_velocity_hat holds its last value.
    air_rate_observable: np.ndarray
    rms_position_error_m: float
    max_position_error_m: float
    max_tilt_rad: float
    rms_euler_error_rad: float
    saturated_fraction: float
    controller: str = field(default="adaptive")


def _yaw_from(samples, velocity: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    euler = _get(samples, "euler")
    if euler is not None:
        yaw = np.unwrap(np.asarray(euler, dtype=float).reshape(-1, 3)[:, 2])
    else:
        # Yaw along the horizontal velocity (no side-slip); held where the vehicle is slow.
        yaw = np.zeros(len(velocity))
        last = 0.0
        for i, v in enumerate(velocity):
            if np.hypot(v[0], v[1]) > 0.2:
                last = float(np.arctan2(v[1], v[0]))
            yaw[i] = last
        yaw = np.unwrap(yaw)
    yaw_rate = np.gradient(yaw, edge_order=1) if len(yaw) > 1 else np.zeros_like(yaw)
    return yaw, yaw_rate


def _get(samples, name):
    if isinstance(samples, dict):
        return samples.get(name)
    return getattr(samples, name, None)


# The largest time step of a track() run (the simulator's RK4 bound, docs/limits.md); a
# small one is bounded by MAX_TRACK_STEPS below.
MAX_DT_S = 0.05


def _number(value, name: str) -> float:
    """The binding layer's scalar converter (InvalidInputError naming the field and value)."""
    return _core._to_double(value, name)


def _integer(value, name: str, lo: int, hi: int) -> int:
    return _core._to_int(value, name, lo, hi)


# Resource bounds of track() (docs/limits.md): control steps per run (1 h at 1 kHz) and
# logged samples; a longer run logs every k-th step (k = ceil(steps / MAX_TRACK_LOG_SAMPLES)),
# so the log's memory stays under MAX_TRACK_LOG_SAMPLES rows whatever the duration.
MAX_TRACK_STEPS = 3_600_000
MAX_TRACK_LOG_SAMPLES = 600_000
# Reference table rows: a run of more steps tabulates the reference every k-th step
# (k = ceil(steps / MAX_TRACK_REFERENCE_SAMPLES)) and the closed loop interpolates it
# linearly in between (TabulatedReference), so its memory is bounded too.
MAX_TRACK_REFERENCE_SAMPLES = 600_000
_SAMPLE_CHUNK = 65_536  # reference samples per trajectory.sample call (bounds the temporaries)


def track(
    trajectory,
    vehicle=None,
    wind=None,
    controller: str = "adaptive",
    baseline_gain_scale: float = 1.0,
    seed: int = 0,
    dt_s: float = 0.001,
    failed_rotor: int | None = None,
    log_every: int | None = None,
    mcap=None,
) -> TrackingResult:
    """Fly ``trajectory`` in closed loop and return a :class:`TrackingResult`.

    vehicle: a VehicleParams (default: the S1000 octocopter). wind: any
    urbanflight wind field or None. controller: "adaptive" (baseline +
    augmentation + drag estimate) or "baseline" (the autopilot PID alone).
    baseline_gain_scale: the autopilot's true gains as a multiple of nominal.
    log_every: log one sample per log_every steps (default: every step, or as few
    as keep the log within MAX_TRACK_LOG_SAMPLES rows); the metrics always use every
    step. At most MAX_TRACK_STEPS steps (duration / dt_s); beyond
    MAX_TRACK_REFERENCE_SAMPLES steps the reference is tabulated every k-th step and
    interpolated linearly (docs/limits.md). dt_s in (0, MAX_DT_S].
    mcap: a path: also write the run there as flight.mcap for Foxglove / PlotJuggler
    (``mission.mcap_log.write_tracking_mcap``: the topics and schemas of ``urbanflight fly``,
    100 Hz; the buildings of an UrbanWind's city).

    Thread safety: safe to call from several threads. A stateful wind field (Dryden, or a
    Sum holding one) is reset at the start of the run and locked for the whole run, so
    runs sharing one field serialise and each gives the sequential result.
    """

    if vehicle is None:
        vehicle = vehicles.s1000()
    elif not isinstance(vehicle, VehicleParams):
        msg = f"vehicle: must be an urbanflight.VehicleParams, got {vehicle!r:.60}"
        raise InvalidInputError(msg)
    if (
        trajectory is None
        or not hasattr(trajectory, "duration")
        or not callable(getattr(trajectory, "sample", None))
    ):
        msg = f"trajectory: must have .duration and .sample(t) (e.g. an urbanflight.Trajectory), got {trajectory!r:.60}"
        raise InvalidInputError(msg)
    # controller and baseline_gain_scale are checked in C++ (tracking_params_for).
    if mcap is not None and not isinstance(mcap, (str, os.PathLike)):
        msg = f"mcap = {mcap!r:.60}: must be a file path (str or os.PathLike) or None"
        raise InvalidInputError(msg)
    seed = _integer(seed, "seed", 0, 2**31 - 1)
    if failed_rotor is not None:
        failed_rotor = _integer(failed_rotor, "failed_rotor", 0, MAX_ROTORS - 1)
    duration = _number(trajectory.duration, "trajectory.duration")
    if not np.isfinite(duration) or duration <= 0.0:
        msg = f"trajectory.duration = {duration}: must be finite and > 0"
        raise InvalidInputError(msg)
    dt_s = _number(dt_s, "dt_s")
    if not np.isfinite(dt_s) or not 0.0 < dt_s <= MAX_DT_S:
        msg = f"dt_s = {dt_s}: must be in (0, {MAX_DT_S}] s"
        raise InvalidInputError(msg)
    steps = duration / dt_s
    if not steps <= MAX_TRACK_STEPS:  # checked before anything is allocated
        msg = (
            f"dt_s = {dt_s}: trajectory.duration {duration:g} s / dt_s = {steps:.3g} steps, "
            f"more than the limit of {MAX_TRACK_STEPS}"
        )
        raise InvalidInputError(msg)
    n = int(np.floor(steps + 1e-9)) + 1
    if log_every is None:
        log_every = max(1, -(-n // MAX_TRACK_LOG_SAMPLES))
    elif (
        isinstance(log_every, bool) or not isinstance(log_every, (int, np.integer)) or not 1 <= log_every <= n
    ):
        msg = f"log_every = {log_every!r:.40}: must be an integer in [1, {n}]"
        raise InvalidInputError(msg)
    elif -(-n // int(log_every)) > MAX_TRACK_LOG_SAMPLES:
        msg = (
            f"log_every = {log_every}: {-(-n // int(log_every))} logged samples, more than "
            f"the limit of {MAX_TRACK_LOG_SAMPLES}"
        )
        raise InvalidInputError(msg)
    ref_every = max(1, -(-(n - 1) // MAX_TRACK_REFERENCE_SAMPLES))
    ref_dt = ref_every * dt_s
    m = -(-(n - 1) // ref_every) + 1  # rows: the table covers the whole duration
    arrays = {name: np.empty((m, 3)) for name in ("position", "velocity", "acceleration", "jerk")}
    euler_yaw = None
    # Sampled in chunks into the preallocated tables: no second copy of the reference.
    for i0 in range(0, m, _SAMPLE_CHUNK):
        i1 = min(m, i0 + _SAMPLE_CHUNK)
        t = np.minimum(np.arange(i0, i1) * ref_dt, duration)
        s = trajectory.sample(t)
        for name, a in arrays.items():
            v = _get(s, name)
            if v is not None:
                try:
                    a[i0:i1] = np.asarray(v, dtype=float).reshape(i1 - i0, 3)
                except (TypeError, ValueError) as exc:
                    msg = f"trajectory.sample(t).{name}: must be ({i1 - i0}, 3) numbers ({exc})"
                    raise InvalidInputError(msg) from None
            elif name == "jerk":
                a[i0:i1] = 0.0
            else:
                msg = f"trajectory.sample(t).{name}: missing"
                raise InvalidInputError(msg)
        e = _get(s, "euler")
        if e is not None:
            if euler_yaw is None:
                euler_yaw = np.empty(m)
            euler_yaw[i0:i1] = np.asarray(e, dtype=float).reshape(-1, 3)[:, 2]
    for name, a in arrays.items():
        if not np.all(np.isfinite(a)):
            msg = f"trajectory.sample(t).{name}: must be finite"
            raise InvalidInputError(msg)
    yaw, yaw_rate = _yaw_from(
        {"euler": None if euler_yaw is None else np.column_stack([np.zeros(m), np.zeros(m), euler_yaw])},
        arrays["velocity"],
    )
    yaw_rate = yaw_rate / ref_dt
    d = _control.run_tracking(
        vehicle,
        wind,
        controller,
        baseline_gain_scale,
        int(seed),
        float(dt_s),
        float(ref_dt),
        arrays["position"],
        arrays["velocity"],
        arrays["acceleration"],
        arrays["jerk"],
        np.ascontiguousarray(yaw),
        np.ascontiguousarray(yaw_rate),
        -1 if failed_rotor is None else int(failed_rotor),
        int(log_every),
    )
    result = TrackingResult(controller=controller, **d)
    if mcap is not None:
        from .mission.mcap_log import write_tracking_mcap

        write_tracking_mcap(
            result, os.fspath(mcap), trajectory=trajectory, vehicle=vehicle, city=getattr(wind, "city", None)
        )
    return result
