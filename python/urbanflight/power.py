"""Required power, induced velocity and battery energy (paper Section V; docs/power.md).

The numerics are C++ (``urbanflight._core.power``); this module adapts Python
inputs: any trajectory object with ``duration`` and ``sample(t)`` (returning
arrays ``velocity`` (N, 3) and ``acceleration`` (N, 3)), disturbance estimates
given as objects or dicts, numpy broadcasting.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import _core, vehicles
from ._core import InvalidInputError
from ._core.power import REGIME_NAMES, Battery, BatteryVerdict, HoverEndurance, PowerModel
from .estimation import as_disturbance

__all__ = [
    "DEFAULT_SAMPLE_PERIOD_S",
    "REGIME_NAMES",
    "REGIME_NORMAL",
    "REGIME_VORTEX_RING",
    "REGIME_WINDMILL_BRAKE",
    "Battery",
    "BatteryVerdict",
    "Discharge",
    "DrawnPower",
    "HoverEndurance",
    "PowerModel",
    "PowerProfile",
    "as_disturbance",
    "battery_check",
    "discharge",
    "drawn_power",
    "hover_endurance",
    "induced_velocity",
    "required_power",
]

REGIME_NORMAL, REGIME_VORTEX_RING, REGIME_WINDMILL_BRAKE = 0, 1, 2
# Default sampling of [0, duration] when t is None: 100 Hz, at least 201 samples.
DEFAULT_SAMPLE_PERIOD_S = 0.01


@dataclass(frozen=True)
class PowerProfile:
    """Power along a trajectory. Arrays have one entry per sample time.

    ``power_w`` is electrical (battery) power, ``ideal_power_w`` eq. (28),
    ``profile_power_w`` the blade profile (shaft) power summed over the rotors,
    ``thrust_n`` the total thrust |T_c|, ``induced_velocity_mps`` of the mean
    rotor, ``regime`` the rotor working state code (``REGIME_NAMES[code]``).
    ``energy_wh`` is the trapezoidal integral of ``power_w`` over the samples:
    the energy to go when the trajectory is the plan just made, and
    ``initial_power_w`` the power needed now to start it.
    """

    time: np.ndarray
    power_w: np.ndarray
    ideal_power_w: np.ndarray
    profile_power_w: np.ndarray
    thrust_n: np.ndarray
    induced_velocity_mps: np.ndarray
    airspeed_mps: np.ndarray
    sin_alpha: np.ndarray
    regime: np.ndarray
    energy_wh: float
    peak_power_w: float
    initial_power_w: float
    time_to_go_s: float

    @property
    def energy_to_go_wh(self) -> float:
        return self.energy_wh

    @property
    def current_power_w(self) -> float:
        return self.initial_power_w

    @property
    def regime_names(self) -> list:
        return [REGIME_NAMES[int(r)] for r in self.regime]

    @property
    def in_vortex_ring(self) -> np.ndarray:
        return self.regime == REGIME_VORTEX_RING


def _number(value, field):
    """The binding layer's scalar converter (InvalidInputError naming the field and value)."""
    return _core._to_double(value, field)


