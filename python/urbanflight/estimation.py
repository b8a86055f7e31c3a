"""Estimation (paper Section VII; docs/control.md): the predictor-based drag/wind
estimator and the estimate it produces, which the planner and the power model consume.

- ``DragEstimator(vehicle, dt_s, ...)``: one ``step(...)`` per control step.
- ``DisturbanceEstimate``: drag and wind with their first derivatives, extrapolated
  linearly in forward time (Remark IV.1).
- ``as_disturbance(x)``: the one conversion of a disturbance argument (None, an estimate,
  a dict of its fields or an object with them) that ``plan`` and ``required_power`` use;
  the C++ constructor checks the values and names the field.
"""

from __future__ import annotations

from typing import Any

from ._core import DisturbanceEstimate, InvalidInputError
from ._core.control import DragEstimator

__all__ = ["DISTURBANCE_FIELDS", "DisturbanceEstimate", "DragEstimator", "as_disturbance"]

# The fields of a DisturbanceEstimate, in the constructor's order.
DISTURBANCE_FIELDS = (
    "time_s",
    "drag_accel_mps2",
    "drag_accel_rate_mps3",
    "wind_mps",
    "wind_rate_mps2",
    "air_angular_velocity_radps",
    "air_angular_velocity_rate_radps2",
    "drag_coeff_per_m",
    "drag_model_ref_mps2",
)


def as_disturbance(disturbance: Any = None) -> DisturbanceEstimate:
    """A DisturbanceEstimate from None (still air), an estimate (returned as is), a dict of
    its fields or any object with some of them as attributes (missing ones are zero).
    Raises InvalidInputError naming the field ("disturbance.wind_mps: ...")."""
    if disturbance is None:
        return DisturbanceEstimate()
    if isinstance(disturbance, DisturbanceEstimate):
        return disturbance
    if isinstance(disturbance, dict):
        unknown = [k for k in disturbance if k not in DISTURBANCE_FIELDS]
        if unknown:
            msg = f"disturbance: unknown field {unknown[0]!r:.60}; expected {DISTURBANCE_FIELDS}"
            raise InvalidInputError(msg)
        kwargs = {k: v for k, v in disturbance.items() if v is not None}
    else:
        kwargs = {
            k: getattr(disturbance, k)
            for k in DISTURBANCE_FIELDS
            if getattr(disturbance, k, None) is not None
        }
        if not kwargs:
            msg = (
                f"disturbance: must be a DisturbanceEstimate, a dict of its fields or an object with "
                f"them ({', '.join(DISTURBANCE_FIELDS)}), got {disturbance!r:.60}"
            )
            raise InvalidInputError(msg)
    return DisturbanceEstimate(**kwargs)
