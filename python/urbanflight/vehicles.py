"""Vehicle presets (sources and estimates: docs/vehicles.md)."""

from __future__ import annotations

from ._core import VehicleParams
from ._core import presets as _presets

__all__ = ["VehicleParams", "hexacopter", "quadrotor", "s1000"]


def s1000(takeoff_mass_kg: float = 9.5) -> VehicleParams:
    """DJI S1000 octocopter (the paper's vehicle) at the given takeoff mass."""
    p = _presets.s1000(float(takeoff_mass_kg))
    p.validate()
    return p


def hexacopter() -> VehicleParams:
    """A generic 550-class hexacopter."""
    return _presets.hexacopter()


def quadrotor() -> VehicleParams:
    """Crazyflie 2.0 with RotorPy 3.0's parameters (for cross-checks against RotorPy)."""
    return _presets.quadrotor()