def required_power(
    trajectory,
    vehicle=None,
    disturbance=None,
    t=None,
    *,
    model: PowerModel | None = None,
    start_time_s: float | None = None,
) -> PowerProfile:
    """Electrical and ideal power needed to fly ``trajectory`` (paper eqs. 23-28, corrected).

    trajectory: any object with ``duration`` [s] and ``sample(t)`` returning arrays
        ``velocity`` (N, 3) and ``acceleration`` (N, 3) in ENU (the planner's Trajectory).
    vehicle: VehicleParams (mass, rotor count and radii); default ``vehicles.s1000()``.
    disturbance: None (still air), a DisturbanceEstimate, a dict or an object with
        drag_accel_mps2, drag_accel_rate_mps3, wind_mps, wind_rate_mps2, time_s.
        They are extrapolated linearly to each forward time (Remark IV.1). With the
        default ``model.drag_source == "airframe"`` the thrust balances the vehicle's
        own drag at the free stream v - w_hat (only the wind of the estimate is used);
        with ``"estimate"`` it balances the drag estimate (the paper's eq. 23).
    t: sample times in [0, duration] on the trajectory's clock; default a dense grid
        (100 Hz, at least 201 samples).
    model: PowerModel; default ``PowerModel.s1000()`` (hover FM 0.55, induced power
        factor 1.15, profile power P_0 (1 + 4.65 mu^2), motor/ESC efficiency calibrated
        to 1500 W hover at 9.5 kg, airframe drag).
    start_time_s: the disturbance clock's time at trajectory t = 0; default the
        estimate's own time_s (a plan made from the latest estimate).
    """
    if trajectory is None:
        msg = "trajectory: must not be None"
        raise InvalidInputError(msg)
    if not hasattr(trajectory, "sample") or not hasattr(trajectory, "duration"):
        msg = "trajectory: needs a duration and a sample(t) method"
        raise InvalidInputError(msg)
    duration = _number(trajectory.duration, "trajectory.duration")
    if not math.isfinite(duration):
        msg = f"trajectory.duration = {duration}: must be finite"
        raise InvalidInputError(msg)
    if vehicle is None:
        vehicle = vehicles.s1000()
    if model is None:
        model = PowerModel.s1000()
    dist = as_disturbance(disturbance)
    if t is None:
        if not duration > 0.0:
            msg = f"trajectory.duration = {duration}: must be > 0 (empty trajectory)"
            raise InvalidInputError(msg)
        n = max(201, int(math.ceil(duration / DEFAULT_SAMPLE_PERIOD_S)) + 1)
        t = np.linspace(0.0, duration, n)
    else:
        try:
            t = np.ascontiguousarray(t, dtype=np.float64).reshape(-1)
        except (TypeError, ValueError):
            msg = "t: must be an array of sample times"
            raise InvalidInputError(msg) from None
        if t.size == 0:
            msg = "t: must have at least one sample (empty trajectory)"
            raise InvalidInputError(msg)
        if duration < 0.0:
            msg = f"trajectory.duration = {duration}: must be >= 0"
            raise InvalidInputError(msg)
    n = t.size
    s = trajectory.sample(t)
    t0 = dist.time_s if start_time_s is None else _number(start_time_s, "start_time_s")
    if not math.isfinite(t0):
        msg = f"start_time_s = {t0}: must be finite"
        raise InvalidInputError(msg)
    tau = t + t0 if t0 != 0.0 else t
    r = _core.power._power_profile(vehicle, model, dist, tau, s.velocity, s.acceleration)
    return PowerProfile(
        time=t,
        power_w=r["power_w"],
        ideal_power_w=r["ideal_power_w"],
        profile_power_w=r["profile_power_w"],
        thrust_n=r["thrust_n"],
        induced_velocity_mps=r["induced_velocity_mps"],
        airspeed_mps=r["airspeed_mps"],
        sin_alpha=r["sin_alpha"],
        regime=r["regime"],
        energy_wh=r["energy_wh"],
        peak_power_w=r["peak_power_w"],
        initial_power_w=r["initial_power_w"],
        time_to_go_s=r["duration_s"],
    )


def induced_velocity(
    thrust_n, airspeed_mps, sin_alpha, rho_kgm3, disc_area_m2, *, return_regime: bool = False
):
    """Induced velocity [m/s] of one rotor (eqs. 25-26, physical root in every regime).

    Vectorised with numpy broadcasting. thrust_n >= 0, airspeed_mps >= 0, sin_alpha
    in [-1, 1] (+1 axial climb, -1 axial descent), rho_kgm3 > 0, disc_area_m2 > 0.
    With ``return_regime`` also the regime codes (REGIME_NAMES).
    """
    names = ("thrust_n", "airspeed_mps", "sin_alpha", "rho_kgm3", "disc_area_m2")
    arrays = []
    for name, value in zip(names, (thrust_n, airspeed_mps, sin_alpha, rho_kgm3, disc_area_m2)):
        try:
            arrays.append(np.asarray(value, dtype=np.float64))
        except (TypeError, ValueError):
            msg = f"{name}: must be numeric, got {value!r}"
            raise InvalidInputError(msg) from None
    try:
        b = np.broadcast_arrays(*arrays)
    except ValueError as exc:
        msg = f"induced_velocity: shapes do not broadcast: {exc}"
        raise InvalidInputError(msg) from None
    shape = b[0].shape
    flat = [np.ascontiguousarray(x).reshape(-1) for x in b]
    vi, regime = _core.power._induced_velocity(*flat)
    vi = vi.reshape(shape)
    regime = regime.reshape(shape)
    if shape == ():
        vi, regime = float(vi), int(regime)
    return (vi, regime) if return_regime else vi


def battery_check(profile, battery: Battery | None = None, *, hold_limit_s: float = 7200.0) -> BatteryVerdict:
    """Energy needed against the battery's available energy (needed, available, margin,
    ok) and, when ``profile`` has a time and a power series (a PowerProfile, or a dict
    or object with ``time`` and ``power_w``), the equivalent circuit's prediction:
    voltage_at_goal_v, min_voltage_v, soc_at_goal, time_to_cutoff_s (from the start,
    holding the last power after the goal, at most hold_limit_s more), cutoff_margin_s
    and cutoff_before_goal (then ok is False). A plain number is energy in Wh."""
    if battery is None:
        battery = Battery()
    series = _series(profile)
    if series is not None:
        t, p = series
        return _core.power._battery_check_profile(battery, t, p, hold_limit_s)
    energy = profile.energy_wh if hasattr(profile, "energy_wh") else profile
    return _core.power._battery_check(energy, battery)


