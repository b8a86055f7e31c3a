"""
Required power, induced velocity and battery (docs/power.md)
"""
from __future__ import annotations
import numpy
import numpy.typing
import typing
import urbanflight._core
__all__: list[str] = ['Battery', 'BatteryVerdict', 'HoverEndurance', 'PowerModel', 'REGIME_NAMES']
class PowerModel:
    """
    Electrical power model: P_elec = (max(P_ideal, 0) / FM + P_profile) / eta_motor + P_avionics
    """
    @staticmethod
    def s1000(hover_power_target_w: typing.SupportsFloat | typing.SupportsIndex = 1500.0, calibration_mass_kg: typing.SupportsFloat | typing.SupportsIndex = 9.5, figure_of_merit: typing.SupportsFloat | typing.SupportsIndex = 0.55) -> PowerModel:
        """
        S1000 preset: motor efficiency calibrated so hover at calibration_mass_kg draws hover_power_target_w (DJI's ~1500 W at 9.5 kg, uncertain)
        """
    def __init__(self, air_density_kgm3: typing.SupportsFloat | typing.SupportsIndex = 1.225, figure_of_merit: typing.SupportsFloat | typing.SupportsIndex = 0.55, motor_efficiency: typing.SupportsFloat | typing.SupportsIndex = 0.75, profile_power_w: typing.SupportsFloat | typing.SupportsIndex = 0.0, avionics_power_w: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def validate(self) -> None:
        ...
    @property
    def air_density_kgm3(self) -> float:
        ...
    @air_density_kgm3.setter
    def air_density_kgm3(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def avionics_power_w(self) -> float:
        ...
    @avionics_power_w.setter
    def avionics_power_w(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def figure_of_merit(self) -> float:
        ...
    @figure_of_merit.setter
    def figure_of_merit(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def motor_efficiency(self) -> float:
        ...
    @motor_efficiency.setter
    def motor_efficiency(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def profile_power_w(self) -> float:
        ...
    @profile_power_w.setter
    def profile_power_w(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class Battery:
    """
    Battery energy budget (docs/power.md, Battery)
    """
    def __init__(self, cells: typing.SupportsInt | typing.SupportsIndex = 6, capacity_mah: typing.SupportsFloat | typing.SupportsIndex = 15000.0, cell_voltage_v: typing.SupportsFloat | typing.SupportsIndex = 3.7, usable_fraction: typing.SupportsFloat | typing.SupportsIndex = 0.85, reserve_fraction: typing.SupportsFloat | typing.SupportsIndex = 0.2, state_of_charge: typing.SupportsFloat | typing.SupportsIndex = 1.0) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def validate(self) -> None:
        ...
    @property
    def available_energy_wh(self) -> float:
        ...
    @property
    def capacity_mah(self) -> float:
        ...
    @capacity_mah.setter
    def capacity_mah(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def cell_voltage_v(self) -> float:
        ...
    @cell_voltage_v.setter
    def cell_voltage_v(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def cells(self) -> int:
        ...
    @cells.setter
    def cells(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def nominal_energy_wh(self) -> float:
        ...
    @property
    def reserve_fraction(self) -> float:
        ...
    @reserve_fraction.setter
    def reserve_fraction(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def state_of_charge(self) -> float:
        ...
    @state_of_charge.setter
    def state_of_charge(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def usable_fraction(self) -> float:
        ...
    @usable_fraction.setter
    def usable_fraction(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class BatteryVerdict:
    """
    Energy needed vs available
    """
    def __bool__(self) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def energy_available_wh(self) -> float:
        ...
    @property
    def energy_needed_wh(self) -> float:
        ...
    @property
    def margin_fraction(self) -> float:
        ...
    @property
    def margin_wh(self) -> float:
        ...
    @property
    def ok(self) -> bool:
        ...
class HoverEndurance:
    """
    Hover power and endurance
    """
    def __repr__(self) -> str:
        ...
    @property
    def endurance_min(self) -> float:
        ...
    @property
    def endurance_s(self) -> float:
        ...
    @property
    def energy_available_wh(self) -> float:
        ...
    @property
    def hover_power_w(self) -> float:
        ...
def _battery_check(energy_needed_wh: typing.SupportsFloat | typing.SupportsIndex, battery: Battery) -> BatteryVerdict:
    ...
def _hover_endurance(vehicle: urbanflight._core.VehicleParams, model: PowerModel, battery: Battery, takeoff_mass_kg: typing.SupportsFloat | typing.SupportsIndex) -> HoverEndurance:
    ...
def _induced_velocity(arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], arg2: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], arg3: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], arg4: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.int8]]:
    ...
def _power_profile(vehicle: urbanflight._core.VehicleParams, model: PowerModel, disturbance: urbanflight._core.DisturbanceEstimate, time_s: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], velocity_mps: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], acceleration_mps2: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> dict:
    ...
REGIME_NAMES: tuple = ('normal', 'vortex_ring', 'windmill_brake')
