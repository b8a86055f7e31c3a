"""
Vehicle presets (docs/vehicles.md)
"""
from __future__ import annotations
import typing
import urbanflight._core
__all__: list[str] = ['hexacopter', 'quadrotor', 's1000']
def hexacopter() -> urbanflight._core.VehicleParams:
    ...
def quadrotor() -> urbanflight._core.VehicleParams:
    ...
def s1000(takeoff_mass_kg: typing.SupportsFloat | typing.SupportsIndex = 9.5) -> urbanflight._core.VehicleParams:
    ...
