"""The urban mission (docs/mission.md): the S1000 crossing a city in gusty wind,
waypoints by A*, replanning every few seconds with the latest wind estimate, the
adaptive controller in the loop, the paper's figures from the run.

    from urbanflight import mission
    result = mission.run_mission()              # the embedded default mission
    mission.write_outputs(result, "out/mission")  # summary.json, logs, scenario, figures
    fig = mission.figures.position_tracking(result)
"""

from __future__ import annotations

from . import figures
from .outputs import write_outputs
from .planner import MissionPlanner
from .run import (
    Fault,
    MissionResult,
    PlanRecord,
    build_city,
    build_supervisor,
    build_wind,
    planner_limits,
    run_mission,
)
from .scenario import (
    Scenario,
    default_scenario,
    load_scenario,
    scenario_from_dict,
    scenario_to_toml,
)
from .supervisor import MissionState, MissionSupervisor

__all__ = [
    "Fault",
    "MissionPlanner",
    "MissionResult",
    "MissionState",
    "MissionSupervisor",
    "PlanRecord",
    "Scenario",
    "build_city",
    "build_supervisor",
    "build_wind",
    "default_scenario",
    "figures",
    "load_scenario",
    "planner_limits",
    "run_mission",
    "scenario_from_dict",
    "scenario_to_toml",
    "write_outputs",
]