def _series(profile):
    if isinstance(profile, dict):
        t, p = profile.get("time"), profile.get("power_w")
    else:
        t, p = getattr(profile, "time", None), getattr(profile, "power_w", None)
    if t is None or p is None:
        return None
    return _array1(t, "time"), _array1(p, "power_w")


def _array1(value, field):
    try:
        a = np.ascontiguousarray(value, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        msg = f"{field}: must be a float array"
        raise InvalidInputError(msg) from None
    if a.size == 0:
        msg = f"{field}: must have at least one sample"
        raise InvalidInputError(msg)
    return a


@dataclass(frozen=True)
class Discharge:
    """The pack along a load (equivalent circuit, docs/power.md section 5): pack voltage,
    current and state of charge at each sample; the first cut-off crossing."""

    time: np.ndarray
    voltage_v: np.ndarray
    current_a: np.ndarray
    soc: np.ndarray
    cutoff_reached: bool
    cutoff_time_s: float
    final_voltage_v: float
    min_voltage_v: float
    final_soc: float
    energy_wh: float
    power_limited: bool


def discharge(
    time_s, load, battery: Battery | None = None, *, kind: str = "power", max_step_s: float = 0.5
) -> Discharge:
    """Pack voltage along a load given at time_s (piecewise linear): electrical power [W]
    (``kind="power"``, e.g. a PowerProfile's power_w) or current [A] (``"current"``)."""
    if battery is None:
        battery = Battery()
    t = _array1(time_s, "time_s")
    load_a = _array1(load, "load")
    r = _core.power._discharge(battery, t, load_a, str(kind), max_step_s)
    return Discharge(
        time=t,
        voltage_v=r["voltage_v"],
        current_a=r["current_a"],
        soc=r["soc"],
        cutoff_reached=bool(r["cutoff_reached"]),
        cutoff_time_s=float(r["cutoff_time_s"]),
        final_voltage_v=float(r["final_voltage_v"]),
        min_voltage_v=float(r["min_voltage_v"]),
        final_soc=float(r["final_soc"]),
        energy_wh=float(r["energy_wh"]),
        power_limited=bool(r["power_limited"]),
    )


@dataclass(frozen=True)
class DrawnPower:
    """Electrical power of a flown (simulated or logged) flight from its rotor thrusts."""

    time: np.ndarray
    power_w: np.ndarray
    energy_wh: float


def drawn_power(
    time_s, rotor_thrust_n, disc_normal, air_velocity_mps, vehicle=None, *, model: PowerModel | None = None
) -> DrawnPower:
    """The power the rotors actually draw: the per-rotor model of ``required_power``
    with each rotor's thrust (N, rotor_count), the disc normal (body z in ENU, (N, 3))
    and the free stream at the vehicle (v - w, ENU, (N, 3)). Energy by trapezoid."""
    if vehicle is None:
        vehicle = vehicles.s1000()
    if model is None:
        model = PowerModel.s1000()
    t = _array1(time_s, "time_s")
    arrays = []
    for name, value in (
        ("rotor_thrust_n", rotor_thrust_n),
        ("disc_normal", disc_normal),
        ("air_velocity_mps", air_velocity_mps),
    ):
        try:
            arrays.append(np.ascontiguousarray(value, dtype=np.float64))
        except (TypeError, ValueError):
            msg = f"{name}: must be a float array"
            raise InvalidInputError(msg) from None
    r = _core.power._drawn_power(vehicle, model, t, *arrays)
    return DrawnPower(time=t, power_w=r["power_w"], energy_wh=float(r["energy_wh"]))


def hover_endurance(
    vehicle=None,
    battery: Battery | None = None,
    model: PowerModel | None = None,
    takeoff_mass_kg: float | None = None,
) -> HoverEndurance:
    """Hover power and time until the battery's available energy is spent, in still
    air at takeoff_mass_kg (default the vehicle's mass)."""
    if vehicle is None:
        vehicle = vehicles.s1000()
    if battery is None:
        battery = Battery()
    if model is None:
        model = PowerModel.s1000()
    mass = vehicle.mass_kg if takeoff_mass_kg is None else takeoff_mass_kg
    return _core.power._hover_endurance(vehicle, model, battery, mass)
