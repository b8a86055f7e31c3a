"""urbanflight: minimum-time coordinated-turn trajectories, required power and
adaptive tracking control for multirotors flying in urban wind.

The numerical core is C++ (Eigen) in ``urbanflight._core``; this package is the
user-facing layer: presets, wind fields, the simulator, scenarios and plots.
"""

from __future__ import annotations

# One module per concern (RotorPy's layout); the names the README and docs use are
# re-exported here.
from . import _core as _core  # the compiled core, as urbanflight._core
from . import (
    allocation,
    control,
    dynamics,
    environment,
    estimation,
    frames,
    io,
    planning,
    power,
    rotation,
    vehicles,
    wind,
)
from ._core import (
    Error,
    InfeasibleError,
    InvalidInputError,
    NotConvergedError,
    NumericalError,
    VehicleParams,
)
from .allocation import AllocationResult, ControlAllocator
from .control import TrackingResult, track
from .dynamics import Multirotor, MultirotorOutputs, MultirotorState
from .environment import City, OccupancyMap, RouteSearchResult, find_route
from .planning import DisturbanceEstimate, PlannerLimits, StartState, Trajectory, plan
from .power import required_power

__version__ = "0.1.0"

__all__ = [
    "AllocationResult",
    "City",
    "ControlAllocator",
    "DisturbanceEstimate",
    "Error",
    "InfeasibleError",
    "InvalidInputError",
    "Multirotor",
    "MultirotorOutputs",
    "MultirotorState",
    "NotConvergedError",
    "NumericalError",
    "OccupancyMap",
    "PlannerLimits",
    "RouteSearchResult",
    "StartState",
    "TrackingResult",
    "Trajectory",
    "VehicleParams",
    "allocation",
    "control",
    "dynamics",
    "environment",
    "estimation",
    "find_route",
    "frames",
    "io",
    "plan",
    "planning",
    "power",
    "required_power",
    "rotation",
    "track",
    "vehicles",
    "wind",
]
