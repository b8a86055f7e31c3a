"""The environment the vehicle flies in (docs/mission.md, docs/wind.md): the city's box
buildings, the occupancy map that inflates them for planning, and the A* route search.

- ``City(buildings)``: (N, 5) rows [x_min, y_min, x_max, y_max, height_m] (ENU, m);
  ``default_city()`` the built-in one. The urban wind field (``urbanflight.wind.Urban``)
  takes a City.
- ``OccupancyMap(city, ...)``: the inflated obstacle grid that ``plan`` and ``find_route`` query.
- ``find_route(map, start, goal, ...)``: A* waypoints clear of the inflated buildings.
"""

from __future__ import annotations

from ._core import OccupancyMap, RouteSearchResult, find_route
from ._core.wind import City, default_city

__all__ = ["City", "OccupancyMap", "RouteSearchResult", "default_city", "find_route"]
