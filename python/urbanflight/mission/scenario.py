"""Mission scenarios: dataclasses with units in the names, TOML loading with
every field validated (errors name the field, e.g. ``wind.gust_intensity_mps``),
and the resolved scenario written back as TOML beside the results.

Every field is optional; the defaults are the embedded default mission (the
S1000 crossing the default city from its south-west to its north-east corner
in urban wind with Dryden gusts). docs/mission.md lists the fields.
"""

from __future__ import annotations

import dataclasses
import math
import os

try:
    import tomllib
except ImportError:  # Python < 3.11: the tomli backport (a dependency there), same API
    try:
        import tomli as tomllib  # type: ignore[no-redef]
    except ImportError:
        tomllib = None
from dataclasses import dataclass, field
from typing import Any

from .._core import InvalidInputError
from .._limits import read_input

__all__ = [
    "BatterySpec",
    "CitySpec",
    "ControllerSpec",
    "MissionSpec",
    "OccupancySpec",
    "PlannerSpec",
    "RouteSpec",
    "Scenario",
    "VehicleSpec",
    "WindSpec",
    "default_scenario",
    "load_scenario",
    "scenario_from_dict",
    "scenario_to_toml",
]

VEHICLE_PRESETS = ("s1000", "hexacopter", "quadrotor")
CONTROLLERS = ("adaptive", "baseline")


@dataclass
class VehicleSpec:
    preset: str = "s1000"  # s1000 | hexacopter | quadrotor
    takeoff_mass_kg: float = 9.5  # S1000 only (the paper's vehicle at 9.5 kg)


@dataclass
class CitySpec:
    source: str = "default"  # "default" (embedded city), a GeoJSON or an OSM (.osm, .osm.pbf) path
    origin_lla: list | None = (
        None  # [lat_deg, lon_deg, alt_m] the one ENU origin; default: footprints' centre
    )
    level_height_m: float = 3.0  # per building:levels when no height is given
    default_height_m: float = 10.0  # when a footprint has no height information


@dataclass
class OccupancySpec:
    resolution_m: float = 2.0  # height-map cell
    inflation_m: float = 3.0  # vehicle radius (~1 m for the S1000) + 2 m margin
    # Extra inflation of the map the route and the planner use (not of the clearance
    # criterion): the planned path keeps inflation_m + this from the buildings so that
    # the tracking error (RMS bound 0.5 m) does not eat into inflation_m.
    tracking_margin_m: float = 0.5
    ground_clearance_m: float = 3.0
    ceiling_m: float = 40.0  # flight ceiling: keeps the route among the buildings (streets)
    map_margin_m: float = 30.0


@dataclass
class RouteSpec:
    start_m: list = field(default_factory=lambda: [-190.0, -125.0, 25.0])  # ENU, in a street
    goal_m: list = field(default_factory=lambda: [190.0, 120.0, 35.0])
    waypoints_m: list | None = None  # explicit waypoints instead of A* (N x 3)
    waypoints_file: str | None = (
        None  # or a .plan / CSV file, placed around city.origin_lla (docs/formats.md)
    )
    search_resolution_m: float = 4.0  # A* lattice, horizontal
    vertical_resolution_m: float = 4.0  # A* lattice, vertical
    clearance_weight: float = 2.0  # A* cost per metre near buildings
    clearance_radius_m: float = 12.0  # beyond this distance no clearance cost


@dataclass
class WindSpec:
    urban: bool = True  # the analytic urban field over the city
    gusts: bool = True  # Dryden gusts on top (mean = urban field at the start)
    gust_wind_speed_20ft_mps: float = 7.7167  # MIL-F-8785C intensity input (light-moderate: 15 kt)
    constant_mps: list = field(default_factory=lambda: [0.0, 0.0, 0.0])  # extra uniform wind


