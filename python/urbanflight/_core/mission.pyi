"""
Closed loop for the urban mission (docs/mission.md)
"""
from __future__ import annotations
import numpy
import numpy.typing
import typing
import urbanflight._core
__all__: list[str] = ['ClosedLoop']
class ClosedLoop:
    """
    Vehicle + estimator + tracking controller + allocation at 1 kHz, keeping its state across references (replanning).
    
    Thread safety: safe to share across threads; flying calls take the loop's own lock (and its Dryden wind's), so concurrent calls serialise. Read properties between flying calls.
    """
    def __init__(self, vehicle: typing.Any, wind: typing.Any = None, controller: typing.Any = 'adaptive', baseline_gain_scale: typing.Any = 1.0, seed: typing.Any = 0, dt_s: typing.Any = 0.001, log_every: typing.Any = 10, capacity_s: typing.Any = 600.0, truth_vehicle: typing.Any = None) -> None:
        ...
    def finish(self) -> None:
        """
        Log the final state (one control evaluation, no step)
        """
    def hold(self, position: typing.Any, yaw_rad: typing.Any) -> None:
        """
        Hover at a point with a yaw from now on
        """
    def log(self) -> dict:
        """
        The logged time series (numpy arrays, one row per logged step)
        """
    def reset(self, position: typing.Any, velocity: typing.Any, yaw_rad: typing.Any = 0.0) -> None:
        """
        Place the vehicle (at t = 0) and reset estimator, controller and log
        """
    def run_until(self, t_end_s: typing.Any) -> None:
        """
        Fly until loop time t_end_s (logging every log_every steps)
        """
    def set_estimator_dropout(self, dropout: typing.Any = True) -> None:
        """
        Hold the disturbance estimate (no estimator updates) from now on, or resume
        """
    def set_reference(self, trajectory: typing.Any, t0_s: typing.Any) -> None:
        """
        Follow a planned trajectory (a CoreTrajectory) from now on; its t = 0 is loop time t0_s
        """
    def set_rotor_failed(self, rotor: typing.Any, failed: typing.Any = True) -> None:
        """
        Fail (or restore) a rotor from now on: the allocator redistributes over the others
        """
    def set_sensor_fault(self, velocity_noise_std_mps: typing.Any = 0.0, gyro_noise_std_radps: typing.Any = 0.0, velocity_bias_mps: typing.Any = None, gyro_bias_radps: typing.Any = None) -> None:
        """
        Measurement noise (std per step) and constant bias on velocity and body rates from now on
        """
    def set_tabulated_reference(self, t0_s: typing.Any, dt_s: typing.Any, position: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], velocity: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], acceleration: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], jerk: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], yaw: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], yaw_rate: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None:
        """
        Follow a tabulated reference (samples every dt_s, linear interpolation; N x 3 position, velocity, acceleration, jerk, N yaw and yaw rate) from now on; its t = 0 is loop time t0_s (the mission's downwind flight, mission/downwind.py)
        """
    @property
    def estimate(self) -> urbanflight._core.DisturbanceEstimate:
        """
        The estimator's latest DisturbanceEstimate (what the planner takes)
        """
    @property
    def failed_rotors(self) -> list:
        """
        Indices of the rotors the allocator has flagged failed (the mission's failure detection)
        """
    @property
    def log_full(self) -> bool:
        ...
    @property
    def metrics(self) -> dict:
        ...
    @property
    def state(self) -> dict:
        ...
    @property
    def time_s(self) -> float:
        ...
    @property
    def weight_error_ratio(self) -> float:
        """
        The estimator's weight error m_model / m_true - 1 (docs/power.md, section 6)
        """
