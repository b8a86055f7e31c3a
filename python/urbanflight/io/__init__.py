"""File formats (docs/formats.md): waypoints (CSV, QGroundControl .plan), city
footprints (GeoJSON, OpenStreetMap .osm/.osm.pbf), all placed around one
geodetic origin (io.geodetic)."""

from __future__ import annotations

from .geodetic import MAX_RANGE_M, check_origin_lla, enu_to_lla, lla_to_enu
from .geojson import city_from_geojson
from .osm import city_from_osm
from .plan import Geofence, PlanMission, check_geofence
from .waypoints import read_csv_waypoints, read_plan, read_waypoints, write_csv_waypoints, write_plan

__all__ = [
    "MAX_RANGE_M",
    "Geofence",
    "PlanMission",
    "check_geofence",
    "check_origin_lla",
    "city_from_geojson",
    "city_from_osm",
    "enu_to_lla",
    "lla_to_enu",
    "read_csv_waypoints",
    "read_plan",
    "read_waypoints",
    "write_csv_waypoints",
    "write_plan",
]
