"""Rigid-body multirotor dynamics (paper eqs. 1-2; docs/dynamics.md): ``Multirotor``
integrates the vehicle with first-order rotors, rotor drag and the gyroscopic term in a
wind field, ground contact included. ``GRAVITY`` is the C++ core's standard gravity [m/s^2];
``body_drag_accel`` the C++ quadratic body-axis drag acceleration (Section III.B) that the
estimator's model, the closed loop and the mission's plan check share."""

from __future__ import annotations

from ._core import GRAVITY, Multirotor, MultirotorOutputs, MultirotorState, body_drag_accel

__all__ = ["GRAVITY", "Multirotor", "MultirotorOutputs", "MultirotorState", "body_drag_accel"]