@dataclass
class PlannerSpec:
    # Planning margins below the vehicle's limits: the planner plans at the limits it is
    # given and the tracking controller needs headroom (docs/mission.md). None: the margins
    # of PlannerLimits.from_vehicle (docs/planner.md "Defaults that track"; S1000: 35 deg,
    # 9 m/s, 70 % of the thrust, 80 % of the rate limits); a number replaces that margin.
    max_tilt_deg: float | None = None  # vehicle limit 45 deg
    max_speed_mps: float | None = None  # cruise speed cap (S1000 ~16 m/s)
    thrust_fraction: float | None = None  # of the rotors' total thrust
    rate_fraction: float | None = None  # of the body rate, roll and yaw rate/acceleration limits
    use_disturbance: bool = True  # replan with the latest estimate (rates held at zero)
    # Drag-aware planning (docs/mission.md, "Drag at the planned air velocity"): the planner
    # models the drag at its own planned air velocity with the vehicle's coefficients and the
    # estimated wind; a refused plan is made again at 70 % of the cruise speed, not below
    # min_speed_mps.
    adapt_to_wind: bool = True
    min_speed_mps: float = 2.0
    # The planner's drag coefficient is k x the nominal one, with the wind re-derived so that
    # the drag at the current velocity is the measured one: the estimator identifies c only
    # in still air, the true c can be 1.5x nominal.
    drag_coeff_margin: float = 1.5
    # Estimate the drag-coefficient scale k jointly with the wind at each plan from the logged
    # drag force at several air velocities (mission/drag_scale.py; docs/power.md section 6):
    # the planner's coefficient becomes drag_coeff_margin x k x nominal and the power
    # prediction uses k. k stays 1 (reported unobservable) until the velocity has varied.
    estimate_drag_scale: bool = True


@dataclass
class ControllerSpec:
    type: str = "adaptive"  # adaptive | baseline
    baseline_gain_scale: float = 1.0  # the autopilot's true gains / nominal


@dataclass
class MissionSpec:
    replan_period_s: float = 5.0
    initial_hover_s: float = 2.0  # hover at the start first: the estimator converges on the wind
    duration_limit_s: float = 240.0
    goal_radius_m: float = 2.0  # reached: within this of the goal at the end
    settle_speed_mps: float = 0.3  # done when the last plan is over and slower than this
    settle_timeout_s: float = 5.0  # extra time allowed to settle after the last plan
    min_replan_horizon_s: float = 3.0  # no replan when less than this remains of the plan
    replan_from_reference_within_m: float = (
        1.0  # replan from the reference state while tracking is this close
    )
    dt_s: float = 0.001  # closed loop (1 kHz)
    log_rate_hz: float = 100.0  # logged samples per second
    # Rotor failure response (docs/mission.md): on the allocator's failure flag the mission
    # replans at once with the thrust limit derated to thrust_fraction_after_failure of the
    # torque-balanced thrust the remaining rotors give (and half the yaw rate/acceleration),
    # or, when that thrust is below min_thrust_to_weight_after_failure x the estimated
    # weight (or yaw is lost, or three replans fail), leaves the route: a safe hold (a
    # planned stop, then hover for hold_duration_s) when it can hold against the wind, else
    # a landing or a flight downwind to a clear landing (reported in the summary).
    thrust_fraction_after_failure: float = 0.9
    min_thrust_to_weight_after_failure: float = 1.15
    hold_duration_s: float = 10.0


@dataclass
class BatterySpec:
    cells: int = 6
    capacity_mah: float = 15000.0
    cell_voltage_v: float = 3.7
    usable_fraction: float = 0.85
    reserve_fraction: float = 0.2


