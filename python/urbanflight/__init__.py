"""urbanflight: minimum-time coordinated-turn trajectories, required power and
adaptive tracking control for multirotors flying in urban wind.

The numerical core is C++ (Eigen) in ``urbanflight._core``; this package is the
user-facing layer: presets, wind fields, the simulator, scenarios and plots.
"""
from . import _core
from ._core import (
    Error,
    InfeasibleError,
    InvalidInputError,
    NotConvergedError,
    NumericalError,
    VehicleParams,
)
# One module per concern (RotorPy's layout); the names the README and docs use are
# re-exported here.
from . import allocation, control, dynamics, environment, estimation, frames, io, planning, power, rotation
from . import vehicles, wind
from .allocation import AllocationResult, ControlAllocator
from .control import TrackingResult, track
from .dynamics import Multirotor, MultirotorOutputs, MultirotorState
from .environment import City, OccupancyMap, RouteSearchResult, find_route
from .planning import DisturbanceEstimate, PlannerLimits, StartState, Trajectory, plan
from .power import required_power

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
    "allocation",
    "dynamics",
    "environment",
    "estimation",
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
