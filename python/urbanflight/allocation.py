"""Control allocation (docs/allocation.md): total thrust and body torques to rotor
thrusts for any rotor layout, roll/pitch before thrust before yaw under saturation,
failed rotors. The C++ ``ControlAllocator`` is exposed as is; ``max_balanced_thrust_n``
is the largest torque-free total thrust the active rotors give (what a mission derates
its thrust limit to after a rotor failure)."""

from __future__ import annotations

from ._core import MAX_ROTORS, AllocationResult, ControlAllocator

__all__ = ["MAX_ROTORS", "AllocationResult", "ControlAllocator"]
