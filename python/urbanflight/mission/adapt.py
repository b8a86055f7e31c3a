"""The mission's drag-aware planning disturbance and its one retry policy (docs/mission.md,
"Drag at the planned air velocity").

The planner models the drag at its own planned air velocity (docs/planner.md, "Drag at the
planned air velocity"): the disturbance carries the drag coefficients per unit mass and the
estimated wind, and the estimate's drag at the vehicle's current state is the model's value
there plus a constant residual (``with_drag_model``). This module builds that disturbance
from the estimator's, with the drag-coefficient margin, and keeps one policy: a plan that
the planner refuses is made again at a lower cruise speed.
"""

from __future__ import annotations

import math

import numpy as np

from .._core import Error
from ..planning import DisturbanceEstimate, PlannerLimits, PlannerOptions, plan, with_drag_model

__all__ = [
    "drag_coeff_per_m",
    "drag_disturbance",
    "margin_wind",
    "plan_with_speed_fallback",
    "start_margin_limits",
]

# The planner's check margin (PlannerOptions.limit_margin, 2 %): limits are checked that far inside.
_LIMIT_MARGIN = float(PlannerOptions().limit_margin)


def drag_coeff_per_m(vehicle) -> np.ndarray:
    """c_D / m per body axis (1/m): the vehicle's nominal drag coefficients over its mass."""
    return np.asarray(vehicle.drag_coeff_n_per_mps2, dtype=float) / float(vehicle.mass_kg)


def margin_wind(wind_mps, velocity_mps, k: float) -> np.ndarray:
    """The wind that explains the *measured* drag with k x the nominal coefficient.

    The estimator measures the drag s at the vehicle's velocity v0 and recovers the wind
    from it with the nominal c, so only c (v0 - w_hat)^2 is known, not c and w_hat apart.
    With k c the air velocity that explains the same s is (v0 - w_hat) / sqrt(k) (per body
    axis; the same factor on every axis commutes with the rotation):
        w_k = v0 - (v0 - w_hat) / sqrt(k).
    Along an axis the drag predicted at v is then that of the air speed sqrt(k) (v - v0) +
    v_a0: for k > 1 more drag above the current air speed (a headwind leg), the worst case
    over c in [c / k, k c]; at v0 the same."""
    if not (math.isfinite(k) and k > 0.0):
        msg = f"drag coefficient margin k = {k!r}: must be finite and > 0"
        raise ValueError(msg)
    v0 = np.asarray(velocity_mps, dtype=float)
    return v0 - (v0 - np.asarray(wind_mps, dtype=float)) / math.sqrt(k)


def drag_disturbance(
    dist: DisturbanceEstimate, vehicle, start, velocity_mps=None, coeff_margin: float = 1.0
) -> DisturbanceEstimate:
    """`dist` with the vehicle's drag model for the planner: coefficients coeff_margin x c / m,
    the wind that explains the measured drag with them (margin_wind at velocity_mps, the
    velocity the estimate was made at; None: the start's), and the reference at the start
    state (with_drag_model: the planned drag there is dist's)."""
    v0 = np.asarray(start.velocity_mps if velocity_mps is None else velocity_mps, dtype=float)
    d = DisturbanceEstimate(
        time_s=dist.time_s,
        drag_accel_mps2=np.asarray(dist.drag_accel_mps2),
        drag_accel_rate_mps3=np.asarray(dist.drag_accel_rate_mps3),
        wind_mps=margin_wind(dist.wind_mps, v0, coeff_margin),
        wind_rate_mps2=np.asarray(dist.wind_rate_mps2),
        air_angular_velocity_radps=np.asarray(dist.air_angular_velocity_radps),
        air_angular_velocity_rate_radps2=np.asarray(dist.air_angular_velocity_rate_radps2),
    )
    return with_drag_model(
        d,
        coeff_margin * drag_coeff_per_m(vehicle),
        v0,
        np.asarray(start.acceleration_mps2),
        float(start.yaw_rad),
    )


def plan_with_speed_fallback(
    waypoints,
    limits: PlannerLimits,
    obstacles,
    start,
    disturbance,
    *,
    min_speed_mps: float,
    attempts: int = 3,
):
    """plan() with `limits`; when the planner refuses, again with 70 % of the cruise speed
    (not below min_speed_mps), at most `attempts` plans in all. The planner already caps
    each leg's speed where the modelled drag leaves too little thrust authority; this
    covers what that cap misses (a turn or a start the drag makes infeasible at speed).
    Raises the last refusal."""
    lim = limits.copy()
    last = None
    for _ in range(max(1, attempts)):
        try:
            return plan(waypoints, limits=lim, obstacles=obstacles, start=start, disturbance=disturbance)
        except Error as exc:
            last = exc
            if "clearance: " in str(exc) or lim.max_speed_mps <= min_speed_mps + 1e-9:
                break
            lim = lim.copy()
            lim.max_speed_mps = max(min_speed_mps, 0.7 * lim.max_speed_mps)
    raise last


def start_margin_limits(limits: PlannerLimits, refusal: Exception, vehicle_max_tilt_rad: float):
    """`limits` with the tilt limit raised so that the planner's check bound, (1 - limit_margin)
    x max_tilt_rad, is the given max_tilt_rad itself (not above the vehicle's own tilt limit),
    when `refusal` is the start's own check: "max_tilt_rad: hover under the drag estimate
    needs ..." (the drag at the start state alone needs more tilt than the check bound). The
    plan then never asks for more tilt than the configured limit; only the planner's 2 %
    check margin is spent. None for any other refusal, or when nothing can be raised."""
    msg = str(refusal)
    if not msg.startswith("max_tilt_rad: hover under the drag estimate"):
        return None
    tilt = min(limits.max_tilt_rad / (1.0 - _LIMIT_MARGIN), float(vehicle_max_tilt_rad))
    if not tilt > limits.max_tilt_rad:
        return None
    lim = limits.copy()
    lim.max_tilt_rad = tilt
    return lim
