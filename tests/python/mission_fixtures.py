"""The short mission the Python tests fly: the default scenario over the first three waypoints
of a route through the default city (two legs and one turn), cut at a duration limit."""

from __future__ import annotations

from urbanflight import mission

SHORT_ROUTE_M = [[-190.0, -125.0, 25.0], [-120.0, -120.0, 25.0], [-120.0, -80.0, 28.0]]


def short_scenario(duration_limit_s=12.0, **mission_fields):
    """The default scenario on SHORT_ROUTE_M with `duration_limit_s` and any other
    `mission.<field>` overrides, validated."""
    s = mission.default_scenario()
    s.route.waypoints_m = [list(p) for p in SHORT_ROUTE_M]
    s.mission.duration_limit_s = duration_limit_s
    for k, v in mission_fields.items():
        setattr(s.mission, k, v)
    return s.validate()