@dataclass
class Scenario:
    name: str = "default city crossing"
    seed: int = 0
    vehicle: VehicleSpec = field(default_factory=VehicleSpec)
    city: CitySpec = field(default_factory=CitySpec)
    occupancy: OccupancySpec = field(default_factory=OccupancySpec)
    route: RouteSpec = field(default_factory=RouteSpec)
    wind: WindSpec = field(default_factory=WindSpec)
    planner: PlannerSpec = field(default_factory=PlannerSpec)
    controller: ControllerSpec = field(default_factory=ControllerSpec)
    mission: MissionSpec = field(default_factory=MissionSpec)
    battery: BatterySpec = field(default_factory=BatterySpec)
    base_dir: str = field(default=".", repr=False)  # relative paths resolve against this

    def validate(self) -> Scenario:
        _validate(self)
        return self


_SECTIONS = {f.name: f.type for f in dataclasses.fields(Scenario)}
_SECTION_CLASSES = {
    "vehicle": VehicleSpec,
    "city": CitySpec,
    "occupancy": OccupancySpec,
    "route": RouteSpec,
    "wind": WindSpec,
    "planner": PlannerSpec,
    "controller": ControllerSpec,
    "mission": MissionSpec,
    "battery": BatterySpec,
}


# The most samples a mission log holds (duration_limit_s x log_rate_hz; docs/limits.md).
MAX_LOG_SAMPLES = 1_000_000


def _fail(name: str, why: str):
    msg = f"{name}: {why}"
    raise InvalidInputError(msg)


def _number(name, v, lo=-math.inf, hi=math.inf, lo_open=False, integer=False):
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        _fail(name, f"must be a number, got {v!r:.80}")
    try:
        x = float(v)
    except OverflowError:  # an int beyond the float range
        x = math.inf
    if not math.isfinite(x):
        _fail(name, f"must be finite, got {v!r:.80}")
    if integer and not (isinstance(v, int) or x.is_integer()):
        _fail(name, f"must be an integer, got {v!r}")
    if integer and isinstance(v, int):
        # Compare the int itself: float(2**63) == float(2**63 - 1) would let 2**63 through.
        if v < lo or v > hi:
            msg = f"{name} = {v!r}: must be in [{lo:g}, {hi:g}]"
            raise InvalidInputError(msg)
        return v
    if x < lo or (lo_open and x <= lo) or x > hi:
        lo_s = ("> " if lo_open else ">= ") + f"{lo:g}"
        rng = lo_s if hi == math.inf else f"in [{lo:g}, {hi:g}]" if not lo_open else f"{lo_s} and <= {hi:g}"
        msg = f"{name} = {v!r}: must be {rng}"
        raise InvalidInputError(msg)
    if integer and not (lo <= int(x) <= hi):  # an integral float rounded past the bound
        msg = f"{name} = {v!r}: must be in [{lo:g}, {hi:g}]"
        raise InvalidInputError(msg)
    return int(x) if integer else x


def _vec(name, v, n=3):
    if not isinstance(v, (list, tuple)) or len(v) != n:
        _fail(name, f"must be a list of {n} numbers, got {v!r:.80}")
    return [_number(f"{name}[{i}]", x) for i, x in enumerate(v)]


def _bool(name, v):
    if not isinstance(v, bool):
        _fail(name, f"must be true or false, got {v!r:.80}")
    return v


def _choice(name, v, choices):
    if not isinstance(v, str) or v not in choices:
        _fail(name, f"= {v!r:.80}: must be one of {', '.join(choices)}")
    return v


def _text(name, v):
    """A string that TOML can hold (UTF-8 encodable: no lone surrogates)."""
    if not isinstance(v, str):
        _fail(name, f"must be a string, got {v!r:.80}")
    try:
        v.encode("utf-8")
    except UnicodeEncodeError:
        _fail(name, f"= {v!r:.80}: must be valid Unicode text")
    return v


