"""What the vehicle flew, as opposed to what the plans predicted (docs/mission.md):

    flown_power        battery power of the simulated flight: the C++ power model (eqs. 23-28,
                       ``urbanflight.power.required_power``) fed the simulated thrust vector
                       and the true airspeed at each log sample
    reference_samples  the flown reference (each plan over the interval it was in force) at the
                       log times: position, velocity, acceleration, attitude, yaw, yaw rate (ENU/FLU)

Pure functions of a MissionResult: safe to call from any thread.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from .. import power, rotation
from .._core import GRAVITY

__all__ = ["flown_power", "reference_samples"]

_G = GRAVITY  # gravity_enu() = [0, 0, -g] in the power model


class _Samples:
    """A trajectory-like view of logged samples for ``power.required_power``: the power model
    takes thrust = m (a - g - s) and airspeed = v - w; with s = 0, w = 0 and
    a = T_vec / m + g, v = v_flown - w_true it evaluates the simulated thrust and airspeed.
    Read-only after construction: safe to share across threads."""

    def __init__(self, t, velocity, acceleration):
        self.duration = float(t[-1])
        self._t, self._v, self._a = t, velocity, acceleration

    def sample(self, t):
        k = np.searchsorted(self._t, t)
        return SimpleNamespace(velocity=self._v[k], acceleration=self._a[k])


def flown_power(result, vehicle=None) -> dict:
    """{time, power_w, energy_wh (cumulative, trapezoid), thrust_n, airspeed_mps} of the
    simulated flight: total thrust along the body z axis (attitude from the logged Euler
    angles), airspeed = velocity - true wind at the vehicle."""
    log = result.log
    t = np.asarray(log["time"], dtype=float)
    if vehicle is None:
        from .run import build_vehicle

        vehicle = build_vehicle(result.scenario)
    euler = np.asarray(log["euler"], dtype=float)
    r = (
        np.asarray(rotation.rotation_from_euler(euler))
        if euler.ndim == 1
        else np.array([rotation.rotation_from_euler(e) for e in euler])
    )
    thrust_vec = r[:, :, 2] * np.asarray(log["thrust_n"], dtype=float)[:, None]
    acc = thrust_vec / vehicle.mass_kg + np.array([0.0, 0.0, -_G])
    va = np.asarray(log["velocity"], dtype=float) - np.asarray(log["wind_true"], dtype=float)
    prof = power.required_power(_Samples(t, va, acc), vehicle, disturbance=None, t=t)
    p = np.asarray(prof.power_w, dtype=float)
    e = np.concatenate([[0.0], np.cumsum(0.5 * (p[1:] + p[:-1]) * np.diff(t))]) / 3600.0
    return {
        "time": t,
        "power_w": p,
        "energy_wh": e,
        "thrust_n": np.asarray(prof.thrust_n),
        "airspeed_mps": np.asarray(prof.airspeed_mps),
    }


def reference_samples(result, t=None) -> dict:
    """The reference the controller followed at times t (default the log's): each plan over
    [t0_s, next plan's t0_s), clamped to its duration (the goal hover after the last)."""
    t = np.asarray(result.log["time"] if t is None else t, dtype=float)
    out = {k: np.zeros((len(t), 3)) for k in ("position_m", "velocity_mps", "acceleration_mps2")}
    out["quaternion"] = np.tile([1.0, 0.0, 0.0, 0.0], (len(t), 1))
    out["yaw_rad"] = np.zeros(len(t))
    out["yaw_rate_radps"] = np.zeros(len(t))
    plans = result.plans
    for k, rec in enumerate(plans):
        lo = rec.t0_s if k > 0 else -np.inf
        hi = plans[k + 1].t0_s if k + 1 < len(plans) else np.inf
        m = (t >= lo - 1e-9) & (t < hi - 1e-9)
        if not np.any(m):
            continue
        tl = np.clip(t[m] - rec.t0_s, 0.0, rec.trajectory.duration)
        s = rec.trajectory.sample(tl)
        beyond = (t[m] - rec.t0_s) > rec.trajectory.duration
        out["position_m"][m] = s.position
        vel, acc = np.array(s.velocity, dtype=float), np.array(s.acceleration, dtype=float)
        vel[beyond] = 0.0
        acc[beyond] = 0.0
        out["velocity_mps"][m] = vel
        out["acceleration_mps2"][m] = acc
        e, w = np.asarray(s.euler), np.asarray(s.body_rate)
        out["quaternion"][m] = s.quaternion
        out["yaw_rad"][m] = e[:, 2]
        # d(yaw)/dt = (sin(roll) w_y + cos(roll) w_z) / cos(pitch): the last row of H, eq. (34).
        rate = (np.sin(e[:, 0]) * w[:, 1] + np.cos(e[:, 0]) * w[:, 2]) / np.cos(e[:, 1])
        out["yaw_rate_radps"][m] = np.where(beyond, 0.0, rate)
    return out
