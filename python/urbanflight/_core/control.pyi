"""
Estimation, baseline PID, adaptive augmentation, closed loop
"""
from __future__ import annotations
import numpy
import numpy.typing
import typing
import urbanflight._core
__all__: list[str] = ['AdaptiveAugmentation', 'BaselineController', 'DragEstimator', 'run_tracking']
class DragEstimator:
    """
    Predictor-based drag/wind estimator (Section VII).
    
    Thread safety: safe to share across threads; step() holds the GIL (it is microseconds long), so concurrent calls serialise.
    """
    def __init__(self, vehicle: typing.Any, dt_s: typing.Any = 0.001, natural_freq_radps: typing.Any = 12.0, damping: typing.Any = 0.9, rotational_natural_freq_radps: typing.Any = 15.0, rotational_damping: typing.Any = 0.9) -> None:
        ...
    def reset(self, velocity: typing.Any = None, body_rate: typing.Any = None) -> None:
        ...
    def step(self, velocity: typing.Any, quaternion: typing.Any, body_rate: typing.Any, thrust_n: typing.Any, torque_nm: typing.Any, rotor_speed_sum_radps: typing.Any = 0.0, air_velocity_body: typing.Any = None) -> dict:
        """
        One estimator step; returns the estimate (ENU) as a dict
        """
class BaselineController:
    """
    PID altitude and attitude autopilot.
    
    Thread safety: safe to share across threads; step() holds the GIL, so concurrent calls serialise.
    """
    def __init__(self, vehicle: typing.Any, gain_scale: typing.Any = 1.0, dt_s: typing.Any = 0.001) -> None:
        ...
    def reset(self) -> None:
        ...
    def step(self, altitude_error_m: typing.Any, vertical_speed_error_mps: typing.Any, euler_error_rad: typing.Any, euler_rate_error_radps: typing.Any, saturated: typing.Any = False) -> tuple[float, typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]]:
        """
        Returns (thrust acceleration u_z,bl [m/s^2], torque [N m])
        """
class AdaptiveAugmentation:
    """
    Corrected eqs. (29)-(41).
    
    Thread safety: safe to share across threads; step() holds the GIL, so concurrent calls serialise.
    """
    def __init__(self, vehicle: typing.Any, dt_s: typing.Any = 0.001) -> None:
        ...
    def reset(self) -> None:
        ...
    def step(self, altitude_error_m: typing.Any, vertical_speed_error_mps: typing.Any, vertical_accel_com_mps2: typing.Any, baseline_feedforward_mps2: typing.Any, drag_accel_z_mps2: typing.Any, euler_rad: typing.Any, euler_error_rad: typing.Any, euler_com_rate_radps: typing.Any, euler_com_accel_radps2: typing.Any, body_rate_radps: typing.Any, drag_angular_accel_radps2: typing.Any, rotor_speed_sum_radps: typing.Any = 0.0, saturated: typing.Any = False) -> dict:
        ...
def run_tracking(vehicle: urbanflight._core.VehicleParams, wind: typing.Any, controller: typing.Any, baseline_gain_scale: typing.Any, seed: typing.SupportsInt | typing.SupportsIndex, dt_s: typing.SupportsFloat | typing.SupportsIndex, reference_dt_s: typing.SupportsFloat | typing.SupportsIndex, position: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], velocity: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], acceleration: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], jerk: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], yaw: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], yaw_rate: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], failed_rotor: typing.SupportsInt | typing.SupportsIndex = -1, log_every: typing.SupportsInt | typing.SupportsIndex = 1) -> dict:
    ...
