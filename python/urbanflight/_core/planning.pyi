"""
Trajectory planner (docs/planner.md)
"""
from __future__ import annotations
import numpy
import numpy.typing
import typing
import urbanflight._core
__all__: list[str] = ['CoreTrajectory', 'PlannerLimits', 'PlannerOptions', 'StartState', 'plan', 'with_drag_model']
class PlannerLimits:
    """
    Planner limits (units in the names)
    """
    @staticmethod
    def from_vehicle(vehicle: typing.Any, *, tilt_reserve_rad: typing.Any = 0.17453292519943295, thrust_fraction: typing.Any = 0.7, rate_fraction: typing.Any = 0.8, max_speed_mps: typing.Any = 9.0) -> PlannerLimits:
        """
        Limits from a vehicle (validated first: InvalidInputError naming the field), less a reserve of
        control authority for the tracking controller (docs/planner.md, "Defaults that track"):
        max_tilt = vehicle tilt - tilt_reserve_rad, max_thrust = thrust_fraction x the rotors' total,
        body rate, roll acceleration, yaw rate and yaw acceleration x rate_fraction, speed cap
        max_speed_mps. tilt_reserve_rad=0, thrust_fraction=1, rate_fraction=1, max_speed_mps=15 give the
        vehicle's own limits.
        """
    def __copy__(self) -> PlannerLimits:
        ...
    def __deepcopy__(self, memo: typing.Any) -> PlannerLimits:
        ...
    def __init__(self) -> None:
        ...
    def copy(self) -> PlannerLimits:
        """
        A copy (every field)
        """
    def validate(self) -> None:
        ...
    @property
    def max_accel_mps2(self) -> float:
        ...
    @max_accel_mps2.setter
    def max_accel_mps2(self, arg1: typing.Any) -> None:
        ...
    @property
    def max_body_rate_radps(self) -> float:
        ...
    @max_body_rate_radps.setter
    def max_body_rate_radps(self, arg1: typing.Any) -> None:
        ...
    @property
    def max_jerk_mps3(self) -> float:
        ...
    @max_jerk_mps3.setter
    def max_jerk_mps3(self, arg1: typing.Any) -> None:
        ...
    @property
    def max_roll_accel_radps2(self) -> float:
        ...
    @max_roll_accel_radps2.setter
    def max_roll_accel_radps2(self, arg1: typing.Any) -> None:
        ...
    @property
    def max_speed_mps(self) -> float:
        ...
    @max_speed_mps.setter
    def max_speed_mps(self, arg1: typing.Any) -> None:
        ...
    @property
    def max_thrust_mps2(self) -> float:
        ...
    @max_thrust_mps2.setter
    def max_thrust_mps2(self, arg1: typing.Any) -> None:
        ...
    @property
    def max_tilt_rad(self) -> float:
        ...
    @max_tilt_rad.setter
    def max_tilt_rad(self, arg1: typing.Any) -> None:
        ...
    @property
    def max_yaw_accel_radps2(self) -> float:
        ...
    @max_yaw_accel_radps2.setter
    def max_yaw_accel_radps2(self, arg1: typing.Any) -> None:
        ...
    @property
    def max_yaw_rate_radps(self) -> float:
        ...
    @max_yaw_rate_radps.setter
    def max_yaw_rate_radps(self, arg1: typing.Any) -> None:
        ...
    @property
    def min_thrust_mps2(self) -> float:
        ...
    @min_thrust_mps2.setter
    def min_thrust_mps2(self, arg1: typing.Any) -> None:
        ...
class PlannerOptions:
    """
    Planner tuning (margins, thresholds)
    """
    def __init__(self) -> None:
        ...
    @property
    def corner_fraction(self) -> float:
        ...
    @corner_fraction.setter
    def corner_fraction(self, arg1: typing.Any) -> None:
        ...
    @property
    def explain_bindings(self) -> bool:
        ...
    @explain_bindings.setter
    def explain_bindings(self, arg1: typing.Any) -> None:
        ...
    @property
    def limit_margin(self) -> float:
        ...
    @limit_margin.setter
    def limit_margin(self, arg1: typing.Any) -> None:
        ...
    @property
    def max_turn_angle_rad(self) -> float:
        ...
    @max_turn_angle_rad.setter
    def max_turn_angle_rad(self, arg1: typing.Any) -> None:
        ...
    @property
    def time_tolerance(self) -> float:
        ...
    @time_tolerance.setter
    def time_tolerance(self, arg1: typing.Any) -> None:
        ...
    @property
    def use_scurve(self) -> bool:
        ...
    @use_scurve.setter
    def use_scurve(self, arg1: typing.Any) -> None:
        ...
    @property
    def vertical_cone_rad(self) -> float:
        ...
    @vertical_cone_rad.setter
    def vertical_cone_rad(self, arg1: typing.Any) -> None:
        ...
class StartState:
    """
    Start state (ENU); may be moving and off-track
    """
    @staticmethod
    def facing(position: typing.Any, next: typing.Any) -> StartState:
        """
        At rest at position facing the horizontal direction to next (yaw 0 when next is straight above or below): the start plan() uses when none is given
        """
    def __init__(self) -> None:
        ...
    @property
    def acceleration_mps2(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @acceleration_mps2.setter
    def acceleration_mps2(self, arg1: typing.Any) -> None:
        ...
    @property
    def position_m(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @position_m.setter
    def position_m(self, arg1: typing.Any) -> None:
        ...
    @property
    def velocity_mps(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @velocity_mps.setter
    def velocity_mps(self, arg1: typing.Any) -> None:
        ...
    @property
    def yaw_rad(self) -> float:
        ...
    @yaw_rad.setter
    def yaw_rad(self, arg1: typing.Any) -> None:
        ...
class CoreTrajectory:
    """
    Planned trajectory (C++ storage)
    """
    def sample(self, arg0: typing.Any) -> dict:
        ...
    @property
    def diagnostics(self) -> dict:
        ...
    @property
    def duration(self) -> float:
        ...
    @property
    def segments(self) -> list:
        ...
    @property
    def skipped(self) -> list:
        ...
    @property
    def waypoints(self) -> list:
        ...
def plan(waypoints: typing.Any, limits: PlannerLimits, options: PlannerOptions, start: typing.Any, disturbance: urbanflight._core.DisturbanceEstimate, triangle_free: typing.Any = None, point_free: typing.Any = None, occupancy: typing.Any = None, segment_free: typing.Any = None, box_free: typing.Any = None) -> CoreTrajectory:
    """
    Plan through waypoints (N x 3, ENU); raises InvalidInputError / InfeasibleError
    """
def with_drag_model(disturbance: urbanflight._core.DisturbanceEstimate, drag_coeff_per_m: typing.Any, velocity_mps: typing.Any, acceleration_mps2: typing.Any, yaw_rad: typing.Any) -> urbanflight._core.DisturbanceEstimate:
    """
    The disturbance with the drag model c = drag_coeff_per_m (c_D / m per body axis, 1/m) and its reference at the state it was estimated at (velocity, acceleration, yaw): the planner's drag there is the estimate's (docs/planner.md, "Drag at the planned air velocity")
    """
