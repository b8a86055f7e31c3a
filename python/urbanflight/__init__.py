"""urbanflight: minimum-time coordinated-turn trajectories, required power and
adaptive tracking control for multirotors flying in urban wind.

The numerical core is C++ (Eigen) in ``urbanflight._core``; this package is the
user-facing layer: presets, wind fields, the simulator, scenarios and plots.
"""
from . import _core
from ._core import (
    OccupancyMap,
    RouteSearchResult,
    find_route,
    AllocationResult,
    ControlAllocator,
    Error,
    InfeasibleError,
    InvalidInputError,
    Multirotor,
    MultirotorOutputs,
    MultirotorState,
    NotConvergedError,
    NumericalError,
    VehicleParams,
)
from . import control, frames, io, planning, power, rotation, vehicles, wind
from .control import TrackingResult, track
from .planning import DisturbanceEstimate, PlannerLimits, StartState, Trajectory, plan
from .power import required_power
from .wind import City

__version__ = "0.1.0"

__all__ = [
    "Error",
    "InvalidInputError",
    "InfeasibleError",
    "NotConvergedError",
    "NumericalError",
    "VehicleParams",
    "ControlAllocator",
    "AllocationResult",
    "Multirotor",
    "MultirotorState",
    "MultirotorOutputs",
    "City",
    "OccupancyMap",
    "RouteSearchResult",
    "find_route",
    "rotation",
    "frames",
    "vehicles",
    "wind",
    "io",
    "power",
    "required_power",
    "control",
    "track",
    "TrackingResult",
    "planning",
    "plan",
    "Trajectory",
    "PlannerLimits",
    "StartState",
    "DisturbanceEstimate",
]
