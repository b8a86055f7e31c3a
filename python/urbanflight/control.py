"""Tracking control in closed loop: ``track(trajectory, ...)`` flies any
trajectory-like object (``.duration`` and ``.sample(t_array)`` returning
``position``, ``velocity``, ``acceleration``, ``jerk`` as (N, 3) arrays, and
optionally ``euler``) through the 1 kHz C++ loop: multirotor, drag estimator,
position loop, baseline PID (+ adaptive augmentation) and control allocation.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ._core import InvalidInputError
from ._core import control as _control
from ._core.control import AdaptiveAugmentation, BaselineController, DragEstimator

__all__ = ["track", "TrackingResult", "DragEstimator", "BaselineController", "AdaptiveAugmentation"]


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
    saturated: np.ndarray          # allocation saturated at that step
    wind_observable: np.ndarray    # (N, 3): wind observable on each body axis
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


# Bounds of a track() call (docs/limits.md): the time step (the simulator's RK4 range) and the
# number of 1/dt_s samples, checked before the reference is sampled (a 3600 s flight at 1 kHz).
MIN_DT_S = 1e-5
MAX_DT_S = 0.05
MAX_TRACK_SAMPLES = 3_600_001


def _number(value, name: str) -> float:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise InvalidInputError(f"{name} = {value!r:.60}: must be a number")
    try:
        return float(value)
    except OverflowError:
        raise InvalidInputError(f"{name} = {value!r:.60}: must be a number within the range of a double") from None


def _integer(value, name: str, lo: int, hi: int) -> int:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)) or not lo <= value <= hi:
        raise InvalidInputError(f"{name} = {value!r:.60}: must be an integer in [{lo}, {hi}]")
    return int(value)


def _get(samples, name):
    if isinstance(samples, dict):
        return samples.get(name)
    return getattr(samples, name, None)


def track(trajectory, vehicle=None, wind=None, controller: str = "adaptive", baseline_gain_scale: float = 1.0,
          seed: int = 0, dt_s: float = 0.001, failed_rotor: int | None = None) -> TrackingResult:
    """Fly ``trajectory`` in closed loop and return a :class:`TrackingResult`.

    vehicle: a VehicleParams (default: the S1000 octocopter). wind: any
    urbanflight wind field or None. controller: "adaptive" (baseline +
    augmentation + drag estimate) or "baseline" (the autopilot PID alone).
    baseline_gain_scale: the autopilot's true gains as a multiple of nominal.
    dt_s in [MIN_DT_S, MAX_DT_S]; at most MAX_TRACK_SAMPLES steps (docs/limits.md).

    Thread safety: safe to call from several threads. A stateful wind field (Dryden, or a
    Sum holding one) is reset at the start of the run and locked for the whole run, so
    runs sharing one field serialise and each gives the sequential result.
    """
    from . import vehicles
    from ._core import VehicleParams

    if vehicle is None:
        vehicle = vehicles.s1000()
    elif not isinstance(vehicle, VehicleParams):
        raise InvalidInputError(f"vehicle: must be an urbanflight.VehicleParams, got {vehicle!r:.60}")
    if trajectory is None or not hasattr(trajectory, "duration") or not callable(getattr(trajectory, "sample", None)):
        raise InvalidInputError(
            f"trajectory: must have .duration and .sample(t) (e.g. an urbanflight.Trajectory), got {trajectory!r:.60}")
    if controller not in ("adaptive", "baseline"):
        raise InvalidInputError(f"controller = {controller!r:.60}: must be 'adaptive' or 'baseline'")
    baseline_gain_scale = _number(baseline_gain_scale, "baseline_gain_scale")
    seed = _integer(seed, "seed", 0, 2**31 - 1)
    if failed_rotor is not None:
        failed_rotor = _integer(failed_rotor, "failed_rotor", 0, 11)
    duration = _number(trajectory.duration, "trajectory.duration")
    if not np.isfinite(duration) or duration <= 0.0:
        raise InvalidInputError(f"trajectory.duration = {duration}: must be finite and > 0")
    dt_s = _number(dt_s, "dt_s")
    if not np.isfinite(dt_s) or not MIN_DT_S <= dt_s <= MAX_DT_S:
        raise InvalidInputError(f"dt_s = {dt_s}: must be in [{MIN_DT_S}, {MAX_DT_S}] s")
    n_samples = math.floor(duration / dt_s + 1e-9) + 1
    if n_samples > MAX_TRACK_SAMPLES:
        raise InvalidInputError(
            f"dt_s = {dt_s}: trajectory.duration / dt_s gives {n_samples} samples, at most {MAX_TRACK_SAMPLES}")
    n = int(n_samples)
    t = np.minimum(np.arange(n) * dt_s, duration)
    s = trajectory.sample(t)
    arrays = {}
    for name in ("position", "velocity", "acceleration", "jerk"):
        a = _get(s, name)
        if a is None:
            if name == "jerk":
                a = np.zeros((n, 3))
            else:
                raise InvalidInputError(f"trajectory.sample(t).{name}: missing")
        try:
            a = np.ascontiguousarray(np.asarray(a, dtype=float).reshape(n, 3))
        except (TypeError, ValueError) as exc:
            raise InvalidInputError(f"trajectory.sample(t).{name}: must be ({n}, 3) numbers ({exc})") from None
        if not np.all(np.isfinite(a)):
            raise InvalidInputError(f"trajectory.sample(t).{name}: must be finite")
        arrays[name] = a
    yaw, yaw_rate = _yaw_from(s, arrays["velocity"])
    yaw_rate = yaw_rate / dt_s
    d = _control.run_tracking(vehicle, wind, controller, float(baseline_gain_scale), int(seed), float(dt_s),
                              float(dt_s), arrays["position"], arrays["velocity"], arrays["acceleration"],
                              arrays["jerk"], np.ascontiguousarray(yaw), np.ascontiguousarray(yaw_rate),
                              -1 if failed_rotor is None else int(failed_rotor))
    return TrackingResult(controller=controller, **d)
