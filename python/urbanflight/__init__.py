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
    Multirotor,
    MultirotorOutputs,
    MultirotorState,
    NotConvergedError,
    NumericalError,
    VehicleParams,
)
from . import rotation, vehicles, wind
from . import planning
from .planning import DisturbanceEstimate, PlannerLimits, StartState, Trajectory, plan

__version__ = "0.1.0"

__all__ = [
    "Error",
    "InvalidInputError",
    "InfeasibleError",
    "NotConvergedError",
    "NumericalError",
    "VehicleParams",
    "Multirotor",
    "MultirotorState",
    "MultirotorOutputs",
    "rotation",
    "vehicles",
    "wind",
    "planning",
    "plan",
    "Trajectory",
    "PlannerLimits",
    "StartState",
    "DisturbanceEstimate",
]
