"""
urbanflight C++ core (Eigen) exposed to Python
"""
from __future__ import annotations
import numpy
import numpy.typing
import typing
from urbanflight import Error
from urbanflight import InfeasibleError
from urbanflight import InvalidInputError
from urbanflight import NotConvergedError
from urbanflight import NumericalError
from . import rotation
from . import presets
from . import wind
from . import planning
from . import power
from . import control
from . import mission
__all__: list[str] = ['AllocationResult', 'City', 'ControlAllocator', 'DisturbanceEstimate', 'Error', 'GRAVITY', 'InfeasibleError', 'InvalidInputError', 'MAX_ROTORS', 'Multirotor', 'MultirotorOutputs', 'MultirotorState', 'NotConvergedError', 'NumericalError', 'OccupancyMap', 'RouteSearchResult', 'VehicleParams', 'body_drag_accel', 'control', 'default_city', 'find_route', 'mission', 'planning', 'power', 'presets', 'rotation', 'wind']
class DisturbanceEstimate:
    """
    Drag/wind estimate with first derivatives, extrapolated linearly in forward time (Remark IV.1); ENU, mass-normalised drag
    """
    def __init__(self, time_s: typing.Any = 0.0, drag_accel_mps2: typing.Any = None, drag_accel_rate_mps3: typing.Any = None, wind_mps: typing.Any = None, wind_rate_mps2: typing.Any = None, air_angular_velocity_radps: typing.Any = None, air_angular_velocity_rate_radps2: typing.Any = None, drag_coeff_per_m: typing.Any = None, drag_model_ref_mps2: typing.Any = None) -> None:
        ...
    def air_angular_velocity_at(self, tau_s: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    def drag_accel_at(self, tau_s: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    def drag_model_accel(self, velocity_mps: typing.Any, world_R_body: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"], tau_s: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        The drag model m(v, R, tau) = R (-c o u |u|), u = R^T (v - wind_at(tau)) (ENU, m/s^2)
        """
    def validate(self) -> None:
        ...
    def wind_at(self, tau_s: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @property
    def air_angular_velocity_radps(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @air_angular_velocity_radps.setter
    def air_angular_velocity_radps(self, arg1: typing.Any) -> None:
        ...
    @property
    def air_angular_velocity_rate_radps2(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @air_angular_velocity_rate_radps2.setter
    def air_angular_velocity_rate_radps2(self, arg1: typing.Any) -> None:
        ...
    @property
    def drag_accel_mps2(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @drag_accel_mps2.setter
    def drag_accel_mps2(self, arg1: typing.Any) -> None:
        ...
    @property
    def drag_accel_rate_mps3(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @drag_accel_rate_mps3.setter
    def drag_accel_rate_mps3(self, arg1: typing.Any) -> None:
        ...
    @property
    def drag_coeff_per_m(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @drag_coeff_per_m.setter
    def drag_coeff_per_m(self, arg1: typing.Any) -> None:
        ...
    @property
    def drag_model_ref_mps2(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @drag_model_ref_mps2.setter
    def drag_model_ref_mps2(self, arg1: typing.Any) -> None:
        ...
    @property
    def has_drag_model(self) -> bool:
        """
        drag_coeff_per_m is not zero: the planner models the drag at its planned air velocity
        """
    @property
    def time_s(self) -> float:
        ...
    @time_s.setter
    def time_s(self, arg1: typing.Any) -> None:
        ...
    @property
    def wind_mps(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @wind_mps.setter
    def wind_mps(self, arg1: typing.Any) -> None:
        ...
    @property
    def wind_rate_mps2(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @wind_rate_mps2.setter
    def wind_rate_mps2(self, arg1: typing.Any) -> None:
        ...
class VehicleParams:
    """
    Vehicle model parameters (units in the names; docs/vehicles.md).
    
    Thread safety: a plain value; safe to read from several threads, not to modify while another thread uses it.
    """
    def __copy__(self) -> VehicleParams:
        ...
    def __deepcopy__(self, arg0: dict) -> VehicleParams:
        ...
    def __init__(self) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def allocation_matrix(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        B with [f_T, tau_x, tau_y, tau_z] = B f
        """
    def copy(self) -> VehicleParams:
        ...
    def hover_rotor_thrust_n(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    def set_rotors(self, positions_m: typing.Any, spin: typing.Any, radius_m: typing.Any) -> None:
        """
        Replace the rotor layout: positions (n, 3) in FLU, spin +1/-1, disc radius
        """
    def validate(self) -> None:
        """
        Raise InvalidInputError naming the first wrong field
        """
    @property
    def drag_coeff_n_per_mps2(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @drag_coeff_n_per_mps2.setter
    def drag_coeff_n_per_mps2(self, arg1: typing.Any) -> None:
        ...
    @property
    def inertia_kgm2(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
        ...
    @inertia_kgm2.setter
    def inertia_kgm2(self, arg1: typing.Any) -> None:
        ...
    @property
    def mass_kg(self) -> float:
        ...
    @mass_kg.setter
    def mass_kg(self, arg1: typing.Any) -> None:
        ...
    @property
    def max_angular_accel_radps2(self) -> float:
        ...
    @max_angular_accel_radps2.setter
    def max_angular_accel_radps2(self, arg1: typing.Any) -> None:
        ...
    @property
    def max_body_rate_radps(self) -> float:
        ...
    @max_body_rate_radps.setter
    def max_body_rate_radps(self, arg1: typing.Any) -> None:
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
    def motor_time_constant_s(self) -> float:
        ...
    @motor_time_constant_s.setter
    def motor_time_constant_s(self, arg1: typing.Any) -> None:
        ...
    @property
    def rot_drag_coeff_nm_per_radps2(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @rot_drag_coeff_nm_per_radps2.setter
    def rot_drag_coeff_nm_per_radps2(self, arg1: typing.Any) -> None:
        ...
    @property
    def rotor_count(self) -> int:
        ...
    @property
    def rotor_inertia_kgm2(self) -> float:
        ...
    @rotor_inertia_kgm2.setter
    def rotor_inertia_kgm2(self, arg1: typing.Any) -> None:
        ...
    @property
    def rotor_positions_m(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
        ...
    @property
    def rotor_radius_m(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def rotor_spin(self) -> typing.Annotated[numpy.typing.NDArray[numpy.int32], "[m, 1]"]:
        ...
    @property
    def rotor_thrust_max_n(self) -> float:
        ...
    @rotor_thrust_max_n.setter
    def rotor_thrust_max_n(self, arg1: typing.Any) -> None:
        ...
    @property
    def rotor_thrust_min_n(self) -> float:
        ...
    @rotor_thrust_min_n.setter
    def rotor_thrust_min_n(self, arg1: typing.Any) -> None:
        ...
    @property
    def thrust_coeff_n_per_radps2(self) -> float:
        ...
    @thrust_coeff_n_per_radps2.setter
    def thrust_coeff_n_per_radps2(self, arg1: typing.Any) -> None:
        ...
    @property
    def torque_coeff_nm_per_radps2(self) -> float:
        ...
    @torque_coeff_nm_per_radps2.setter
    def torque_coeff_nm_per_radps2(self, arg1: typing.Any) -> None:
        ...
class City:
    """
    Box and extruded-polygon buildings on flat ground (z = 0), ENU.
    
    Thread safety: immutable after construction (queries only read it); safe to share across threads.
    """
    def __init__(self, buildings: typing.Any = None, polygons: typing.Any = None) -> None:
        """
        buildings: (M, 5) array [cx, cy, hx, hy, height] in m (boxes); polygons: list of dicts {outer: (K, 2), holes: [(K, 2), ...], height_m, min_height_m} (extruded polygons, ENU m)
        """
    def __len__(self) -> int:
        ...
    def contains(self, points: typing.Any, margin_m: typing.Any = 0.0) -> typing.Any:
        """
        inside a building grown by margin_m; bool or (N,) bools
        """
    def distance_to_nearest_building(self, position_m: typing.Any) -> float:
        ...
    def height_at(self, x_m: typing.Any, y_m: typing.Any) -> float:
        ...
    @property
    def bounds(self) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"], float]:
        """
        (min_xy_m, max_xy_m, max_height_m)
        """
    @property
    def buildings(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (M, 5) array [cx, cy, hx, hy, height] in m; a polygon's axis-aligned bounding box
        """
    @property
    def footprints(self) -> list:
        """
        every building as {outer, holes, height_m, min_height_m, is_polygon} (a box as its 4 corners)
        """
class OccupancyMap:
    """
    2.5-D inflated height map of a City for route search and obstacle queries.
    
    Thread safety: immutable after construction; safe to share across threads (plan() and find_route() read it with the GIL released).
    """
    def __init__(self, city: typing.Any, resolution_m: typing.Any = 2.0, inflation_m: typing.Any = 3.0, ground_clearance_m: typing.Any = 3.0, ceiling_m: typing.Any = 120.0, map_margin_m: typing.Any = 30.0) -> None:
        ...
    def occupied(self, points: typing.Any) -> typing.Any:
        """
        True where blocked; a bool for (3,), an (N,) array for (N, 3)
        """
    def segment_free(self, a: typing.Any, b: typing.Any) -> bool:
        ...
    def triangle_free(self, a: typing.Any, b: typing.Any, c: typing.Any) -> bool:
        ...
    @property
    def heights_m(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        inflated obstacle tops, indexed [ix, iy]
        """
    @property
    def inflation_m(self) -> float:
        ...
    @property
    def max_xy_m(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        ...
    @property
    def min_xy_m(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        ...
    @property
    def resolution_m(self) -> float:
        ...
class RouteSearchResult:
    """
    A* lattice path and its pruned waypoints
    """
    @property
    def expansions(self) -> int:
        ...
    @property
    def pruned_length_m(self) -> float:
        ...
    @property
    def raw_length_m(self) -> float:
        ...
    @property
    def raw_path(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
        ...
    @property
    def waypoints(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
        ...
class MultirotorState:
    """
    Snapshot of the rigid-body state
    """
    @property
    def body_rate(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        FLU, rad/s
        """
    @property
    def euler(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        [roll pitch yaw], rad (ZYX)
        """
    @property
    def position(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        ENU, m
        """
    @property
    def quaternion(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 1]"]:
        """
        world_q_body [w x y z]
        """
    @property
    def rotation(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
        """
        world_R_body
        """
    @property
    def rotor_thrust_n(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def time(self) -> float:
        """
        s
        """
    @property
    def velocity(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        ENU, m/s
        """
class MultirotorOutputs:
    """
    Truth at the start of the last step
    """
    @property
    def acceleration(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @property
    def drag_force_n(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @property
    def drag_torque_nm(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @property
    def gyro_torque_nm(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @property
    def rotor_torque_nm(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @property
    def total_thrust_n(self) -> float:
        ...
    @property
    def wind_angular_velocity(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @property
    def wind_velocity(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
class Multirotor:
    """
    6-DOF multirotor simulator (RK4, eqs. (1)-(2)).
    
    Thread safety: safe to share across threads. Every call takes the simulator's own lock (and that of its wind field if the field is stateful), so concurrent steps serialise: 8 threads stepping one simulator end where the same steps made one after another end. Separate simulators run in parallel.
    """
    def __init__(self, vehicle: typing.Any, wind: typing.Any = None, dt_s: typing.Any = 0.001) -> None:
        ...
    def reset(self, position: typing.Any, velocity: typing.Any = None, euler: typing.Any = None, body_rate: typing.Any = None, rotor_thrust_n: typing.Any = None) -> None:
        ...
    def step(self, rotor_thrust_cmd_n: typing.Any, steps: typing.Any = 1) -> None:
        ...
    @property
    def dt_s(self) -> float:
        ...
    @property
    def hover_thrust_n(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def outputs(self) -> MultirotorOutputs:
        ...
    @property
    def state(self) -> MultirotorState:
        ...
    @property
    def vehicle(self) -> VehicleParams:
        ...
    @property
    def wind(self) -> typing.Any:
        ...
class AllocationResult:
    """
    Rotor thrusts and what part of the wrench they make
    """
    @property
    def allocated(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 1]"]:
        """
        [f_T, tau_x, tau_y, tau_z] produced
        """
    @property
    def roll_pitch_scale(self) -> float:
        ...
    @property
    def rotor_thrust_n(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def saturated(self) -> bool:
        ...
    @property
    def unallocated(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 1]"]:
        """
        commanded minus produced
        """
    @property
    def yaw_controllable(self) -> bool:
        ...
    @property
    def yaw_scale(self) -> float:
        ...
class ControlAllocator:
    """
    Wrench to rotor thrusts; roll/pitch > thrust > yaw under saturation.
    
    Thread safety: safe to share across threads; every call holds the GIL (microseconds), so concurrent calls serialise.
    """
    def __init__(self, vehicle: typing.Any) -> None:
        ...
    def set_rotor_failed(self, rotor: typing.Any, failed: typing.Any = True) -> bool:
        """
        Returns False when the remaining rotors cannot produce yaw torque (yaw is given up)
        """
    def step(self, thrust_n: typing.Any, torque_nm: typing.Any) -> AllocationResult:
        ...
    @property
    def active_rotor_count(self) -> int:
        ...
    @property
    def max_balanced_thrust_n(self) -> float:
        """
        Largest total thrust [N] with zero roll and pitch torque (and zero yaw torque while yaw is controllable) along the allocator's collective direction over the active rotors
        """
    @property
    def yaw_controllable(self) -> bool:
        """
        False when the active rotors cannot produce yaw torque
        """
def _to_double(value: typing.Any, field: str) -> float:
    ...
def _to_int(value: typing.Any, field: str, lo: typing.SupportsInt | typing.SupportsIndex, hi: typing.SupportsInt | typing.SupportsIndex) -> int:
    ...
def body_drag_accel(coeff_over_mass_per_m: typing.Any, wind_mps: typing.Any, velocity_mps: typing.Any, quaternion: typing.Any) -> typing.Any:
    """
    Quadratic body-axis drag acceleration s = R (-(c / m) o v_a |v_a|), v_a = R^T (v - w) [m/s^2, ENU] (Section III.B): (3,) for a (3,) velocity and (4,) quaternion, (N, 3) for (N, 3) and (N, 4)
    """
def default_city() -> City:
    """
    The deterministic ~400 m x 400 m test city (docs/wind.md)
    """
def find_route(map: typing.Any, start: typing.Any, goal: typing.Any, resolution_m: typing.Any = 4.0, vertical_resolution_m: typing.Any = 4.0, clearance_weight: typing.Any = 2.0, clearance_radius_m: typing.Any = 12.0) -> RouteSearchResult:
    """
    A* with a clearance cost from start to goal, then line-of-sight pruning
    """
GRAVITY: float = 9.80665
MAX_ROTORS: int = 12