def _validate(s: Scenario) -> None:
    s.name = _text("name", s.name)
    s.seed = _number("seed", s.seed, 0, 2**63 - 1, integer=True)
    v = s.vehicle
    v.preset = _choice("vehicle.preset", v.preset, VEHICLE_PRESETS)
    v.takeoff_mass_kg = _number("vehicle.takeoff_mass_kg", v.takeoff_mass_kg, 4.0, 11.0)
    c = s.city
    if not isinstance(c.source, str) or not c.source:
        _fail("city.source", 'must be "default", a GeoJSON or an OpenStreetMap (.osm, .osm.pbf) path')
    c.source = _text("city.source", c.source)
    if c.source != "default":
        path = c.source if os.path.isabs(c.source) else os.path.join(s.base_dir, c.source)
        if not os.path.isfile(path):  # a directory "exists" too
            _fail("city.source", f"city file {c.source!r} not found")
    if c.origin_lla is not None:
        c.origin_lla = _vec("city.origin_lla", c.origin_lla)
        if abs(c.origin_lla[0]) > 90 or abs(c.origin_lla[1]) > 180:
            _fail("city.origin_lla", "latitude must be in [-90, 90] and longitude in [-180, 180] deg")
    c.level_height_m = _number("city.level_height_m", c.level_height_m, 0.0, 20.0, lo_open=True)
    c.default_height_m = _number("city.default_height_m", c.default_height_m, 0.0, 500.0, lo_open=True)
    o = s.occupancy
    o.resolution_m = _number("occupancy.resolution_m", o.resolution_m, 0.1, 50.0)
    o.inflation_m = _number("occupancy.inflation_m", o.inflation_m, 0.0, 50.0)
    o.ground_clearance_m = _number("occupancy.ground_clearance_m", o.ground_clearance_m, 0.0, 100.0)
    o.ceiling_m = _number("occupancy.ceiling_m", o.ceiling_m, 1.0, 1000.0)
    if o.ceiling_m <= o.ground_clearance_m:
        _fail("occupancy.ceiling_m", "must be above occupancy.ground_clearance_m")
    o.map_margin_m = _number("occupancy.map_margin_m", o.map_margin_m, 0.0, 1000.0)
    o.tracking_margin_m = _number("occupancy.tracking_margin_m", o.tracking_margin_m, 0.0, 10.0)
    r = s.route
    r.start_m = _vec("route.start_m", r.start_m)
    r.goal_m = _vec("route.goal_m", r.goal_m)
    if r.waypoints_file is not None:
        r.waypoints_file = _text("route.waypoints_file", r.waypoints_file)
        if r.waypoints_m is not None:
            _fail("route.waypoints_file", "give route.waypoints_m or route.waypoints_file, not both")
        path = (
            r.waypoints_file
            if os.path.isabs(r.waypoints_file)
            else os.path.join(s.base_dir, r.waypoints_file)
        )
        if not os.path.isfile(path):
            _fail("route.waypoints_file", f"file {r.waypoints_file!r} not found")
    if r.waypoints_m is not None:
        if not isinstance(r.waypoints_m, (list, tuple)) or len(r.waypoints_m) < 2:
            _fail("route.waypoints_m", "must be a list of at least 2 [x, y, z] points")
        r.waypoints_m = [_vec(f"route.waypoints_m[{i}]", p) for i, p in enumerate(r.waypoints_m)]
    r.search_resolution_m = _number("route.search_resolution_m", r.search_resolution_m, 0.5, 50.0)
    r.vertical_resolution_m = _number("route.vertical_resolution_m", r.vertical_resolution_m, 0.5, 50.0)
    r.clearance_weight = _number("route.clearance_weight", r.clearance_weight, 0.0, 100.0)
    r.clearance_radius_m = _number("route.clearance_radius_m", r.clearance_radius_m, 0.0, 200.0)
    w = s.wind
    w.urban = _bool("wind.urban", w.urban)
    w.gusts = _bool("wind.gusts", w.gusts)
    w.gust_wind_speed_20ft_mps = _number(
        "wind.gust_wind_speed_20ft_mps", w.gust_wind_speed_20ft_mps, 0.0, 30.0
    )
    w.constant_mps = _vec("wind.constant_mps", w.constant_mps)
    p = s.planner
    if p.max_tilt_deg is not None:
        p.max_tilt_deg = _number("planner.max_tilt_deg", p.max_tilt_deg, 5.0, 60.0)
    if p.max_speed_mps is not None:
        p.max_speed_mps = _number("planner.max_speed_mps", p.max_speed_mps, 0.5, 30.0)
    if p.thrust_fraction is not None:
        p.thrust_fraction = _number("planner.thrust_fraction", p.thrust_fraction, 0.3, 1.0)
    if p.rate_fraction is not None:
        p.rate_fraction = _number("planner.rate_fraction", p.rate_fraction, 0.1, 1.0)
    p.use_disturbance = _bool("planner.use_disturbance", p.use_disturbance)
    p.adapt_to_wind = _bool("planner.adapt_to_wind", p.adapt_to_wind)
    p.estimate_drag_scale = _bool("planner.estimate_drag_scale", p.estimate_drag_scale)
    # The speed floor against the limits planned with (the scenario's or the default margins').
    from .run import build_vehicle, planner_limits

    planned = planner_limits(s, build_vehicle(s))
    p.min_speed_mps = _number("planner.min_speed_mps", p.min_speed_mps, 0.1, 30.0)
    p.drag_coeff_margin = _number("planner.drag_coeff_margin", p.drag_coeff_margin, 0.25, 4.0)
    if p.min_speed_mps > planned.max_speed_mps:
        _fail(
            "planner.min_speed_mps",
            f"= {p.min_speed_mps!r}: must be <= the planned speed cap "
            f"{planned.max_speed_mps:g} m/s (planner.max_speed_mps or the default margin)",
        )
    k = s.controller
    k.type = _choice("controller.type", k.type, CONTROLLERS)
    k.baseline_gain_scale = _number("controller.baseline_gain_scale", k.baseline_gain_scale, 0.1, 10.0)
    m = s.mission
    m.replan_period_s = _number("mission.replan_period_s", m.replan_period_s, 0.0, 600.0)
    m.initial_hover_s = _number("mission.initial_hover_s", m.initial_hover_s, 0.0, 60.0)
    m.duration_limit_s = _number("mission.duration_limit_s", m.duration_limit_s, 1.0, 3600.0)
    m.goal_radius_m = _number("mission.goal_radius_m", m.goal_radius_m, 0.0, 100.0, lo_open=True)
    m.settle_speed_mps = _number("mission.settle_speed_mps", m.settle_speed_mps, 0.0, 10.0, lo_open=True)
    m.settle_timeout_s = _number("mission.settle_timeout_s", m.settle_timeout_s, 0.0, 600.0)
    m.min_replan_horizon_s = _number("mission.min_replan_horizon_s", m.min_replan_horizon_s, 0.0, 600.0)
    m.replan_from_reference_within_m = _number(
        "mission.replan_from_reference_within_m", m.replan_from_reference_within_m, 0.0, 100.0
    )
    m.dt_s = _number("mission.dt_s", m.dt_s, 1e-4, 0.01)
    m.log_rate_hz = _number("mission.log_rate_hz", m.log_rate_hz, 1.0, 1.0 / m.dt_s)
    if m.duration_limit_s * m.log_rate_hz > MAX_LOG_SAMPLES:
        # The log is preallocated for the whole duration limit: its memory is bounded here.
        _fail(
            "mission.log_rate_hz",
            f"{m.log_rate_hz:g} Hz x mission.duration_limit_s {m.duration_limit_s:g} s = "
            f"{m.duration_limit_s * m.log_rate_hz:.0f} logged samples, more than the limit of {MAX_LOG_SAMPLES}",
        )
    m.thrust_fraction_after_failure = _number(
        "mission.thrust_fraction_after_failure", m.thrust_fraction_after_failure, 0.3, 1.0
    )
    m.min_thrust_to_weight_after_failure = _number(
        "mission.min_thrust_to_weight_after_failure", m.min_thrust_to_weight_after_failure, 1.0, 5.0
    )
    m.hold_duration_s = _number("mission.hold_duration_s", m.hold_duration_s, 0.0, 600.0)
    b = s.battery
    b.cells = _number("battery.cells", b.cells, 1, 24, integer=True)
    b.capacity_mah = _number("battery.capacity_mah", b.capacity_mah, 0.0, 1e6, lo_open=True)
    b.cell_voltage_v = _number("battery.cell_voltage_v", b.cell_voltage_v, 1.0, 5.0)
    b.usable_fraction = _number("battery.usable_fraction", b.usable_fraction, 0.0, 1.0, lo_open=True)
    b.reserve_fraction = _number("battery.reserve_fraction", b.reserve_fraction, 0.0, 1.0)


