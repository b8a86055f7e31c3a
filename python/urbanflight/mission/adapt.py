"""Planning limits adapted to the estimated wind and drag at each (re)plan
(docs/mission.md, "Limits adapted to the wind").

The planner holds the disturbance estimate constant over a plan (the drag at the
vehicle's *current* air velocity). Drag grows with the square of the air speed, so
a plan made at hover in a 10 m/s wind, accelerating into it to 10 m/s, meets 4x
the drag it planned for and needs far more tilt than its limit: the Monte Carlo
runs that exceeded 45 deg did exactly that. Each plan is therefore checked against
the drag *at its own velocities* before it is flown:

    v_a^B(t) = R(t)^T (v(t) - w_hat)                       air velocity, body frame
    s(t)     = R(t) (-(c / m) o v_a^B |v_a^B|)             drag acceleration (Section III.B)
    f(t)     = a(t) - g - s(t)                              specific thrust the vehicle needs
    tilt(t)  = atan2(|f_xy|, f_z)

with R(t) the planned attitude, w_hat the estimator's wind and c, m the vehicle's
(nominal) drag coefficients and mass: the C++ ``body_drag_accel`` (urbanflight.dynamics),
the model the closed loop holds during a dropout and the estimator recovers the wind
with (so at the current air velocity the prediction equals the estimate). When the
predicted tilt exceeds ``max_tilt_with_drag_rad`` the plan is made again with a lower
tilt limit (by the excess of tan(tilt)) and, when the worst point is
drag-dominated (cruise), a lower cruise speed, up to ``max_iterations`` times.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._core import GRAVITY, Error, body_drag_accel
from ..planning import plan

__all__ = ["AdaptedPlan", "DragModel", "hover_tilt", "plan_adapted", "predicted_tilt"]

_G = np.array([0.0, 0.0, -GRAVITY])


@dataclass
class DragModel:
    """Drag per unit mass (c / m per body axis, 1/m) and the estimated wind (ENU)."""

    coeff_over_mass: np.ndarray
    wind_mps: np.ndarray

    @classmethod
    def from_vehicle(cls, vehicle, wind_mps) -> DragModel:
        c = np.asarray(vehicle.drag_coeff_n_per_mps2, dtype=float) / float(vehicle.mass_kg)
        return cls(coeff_over_mass=c, wind_mps=np.asarray(wind_mps, dtype=float))

    def with_coeff_margin(self, k: float, velocity_mps) -> DragModel:
        """The model with the coefficient k x c that still gives the *measured* drag at
        the current velocity: the estimator measures the drag acceleration s at the
        vehicle's velocity v0 and recovers the wind from it with the nominal c, so only
        c (v0 - w_hat)^2 is known, not c and w_hat apart. With k c the air velocity that
        explains the same s is (v0 - w_hat) / sqrt(k) (per body axis; the same factor on
        every axis commutes with the rotation), so the wind becomes
            w_k = v0 - (v0 - w_hat) / sqrt(k).
        Along an axis the predicted air speed at v is then sqrt(k) (v - v0) + v_a0: for
        k > 1 the drag predicted at speeds above the current air speed (a headwind
        leg) grows, the worst case over c in [c / k, k c]; at v0 it is unchanged."""
        if not (math.isfinite(k) and k > 0.0):
            msg = f"drag coefficient margin k = {k!r}: must be finite and > 0"
            raise ValueError(msg)
        v0 = np.asarray(velocity_mps, dtype=float)
        wind = v0 - (v0 - self.wind_mps) / math.sqrt(k)
        return DragModel(coeff_over_mass=self.coeff_over_mass * k, wind_mps=wind)


@dataclass
class AdaptedPlan:
    trajectory: object
    limits: object
    predicted_tilt_rad: float  # of the returned trajectory, with the drag at its velocities
    iterations: int  # plans made (1: the nominal limits were fine)
    adapted: bool  # the limits were lowered


def predicted_tilt(trajectory, drag: DragModel, dt_s: float = 0.05):
    """(max tilt [rad], tilt per sample, drag-only tilt per sample, speed per sample):
    the tilt the vehicle needs to fly `trajectory` with the drag at its velocities."""
    n = max(2, int(math.ceil(trajectory.duration / dt_s)) + 1)
    smp = trajectory.sample(np.linspace(0.0, trajectory.duration, n))
    s = body_drag_accel(drag.coeff_over_mass, drag.wind_mps, smp.velocity, smp.quaternion)
    f = np.asarray(smp.acceleration, dtype=float) - _G - s
    tilt = np.arctan2(np.linalg.norm(f[:, :2], axis=1), f[:, 2])
    f_drag = -_G - s
    tilt_drag = np.arctan2(np.linalg.norm(f_drag[:, :2], axis=1), f_drag[:, 2])
    return float(np.max(tilt)), tilt, tilt_drag, np.linalg.norm(np.asarray(smp.velocity), axis=1)


def hover_tilt(disturbance) -> float:
    """The tilt [rad] that holding the disturbance's drag at rest needs (what the planner
    checks first: a tilt limit below it makes every plan infeasible)."""
    s = np.zeros(3) if disturbance is None else np.asarray(disturbance.drag_accel_mps2, dtype=float)
    f = -_G - s
    return float(math.atan2(math.hypot(f[0], f[1]), f[2]))


def plan_adapted(
    waypoints,
    limits,
    obstacles,
    start,
    disturbance,
    drag: DragModel,
    *,
    max_tilt_with_drag_rad: float,
    min_tilt_rad: float,
    min_speed_mps: float,
    max_iterations: int = 8,
) -> AdaptedPlan:
    """Plan with `limits`, lowering the tilt limit and the cruise speed until the tilt
    predicted with the drag at the plan's velocities is within max_tilt_with_drag_rad
    (or the floors min_tilt_rad, min_speed_mps are reached), and return the plan that
    needs the least tilt.

    The tilt limit is never lowered below the tilt the held drag needs at rest plus
    3 deg (the planner rejects such limits). A lowered plan that fails is not the end:
    the tilt goes back half way to the last feasible limit and the speed is lowered.
    When the first plan fails (the held drag at a fast start needs more than the
    planner's tilt limit, e.g. a headwind leg with a larger drag coefficient than
    nominal) it is made once more with the tilt limit at max_tilt_with_drag_rad and
    70 % of the speed; raises what plan() raised when that fails too."""
    lim = limits.copy()
    try:
        traj = plan(waypoints, limits=lim, obstacles=obstacles, start=start, disturbance=disturbance)
    except Error:
        if lim.max_tilt_rad >= max_tilt_with_drag_rad:
            raise
        retry = lim.copy()
        retry.max_tilt_rad = max_tilt_with_drag_rad
        retry.max_speed_mps = max(min_speed_mps, 0.7 * lim.max_speed_mps)
        try:
            traj = plan(waypoints, limits=retry, obstacles=obstacles, start=start, disturbance=disturbance)
        except Error:
            pass
        else:
            lim = retry
        if lim is not retry:
            raise
    need, tilt, tilt_drag, speed = predicted_tilt(traj, drag)
    best = AdaptedPlan(traj, lim.copy(), need, 1, lim.max_tilt_rad != limits.max_tilt_rad)
    tan_target = math.tan(max_tilt_with_drag_rad)
    tilt_floor = max(min_tilt_rad, min(hover_tilt(disturbance) + math.radians(3.0), lim.max_tilt_rad))
    good_tilt = lim.max_tilt_rad
    for it in range(2, max_iterations + 1):
        if need <= max_tilt_with_drag_rad:
            break
        at_floor_tilt = lim.max_tilt_rad <= tilt_floor + 1e-9
        at_floor_speed = lim.max_speed_mps <= min_speed_mps + 1e-9
        if at_floor_tilt and at_floor_speed:
            break
        k = int(np.argmax(tilt))
        excess = math.tan(need) - tan_target
        lim.max_tilt_rad = max(tilt_floor, math.atan(max(math.tan(lim.max_tilt_rad) - excess, 0.0)))
        if tilt_drag[k] > 0.5 * max_tilt_with_drag_rad or at_floor_tilt:
            # The drag itself (cruise) takes most of the tilt: fly slower, air speed ~ v + |w|
            # (drag ~ air speed^2: a step of the square root of the excess ratio, 0.6 to 0.85).
            step = min(0.85, max(0.6, math.sqrt(tan_target / math.tan(need))))
            lim.max_speed_mps = max(min_speed_mps, min(lim.max_speed_mps, float(speed[k])) * step)
        try:
            traj = plan(waypoints, limits=lim, obstacles=obstacles, start=start, disturbance=disturbance)
        except Error:
            # Too low for this start (e.g. the deceleration from a fast start): back half
            # way to the last feasible tilt limit, keep the lower speed, try again.
            lim.max_tilt_rad = 0.5 * (lim.max_tilt_rad + good_tilt)
            tilt_floor = max(tilt_floor, lim.max_tilt_rad)
            best.iterations = it
            continue
        good_tilt = lim.max_tilt_rad
        need, tilt, tilt_drag, speed = predicted_tilt(traj, drag)
        if need < best.predicted_tilt_rad:
            best = AdaptedPlan(traj, lim.copy(), need, it, True)
        else:
            best.iterations = it
    return best
