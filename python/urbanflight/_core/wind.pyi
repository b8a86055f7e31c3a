"""
Wind fields: velocity, its time derivative, air angular velocity
"""
from __future__ import annotations
import numpy
import numpy.typing
import typing
import urbanflight._core
__all__: list[str] = ['Constant', 'Dryden', 'Grid', 'Sum', 'Urban', 'WindField']
class WindField:
    """
    Base of every wind field.
    
    Thread safety: every field is safe to share across threads. Constant, Urban and Grid are immutable; Dryden (stateful) and a Sum holding one serialise concurrent calls on a per-field lock.
    """
    def angular_velocity(self, t: typing.Any, position: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        air angular velocity curl(w)/2 [rad/s], ENU
        """
    def reset(self) -> None:
        """
        Back to the state at t = 0
        """
    def velocity(self, t: typing.Any, position: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        wind velocity [m/s], ENU; (3,) or (N, 3)
        """
    def velocity_rate(self, t: typing.Any, position: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        local time derivative of the wind [m/s^2], ENU
        """
class Constant(WindField):
    """
    Uniform steady wind
    """
    def __init__(self, velocity: typing.Any = None, angular_velocity: typing.Any = None) -> None:
        ...
class Dryden(WindField):
    """
    MIL-F-8785C Dryden gusts (gust only, no mean).
    
    Thread safety: safe to share across threads. The field is stateful (its gust history advances with time); every call takes the field's own lock, so concurrent calls serialise and give the result of some sequential order. A run that flies through a shared field (track, Multirotor, mission ClosedLoop) holds the lock for the whole call, so runs in several threads through one field give the sequential result each; give each thread its own Dryden to run them in parallel.
    """
    def __init__(self, altitude_m: typing.Any = 30.0, wind_speed_20ft_mps: typing.Any = 7.7167, mean_wind_mps: typing.Any = None, sigma_mps: typing.Any = None, length_scale_m: typing.Any = None, airspeed_floor_mps: typing.Any = 1.0, seed: typing.Any = 0, dt_s: typing.Any = 0.001) -> None:
        ...
    def advance(self, t: typing.Any, position: typing.Any, observer_velocity: typing.Any) -> None:
        """
        generate the gust grid up to t for an observer with this inertial velocity
        """
    @property
    def airspeed_mps(self) -> float:
        ...
    @property
    def dt_s(self) -> float:
        ...
    @property
    def length_scale_m(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @property
    def sigma_mps(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
class Urban(WindField):
    """
    Analytic urban wind over a City; no arguments: the calibrated default city field
    """
    def __init__(self, city: typing.Any = None, **kwargs) -> None:
        ...
    @property
    def city(self) -> urbanflight._core.City:
        ...
    @property
    def params(self) -> dict:
        ...
class Grid(WindField):
    """
    Steady wind on a rectilinear grid; u, v, w shaped (len(x), len(y), len(z))
    """
    @staticmethod
    def from_npz(path):
        """
        Grid from an .npz holding arrays x, y, z (1-D) and u, v, w shaped (nx, ny, nz).
        """
    def __init__(self, x: typing.Any, y: typing.Any, z: typing.Any, u: typing.Any, v: typing.Any, w: typing.Any) -> None:
        ...
    @property
    def shape(self) -> tuple[int, int, int]:
        ...
class Sum(WindField):
    """
    Sum of up to 8 wind fields; sums nest at most 8 deep with at most 64 fields in the tree (docs/limits.md).
    
    Thread safety: as its fields (a call locks every Dryden field in the tree).
    """
    def __init__(self, *args) -> None:
        ...
    @property
    def fields(self) -> tuple:
        ...