def default_scenario() -> Scenario:
    """The embedded default mission (no files needed)."""
    return Scenario().validate()


def scenario_from_dict(data: dict, base_dir: str = ".") -> Scenario:
    """A validated Scenario from a dict shaped like the TOML file; unknown names are errors."""
    if not isinstance(data, dict):
        _fail("scenario", "must be a table")
    s = Scenario(base_dir=base_dir)
    for key, value in data.items():
        if key in _SECTION_CLASSES:
            if not isinstance(value, dict):
                _fail(key, "must be a table ([" + key + "])")
            spec = getattr(s, key)
            names = {f.name for f in dataclasses.fields(spec)}
            for k, v in value.items():
                if k not in names:
                    _fail(f"{key}.{k}", f"unknown field (known: {', '.join(sorted(names))})")
                setattr(spec, k, v)
        elif key in ("name", "seed"):
            setattr(s, key, value)
        else:
            _fail(key, "unknown field or section (known: name, seed, " + ", ".join(_SECTION_CLASSES) + ")")
    return s.validate()


def load_scenario(path) -> Scenario:
    """Read and validate a TOML scenario file."""
    path = os.fspath(path)
    if tomllib is None:
        msg = (
            f"{path}: reading TOML scenarios needs Python >= 3.11 (tomllib) "
            f"or the tomli package (pip install tomli)"
        )
        raise InvalidInputError(msg)
    try:
        data = tomllib.loads(
            read_input(path, "scenario", "scenario", binary=True).decode("utf-8")
        )  # within its cap
    except FileNotFoundError:
        raise
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:  # type: ignore[union-attr]
        msg = f"{path}: not valid TOML ({exc})"
        raise InvalidInputError(msg) from None
    except RecursionError:
        msg = f"{path}: not valid TOML (nested too deeply)"
        raise InvalidInputError(msg) from None
    return scenario_from_dict(data, base_dir=os.path.dirname(os.path.abspath(path)))


_TOML_ESCAPES = {'"': '\\"', "\\": "\\\\", "\n": "\\n", "\t": "\\t", "\r": "\\r"}


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, str):
        # TOML basic string: escape the quote, the backslash and every control character.
        return (
            '"'
            + "".join(
                _TOML_ESCAPES.get(ch) or (f"\\u{ord(ch):04x}" if ord(ch) < 0x20 or ord(ch) == 0x7F else ch)
                for ch in v
            )
            + '"'
        )
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    msg = f"cannot write {v!r} as TOML"
    raise TypeError(msg)


def scenario_to_toml(s: Scenario) -> str:
    """The resolved scenario as TOML (loads back to the same Scenario)."""
    lines = [f"name = {_toml_value(s.name)}", f"seed = {s.seed}", ""]
    for section in _SECTION_CLASSES:
        lines.append(f"[{section}]")
        for f in dataclasses.fields(getattr(s, section)):
            v = getattr(getattr(s, section), f.name)
            if v is None:
                continue
            lines.append(f"{f.name} = {_toml_value(v)}")
        lines.append("")
    return "\n".join(lines)
